// simulator_node: the real-time model paced to the wall clock (runtime::PacedSimulation), its
// samples published on the simulator's topics (ros_glue::MessageStream) by a publisher thread,
// live speed from a topic or a service, status and /diagnostics. Settings are private
// parameters; the engine is the YAML file named by ~config_file, read by the CLI's loader.
#include "valvetrain_hil/InjectFault.h"
#include "valvetrain_hil/Reload.h"
#include "valvetrain_hil/RunScenario.h"
#include "valvetrain_hil/SetSpeed.h"
#include "valvetrain_hil/SimulatorStatus.h"
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/model/names.h"
#include "valvetrain_hil/output/provenance.h"
#include "valvetrain_hil/ros/message_conversion.h"
#include "valvetrain_hil/ros/message_stream.h"
#include "valvetrain_hil/ros/topics.h"
#include "valvetrain_hil/can/in_memory_bus.h"
#include "valvetrain_hil/config/sensor_loader.h"
#include "valvetrain_hil/ros/sensor_stream.h"
#include "valvetrain_hil/can/socketcan_bus.h"
#include "valvetrain_hil/config/scenario.h"
#include "valvetrain_hil/runtime/can_bridge.h"
#include "valvetrain_hil/runtime/clocks.h"
#include "valvetrain_hil/runtime/paced_simulation.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Float64.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

using namespace valvetrain_hil;

namespace {

/// Publishers of the stream's messages, in the node's namespace.
class TopicEmitter : public ros_glue::MessageEmitter {
 public:
  TopicEmitter(ros::NodeHandle& nh, const model::OutputLayout& layout, int queue, bool publish_clock) {
    namespace t = ros_glue::topics;
    cam_ = nh.advertise<CamState>(t::kCamState, static_cast<uint32_t>(queue));
    contacts_ = nh.advertise<CamContactArray>(t::kContacts, static_cast<uint32_t>(queue));
    train_ = nh.advertise<ValveTrainMotionArray>(t::kValveTrain, static_cast<uint32_t>(queue));
    shaft_ = nh.advertise<CamshaftState>(t::kCamshaftState, static_cast<uint32_t>(queue));
    for (const auto& n : layout.element_names)
      accel_.push_back(nh.advertise<AccelerometerBatch>(t::valve_acceleration(model::to_graph_name(n)),
                                                        static_cast<uint32_t>(queue)));
    if (publish_clock) clock_ = ros::NodeHandle().advertise<rosgraph_msgs::Clock>("/clock", 10);
  }
  void cam_state(const CamState& m) override {
    cam_.publish(m);
    if (clock_) {
      rosgraph_msgs::Clock c;
      c.clock = m.header.stamp;
      clock_.publish(c);
    }
  }
  void contacts(const CamContactArray& m) override { contacts_.publish(m); }
  void valve_train(const ValveTrainMotionArray& m) override { train_.publish(m); }
  void camshaft_state(const CamshaftState& m) override { shaft_.publish(m); }
  void accelerometer(std::size_t k, const AccelerometerBatch& m) override { accel_[k].publish(m); }

