#include "valvetrain_hil/runtime/can_bridge.h"

#include "valvetrain_hil/runtime/clocks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace valvetrain_hil::runtime {

const char kDuringFault[] = "window open";

CanBridge::CanBridge(PacedSimulation& loop, SpeedArbiter& speed, can::CanBus& bus, CanBridgeOptions o, CanLog log)
    : loop_(loop), speed_(speed), bus_(bus), options_(o), log_(std::move(log)),
      encoder_(loop.layout(), o.profile.kind), torque_(o.torque, o.profile.rates.cam_state_hz), bench_(o.bench_speed),
      cadence_(can_cadence(o.profile, loop.options().sample_rate_hz)), phase_(o.phase_lock_options),
      faults_(o.profile.kind, o.fault_seed) {
  decimators_.assign(loop.layout().element_names.size(), Decimator::anti_alias(cadence_.accel_decimation));
  pending_.reserve(kPendingCapacity);
  if (o.can_sensors.size() > static_cast<std::size_t>(sensors::kMaxCanSensors))
    throw std::invalid_argument(std::to_string(o.can_sensors.size()) + " virtual sensors on CAN: at most " +
                                std::to_string(sensors::kMaxCanSensors) + " (vt_sensor_0..3)");
  if (!o.can_sensors.empty() && o.profile.kind != CanBusKind::Fd)
    throw std::invalid_argument("virtual sensors on CAN need the FD profile (64-byte vt_sensor_* frames)");
  const auto& names = loop.layout().element_names;
  for (const auto& p : o.can_sensors) {
    const auto it = std::find(names.begin(), names.end(), p.element);
    if (it == names.end())
      throw std::invalid_argument("virtual sensor " + p.name + " is at " + p.element + ", which this run does not drive");
    sensor_channels_.push_back({sensors::VirtualSensor(p, loop.options().sample_rate_hz, static_cast<int>(it - names.begin()))});
  }
}

void CanBridge::check_faults(const config::Scenario& scenario) const {
  OutputFaultInjector check(options_.profile.kind);
  for (const auto& a : scenario.actions) {
    if (a.kind != config::ScenarioActionKind::Fault) continue;
    try {
      check.schedule(a.fault, a.at, a.where);  // what it refuses, it refuses on the caller's thread
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(a.where + ": " + e.what());
    }
  }
}

void CanBridge::schedule_faults(const config::Scenario& scenario, config::ScenarioTime::Origin origin) {
  check_faults(scenario);
  std::vector<Injection> faults;
  for (const auto& a : scenario.actions)
    if (a.kind == config::ScenarioActionKind::Fault) faults.push_back({a.fault, a.at.after(origin), a.where, scenario.seed});
  std::lock_guard<std::mutex> lock(inject_mutex_);
  injections_.insert(injections_.end(), faults.begin(), faults.end());
}

void CanBridge::inject(const config::OutputFaultSpec& fault, const std::string& origin) {
  OutputFaultInjector check(options_.profile.kind);
  check.schedule(fault, {}, origin);  // refused here, on the caller's thread
  std::lock_guard<std::mutex> lock(inject_mutex_);
  injections_.push_back({fault, std::nullopt, origin, options_.fault_seed});
}

void CanBridge::take_bench_angle(double stamp_s, double angle_rad) {
  std::lock_guard<std::mutex> lock(inject_mutex_);
  if (angles_.size() < 4096) angles_.emplace_back(stamp_s, angle_rad);
}

std::vector<OutputFaultInjector::Event> CanBridge::fault_events() const {
  std::lock_guard<std::mutex> lock(events_mutex_);
  return events_;
}

void CanBridge::take_fault_events() {
  const auto fresh = faults_.take_events();
  if (fresh.empty()) return;
  for (const auto& e : fresh)
    if (log_.note) log_.note(e.model_time_s, e.wall_time_s, e.text);
  std::lock_guard<std::mutex> lock(events_mutex_);
  events_.insert(events_.end(), fresh.begin(), fresh.end());
}

bool CanBridge::try_send(const can::CanFrame& f, const char* fault) {
  switch (bus_.send(f)) {
    case can::SendResult::Sent:
      ++counts_.sent;
      if (bus_state_ == can::BusState::BusOff) bus_state_ = can::BusState::Active;  // it is sending again
      // Every frame that leaves while a fault window is open is marked: by the fault that
      // touched it, else as sent during one.
      if (log_.frame) log_.frame(f, true, fault ? fault : (faults_.any_active() ? kDuringFault : nullptr));
      return true;
    case can::SendResult::Backpressure: ++counts_.backpressure; return false;
    case can::SendResult::Down: ++counts_.bus_down; return false;
  }
  return false;
}

