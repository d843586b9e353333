#include "valvetrain_hil/runtime/can_bridge.h"

#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::runtime {

CanBridge::CanBridge(PacedSimulation& loop, SpeedArbiter& speed, can::CanBus& bus, CanBridgeOptions o,
                     std::function<void(const can::CanFrame&, bool)> log)
    : loop_(loop), speed_(speed), bus_(bus), options_(o), log_(std::move(log)),
      encoder_(loop.layout(), o.profile.kind), torque_(o.torque, o.profile.rates.cam_state_hz), bench_(o.bench_speed),
      cadence_(can_cadence(o.profile, loop.options().sample_rate_hz)) {
  decimators_.assign(loop.layout().element_names.size(), Decimator::anti_alias(cadence_.accel_decimation));
  pending_.reserve(kPendingCapacity);
}

bool CanBridge::try_send(const can::CanFrame& f) {
  switch (bus_.send(f)) {
    case can::SendResult::Sent:
      ++counts_.sent;
      if (bus_state_ == can::BusState::BusOff) bus_state_ = can::BusState::Active;  // it is sending again
      if (log_) log_(f, true);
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
    if (!try_send(best->frame)) return;
    pending_.erase(best);
  }
}

void CanBridge::send(const can::CanFrame& f, Priority p) {
  flush_pending();
  if (pending_.empty() && try_send(f)) return;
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
  pending_.push_back({f, p, pending_order_++});
}

void CanBridge::receive(double now_s) {
  if (std::isnan(last_status_wall_s_)) last_status_wall_s_ = now_s;
  now_s_ = now_s;
  can::CanFrame f;
  // In bites: a flood on the bus must not hold the consumer here (the samples it also sends
  // would back up into the ring); what is left is taken at the next call.
  for (std::size_t n = 0; n < kMaxFramesPerReceive && bus_.receive(f); ++n) {
    ++counts_.received;
    if (log_) log_(f, false);
    if (f.error_frame) {
      on_error_frame(f);
      continue;
    }
    if (BenchFrameDecoder::is_speed(f)) {
      bench_.on_frame(f);
      if (bench_.state() == BenchSpeedInput::State::Fresh) speed_.command(SpeedSource::Can, bench_.cam_speed_rad_s());
    }
    BenchCommand c;
    if (BenchFrameDecoder::is_command(f) && command_decoder_.command(f, c) == RxVerdict::Ok) {
      ++counts_.commands;
      if (c == BenchCommand::Run) loop_.set_mode(RunMode::Realtime);
      if (c == BenchCommand::Pause) loop_.set_mode(RunMode::Paused);
      if (c == BenchCommand::Reset) loop_.reset();
    }
  }
  // Priority and the watchdog: the bench speed holds the command while it is fresh.
  const BenchSpeedInput::State st = bench_.poll(now_s);
  if (st != last_bench_state_) {
    speed_.set_priority(st == BenchSpeedInput::State::Fresh, SpeedSource::Can);
    if (st == BenchSpeedInput::State::Lost) {
      if (bench_.options().fallback == BenchSpeedFallback::Stop)
        loop_.set_mode(RunMode::Paused);
      else
        speed_.command(SpeedSource::Can, bench_.fallback_speed_rad_s());
    }
    last_bench_state_ = st;
  }
  can_degraded_ = st == BenchSpeedInput::State::Lost || bus_state_ == can::BusState::BusOff;
  // No samples (paused, held on a solver error, stalled): the status frame goes on by the wall
  // clock (at least every 1.5 periods), so the bus still hears that the simulator is alive and
  // why it is not running.
  if (now_s - last_status_wall_s_ > 1.5 / options_.profile.rates.status_hz) send_status();
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  snapshot_.counts = counts_;
  snapshot_.bench = bench_.counts();
  snapshot_.bench_state = st;
  snapshot_.degraded = can_degraded_;
  snapshot_.bus_state = bus_state_;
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
  const PacedStatus st = loop_.status();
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
  if (i % static_cast<std::uint64_t>(cadence_.cam_state) == 0) {
    const PacedStatus st = loop_.status();
    const bool allowed = !st.degraded && !can_degraded_ && st.mode != RunMode::Paused &&
                         (!options_.require_bench_speed || bench_.state() == BenchSpeedInput::State::Fresh);
    const SafeTorque::Output t = torque_.update(s.drive_torque_Nm, allowed);
    send(encoder_.cam_state(s, t.torque_Nm, t.valid), kSafety);
    if (encoder_.kind() == CanBusKind::Classic) send(encoder_.cam_time(), kSafety);
  }
  if (i % static_cast<std::uint64_t>(cadence_.contact) == 0)
    for (std::size_t k = 0; k < s.elements.size(); ++k) send(encoder_.contact(s, k), kContact);
  if (i % static_cast<std::uint64_t>(cadence_.status) == 0) send_status();
  for (std::size_t k = 0; k < s.elements.size(); ++k) {
    double a = 0.0;
    can::CanFrame f;
    if (decimators_[k].push(s.elements[k].valve_accel_mps2, a) &&
        encoder_.accelerometer(k, i / static_cast<std::uint64_t>(cadence_.accel_decimation), a, f))
      send(f, kAccel);
  }
}

}  // namespace valvetrain_hil::runtime