 private:
  ros::Publisher cam_, contacts_, train_, shaft_, clock_;
  std::vector<ros::Publisher> accel_;
};

std::vector<std::string> split_names(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

class SimulatorNode {
 public:
  SimulatorNode() : nh_(), pnh_("~") {}

  /// @throws std::runtime_error with a message naming the parameter or file
  void start() {
    std::string config_file;
    if (!pnh_.getParam("config_file", config_file))
      throw std::runtime_error("parameter ~config_file is required (the engine YAML, e.g. config/engine_4cyl_diesel.yaml)");
    const auto loaded = config::load_engine_file(config_file);  // throws ConfigError with file:line
    runtime::PacedOptions o;
    o.mode = runtime::run_mode_from_name(pnh_.param<std::string>("mode", "realtime"));
    o.loop_rate_hz = pnh_.param("loop_rate", 1000.0);
    o.sample_rate_hz = pnh_.param("sample_rate", 20000.0);
    o.speed_ramp_rad_s2 = pnh_.param("speed_ramp_rad_s2", 50.0);
    o.max_catch_up = pnh_.param("max_catch_up", 2.0);
    o.overload.max_backlog_s = pnh_.param("max_backlog_s", 0.010);
    o.overload.max_consecutive_misses = pnh_.param("max_consecutive_misses", 10);
    o.realtime.fifo_priority = pnh_.param("realtime/fifo_priority", 0);
    o.realtime.cpu = pnh_.param("realtime/cpu", -1);
    o.realtime.lock_memory = pnh_.param("realtime/lock_memory", false);
    const bool enforce = pnh_.param("realtime/enforce", false);
    const double state_rate = pnh_.param("state_rate", 1000.0);
    const double decimation = o.sample_rate_hz / state_rate;
    if (!(state_rate > 0) || std::abs(decimation - std::round(decimation)) > 1e-9)
      throw std::runtime_error("~state_rate " + std::to_string(state_rate) + " Hz must divide ~sample_rate " +
                               std::to_string(o.sample_rate_hz) + " Hz");
    o.shaft_nodes_every = static_cast<int>(std::round(decimation));  // CamshaftState's samples only
    o.element_details_every = o.shaft_nodes_every;  // ValveTrainState's (and a sensor's element: below)
    const double start_speed = pnh_.param("cam_speed_rad_s", 700.0 * M_PI / 30.0);
    const std::string model_name = pnh_.param<std::string>("model", "realtime");
    const runtime::ModelKind kind = runtime::model_from_name(model_name);
    if (kind == runtime::ModelKind::Reference && o.mode == runtime::RunMode::Realtime)
      ROS_WARN("model 'reference' runs at about 1/100 of real time here: it cannot keep up in realtime mode "
               "(use mode fast, or model realtime)");
    std::vector<std::string> active = split_names(pnh_.param<std::string>("active", ""));
    if (active.empty()) active = loaded.engine.active_elements;
    model::RealtimeModelOptions rt;
    rt.cutoff_hz = pnh_.param("realtime_model/cutoff_hz", rt.cutoff_hz);
    kind_ = kind;
    active_ = active;
    realtime_options_ = rt;
    config_file_ = config_file;
    auto sim = runtime::make_simulation(kind, loaded.engine, active, model::SpeedProfile::constant(start_speed),
                                        solver::Settings(), rt);
    speed_ = std::make_unique<runtime::SpeedArbiter>(start_speed);
    const std::string integrator = sim->integrator_name();
    prov_integrator_ = integrator;
    // Virtual sensors (~sensors_file, config/virtual_sensors.yaml): read before the loop starts,
    // which fills an element's details at every sample where a sensor reads one of them there.
    std::vector<sensors::VirtualSensorParameters> channels;
    const std::string sensors_file = pnh_.param<std::string>("sensors_file", "");
    if (!sensors_file.empty()) {
      const auto& names = sim->layout().element_names;
      channels = config::load_sensors_file(sensors_file, names, o.sample_rate_hz);  // ConfigError: refused
      o.element_details_always = sensors::elements_read_in_detail(channels, names);
    }
    loop_ = std::make_unique<runtime::PacedSimulation>(std::move(sim), *speed_, o);
    const auto& layout = loop_->layout();

    // Publisher queues hold a second of messages (of wall time: in fast mode up to 100 s of
    // model time go by in one).
    const double per_wall_second = o.mode == runtime::RunMode::Fast ? 100.0 : 1.0;
    const int queue = static_cast<int>(std::ceil(std::max(state_rate, 10.0) * per_wall_second));
    emitter_ = std::make_unique<TopicEmitter>(nh_, layout, queue, o.mode == runtime::RunMode::Fast);
    stream_ = std::make_unique<ros_glue::MessageStream>(layout, o.sample_rate_hz, static_cast<int>(std::round(decimation)));
    // Virtual sensors (~sensors_file, config/virtual_sensors.yaml): each channel and its raw value.
    if (!sensors_file.empty()) {
      for (const auto& c : channels)
        if (c.on_can) can_options_.can_sensors.push_back(c);  // also on the bus (vt_sensor_*)
      sensors_ = std::make_unique<ros_glue::SensorStream>(channels, layout, o.sample_rate_hz, state_rate);
      for (std::size_t k = 0; k < sensors_->size(); ++k)
        for (bool raw : {false, true})
          sensor_pubs_.push_back(nh_.advertise<AccelerometerBatch>(ros_glue::SensorStream::topic(sensors_->name(k), raw),
                                                                   static_cast<uint32_t>(queue)));
      emit_sensor_ = [this](std::size_t k, bool raw, const AccelerometerBatch& m) { sensor_pubs_[2 * k + (raw ? 1 : 0)].publish(m); };
      ROS_INFO("virtual sensors: %zu channel(s) from %s on sensors/<name>", sensors_->size(), sensors_file.c_str());
    }
    status_pub_ = nh_.advertise<SimulatorStatus>("status", 10);
    metadata_pub_ = nh_.advertise<SimulationMetadata>(ros_glue::topics::kMetadata, 1, true);
    speed_sub_ = nh_.subscribe("speed_command", 10, &SimulatorNode::on_speed, this);
    oil_sub_ = nh_.subscribe("oil_temperature", 10, &SimulatorNode::on_oil_temperature, this);
    services_.push_back(nh_.advertiseService("reload", &SimulatorNode::on_reload, this));
    services_.push_back(nh_.advertiseService("set_speed", &SimulatorNode::on_set_speed, this));
    services_.push_back(nh_.advertiseService("reset", &SimulatorNode::on_reset, this));
    services_.push_back(nh_.advertiseService("pause", &SimulatorNode::on_pause, this));
    services_.push_back(nh_.advertiseService("run_scenario", &SimulatorNode::on_run_scenario, this));
    services_.push_back(nh_.advertiseService("inject_fault", &SimulatorNode::on_inject_fault, this));
    bench_angle_sub_ = nh_.subscribe("bench_angle", 100, &SimulatorNode::on_bench_angle, this);
    for (const auto& cam : loaded.engine.cams) engine_elements_.push_back(cam.name);
    // A scenario from the start (~scenario_file): its model actions from model time 0, its
    // faults once the CAN side is open.
    if (const std::string file = pnh_.param<std::string>("scenario_file", ""); !file.empty()) {
      scenario_ = std::make_unique<config::Scenario>(config::load_scenario_file(file, engine_elements_));  // ConfigError: refused
      check_scenario_elements(*scenario_);
      scenario_origin_ = loop_->set_scenario(*scenario_);  // invalid_argument: refused, naming the action
      scenario_file_ = file;
      ROS_INFO("scenario %s: %zu action(s) from model time 0", file.c_str(), scenario_->actions.size());
    }

    prov_ = output::make_provenance(layout, config_file, loaded.content_sha256, loaded.engine.name,
                                    o.sample_rate_hz, integrator);

    const auto report = loop_->start();
    for (const auto& a : report.applied) ROS_INFO("real-time set-up: %s", a.c_str());
    for (const auto& r : report.refused) ROS_WARN("real-time set-up refused: %s", r.c_str());
    if (!report.preempt_rt) ROS_INFO("kernel %s is not PREEMPT_RT: expect wake-up latencies of 0.1-10 ms", report.kernel.c_str());
    if (enforce && !report.refused.empty()) throw std::runtime_error("~realtime/enforce is set and the real-time set-up was refused");
    ROS_INFO("simulator: %s, %zu elements, %s mode, loop %.0f Hz, samples %.0f Hz, start speed %.2f rad/s",
             layout.model_description.c_str(), layout.element_names.size(), runtime::to_string(o.mode),
             o.loop_rate_hz, o.sample_rate_hz, start_speed);

    can_interface_ = pnh_.param<std::string>("can/interface", "");
    can_options_.bench_speed.timeout_s = pnh_.param("can/bench_speed_timeout_s", can_options_.bench_speed.timeout_s);
    can_options_.bench_speed.motor_per_cam = pnh_.param("can/motor_per_cam", can_options_.bench_speed.motor_per_cam);
    const std::string fallback = pnh_.param<std::string>("can/fallback", "ramp_to_zero");
    if (fallback == "hold_last")
      can_options_.bench_speed.fallback = runtime::BenchSpeedFallback::HoldLast;
    else if (fallback == "stop")
      can_options_.bench_speed.fallback = runtime::BenchSpeedFallback::Stop;
    else if (fallback != "ramp_to_zero")
      throw std::runtime_error("~can/fallback '" + fallback + "' is not one of: hold_last, ramp_to_zero, stop");
    can_options_.phase_lock = pnh_.param("can/phase_lock", false);
    auto& pl = can_options_.phase_lock_options;
    pl.gain_1_s = pnh_.param("can/phase_gain", pl.gain_1_s);
    pl.integral_gain_1_s2 = pnh_.param("can/phase_integral_gain", pl.integral_gain_1_s2);
    pl.max_correction_rad_s = pnh_.param("can/phase_max_correction_rad_s", pl.max_correction_rad_s);
    pl.angle_latency_s = pnh_.param("can/phase_angle_latency_s", pl.angle_latency_s);
    if (can_options_.phase_lock) can_options_.profile.rates.bench_angle_hz = 1000.0;
    if (scenario_) can_options_.fault_seed = scenario_->seed;
    can_options_.torque.max_abs_Nm = pnh_.param("can/torque_max_Nm", can_options_.torque.max_abs_Nm);
    can_options_.torque.slew_Nm_per_s = pnh_.param("can/torque_slew_Nm_s", can_options_.torque.slew_Nm_per_s);
    can_options_.torque.bandwidth_hz = pnh_.param("can/torque_bandwidth_hz", can_options_.torque.bandwidth_hz);
    try {
      auto& p = can_options_.profile;
      const double angle_hz = p.rates.bench_angle_hz;
      p = runtime::CanProfile::from_name(pnh_.param<std::string>("can/profile", "fd"));
      p.rates.bench_angle_hz = angle_hz;
      for (const auto& c : can_options_.can_sensors) p.rates.sensor_hz.push_back(c.output_rate_hz);
      if (!can_options_.can_sensors.empty() && p.kind != runtime::CanBusKind::Fd)
        throw std::invalid_argument("virtual sensors with can: true need the fd profile (64-byte vt_sensor_* frames)");
      p.rates.cam_state_hz = pnh_.param("can/cam_state_hz", p.rates.cam_state_hz);
      p.rates.contact_hz = pnh_.param("can/contact_hz", p.rates.contact_hz);
      p.rates.accel_hz = pnh_.param("can/accel_hz", p.rates.accel_hz);
      p.rates.status_hz = pnh_.param("can/status_hz", p.rates.status_hz);
      p.load_limit = pnh_.param("can/bus_load_limit", p.load_limit);
      p.nominal_bitrate = pnh_.param("can/nominal_bitrate", p.nominal_bitrate);
      p.data_bitrate = pnh_.param("can/data_bitrate", p.data_bitrate);
      (void)runtime::can_cadence(p, o.sample_rate_hz);
      const auto load = runtime::check_bus_load(p, layout.element_names.size());
      ROS_INFO("CAN: %s profile, %.0f/%.0f kbit/s, expected bus load %.1f %% (limit %.0f %%)", p.name(),
               p.nominal_bitrate / 1e3, p.data_bitrate / 1e3, 100.0 * load.total, 100.0 * p.load_limit);
      if (!can_interface_.empty())  // reported at start and in the metadata of what is recorded
        for (const auto& d : runtime::rates_unlike_the_dbc(p)) {
          ROS_WARN("CAN: configured rate: %s", d.c_str());
          prov_.notes.push_back("CAN: " + d);
        }
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("~can/: ") + e.what());
    }
    if (!can_interface_.empty()) open_can();

    diagnostics_.setHardwareID("valvetrain_hil simulator (" + layout.model_name + " model)");
    diagnostics_.add("paced loop", this, &SimulatorNode::diagnose);
    status_timer_ = nh_.createTimer(ros::Duration(0.1), &SimulatorNode::on_status_timer, this);
    publisher_ = std::thread([this] { publish_loop(); });
  }

  void stop() {
    publishing_ = false;
    if (publisher_.joinable()) publisher_.join();
    if (loop_) loop_->stop();
  }

 private:
  void publish_loop() {
    auto& ring = loop_->ring();
    double last_origin = -1.0;
    while (publishing_ && ros::ok()) {
      loop_->service_scenario();  // a scenario's reset waits for a thread that may allocate
      const runtime::StampedSample* s = ring.consumer_slot();
      if (!s) {
        std::this_thread::sleep_for(std::chrono::microseconds(500));
        continue;
      }
      if (s->stamp_origin_s != last_origin) {  // start, or the time map moved (pause, reset, reload)
        last_origin = s->stamp_origin_s;
        std::lock_guard<std::mutex> lock(prov_mutex_);
        prov_.model_time_origin_s = last_origin;
        const ros::Time t0 = ros_glue::stamp_of(last_origin, 0.0);
        metadata_pub_.publish(ros_glue::make_metadata(prov_, t0));
      }
      stream_->push(s->sample, s->index, s->stamp_origin_s, *emitter_);
      if (sensors_) sensors_->push(s->sample, s->stamp_origin_s, emit_sensor_);
      if (bridge_ready_.load(std::memory_order_acquire)) bridge_->on_sample(*s);
      ring.pop();
      if (bridge_ready_.load(std::memory_order_acquire) && ++since_receive_ >= 10) {
        bridge_->receive(runtime::realtime_s());
        since_receive_ = 0;
      }
    }
  }

  void on_speed(const std_msgs::Float64::ConstPtr& m) {
    if (!std::isfinite(m->data)) {
      ROS_WARN_THROTTLE(5, "speed_command %f ignored: not a finite speed", m->data);
      return;
    }
    speed_->command(runtime::SpeedSource::Topic, m->data);
  }
  /// Opens the CAN interface; on failure the ROS side runs on and CAN is flagged degraded with
  /// the reason (retried by the status timer every 2 s, so a bus that appears is picked up).
  void open_can() {
    if (can_interface_ == "memory") {
      // A bus in memory whose far end this node drains itself (the status timer): the CAN side
      // on a host without kernel CAN (make soak); what the far end took is can_frames_taken.
      memory_bus_ = std::make_unique<can::InMemoryBus>();
      bridge_ = std::make_unique<runtime::CanBridge>(*loop_, *speed_, memory_bus_->a(), can_options_, can_log());
      attach_scenario_faults();
      bridge_ready_.store(true, std::memory_order_release);
      can_state_ = "open";
      ROS_INFO("CAN: in memory (frames of config/valvetrain_hil.dbc, taken by the node itself)");
      return;
    }
    try {
      can::SocketCanOptions co;
      co.receive_ids = {0x200, 0x201, 0x202, 0x203};  // bench_speed, _command, _angle, _status (the DBC)
      co.fd = can_options_.profile.kind == runtime::CanBusKind::Fd;
      auto bus = std::make_unique<can::SocketCanBus>(can_interface_, co);
      bus_ = std::move(bus);
      bridge_ = std::make_unique<runtime::CanBridge>(*loop_, *speed_, *bus_, can_options_, can_log());
      attach_scenario_faults();
      bridge_ready_.store(true, std::memory_order_release);
      can_state_ = "open";
      ROS_INFO("CAN: %s open (CAN FD, frames of config/valvetrain_hil.dbc)", can_interface_.c_str());
    } catch (const std::exception& e) {
      if (can_state_ != std::string("unavailable: ") + e.what())
        ROS_ERROR("CAN unavailable, ROS outputs go on: %s", e.what());
      can_state_ = std::string("unavailable: ") + e.what();
    }
  }

  /// The bridge's notes (fault windows, withheld frames, the bench controller's alarms) in the
  /// node's log; withheld frames at debug level (there can be many).
  runtime::CanLog can_log() {
    runtime::CanLog log;
    log.note = [](double model_t, double wall_t, const std::string& text) {
      if (text.find(" withheld") != std::string::npos)
        ROS_DEBUG("t = %.6f s (wall %.6f): %s", model_t, wall_t, text.c_str());
      else
        ROS_INFO("t = %.6f s (wall %.6f): %s", model_t, wall_t, text.c_str());
    };
    return log;
  }
  void attach_scenario_faults() {
    if (!scenario_) return;
    try {
      bridge_->schedule_faults(*scenario_, scenario_origin_);
    } catch (const std::invalid_argument& e) {
      ROS_ERROR("scenario %s: its faults are not injected: %s", scenario_file_.c_str(), e.what());
    }
  }
  /// A scenario's `elements` must be the node's (~active): the node cannot change them.
  void check_scenario_elements(const config::Scenario& s) const {
    if (s.elements.empty() || s.elements == loop_->layout().element_names) return;
    std::string want, have;
    for (const auto& e : s.elements) want += (want.empty() ? "" : ",") + e;
    for (const auto& e : loop_->layout().element_names) have += (have.empty() ? "" : ",") + e;
    throw std::runtime_error(s.file + ": the scenario's elements (" + want + ") are not the node's (" + have +
                             "): start the node with ~active " + want);
  }
  bool has_faults(const config::Scenario& s) const {
    for (const auto& a : s.actions)
      if (a.kind == config::ScenarioActionKind::Fault) return true;
    return false;
  }
  bool on_run_scenario(RunScenario::Request& q, RunScenario::Response& r) {
    try {
      auto next = std::make_unique<config::Scenario>(config::load_scenario_file(q.scenario_file, engine_elements_));
      check_scenario_elements(*next);
      if (has_faults(*next) && !bridge_ready_.load())
        throw std::runtime_error("the scenario injects output faults and the CAN side is not open (~can/interface; "
                                 "`memory` needs no bus)");
      if (bridge_ready_.load()) bridge_->check_faults(*next);  // before anything runs
      const auto origin = loop_->set_scenario(*next);
      if (bridge_ready_.load()) bridge_->schedule_faults(*next, origin);
      std::lock_guard<std::mutex> lock(scenario_mutex_);
      scenario_ = std::move(next);
      scenario_origin_ = origin;
      scenario_file_ = q.scenario_file;
      r.success = true;
      r.message = "scenario " + q.scenario_file + " from model time " + std::to_string(origin.model_time_s) + " s";
      ROS_INFO("%s", r.message.c_str());
    } catch (const config::ConfigError& e) {
      r.success = false;
      for (const auto& m : e.messages()) r.message += (r.message.empty() ? "" : "\n") + m.format();
    } catch (const std::exception& e) {
      r.success = false;
      r.message = e.what();
    }
    if (!r.success) ROS_WARN("run_scenario refused, nothing changed: %s", r.message.c_str());
    return true;
  }
  bool on_inject_fault(InjectFault::Request& q, InjectFault::Response& r) {
    r.success = false;
    const auto& names = config::output_fault_names();
    const auto it = std::find(names.begin(), names.end(), q.fault);
    if (it == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      r.message = "fault '" + q.fault + "' is not one of: " + known;
      return true;
    }
    if (!bridge_ready_.load()) {
      r.message = "the CAN side is not open (~can/interface)";
      return true;
    }
    config::OutputFaultSpec f;
    f.kind = static_cast<config::OutputFaultKind>(it - names.begin());
    f.frame = q.frame;
    if (q.duration_s > 0.0) f.duration = {q.duration_s, false};
    if (q.rate > 0.0) f.rate = std::min(1.0, q.rate);
    f.once = q.once;
    f.delay_s = 1e-3 * q.delay_ms;
    if (q.length > 0) f.length = q.length;
    f.load = q.load;
    if (f.kind == config::OutputFaultKind::Delay && !(f.delay_s > 0.0)) {
      r.message = "a delay fault needs delay_ms > 0";
      return true;
    }
    if (f.kind == config::OutputFaultKind::BusLoad && !(f.load > 0.0 && f.load < 1.0)) {
      r.message = "a bus_load fault needs load in (0, 1)";
      return true;
    }
    try {
      bridge_->inject(f, "inject_fault service");
      r.success = true;
      r.message = "fault " + q.fault + " from the next sample on";
    } catch (const std::invalid_argument& e) {
      r.message = e.what();
    }
    return true;
  }
  void on_bench_angle(const CamState::ConstPtr& m) {
    if (!can_options_.phase_lock || !bridge_ready_.load()) {
      ROS_WARN_THROTTLE(10, "bench_angle ignored: the phase lock runs on the CAN side (~can/phase_lock true and "
                             "~can/interface, `memory` needs no bus)");
      return;
    }
    if (!std::isfinite(m->angle)) return;
    bridge_->take_bench_angle(m->header.stamp.toSec(), std::fmod(m->angle, 2 * M_PI));
  }

  void on_oil_temperature(const std_msgs::Float64::ConstPtr& m) {
    if (!(m->data > 200.0 && m->data < 500.0)) {  // a Celsius value sent by mistake lands here
      ROS_WARN_THROTTLE(5, "oil_temperature %g ignored: expected kelvin in (200, 500)", m->data);
      return;
    }
    loop_->set_oil_temperature(m->data);
  }
  bool on_reload(Reload::Request& q, Reload::Response& r) {
    const std::string path = q.config_file.empty() ? config_file_ : q.config_file;
    try {
      const auto loaded = config::load_engine_file(path);
      auto next = runtime::make_simulation(kind_, loaded.engine, active_, model::SpeedProfile::constant(0.0),
                                           solver::Settings(), realtime_options_);
      const std::string why = loop_->replace(std::move(next));
      if (!why.empty()) throw std::runtime_error(why);
      {
        std::lock_guard<std::mutex> lock(prov_mutex_);
        prov_.config_file = path;
        prov_.config_sha256 = loaded.content_sha256;
        prov_.engine_name = loaded.engine.name;
        prov_.model_description = loop_->layout().model_description;
      }
      config_file_ = path;
      r.success = true;
      r.message = "reloaded " + path;
      ROS_INFO("reloaded %s", path.c_str());
    } catch (const std::exception& e) {
      r.success = false;
      r.message = e.what();
      ROS_WARN("reload refused, the running model is untouched: %s", e.what());
    }
    return true;
  }
  bool on_set_speed(SetSpeed::Request& q, SetSpeed::Response& r) {
    if (!std::isfinite(q.speed_rad_s)) {
      r.success = false;
      r.message = "speed_rad_s must be finite";
      return true;
    }
    if (!speed_->command(runtime::SpeedSource::Service, q.speed_rad_s)) {
      r.success = false;
      r.message = "refused: the bench speed over CAN is in force";
      return true;
    }
    r.success = loop_->status().live_speed;
    r.message = r.success ? "ramping to " + std::to_string(q.speed_rad_s) + " rad/s"
                          : "this model cannot take a live speed (reference model)";
    return true;
  }
  bool on_reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& r) {
    r.success = loop_->reset();
    r.message = r.success ? "model reset to its quasi-static start at the present model time and angle, at the commanded speed" : "this model cannot reset";
    return true;
  }
  bool on_pause(std_srvs::SetBool::Request& q, std_srvs::SetBool::Response& r) {
    if (q.data) {
      resume_mode_ = loop_->status().mode == runtime::RunMode::Paused ? resume_mode_ : loop_->status().mode;
      loop_->set_mode(runtime::RunMode::Paused);
    } else {
      loop_->set_mode(resume_mode_);
    }
    r.success = true;
    r.message = q.data ? "paused" : std::string("resumed (") + runtime::to_string(resume_mode_) + ")";
    return true;
  }

