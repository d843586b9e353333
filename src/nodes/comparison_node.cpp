// comparison_node: the live comparison. Subscribes to a measured accelerometer channel (our
// AccelerometerBatch or sensor_msgs/Imu, from the bench or `rosbag play`), optionally its cam
// state, and the simulator's virtual accelerometer and cam state; every `window_cycles` cam
// cycles it compares the two windows (analysis::compare_channels, as `valvetrain compare`
// does), publishes a ComparisonReport on ~report and diagnostics, and starts a new window.
// Thin: buffering is analysis::ChannelBuilder, the comparison is analysis.
#include "valvetrain_hil/analysis/channel_builder.h"
#include "valvetrain_hil/analysis/channel_comparison.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <valvetrain_hil/AccelerometerBatch.h>
#include <valvetrain_hil/CamState.h>
#include <valvetrain_hil/ComparisonReport.h>

#include <cmath>
#include <mutex>
#include <optional>

namespace {

using valvetrain_hil::analysis::AngleReference;
using valvetrain_hil::analysis::ChannelBuilder;

class ComparisonNode {
 public:
  ComparisonNode() : pnh_("~"), diagnostics_(nh_, pnh_) {
    measured_topic_ = pnh_.param<std::string>("measured_topic", "/bench/valve_accel/in_2");
    const std::string measured_type = pnh_.param<std::string>("measured_type", "batch");
    reference_topic_ = pnh_.param<std::string>("measured_reference_topic", "");
    simulated_topic_ = pnh_.param<std::string>("simulated_topic", "/valvetrain/valve_acceleration/in_2");
    const std::string sim_ref = pnh_.param<std::string>("simulated_reference_topic", "/valvetrain/cam_state");
    window_cycles_ = pnh_.param("window_cycles", 10);
    axis_ = pnh_.param<std::string>("imu_axis", "z");
    imu_period_s_ = 1.0 / pnh_.param("imu_rate_hz", 10000.0);
    options_.points_per_cycle = pnh_.param("points_per_cycle", 1024);
    options_.welch_segment = static_cast<std::size_t>(pnh_.param("welch_segment", 4096));
    channel_ = measured_topic_.substr(measured_topic_.find_last_of('/') + 1);
    if (window_cycles_ < 2) throw std::runtime_error("~window_cycles must be 2 or more");
    if (measured_type != "batch" && measured_type != "imu")
      throw std::runtime_error("~measured_type '" + measured_type + "': expected batch or imu");
    reset_window();
    report_pub_ = pnh_.advertise<valvetrain_hil::ComparisonReport>("report", 10);
    if (measured_type == "batch")
      subs_.push_back(nh_.subscribe(measured_topic_, 200, &ComparisonNode::on_measured_batch, this));
    else
      subs_.push_back(nh_.subscribe(measured_topic_, 20000, &ComparisonNode::on_measured_imu, this));
    if (!reference_topic_.empty())
      subs_.push_back(nh_.subscribe(reference_topic_, 2000, &ComparisonNode::on_measured_cam, this));
    subs_.push_back(nh_.subscribe(simulated_topic_, 200, &ComparisonNode::on_simulated_batch, this));
    subs_.push_back(nh_.subscribe(sim_ref, 2000, &ComparisonNode::on_simulated_cam, this));
    diagnostics_.setHardwareID("valvetrain_hil comparison (" + channel_ + ")");
    diagnostics_.add("comparison " + channel_, this, &ComparisonNode::diagnose);
    timer_ = nh_.createTimer(ros::Duration(0.1), &ComparisonNode::on_timer, this);
    ROS_INFO("comparison: %s (%s) against %s, every %d cam cycles%s", measured_topic_.c_str(), measured_type.c_str(),
             simulated_topic_.c_str(), window_cycles_,
             reference_topic_.empty() ? ", no measured cam reference: aligned by correlation" : "");
  }

 private:
  void reset_window() {
    measured_ = ChannelBuilder(measured_topic_, "measured");
    simulated_ = ChannelBuilder(simulated_topic_, "valvetrain_hil/AccelerometerBatch");
    measured_ref_ = AngleReference{reference_topic_, "cam_state", {}, {}};
    simulated_ref_ = AngleReference{"simulator cam_state", "cam_state", {}, {}};
    sim_turns_ = meas_turns_ = 0.0;
  }
  static double unwrap_step(const AngleReference& r, double angle) {
    return r.angle_rad.empty() ? 0.0 : std::abs(std::remainder(angle - r.angle_rad.back(), 2 * M_PI)) / (2 * M_PI);
  }
  /// Feeds one side; a message that breaks the window (indices backwards, stamps not
  /// advancing) is counted and the window starts again.
  template <typename Feed>
  void guarded(Feed feed) {
    std::lock_guard<std::mutex> lock(mutex_);
    try {
      feed();
    } catch (const std::invalid_argument& e) {
      ++bad_messages_;
      last_error_ = e.what();
      reset_window();
    }
  }
  void on_measured_batch(const valvetrain_hil::AccelerometerBatch& b) {
    guarded([&] { measured_.add_batch(b.header.stamp.toSec(), b.first_sample_index, b.sample_rate, b.samples); });
  }
  void on_measured_imu(const sensor_msgs::Imu& m) {
    const auto& a = m.linear_acceleration;
    const double v = axis_ == "x" ? a.x : axis_ == "y" ? a.y : a.z;
    guarded([&] { measured_.add_sample(m.header.stamp.toSec(), v, imu_period_s_); });
  }
  void on_measured_cam(const valvetrain_hil::CamState& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    meas_turns_ += unwrap_step(measured_ref_, s.angle);
    measured_ref_.stamp_s.push_back(s.header.stamp.toSec());
    measured_ref_.angle_rad.push_back(s.angle);
  }
  void on_simulated_batch(const valvetrain_hil::AccelerometerBatch& b) {
    guarded([&] { simulated_.add_batch(b.header.stamp.toSec(), b.first_sample_index, b.sample_rate, b.samples); });
  }
  void on_simulated_cam(const valvetrain_hil::CamState& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    sim_turns_ += unwrap_step(simulated_ref_, s.angle);
    simulated_ref_.stamp_s.push_back(s.header.stamp.toSec());
    simulated_ref_.angle_rad.push_back(s.angle);
  }