void CanBridge::flush_pending() {
  // Highest priority first, oldest first within it, until the bus refuses again.
  while (!pending_.empty()) {
    auto best = pending_.begin();
    for (auto it = pending_.begin(); it != pending_.end(); ++it)
      if (it->priority > best->priority || (it->priority == best->priority && it->order < best->order)) best = it;
    if (!try_send(best->frame, best->fault)) return;
    pending_.erase(best);
  }
}

void CanBridge::send(const can::CanFrame& f, Priority p) {
  faults_.process(f, [&](const can::CanFrame& out, const char* fault, bool sendit) {
    if (fault) ++(sendit ? counts_.faulted : counts_.withheld);
    if (sendit) {
      enqueue(out, p, fault);
    } else if (log_.note) {
      char text[96];
      std::snprintf(text, sizeof text, "%s: frame 0x%03X withheld", fault, static_cast<unsigned>(out.id));
      log_.note(sample_t_, realtime_s(), text);
    }
  });
}

void CanBridge::enqueue(const can::CanFrame& f, Priority p, const char* fault) {
  flush_pending();
  if (pending_.empty() && try_send(f, fault)) return;
  // Refused: keep it for later; when the queue is full the oldest frame of the lowest priority
  // below this one makes room, else this frame is the one given up.
  if (pending_.size() >= kPendingCapacity) {
    auto victim = pending_.end();
    for (auto it = pending_.begin(); it != pending_.end(); ++it)
      if (it->priority < p && (victim == pending_.end() || it->priority < victim->priority ||
                               (it->priority == victim->priority && it->order < victim->order)))
        victim = it;
    ++counts_.dropped;
    if (victim == pending_.end()) return;
    pending_.erase(victim);
  }
  pending_.push_back({f, p, pending_order_++, fault});
}

void CanBridge::receive(double now_s) {
  if (std::isnan(last_status_wall_s_)) last_status_wall_s_ = now_s;
  now_s_ = now_s;
  can::CanFrame f;
  // In bites: a flood on the bus must not hold the consumer here (the samples it also sends
  // would back up into the ring); what is left is taken at the next call.
  for (std::size_t n = 0; n < kMaxFramesPerReceive && bus_.receive(f); ++n) {
    ++counts_.received;
    if (log_.frame) log_.frame(f, false, nullptr);
    if (f.error_frame) {
      on_error_frame(f);
      continue;
    }
    if (BenchFrameDecoder::is_speed(f)) {
      bench_.on_frame(f);
      // While the phase lock commands, the bench speed is its fallback only.
      if (bench_.state() == BenchSpeedInput::State::Fresh && !phase_commanding_)
        speed_.command(SpeedSource::Can, bench_.cam_speed_rad_s());
    }
    if (options_.phase_lock && BenchFrameDecoder::is_angle(f)) {
      BenchAngle a;
      if (command_decoder_.angle(f, a) == RxVerdict::Ok && a.valid) {
        ++counts_.angles;
        phase_.on_angle(f.receive_time_s, a.cam_angle_rad);
      } else {
        ++counts_.angles_rejected;
      }
    }
    if (BenchFrameDecoder::is_bench_status(f)) on_bench_status(f);
    BenchCommand c;
    if (BenchFrameDecoder::is_command(f) && command_decoder_.command(f, c) == RxVerdict::Ok) {
      ++counts_.commands;
      if (c == BenchCommand::Run) loop_.set_mode(RunMode::Realtime);
      if (c == BenchCommand::Pause) loop_.set_mode(RunMode::Paused);
      if (c == BenchCommand::Reset) loop_.reset();
    }
  }
  if (options_.phase_lock) {
    std::lock_guard<std::mutex> lock(inject_mutex_);
    for (const auto& [stamp, angle] : angles_) {
      ++counts_.angles;
      phase_.on_angle(stamp, angle);
    }
    angles_.clear();
  }
  // Priority and the watchdog: the bench speed holds the command while it is fresh.
  const BenchSpeedInput::State st = bench_.poll(now_s);
  if (st != last_bench_state_) {
    last_bench_state_ = st;
    update_priority();
    if (st == BenchSpeedInput::State::Lost && !phase_commanding_) {
      if (bench_.options().fallback == BenchSpeedFallback::Stop)
        loop_.set_mode(RunMode::Paused);
      else
        speed_.command(SpeedSource::Can, bench_.fallback_speed_rad_s());
    }
  }
  can_degraded_ = st == BenchSpeedInput::State::Lost || bus_state_ == can::BusState::BusOff;
  // No samples (paused, held on a solver error, stalled): the status frame goes on by the wall
  // clock (at least every 1.5 periods), so the bus still hears that the simulator is alive and
  // why it is not running.
  // (While samples flow, however slowly, the status goes with them: a run's frames stay the same.)
  const double gap = 1.5 / options_.profile.rates.status_hz;
  if (now_s - last_status_wall_s_ > gap && !(now_s - last_sample_wall_s_ <= gap)) send_status();
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  snapshot_.counts = counts_;
  snapshot_.bench = bench_.counts();
  snapshot_.bench_state = st;
  snapshot_.degraded = can_degraded_;
  snapshot_.bus_state = bus_state_;
  snapshot_.phase_state = phase_.state();
  snapshot_.phase = phase_.last();
  snapshot_.phase_counts = phase_.counts();
  snapshot_.bench_tracked_speed_rad_s = phase_.bench_speed_rad_s();
  snapshot_.bench_status = bench_status_;
  snapshot_.faults_active = faults_.any_active();
}

