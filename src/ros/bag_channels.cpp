#include "valvetrain_hil/ros/bag_channels.h"

#include "valvetrain_hil/ros/bag_structure.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/TimeReference.h>
#include <valvetrain_hil/AccelerometerBatch.h>
#include <valvetrain_hil/CamState.h>
#include <valvetrain_hil/SimulationMetadata.h>

#include <algorithm>
#include <deque>
#include <cmath>
#include <fstream>
#include <memory>

namespace valvetrain_hil::ros_glue {

namespace {
std::unique_ptr<rosbag::Bag> open_bag(const std::string& path) {
  if (!std::ifstream(path).good()) throw BagReadError(path + ": no such file (or it cannot be read)");
  const bool active = path.size() > 7 && path.compare(path.size() - 7, 7, ".active") == 0;
  const char* const cut_off = active ? "a .bag.active file is a recording still being written or cut off: "
                                     : "if the recording was cut off, ";
  // rosbag allocates what a corrupt length field says and reads past records: check first.
  if (const BagStructure st = check_bag_structure(path); !st.ok)
    throw BagReadError(path + ": not a complete bag (" + st.problem + "); " + cut_off +
                       "`rosbag reindex` a copy of it and compare that");
  auto bag = std::make_unique<rosbag::Bag>();
  try {
    bag->open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    throw BagReadError(path + ": the bag is not indexed (a recording that was cut off?); make an indexed copy with "
                              "`cp " + path + " copy.bag && rosbag reindex copy.bag` and compare that");
  } catch (const rosbag::BagException& e) {
    throw BagReadError(path + ": not a readable bag (" + e.what() + "); " + cut_off +
                       "`rosbag reindex` a copy of it and compare that");
  }
  return bag;
}

std::vector<std::string> topic_list(rosbag::Bag& bag) {
  rosbag::View all(bag);
  std::vector<std::string> names;
  for (const auto* c : all.getConnections()) names.push_back(c->topic + " (" + c->datatype + ")");
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

std::string topics_of(rosbag::Bag& bag) {
  std::string out;
  for (const auto& n : topic_list(bag)) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

/// The topic's datatype, or a BagReadError listing what the bag has.
std::string datatype(rosbag::Bag& bag, const std::string& path, const std::string& topic) {
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  const auto connections = view.getConnections();
  if (connections.empty())
    throw BagReadError(path + ": no topic '" + topic + "' with messages (a topic that never published is not recorded); the bag has: " + topics_of(bag));
  if (view.size() == 0) throw BagReadError(path + ": topic '" + topic + "' has no messages");
  return connections.front()->datatype;
}

double stamp(const ros::Time& t) { return t.toSec(); }

/// m as an M (nullptr if it is another type), its lengths checked before roscpp deserialises it
/// (bag_structure.h, serialized_fits).
template <typename M>
boost::shared_ptr<M> checked(const rosbag::MessageInstance& m, const char* layout, const std::string& path) {
  if (!m.isType<M>()) return nullptr;
  static thread_local std::vector<std::uint8_t> bytes;
  bytes.resize(m.size());
  ros::serialization::OStream os(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  m.write(os);
  if (!serialized_fits(bytes.data(), bytes.size(), layout))
    throw BagReadError(path + ":" + m.getTopic() + ": the message at " + std::to_string(m.getTime().toSec()) +
                       " s is corrupt (a length in it runs past its " + std::to_string(bytes.size()) + " bytes)");
  return m.instantiate<M>();
}

/// The reference topic is there, has messages, and is of the type its kind says.
void check_reference_type(rosbag::Bag& bag, const std::string& path, const ReferenceTopic& reference) {
  const std::string type = datatype(bag, path, reference.topic);
  const char* const wanted = reference.pulse ? "sensor_msgs/TimeReference" : "valvetrain_hil/CamState";
  if (type != wanted)
    throw BagReadError(path + ":" + reference.topic + ": type " + type + "; a " +
                       (reference.pulse ? "once-per-revolution pulse" : "cam-angle reference") + " is " + wanted);
}

/// The cam's unwrapped angle at the pulse counted `n` from the first.
double pulse_angle(const ReferenceTopic& r, std::size_t n) {
  return r.pulse_angle_rad + (r.tdc ? M_PI : 2 * M_PI) * static_cast<double>(n);
}

/// The sampling period from stamp intervals: the mean of those within half a median of the
/// median (a gap is not a period; jittered stamps average out, where their median would not).
double nominal_period(const std::vector<double>& intervals) {
  std::vector<double> sorted = intervals;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  double sum = 0.0;
  int n = 0;
  for (double d : intervals)
    if (std::abs(d - median) <= 0.5 * median) {
      sum += d;
      ++n;
    }
  return n > 0 ? sum / n : median;
}

/// Runs a read, turning what rosbag and roscpp's deserialisation throw on a corrupt bag (and an
/// allocation a corrupt array length asks for) into a BagReadError that names the file.
template <typename F>
auto guarded(const std::string& path, F&& read) {
  try {
    return read();
  } catch (const BagReadError&) {
    throw;
  } catch (const rosbag::BagException& e) {
    throw BagReadError(path + ": the bag is corrupt (" + e.what() + ")");
  } catch (const ros::Exception& e) {
    throw BagReadError(path + ": a message in the bag is corrupt (" + e.what() + ")");
  } catch (const std::bad_alloc&) {
    throw BagReadError(path + ": a message in the bag is corrupt (it asks for more memory than there is)");
  } catch (const std::length_error& e) {
    throw BagReadError(path + ": a message in the bag is corrupt (" + e.what() + ")");
  }
}
}  // namespace

std::vector<std::string> bag_topics(const std::string& path) {
  return guarded(path, [&] {
    auto bag = open_bag(path);
    return topic_list(*bag);
  });
}

std::optional<BagProvenance> read_provenance(const std::string& path) {
  return guarded(path, [&]() -> std::optional<BagProvenance> {
    auto bag = open_bag(path);
    rosbag::View view(*bag);
    for (const auto* c : view.getConnections()) {
      if (c->datatype != "valvetrain_hil/SimulationMetadata") continue;
      for (const rosbag::MessageInstance& m : rosbag::View(*bag, rosbag::TopicQuery(c->topic)))
        if (const auto md = checked<valvetrain_hil::SimulationMetadata>(m, layouts::kSimulationMetadata, path))
          return BagProvenance{md->config_file, md->config_sha256, md->model};
    }
    return std::nullopt;
  });
}

analysis::AngleReference read_reference(const std::string& path, const ReferenceTopic& reference) {
  return guarded(path, [&] {
    auto bag = open_bag(path);
    const std::string& topic = reference.topic;
    check_reference_type(*bag, path, reference);
    analysis::AngleReference ref;
    ref.source = path + ":" + topic;
    ref.kind = reference.pulse ? "pulse" : "cam_state";
    rosbag::View view(*bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& m : view) {
      if (const auto s = checked<valvetrain_hil::CamState>(m, layouts::kCamState, path)) {
        ref.stamp_s.push_back(stamp(s->header.stamp));
        ref.angle_rad.push_back(s->angle);
      } else if (const auto p = checked<sensor_msgs::TimeReference>(m, layouts::kTimeReference, path)) {
        ref.angle_rad.push_back(pulse_angle(reference, ref.stamp_s.size()));
        ref.stamp_s.push_back(stamp(p->header.stamp));
      }
    }
    if (ref.stamp_s.size() < 2)
      throw BagReadError(ref.source + (reference.pulse ? ": fewer than 2 pulses" : ": fewer than 2 cam states"));
    return ref;
  });
}

analysis::ChannelAnalysis analyse_accelerometer(const std::string& path, const std::string& topic, const std::string& axis,
                                                const ReferenceTopic& reference, double assumed_speed_rad_s,
                                                int points_per_cycle, std::size_t welch_segment) {
  return guarded(path, [&] {
    const std::string& reference_topic = reference.topic;
    auto bag = open_bag(path);
    const std::string type = datatype(*bag, path, topic);
    const std::string source = path + ":" + topic;
    if (type != "valvetrain_hil/AccelerometerBatch" && type != "sensor_msgs/Imu")
      throw BagReadError(source + ": type " + type +
                         "; an accelerometer channel is valvetrain_hil/AccelerometerBatch or sensor_msgs/Imu");
    if (type == "sensor_msgs/Imu" && axis != "x" && axis != "y" && axis != "z")
      throw BagReadError("Imu axis '" + axis + "': expected x, y or z");
    const bool referenced = !reference_topic.empty();
    if (referenced) check_reference_type(*bag, path, reference);
    std::size_t pulses = 0;
    analysis::ChannelAnalysis out(source, type, points_per_cycle, welch_segment);
    analysis::ReadingAngle angle;
    // Samples wait here until the reference has a reading at or after them; a NaN value marks
    // the end of a run (a gap).
    std::deque<std::pair<double, double>> pending;
    double t_first = NAN;
    const auto drain = [&](bool all) {
      while (!pending.empty()) {
        const auto [t, x] = pending.front();
        if (std::isnan(x)) {
          out.end_run();
        } else {
          if (referenced && !(all ? !angle.empty() : angle.ready(t))) return;
          if (std::isnan(t_first)) t_first = t;
          out.sample(t, referenced ? angle.angle(t) : assumed_speed_rad_s * (t - t_first), x);
        }
        pending.pop_front();
      }
    };
    std::vector<std::string> topics = {topic};
    if (referenced) topics.push_back(reference_topic);
    rosbag::View view(*bag, rosbag::TopicQuery(topics));
    long long next = -1;
    // Imu: the nominal period from the first 200 intervals (nominal_period); samples wait for it.
    std::vector<double> first_intervals;
    double period = 0.0, last_t = NAN;
    std::vector<std::pair<double, double>> early;
    const auto add_imu = [&](double t, double x) {
      if (!std::isnan(last_t)) {
        if (!(t > last_t)) throw BagReadError(source + ": Imu stamps do not advance at " + std::to_string(t));
        if (period > 0.0 && t - last_t > 1.5 * period) {
          out.add_gap({last_t, t - last_t, std::llround((t - last_t) / period) - 1});
          pending.emplace_back(t, NAN);
        }
      }
      last_t = t;
      pending.emplace_back(t, x);
    };
    try {
      for (const rosbag::MessageInstance& m : view) {
        if (m.getTopic() == topic) {
          if (const auto b = checked<valvetrain_hil::AccelerometerBatch>(m, layouts::kAccelerometerBatch, path)) {
            out.set_sample_rate(b->sample_rate);
            const auto first = static_cast<long long>(b->first_sample_index);
            const double t0 = stamp(b->header.stamp);
            if (next >= 0 && first != next) {
              if (first < next) throw BagReadError(source + ": batches out of order or repeated at sample " + std::to_string(first));
              const double last = t0 - static_cast<double>(first - next + 1) / b->sample_rate;
              out.add_gap({last, t0 - last, first - next});
              pending.emplace_back(t0, NAN);
            }
            for (std::size_t i = 0; i < b->samples.size(); ++i) pending.emplace_back(t0 + static_cast<double>(i) / b->sample_rate, b->samples[i]);
            next = first + static_cast<long long>(b->samples.size());
          } else if (const auto imu = checked<sensor_msgs::Imu>(m, layouts::kImu, path)) {
            const auto& a = imu->linear_acceleration;
            const double t = stamp(imu->header.stamp), x = axis == "x" ? a.x : axis == "y" ? a.y : a.z;
            if (period == 0.0) {
              if (!early.empty()) first_intervals.push_back(t - early.back().first);
              early.emplace_back(t, x);
              if (first_intervals.size() < 200) continue;
              period = nominal_period(first_intervals);
              if (!(period > 0.0)) throw BagReadError(source + ": Imu stamps do not advance");
              out.set_sample_rate(1.0 / period);
              for (const auto& [te, xe] : early) add_imu(te, xe);
              early.clear();
            } else {
              add_imu(t, x);
            }
          }
        } else if (const auto s = checked<valvetrain_hil::CamState>(m, layouts::kCamState, path)) {
          angle.add_reading(stamp(s->header.stamp), s->angle);
        } else if (const auto p = checked<sensor_msgs::TimeReference>(m, layouts::kTimeReference, path)) {
          angle.add_unwrapped(stamp(p->header.stamp), pulse_angle(reference, pulses++));
        }
        drain(false);
      }
      if (period == 0.0 && !early.empty()) {  // a short Imu recording: from what there is
        if (first_intervals.empty()) throw BagReadError(source + ": fewer than 2 Imu messages");
        period = nominal_period(first_intervals);
        out.set_sample_rate(1.0 / period);
        for (const auto& [te, xe] : early) add_imu(te, xe);
      }
      if (referenced && angle.empty())
        throw BagReadError(path + ":" + reference_topic + (reference.pulse ? ": fewer than 2 pulses" : ": fewer than 2 cam states"));
      drain(true);
      out.end_run();
    } catch (const std::invalid_argument& e) {
      throw BagReadError(source + ": " + e.what());
    }
    if (out.samples() == 0) throw BagReadError(source + ": no samples");
    return out;
  });
}

}  // namespace valvetrain_hil::ros_glue