  /// Cam turns the measured window holds: by its own reference, else by the simulation's
  /// speed over the measured span.
  double measured_turns() const {
    if (!reference_topic_.empty()) return meas_turns_;
    const auto& ch = measured_.channel();
    if (ch.runs.empty() || simulated_ref_.stamp_s.size() < 2) return 0.0;
    const double span = ch.runs.back().time_s.back() - ch.runs.front().time_s.front();
    const double sim_span = simulated_ref_.stamp_s.back() - simulated_ref_.stamp_s.front();
    return sim_span > 0.0 ? span * sim_turns_ / sim_span : 0.0;
  }

  void on_timer(const ros::TimerEvent&) {
    diagnostics_.update();
    std::lock_guard<std::mutex> lock(mutex_);
    // One more turn than the window: whole cycles from angle 0 within it.
    if (measured_turns() < window_cycles_ + 1 || sim_turns_ < window_cycles_ + 1) return;
    valvetrain_hil::ComparisonReport r;
    r.header.stamp = ros::Time::now();
    r.channel = channel_;
    r.measured_source = measured_topic_;
    r.simulated_source = simulated_topic_;
    try {
      const auto measured = measured_.channel();
      const auto c = valvetrain_hil::analysis::compare_channels(measured, reference_topic_.empty() ? nullptr : &measured_ref_,
                                                                simulated_.channel(), simulated_ref_, options_);
      const auto& m = c.metrics;
      r.alignment = c.alignment;
      r.aligned_by_correlation = c.aligned_by_correlation;
      r.gaps = static_cast<std::uint32_t>(c.measured_gaps.size());
      r.partial = r.gaps > 0;
      r.measured_cycles = static_cast<std::uint32_t>(c.measured.cycles);
      r.simulated_cycles = static_cast<std::uint32_t>(c.simulated.cycles);
      r.measured_scatter = c.measured.scatter;
      r.mean_speed_rpm = c.mean_speed_rpm;
      r.pearson_r = m.pearson_r;
      r.nrmse = m.nrmse;
      r.peak_to_peak_ratio = m.peak_to_peak_ratio;
      r.sprague_geers_magnitude = m.sg_magnitude;
      r.sprague_geers_phase = m.sg_phase;
      r.sprague_geers_comprehensive = m.sg_comprehensive;
      r.shift_deg = m.shift_rad * 180.0 / M_PI;
      r.measured_peak_hz = c.psd_peaks.empty() ? NAN : c.psd_peaks.front().measured.frequency;
      r.measured_peak_coherence = c.psd_peaks.empty() ? NAN : c.coherence_at_hz(c.psd_peaks.front().measured.frequency);
      r.simulated_peak_hz = c.psd_peaks.empty() || !c.psd_peaks.front().simulated ? NAN
                                                                                  : c.psd_peaks.front().simulated->frequency;
      r.verdict = valvetrain_hil::analysis::verdict(m);
      report_pub_.publish(r);
      last_ = r;
      ++windows_;
    } catch (const std::exception& e) {
      ++failed_windows_;
      last_error_ = e.what();
      ROS_WARN_THROTTLE(5.0, "comparison window failed: %s", e.what());
    }
    reset_window();
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!last_)
      s.summary(diagnostic_msgs::DiagnosticStatus::WARN, "waiting for " + std::to_string(window_cycles_) + " cam cycles on both sides");
    else if (last_->verdict == "poor")
      s.summary(diagnostic_msgs::DiagnosticStatus::WARN, "poor agreement (" + last_->verdict + ")");
    else
      s.summary(diagnostic_msgs::DiagnosticStatus::OK, last_->verdict + " agreement");
    s.add("windows compared", windows_);
    s.add("windows failed", failed_windows_);
    s.add("bad messages", bad_messages_);
    s.add("last error", last_error_);
    if (last_) {
      s.add("pearson r", last_->pearson_r);
      s.add("Sprague-Geers C", last_->sprague_geers_comprehensive);
      s.add("shift [deg]", last_->shift_deg);
      s.add("measured peak [Hz]", last_->measured_peak_hz);
      s.add("partial", last_->partial ? "yes" : "no");
    }
  }

  ros::NodeHandle nh_, pnh_;
  diagnostic_updater::Updater diagnostics_;
  ros::Publisher report_pub_;
  std::vector<ros::Subscriber> subs_;
  ros::Timer timer_;
  std::string measured_topic_, reference_topic_, simulated_topic_, channel_, axis_;
  int window_cycles_ = 10;
  double imu_period_s_ = 1e-4;
  valvetrain_hil::analysis::ComparisonOptions options_;
  std::mutex mutex_;
  ChannelBuilder measured_{"", ""}, simulated_{"", ""};
  AngleReference measured_ref_, simulated_ref_;
  double sim_turns_ = 0.0, meas_turns_ = 0.0;
  std::optional<valvetrain_hil::ComparisonReport> last_;
  int windows_ = 0, failed_windows_ = 0, bad_messages_ = 0;
  std::string last_error_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "comparison");
  try {
    ComparisonNode node;
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("comparison_node: %s", e.what());
    return 2;
  }
  return 0;
}