  void on_status_timer(const ros::TimerEvent&) {
    const runtime::PacedStatus st = loop_->status();
    SimulatorStatus m;
    m.header.stamp = ros::Time::now();
    m.mode = runtime::to_string(st.mode);
    m.degraded = st.degraded;
    m.degraded_reason = runtime::to_string(st.degraded_reason);
    m.deadline_misses = st.deadline_misses;
    m.consecutive_misses = static_cast<uint32_t>(st.consecutive_misses);
    m.backlog_s = st.backlog_s;
    m.solver_errors = st.solver_errors;
    m.last_error = st.last_error;
    m.speed_source = runtime::to_string(st.speed_source);
    m.commanded_speed_rad_s = st.commanded_speed_rad_s;
    m.model_speed_rad_s = st.model_speed_rad_s;
    m.live_speed = st.live_speed;
    m.oil_temperature_K = st.oil_temperature_K;
    m.config_file = config_file_;
    m.can_interface = can_interface_;
    if (!can_interface_.empty() && !bridge_ready_.load() && ++can_retry_ticks_ >= 20) {
      can_retry_ticks_ = 0;
      open_can();
    }
    m.can_state = can_interface_.empty() ? "off" : can_state_;
    m.can_degraded = !can_interface_.empty() && !bridge_ready_.load();
    if (bridge_ready_.load()) {
      const auto snap = bridge_->snapshot();
      if (memory_bus_) {  // after the snapshot: every frame it counts as sent is taken by now
        can::CanFrame f;
        while (memory_bus_->b().receive(f)) ++memory_frames_taken_;
        m.can_frames_taken = memory_frames_taken_;
      }
      m.can_degraded = snap.degraded;
      if (snap.degraded)
        m.can_state = snap.bus_state == can::BusState::BusOff ? "bus-off" : "bench speed lost";
      else if (snap.bus_state != can::BusState::Active)
        m.can_state = can_state_ + ", " + can::to_string(snap.bus_state);
      m.can_frames_sent = snap.counts.sent;
      m.can_backpressure = snap.counts.backpressure;
      m.can_bad_frames = snap.bench.bad_crc + snap.bench.bad_counter + snap.bench.wrong_length;
      m.phase_lock = can_options_.phase_lock ? runtime::to_string(snap.phase_state) : "off";
      m.phase_error_rad = snap.phase.phase_error_rad;
      m.phase_reindexes = snap.phase_counts.reindexes;
      m.fault_events = bridge_->fault_events().size();
      m.faults_active = snap.faults_active;
    }
    {
      std::lock_guard<std::mutex> lock(scenario_mutex_);
      m.scenario_file = scenario_file_;
    }
    m.ring_drops = st.ring_drops;
    m.model_time_s = st.model_time_s;
    m.real_time_factor = st.real_time_factor;
    status_pub_.publish(m);
    if (st.degraded && !was_degraded_) ROS_WARN("degraded: %s", m.degraded_reason.c_str());
    if (!st.degraded && was_degraded_) ROS_INFO("no longer degraded");
    was_degraded_ = st.degraded;
    diagnostics_.update();
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& d) {
    const runtime::PacedStatus st = loop_->status();
    if (st.degraded)
      d.summary(diagnostic_msgs::DiagnosticStatus::WARN, std::string("degraded: ") + runtime::to_string(st.degraded_reason));
    else
      d.summary(diagnostic_msgs::DiagnosticStatus::OK, "keeping up");
    const double now = ros::WallTime::now().toSec();
    if (last_diag_wall_ > 0) d.add("achieved loop rate [Hz]", (st.ticks - last_diag_ticks_) / (now - last_diag_wall_));
    last_diag_wall_ = now;
    last_diag_ticks_ = st.ticks;
    d.add("mode", runtime::to_string(st.mode));
    d.add("deadline misses", st.deadline_misses);
    d.add("backlog [ms]", 1e3 * st.backlog_s);
    d.add("wake-up latency p50 [us]", 1e6 * st.wake_latency.quantile(0.5));
    d.add("wake-up latency p99 [us]", 1e6 * st.wake_latency.quantile(0.99));
    d.add("wake-up latency max [us]", 1e6 * st.wake_latency.max());
    d.add("compute per tick p50 [us]", 1e6 * st.compute.quantile(0.5));
    d.add("compute per tick p99 [us]", 1e6 * st.compute.quantile(0.99));
    d.add("compute per tick max [us]", 1e6 * st.compute.max());
    d.add("compute p99 / period", st.compute.quantile(0.99) / st.period_s);
    d.add("real-time factor", st.real_time_factor);
    d.add("ring drops", st.ring_drops);
    d.add("solver errors", st.solver_errors);
    d.add("speed source", runtime::to_string(st.speed_source));
    d.add("model time [s]", st.model_time_s);
    d.add("integrator", prov_integrator_);
    d.add("CAN", can_interface_.empty() ? std::string("off") : can_interface_ + ": " + can_state_);
    if (bridge_ready_.load()) {
      const auto snap = bridge_->snapshot();
      d.add("CAN bus state", can::to_string(snap.bus_state));
      d.add("CAN error frames (bus-off / error-passive / controller)",
            std::to_string(snap.counts.error_frames) + " (" + std::to_string(snap.counts.bus_off) + " / " +
                std::to_string(snap.counts.error_passive) + " / " + std::to_string(snap.counts.controller_errors) + ")");
    }
    d.add("solver steps", st.solver.steps);
    d.add("solver RHS evaluations", st.solver.rhs_evaluations);
    d.add("solver last step [us]", 1e6 * st.solver.last_step_s);
    d.add("solver nonlinear / error-test failures",
          std::to_string(st.solver.nonlinear_failures) + " / " + std::to_string(st.solver.error_test_failures));
  }