void CanBridge::update_priority() {
  const bool on = phase_commanding_ || last_bench_state_ == BenchSpeedInput::State::Fresh;
  if (on == priority_on_) return;
  priority_on_ = on;
  speed_.set_priority(on, SpeedSource::Can);
}

void CanBridge::on_bench_status(const can::CanFrame& f) {
  BenchStatus b;
  if (command_decoder_.bench_status(f, b) != RxVerdict::Ok) return;
  ++counts_.bench_status;
  const bool alarm = b.heartbeat_lost || b.bad_crc || b.counter || b.cam_state_late;
  if (alarm) ++counts_.bench_alarms;
  if (log_.note && (alarm != bench_alarm_ || b.heartbeat_lost != bench_status_.heartbeat_lost ||
                    b.bad_crc != bench_status_.bad_crc || b.counter != bench_status_.counter ||
                    b.cam_state_late != bench_status_.cam_state_late)) {
    char text[160];
    std::snprintf(text, sizeof text, "bench_status: heartbeat_lost %d bad_crc %d counter %d cam_state_late %d (%u checked, %u faults)",
                  b.heartbeat_lost, b.bad_crc, b.counter, b.cam_state_late, b.frames_checked, b.faults_seen);
    log_.note(sample_t_, f.receive_time_s, text);
  }
  bench_alarm_ = alarm;
  bench_status_ = b;
}

void CanBridge::on_error_frame(const can::CanFrame& f) {
  ++counts_.error_frames;
  if (f.id & can::error_class::kBusOff) {
    ++counts_.bus_off;
    bus_state_ = can::BusState::BusOff;
  }
  if (f.id & can::error_class::kRestarted) bus_state_ = can::BusState::Active;
  if (f.id & can::error_class::kController) {
    ++counts_.controller_errors;
    const std::uint8_t c = f.data[1];
    if (c & (can::controller_status::kRxPassive | can::controller_status::kTxPassive)) {
      ++counts_.error_passive;
      if (bus_state_ != can::BusState::BusOff) bus_state_ = can::BusState::Passive;
    } else if (c & (can::controller_status::kRxWarning | can::controller_status::kTxWarning)) {
      if (bus_state_ == can::BusState::Active) bus_state_ = can::BusState::Warning;
    } else if (c & can::controller_status::kActive) {
      if (bus_state_ != can::BusState::BusOff) bus_state_ = can::BusState::Active;
    }
  }
}

void CanBridge::poll(double now_s) {
  receive(now_s);
  // What is there now, not what arrives meanwhile: a consumer slower than the loop still
  // returns (the ring counts the drops) instead of draining forever.
  auto& ring = loop_.ring();
  for (std::size_t n = ring.size(); n > 0; --n) {
    const StampedSample* slot = ring.consumer_slot();
    if (!slot) break;
    on_sample(*slot);
    ring.pop();
  }
}

void CanBridge::send_status() {
  const PacedStatus p = loop_.status();
  LoopState st;
  st.mode = p.mode;
  st.degraded = p.degraded;
  st.degraded_reason = p.degraded_reason;
  st.speed_source = p.speed_source;
  st.deadline_misses = p.deadline_misses;
  st.solver_errors = p.solver_errors;
  st.ring_drops = p.ring_drops;
  send_status(st);
}

