#include "valvetrain_hil/ros/bag_channels.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <valvetrain_hil/AccelerometerBatch.h>
#include <valvetrain_hil/CamState.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>

namespace valvetrain_hil::ros_glue {

namespace {
std::unique_ptr<rosbag::Bag> open_bag(const std::string& path) {
  if (!std::ifstream(path).good()) throw BagReadError(path + ": no such file (or it cannot be read)");
  auto bag = std::make_unique<rosbag::Bag>();
  try {
    bag->open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    throw BagReadError(path + ": the bag is not indexed (a recording that was cut off?); make an indexed copy with "
                              "`cp " + path + " copy.bag && rosbag reindex copy.bag` and compare that");
  } catch (const rosbag::BagException& e) {
    const bool active = path.size() > 7 && path.compare(path.size() - 7, 7, ".active") == 0;
    throw BagReadError(path + ": not a readable bag (" + e.what() + "); " +
                       (active ? "a .bag.active file is a recording still being written or cut off: "
                               : "if the recording was cut off, ") +
                       "`rosbag reindex` a copy of it and compare that");
  }
  return bag;
}

std::string topics_of(rosbag::Bag& bag) {
  rosbag::View all(bag);
  std::vector<std::string> names;
  for (const auto* c : all.getConnections()) names.push_back(c->topic + " (" + c->datatype + ")");
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

/// The topic's datatype, or a BagReadError listing what the bag has.
std::string datatype(rosbag::Bag& bag, const std::string& path, const std::string& topic) {
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  const auto connections = view.getConnections();
  if (connections.empty())
    throw BagReadError(path + ": no topic '" + topic + "'; the bag has: " + topics_of(bag));
  if (view.size() == 0) throw BagReadError(path + ": topic '" + topic + "' has no messages");
  return connections.front()->datatype;
}

double stamp(const ros::Time& t) { return t.toSec(); }
}  // namespace

std::vector<std::string> bag_topics(const std::string& path) {
  auto bag = open_bag(path);
  rosbag::View all(*bag);
  std::vector<std::string> names;
  for (const auto* c : all.getConnections()) names.push_back(c->topic + " (" + c->datatype + ")");
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

analysis::SampledChannel read_accelerometer(const std::string& path, const std::string& topic, const std::string& axis) {
  auto bag = open_bag(path);
  const std::string type = datatype(*bag, path, topic);
  analysis::SampledChannel ch;
  ch.source = path + ":" + topic;
  ch.type = type;
  rosbag::View view(*bag, rosbag::TopicQuery(topic));
  if (type == "valvetrain_hil/AccelerometerBatch") {
    long long next = -1;
    for (const rosbag::MessageInstance& m : view) {
      const auto b = m.instantiate<valvetrain_hil::AccelerometerBatch>();
      if (!b) continue;
      if (!(b->sample_rate > 0.0)) throw BagReadError(ch.source + ": a batch with sample_rate " + std::to_string(b->sample_rate));
      if (ch.sample_rate_hz == 0.0) {
        ch.sample_rate_hz = b->sample_rate;
        ch.unit = b->unit;
      }
      const long long first = static_cast<long long>(b->first_sample_index);
      const double t0 = stamp(b->header.stamp);
      if (next >= 0 && first != next) {
        if (first < next) throw BagReadError(ch.source + ": batches out of order or repeated at sample " + std::to_string(first));
        const double last_t = ch.runs.back().time_s.back();
        ch.gaps.push_back({last_t, t0 - last_t, first - next});
      }
      if (ch.runs.empty() || first != next) ch.runs.emplace_back();
      auto& run = ch.runs.back();
      for (std::size_t i = 0; i < b->samples.size(); ++i) {
        run.time_s.push_back(t0 + static_cast<double>(i) / b->sample_rate);
        run.value.push_back(b->samples[i]);
      }
      next = first + static_cast<long long>(b->samples.size());
    }
  } else if (type == "sensor_msgs/Imu") {
    if (axis != "x" && axis != "y" && axis != "z") throw BagReadError("Imu axis '" + axis + "': expected x, y or z");
    std::vector<double> t, v;
    for (const rosbag::MessageInstance& m : view) {
      const auto imu = m.instantiate<sensor_msgs::Imu>();
      if (!imu) continue;
      t.push_back(stamp(imu->header.stamp));
      const auto& a = imu->linear_acceleration;
      v.push_back(axis == "x" ? a.x : axis == "y" ? a.y : a.z);
    }
    if (t.size() < 2) throw BagReadError(ch.source + ": fewer than 2 Imu messages");
    std::vector<double> dt(t.size() - 1);
    for (std::size_t i = 1; i < t.size(); ++i) dt[i - 1] = t[i] - t[i - 1];
    std::vector<double> sorted = dt;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    const double period = sorted[sorted.size() / 2];
    if (!(period > 0.0)) throw BagReadError(ch.source + ": Imu stamps do not advance");
    ch.sample_rate_hz = 1.0 / period;
    ch.unit = "m/s^2";
    ch.runs.emplace_back();
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (i > 0 && dt[i - 1] > 1.5 * period) {
        ch.gaps.push_back({t[i - 1], dt[i - 1], std::llround(dt[i - 1] / period) - 1});
        ch.runs.emplace_back();
      } else if (i > 0 && dt[i - 1] <= 0.0) {
        throw BagReadError(ch.source + ": Imu stamps go backwards at message " + std::to_string(i));
      }
      ch.runs.back().time_s.push_back(t[i]);
      ch.runs.back().value.push_back(v[i]);
    }
  } else {
    throw BagReadError(ch.source + ": type " + type +
                       "; an accelerometer channel is valvetrain_hil/AccelerometerBatch or sensor_msgs/Imu");
  }
  if (ch.samples() == 0) throw BagReadError(ch.source + ": no samples");
  return ch;
}

analysis::AngleReference read_cam_state(const std::string& path, const std::string& topic) {
  auto bag = open_bag(path);
  const std::string type = datatype(*bag, path, topic);
  if (type != "valvetrain_hil/CamState")
    throw BagReadError(path + ":" + topic + ": type " + type + "; a cam-angle reference is valvetrain_hil/CamState");
  analysis::AngleReference ref;
  ref.source = path + ":" + topic;
  ref.kind = "cam_state";
  rosbag::View view(*bag, rosbag::TopicQuery(topic));
  for (const rosbag::MessageInstance& m : view) {
    const auto s = m.instantiate<valvetrain_hil::CamState>();
    if (!s) continue;
    ref.stamp_s.push_back(stamp(s->header.stamp));
    ref.angle_rad.push_back(s->angle);
  }
  if (ref.stamp_s.size() < 2) throw BagReadError(ref.source + ": fewer than 2 cam states");
  return ref;
}

}  // namespace valvetrain_hil::ros_glue