  ros::NodeHandle nh_, pnh_;
  std::unique_ptr<runtime::SpeedArbiter> speed_;
  std::unique_ptr<runtime::PacedSimulation> loop_;
  std::unique_ptr<TopicEmitter> emitter_;
  std::unique_ptr<ros_glue::MessageStream> stream_;
  output::Provenance prov_;
  std::mutex prov_mutex_;
  runtime::ModelKind kind_ = runtime::ModelKind::Realtime;
  std::vector<std::string> active_;
  model::RealtimeModelOptions realtime_options_;
  std::string config_file_;
  std::string prov_integrator_;
  // CAN side: the publisher thread feeds the bridge once bridge_ready_ is set (the status timer
  // may open the bus later; the bridge is never replaced once set).
  std::string can_interface_, can_state_ = "off";
  runtime::CanBridgeOptions can_options_;
  std::unique_ptr<can::SocketCanBus> bus_;
  std::unique_ptr<can::InMemoryBus> memory_bus_;
  std::unique_ptr<ros_glue::SensorStream> sensors_;  // the publisher thread's
  std::vector<ros::Publisher> sensor_pubs_;           // per channel: output, raw
  ros_glue::SensorStream::Emit emit_sensor_;
  std::uint64_t memory_frames_taken_ = 0;
  std::unique_ptr<runtime::CanBridge> bridge_;
  std::atomic<bool> bridge_ready_{false};
  int since_receive_ = 0, can_retry_ticks_ = 0;
  // Scenario (~scenario_file at start, ~run_scenario later); its file name is read by the status timer.
  std::vector<std::string> engine_elements_;
  std::unique_ptr<config::Scenario> scenario_;
  config::ScenarioTime::Origin scenario_origin_;
  std::string scenario_file_;
  std::mutex scenario_mutex_;
  ros::Subscriber bench_angle_sub_;
  ros::Subscriber oil_sub_;
  ros::Publisher status_pub_, metadata_pub_;
  ros::Subscriber speed_sub_;
  std::vector<ros::ServiceServer> services_;
  ros::Timer status_timer_;
  diagnostic_updater::Updater diagnostics_;
  std::thread publisher_;
  std::atomic<bool> publishing_{true};
  runtime::RunMode resume_mode_ = runtime::RunMode::Realtime;
  bool was_degraded_ = false;
  double last_diag_wall_ = 0.0;
  std::uint64_t last_diag_ticks_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "simulator");
  SimulatorNode node;
  try {
    node.start();
  } catch (const std::exception& e) {
    ROS_FATAL("simulator_node: %s", e.what());
    node.stop();
    return 2;
  }
  ros::spin();
  node.stop();
  return 0;
}