void CanBridge::send_status(const LoopState& st) {
  CanStatus cs;
  cs.state = st.mode == RunMode::Paused ? 1 : (st.degraded_reason == DegradedReason::SolverError ? 3 : 0);
  cs.degraded = st.degraded || can_degraded_;
  // The DBC's value table: 4 bench_speed_lost, 5 can_bus; the loop's own reasons below.
  cs.degraded_reason = bus_state_ == can::BusState::BusOff ? 5
                       : can_degraded_                      ? 4
                                                            : static_cast<std::uint8_t>(st.degraded_reason);
  cs.speed_source = static_cast<std::uint8_t>(st.speed_source);
  cs.deadline_misses = st.deadline_misses;
  cs.solver_errors = st.solver_errors;
  cs.ring_drops = st.ring_drops;
  send(encoder_.status(cs), kSafety);
  last_status_wall_s_ = now_s_;
}

void CanBridge::on_sample(const StampedSample& slot) {
  const model::Sample& s = slot.sample;
  const std::uint64_t i = slot.index;
  sample_t_ = s.time_s;
  last_sample_wall_s_ = now_s_;
  const double cycles = cycles_.update(s.cam_angle_rad);
  {
    std::lock_guard<std::mutex> lock(inject_mutex_);
    for (const auto& j : injections_)
      faults_.schedule(j.spec, j.at.value_or(config::ScenarioTime{s.time_s, false}), j.origin, j.seed);
    injections_.clear();
  }
  if (faults_.scheduled() > 0) {
    faults_.advance(s.time_s, cycles, realtime_s(), [&](const can::CanFrame& f, const char* fault, bool) {
      ++counts_.faulted;
      enqueue(f, kAccel, fault);  // filler and delayed frames: below everything else
    });
    take_fault_events();
  }
  if (options_.phase_lock && i % static_cast<std::uint64_t>(cadence_.cam_state) == 0) {
    const PhaseLock::Output out = phase_.update(realtime_s(), s.cam_angle_rad, slot.stamp_origin_s + s.time_s);
    const bool was = phase_commanding_;
    phase_commanding_ = out.commanding;
    if (out.commanding) {
      update_priority();
      speed_.command(SpeedSource::Can, out.speed_rad_s);
    } else if (was) {
      // Lost: speed following at the bench's last tracked speed (a fresh bench_speed frame
      // takes over from here as without the lock).
      speed_.command(SpeedSource::Can, bench_.state() == BenchSpeedInput::State::Fresh ? bench_.cam_speed_rad_s()
                                                                                         : out.speed_rad_s);
      update_priority();
    }
  }
  if (i % static_cast<std::uint64_t>(cadence_.cam_state) == 0) {
    const LoopState& st = slot.loop;
    const bool allowed = !st.degraded && !can_degraded_ && st.mode != RunMode::Paused &&
                         (!options_.require_bench_speed || bench_.state() == BenchSpeedInput::State::Fresh);
    const SafeTorque::Output t = torque_.update(s.drive_torque_Nm, allowed);
    send(encoder_.cam_state(s, t.torque_Nm, t.valid), kSafety);
    if (encoder_.kind() == CanBusKind::Classic) send(encoder_.cam_time(), kSafety);
  }
  if (i % static_cast<std::uint64_t>(cadence_.contact) == 0)
    for (std::size_t k = 0; k < s.elements.size(); ++k) send(encoder_.contact(s, k), kContact);
  if (i % static_cast<std::uint64_t>(cadence_.status) == 0) {
    send_status(slot.loop);
    if (options_.phase_lock) {
      CanPhaseLock p;
      p.state = static_cast<std::uint8_t>(phase_.state());
      p.reindexes = phase_.counts().reindexes;
      p.phase_error_rad = phase_.last().phase_error_rad;
      p.correction_rad_s = phase_.last().correction_rad_s;
      p.bench_speed_rad_s = phase_.bench_speed_rad_s();
      send(encoder_.phase_lock(p), kContact);
    }
  }
  for (std::size_t k = 0; k < sensor_channels_.size(); ++k) {
    SensorChannel& c = sensor_channels_[k];
    sensors::VirtualSensor::Reading r;
    if (!c.sensor.push(s, r)) continue;
    if (c.count == 0) c.first = c.next;
    ++c.next;
    c.samples[c.count++] = static_cast<float>(r.value);
    c.clipped = c.clipped || r.clipped;
    if (c.count == kSensorBatch) {
      send(CanFrameEncoder::sensor(k, c.first, c.samples, c.count, c.clipped), kAccel);
      c.count = 0;
      c.clipped = false;
    }
  }
  for (std::size_t k = 0; k < s.elements.size(); ++k) {
    double a = 0.0;
    can::CanFrame f;
    if (decimators_[k].push(s.elements[k].valve_accel_mps2, a) &&
        encoder_.accelerometer(k, i / static_cast<std::uint64_t>(cadence_.accel_decimation), a, f))
      send(f, kAccel);
  }
}

}  // namespace valvetrain_hil::runtime
