// The checks that stand before rosbag (bag_structure.h): each message layout against roscpp's
// own serialisation of a filled message (every shorter prefix and a corrupted length refused),
// and the record walk on a bag rosbag wrote (accepted) and on cut and corrupted copies
// (refused, with the place).
#include "valvetrain_hil/ros/bag_structure.h"

#include <rosbag/bag.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/TimeReference.h>
#include <valvetrain_hil/AccelerometerBatch.h>
#include <valvetrain_hil/CamState.h>
#include <valvetrain_hil/SimulationMetadata.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

using namespace valvetrain_hil::ros_glue;

namespace {
template <typename M>
std::vector<std::uint8_t> serialized(const M& m) {
  std::vector<std::uint8_t> b(ros::serialization::serializationLength(m));
  ros::serialization::OStream os(b.data(), static_cast<std::uint32_t>(b.size()));
  ros::serialization::serialize(os, m);
  return b;
}

template <typename M>
void expect_layout(const M& m, const char* layout, std::size_t first_length_at) {
  const auto b = serialized(m);
  EXPECT_TRUE(serialized_fits(b.data(), b.size(), layout)) << layout;
  for (std::size_t n = 0; n < b.size(); ++n) EXPECT_FALSE(serialized_fits(b.data(), n, layout)) << layout << " cut at " << n;
  auto bad = b;  // the first length prefix (the header's frame_id) made huge
  bad[first_length_at + 3] = 0x7F;
  EXPECT_FALSE(serialized_fits(bad.data(), bad.size(), layout)) << layout;
}

std::vector<char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void write_all(const std::string& path, const std::vector<char>& data, std::size_t n) {
  std::ofstream(path, std::ios::binary).write(data.data(), static_cast<std::streamsize>(n));
}
}  // namespace

TEST(BagStructure, EachLayoutMatchesRoscppsSerialisation) {
  constexpr std::size_t kFrameIdLength = 12;  // after seq and stamp
  valvetrain_hil::AccelerometerBatch a;
  a.header.frame_id = "f";
  a.channel = "in_2";
  a.unit = "m/s^2";
  a.measurement_point = "valve";
  a.samples = {1.0f, 2.0f, 3.0f};
  expect_layout(a, layouts::kAccelerometerBatch, kFrameIdLength);
  valvetrain_hil::CamState c;
  c.header.frame_id = "cam";
  expect_layout(c, layouts::kCamState, kFrameIdLength);
  valvetrain_hil::SimulationMetadata md;
  md.header.frame_id = "x";
  md.package_version = "0.1";
  md.model_description = "realtime";
  md.element_names = {"In.2", "Ex.2"};
  md.element_graph_names = {"in_2"};
  md.notes = {"a note"};
  expect_layout(md, layouts::kSimulationMetadata, kFrameIdLength);
  sensor_msgs::TimeReference t;
  t.header.frame_id = "p";
  t.source = "encoder";
  expect_layout(t, layouts::kTimeReference, kFrameIdLength);
  sensor_msgs::Imu imu;
  imu.header.frame_id = "imu";
  expect_layout(imu, layouts::kImu, kFrameIdLength);
}

TEST(BagStructure, AcceptsWhatRosbagWroteAndRefusesCutOrCorruptCopies) {
  const std::string path = ::testing::TempDir() + "vt_bag_structure.bag";
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    valvetrain_hil::AccelerometerBatch a;
    a.samples.assign(20, 1.0f);
    for (int i = 1; i <= 50; ++i) bag.write("/a", ros::Time(1000 + i), a);
  }
  const BagStructure ok = check_bag_structure(path);
  EXPECT_TRUE(ok.ok) << ok.problem;
  EXPECT_TRUE(ok.indexed);
  EXPECT_GT(ok.records, 2u);
  const auto data = read_all(path);
  const std::string cut = path + ".cut";
  for (double fraction : {0.0, 0.001, 0.3, 0.6, 0.99}) {
    write_all(cut, data, static_cast<std::size_t>(fraction * static_cast<double>(data.size())));
    const BagStructure s = check_bag_structure(cut);
    EXPECT_FALSE(s.ok) << "cut at " << fraction;
    EXPECT_FALSE(s.problem.empty());
  }
  // The first record's header length made larger than the file.
  auto bad = data;
  bad[13 + 3] = 0x40;
  write_all(cut, bad, bad.size());
  const BagStructure s = check_bag_structure(cut);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.problem.find("at byte 13"), std::string::npos) << s.problem;
  std::remove(path.c_str());
  std::remove(cut.c_str());
}
