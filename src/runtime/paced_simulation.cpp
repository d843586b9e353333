#include "valvetrain_hil/runtime/paced_simulation.h"

#include "valvetrain_hil/runtime/clocks.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace valvetrain_hil::runtime {

namespace {
void sleep_until(double monotonic_deadline_s) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(std::floor(monotonic_deadline_s));
  ts.tv_nsec = static_cast<long>((monotonic_deadline_s - static_cast<double>(ts.tv_sec)) * 1e9);
  if (ts.tv_nsec >= 1000000000L) {
    ts.tv_sec += 1;
    ts.tv_nsec -= 1000000000L;
  }
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}
}  // namespace

const char* to_string(RunMode m) {
  switch (m) {
    case RunMode::Realtime: return "realtime";
    case RunMode::Fast: return "fast";
    case RunMode::Paused: return "paused";
  }
  return "?";
}

RunMode run_mode_from_name(const std::string& n) {
  if (n == "realtime") return RunMode::Realtime;
  if (n == "fast") return RunMode::Fast;
  if (n == "paused") return RunMode::Paused;
  throw std::invalid_argument("mode '" + n + "' is not one of: realtime, fast, paused");
}

PacedSimulation::PacedSimulation(std::unique_ptr<Simulation> sim, SpeedArbiter& speed, PacedOptions o)
    : sim_(std::move(sim)), speed_(speed), options_(o), layout_(sim_->layout()), monitor_(o.overload) {
  if (!(o.loop_rate_hz > 0.0) || !(o.sample_rate_hz >= o.loop_rate_hz))
    throw std::invalid_argument("loop rate must be > 0 and at most the sample rate");
  const double ratio = o.sample_rate_hz / o.loop_rate_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9)
    throw std::invalid_argument("sample rate " + std::to_string(o.sample_rate_hz) + " Hz is not a whole multiple of the loop rate " +
                                std::to_string(o.loop_rate_hz) + " Hz");
  if (!(o.max_catch_up >= 1.0)) throw std::invalid_argument("max_catch_up must be >= 1");
  if (!(o.speed_ramp_rad_s2 > 0.0)) throw std::invalid_argument("speed ramp must be > 0 rad/s^2");
  samples_per_tick_ = static_cast<int>(std::lround(ratio));
  period_s_ = 1.0 / o.loop_rate_hz;
  // The first sample sizes every slot: later samples fill them in place (sample 0 is every
  // n-th: everything in it).
  scratch_.sample.element_details_always = o.element_details_always;
  sim_->sample_at(0.0, scratch_.sample);
  const auto capacity = static_cast<std::size_t>(std::max(2.0, std::ceil(o.ring_seconds * o.sample_rate_hz)));
  ring_ = std::make_unique<SpscRing<StampedSample>>(capacity, scratch_);
  mode_.store(o.mode);
  local_.period_s = period_s_;
  local_.live_speed = true;
  command_target_rad_s_ = speed.current().speed_rad_s;
  command_ramp_rad_s2_ = o.speed_ramp_rad_s2;
}

config::ScenarioTime::Origin PacedSimulation::set_scenario(const config::Scenario& scenario) {
  std::vector<LoopAction> by_time, by_cycle;
  for (std::size_t k = 0; k < scenario.actions.size(); ++k) {
    const auto& a = scenario.actions[k];
    using K = config::ScenarioActionKind;
    if (a.kind == K::Fault) continue;
    LoopAction l;
    l.kind = a.kind;
    l.at = a.at.value;
    l.index = k;
    l.speed_rad_s = a.speed_rad_s;
    l.ramp_rad_s2 = a.kind == K::Ramp ? a.ramp_rad_s2 : options_.speed_ramp_rad_s2;
    l.temperature_K = a.temperature_K;
    l.pause_ticks = static_cast<std::uint64_t>(std::llround(a.pause_s * options_.loop_rate_hz));
    for (const auto& name : a.elements) {
      const auto& names = layout_.element_names;
      const auto it = std::find(names.begin(), names.end(), name);
      if (it == names.end()) {
        std::string known;
        for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
        throw std::invalid_argument(a.where + ": " + name + " is not driven in this run (" + known + ")");
      }
      l.elements.push_back(static_cast<std::size_t>(it - names.begin()));
    }
    if ((a.kind == K::Deactivate || a.kind == K::Activate) && !sim_->can_deactivate())
      throw std::invalid_argument(a.where + ": valve deactivation needs the real-time model");
    (a.at.cycles ? by_cycle : by_time).push_back(std::move(l));
  }
  // Stable: actions at the same moment keep their file order.
  const auto earlier = [](const LoopAction& x, const LoopAction& y) { return x.at < y.at; };
  std::stable_sort(by_time.begin(), by_time.end(), earlier);
  std::stable_sort(by_cycle.begin(), by_cycle.end(), earlier);
  auto applied = std::make_unique<std::atomic<double>[]>(scenario.actions.size());
  for (std::size_t k = 0; k < scenario.actions.size(); ++k) applied[k].store(NAN);
  config::ScenarioTime::Origin origin;
  with_parked([&](Simulation&) {
    if (running_.load()) {
      origin.model_time_s = static_cast<double>(next_index_ - 1) / options_.sample_rate_hz;
      origin.cam_cycles = cycles_.cycles();
    }
    for (auto& l : by_time) l.at += origin.model_time_s;
    for (auto& l : by_cycle) l.at += origin.cam_cycles;
    by_time_ = std::move(by_time);
    by_cycle_ = std::move(by_cycle);
    next_by_time_ = next_by_cycle_ = 0;
    scenario_size_ = scenario.actions.size();
    applied_at_ = std::move(applied);
  });
  return origin;
}

double PacedSimulation::scenario_applied_at(std::size_t k) const {
  return k < scenario_size_ ? applied_at_[k].load(std::memory_order_acquire) : NAN;
}

bool PacedSimulation::service_scenario() {
  if (!reset_due_.load(std::memory_order_acquire)) return false;
  reset();
  reset_due_.store(false, std::memory_order_release);
  return true;
}

void PacedSimulation::command_model(double t, double target, double ramp, SpeedSource source) {
  local_.live_speed = sim_->command_speed(t, target, ramp);
  local_.commanded_speed_rad_s = target;
  local_.speed_source = source;
  command_target_rad_s_ = target;
  command_ramp_rad_s2_ = ramp;
}

bool PacedSimulation::apply_scenario(std::uint64_t index) {
  const double t_next = static_cast<double>(index) / options_.sample_rate_hz;
  const double t_now = static_cast<double>(index - 1) / options_.sample_rate_hz;
  for (;;) {
    LoopAction* a = nullptr;
    // A pause or a reset holds the model after the sample at its time; the others act from
    // their time inside the step ahead.
    if (next_by_time_ < by_time_.size()) {
      const LoopAction& n = by_time_[next_by_time_];
      const bool holds = n.kind == config::ScenarioActionKind::Pause || n.kind == config::ScenarioActionKind::Reset;
      if (n.at <= (holds ? t_now : t_next) + 1e-12) a = &by_time_[next_by_time_++];
    }
    if (!a && next_by_cycle_ < by_cycle_.size() && by_cycle_[next_by_cycle_].at <= cycles_.cycles())
      a = &by_cycle_[next_by_cycle_++];
    if (!a) return true;
    // From its own time within the step ahead (a speed command may start there), else now.
    const bool by_time = a >= by_time_.data() && a < by_time_.data() + by_time_.size();
    const double t = by_time ? std::max(a->at, t_now) : t_now;
    applied_at_[a->index].store(t, std::memory_order_release);
    using K = config::ScenarioActionKind;
    switch (a->kind) {
      case K::Speed:
      case K::Ramp: command_model(t, a->speed_rad_s, a->ramp_rad_s2, SpeedSource::Scenario); break;
      case K::OilTemperature:
        oil_applied_K_ = a->temperature_K;
        oil_command_K_.store(a->temperature_K, std::memory_order_relaxed);
        local_.live_oil_temperature = sim_->set_oil_temperature(a->temperature_K);
        local_.oil_temperature_K = a->temperature_K;
        break;
      case K::Deactivate:
      case K::Activate:
        for (std::size_t e : a->elements) sim_->set_element_engaged(e, a->kind == K::Activate);
        break;
      case K::Pause:
        pause_ticks_left_ = std::max<std::uint64_t>(1, a->pause_ticks);
        return false;
      case K::Reset:
        reset_due_.store(true, std::memory_order_release);
        return false;
      case K::Fault: break;
    }
  }
}

PacedSimulation::~PacedSimulation() { stop(); }

RealtimeSetupReport PacedSimulation::start() {
  if (running_.exchange(true)) return setup_report_;
  stamp_origin_s_ = realtime_s();
  if (StampedSample* s = ring_->producer_slot()) {  // sample 0, the start
    s->sample = scratch_.sample;
    s->index = 0;
    s->stamp_origin_s = stamp_origin_s_;
    ring_->push();
  }
  thread_ = std::thread([this] {
    setup_report_ = apply_realtime_setup(options_.realtime);
    started_.store(true, std::memory_order_release);
    run();
  });
  while (!started_.load(std::memory_order_acquire)) std::this_thread::yield();
  return setup_report_;
}

void PacedSimulation::stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
}

void PacedSimulation::set_mode(RunMode m) { mode_.store(m, std::memory_order_release); }

void PacedSimulation::with_parked(const std::function<void(Simulation&)>& f) {
  if (!running_.load()) {
    f(*sim_);
    return;
  }
  park_request_.store(true, std::memory_order_release);
  while (!parked_.load(std::memory_order_acquire)) std::this_thread::sleep_for(std::chrono::microseconds(100));
  try {
    f(*sim_);
  } catch (...) {
    park_request_.store(false, std::memory_order_release);
    throw;
  }
  park_request_.store(false, std::memory_order_release);
  while (parked_.load(std::memory_order_acquire)) std::this_thread::sleep_for(std::chrono::microseconds(100));
}

std::string PacedSimulation::replace(std::unique_ptr<Simulation> next) {
  const model::OutputLayout& a = layout_;
  const model::OutputLayout& b = next->layout();
  if (a.element_names != b.element_names)
    return "the new configuration drives other elements than the running model (restart the node to change them)";
  if (a.node_positions_m.size() != b.node_positions_m.size())
    return "the new camshaft has " + std::to_string(b.node_positions_m.size()) + " FE nodes, the running one " +
           std::to_string(a.node_positions_m.size()) + " (restart the node to change the mesh)";
  std::string error;
  with_parked([&](Simulation&) {
    const double t = static_cast<double>(next_index_ - 1) / options_.sample_rate_hz;
    model::DriveState drive;
    drive.angle_rad = last_angle_rad_;
    drive.speed_rad_s = local_.model_speed_rad_s;
    if (!next->restart(t, drive)) {
      error = "this model cannot take over a running one (only the real-time model can)";
      return;
    }
    if (oil_applied_K_ > 0.0) next->set_oil_temperature(oil_applied_K_);
    sim_ = std::move(next);
    layout_ = sim_->layout();  // same shape: model description and names may differ
  });
  return error;
}

bool PacedSimulation::reset() {
  bool ok = false;
  // A new quasi-static start at the present model time and angle, at the speed in command (not
  // the ramp's present value: a run that failed at a speed would only fail again ramping down
  // from it). The loop clears a solver error as it resumes.
  with_parked([&](Simulation& s) {
    model::DriveState drive;
    drive.angle_rad = last_angle_rad_;
    drive.speed_rad_s = command_target_rad_s_;
    ok = s.restart(static_cast<double>(next_index_ - 1) / options_.sample_rate_hz, drive) || s.reset();
  });
  return ok;
}

void PacedSimulation::park_if_requested() {
  if (!park_request_.load(std::memory_order_acquire)) return;
  parked_.store(true, std::memory_order_release);
  while (park_request_.load(std::memory_order_acquire)) sleep_until(monotonic_s() + 1e-4);
  // A reset may have happened: a solver error is cleared, the loop re-anchors (the time
  // spent parked is not model time to catch up).
  monitor_.clear_solver_error();
  local_.last_error[0] = '\0';
  reapply_command_ = true;  // the command in force, on the model as it now stands
  anchor(monotonic_s());
  parked_.store(false, std::memory_order_release);
}

void PacedSimulation::anchor(double now_s) {
  anchor_wall_s_ = now_s;
  anchor_index_ = next_index_ - 1;
  // Stamps follow the wall clock again from here: model time t maps to origin + t.
  stamp_origin_s_ = realtime_s() - static_cast<double>(anchor_index_) / options_.sample_rate_hz;
}

bool PacedSimulation::produce(std::uint64_t index) {
  StampedSample* slot = ring_->producer_slot();
  const bool dropped = slot == nullptr;
  if (dropped) slot = &scratch_;
  const auto every = [index](int n) { return index % static_cast<std::uint64_t>(std::max(1, n)) == 0; };
  slot->sample.want_shaft_nodes = every(options_.shaft_nodes_every);
  slot->sample.want_element_details = every(options_.element_details_every);
  try {
    sim_->sample_at(static_cast<double>(index) / options_.sample_rate_hz, slot->sample);
  } catch (const std::exception& e) {
    monitor_.solver_error();
    ++local_.solver_errors;
    std::snprintf(local_.last_error, sizeof local_.last_error, "%s", e.what());
    return false;
  }
  slot->index = index;
  slot->stamp_origin_s = stamp_origin_s_;
  LoopState& ls = slot->loop;
  ls.mode = mode_.load(std::memory_order_relaxed);
  ls.degraded = monitor_.degraded();
  ls.degraded_reason = monitor_.reason();
  ls.speed_source = local_.speed_source;
  ls.deadline_misses = monitor_.misses();
  ls.solver_errors = local_.solver_errors;
  ls.ring_drops = local_.ring_drops;
  local_.model_speed_rad_s = slot->sample.cam_speed_rad_s;
  last_angle_rad_ = slot->sample.cam_angle_rad;
  cycles_.update(last_angle_rad_);
  if (dropped)
    ++local_.ring_drops;
  else
    ring_->push();
  ++local_.samples;
  return true;
}

void PacedSimulation::tick(double deadline_s) {
  const RunMode mode = mode_.load(std::memory_order_acquire);
  if (mode != last_mode_) {
    anchor(monotonic_s());
    last_mode_ = mode;
  }
  const double model_t = static_cast<double>(next_index_ - 1) / options_.sample_rate_hz;
  const SpeedCommand cmd = speed_.current();
  if (cmd.sequence != applied_speed_seq_) {
    applied_speed_seq_ = cmd.sequence;
    command_model(model_t, cmd.speed_rad_s, options_.speed_ramp_rad_s2, cmd.source);
  } else if (reapply_command_) {
    command_model(model_t, command_target_rad_s_, command_ramp_rad_s2_, local_.speed_source);
  }
  reapply_command_ = false;
  const double oil = oil_command_K_.load(std::memory_order_acquire);
  if (oil > 0.0 && oil != oil_applied_K_) {
    oil_applied_K_ = oil;
    local_.live_oil_temperature = sim_->set_oil_temperature(oil);
    local_.oil_temperature_K = oil;
  }
  if (pause_ticks_left_ > 0) {  // a scenario's pause: held for its ticks, then on from now
    if (--pause_ticks_left_ == 0) anchor(monotonic_s());
    monitor_.tick(false, 0.0);
    return;
  }
  if (mode == RunMode::Paused || monitor_.reason() == DegradedReason::SolverError ||
      reset_due_.load(std::memory_order_acquire)) {
    monitor_.tick(false, 0.0);
    return;
  }
  std::uint64_t target;
  if (mode == RunMode::Fast) {
    target = next_index_ - 1 + static_cast<std::uint64_t>(samples_per_tick_);
  } else {
    // Model time due at the end of this tick: the next deadline.
    const double due = (deadline_s + period_s_ - anchor_wall_s_) * options_.sample_rate_hz;
    target = anchor_index_ + static_cast<std::uint64_t>(std::floor(due + 1e-6));
  }
  const auto cap = static_cast<std::uint64_t>(options_.max_catch_up * samples_per_tick_);
  const std::uint64_t last = std::min(target, next_index_ - 1 + cap);
  while (next_index_ <= last) {
    if (mode == RunMode::Fast) {
      while (ring_->producer_slot() == nullptr && running_.load(std::memory_order_relaxed) &&
             !park_request_.load(std::memory_order_relaxed))
        sleep_until(monotonic_s() + 1e-4);  // fast mode waits for the consumer, never drops
      if (!running_.load(std::memory_order_relaxed) || park_request_.load(std::memory_order_relaxed)) break;
    }
    if (!apply_scenario(next_index_)) break;
    if (!produce(next_index_)) break;
    ++next_index_;
  }
  const double backlog = target > next_index_ - 1 ? static_cast<double>(target - (next_index_ - 1)) / options_.sample_rate_hz : 0.0;
  const bool missed = mode == RunMode::Realtime && monotonic_s() > deadline_s + period_s_;
  monitor_.tick(missed, mode == RunMode::Realtime ? backlog : 0.0);
}

void PacedSimulation::publish_status(double now_s) {
  local_.mode = pause_ticks_left_ > 0 ? RunMode::Paused : mode_.load(std::memory_order_relaxed);
  local_.model_time_s = static_cast<double>(next_index_ - 1) / options_.sample_rate_hz;
  local_.deadline_misses = monitor_.misses();
  local_.consecutive_misses = monitor_.consecutive_misses();
  local_.backlog_s = monitor_.backlog_s();
  local_.degraded = monitor_.degraded();
  local_.degraded_reason = monitor_.reason();
  if (local_.ticks % 100 == 0) local_.solver = sim_->statistics();
  const double wall = now_s - start_wall_s_;
  local_.real_time_factor = wall > 0.0 ? (local_.model_time_s - start_model_s_) / wall : 0.0;
  if (status_mutex_.try_lock()) {
    shared_ = local_;
    status_mutex_.unlock();
  }
}

void PacedSimulation::run() {
  start_wall_s_ = monotonic_s();
  start_model_s_ = 0.0;
  anchor(start_wall_s_);
  last_mode_ = mode_.load();
  double deadline = start_wall_s_;
  while (running_.load(std::memory_order_acquire)) {
    park_if_requested();
    const RunMode mode = mode_.load(std::memory_order_acquire);
    double wake = monotonic_s();
    if (mode != RunMode::Fast) {
      if (wake < deadline) {
        sleep_until(deadline);
        wake = monotonic_s();
      }
      local_.wake_latency.add(std::max(0.0, wake - deadline));
    } else {
      deadline = wake;
    }
    tick(deadline);
    const double done = monotonic_s();
    local_.compute.add(done - wake);
    ++local_.ticks;
    ticks_.fetch_add(1, std::memory_order_relaxed);
    publish_status(done);
    deadline += period_s_;
    // After a long stall (a debugger, a suspended VM) do not fire a burst of ticks: the
    // backlog is in model time, not in ticks.
    if (done > deadline + 100 * period_s_) deadline = done;
  }
}

PacedStatus PacedSimulation::status() const {
  std::lock_guard<std::mutex> lock(status_mutex_);
  return shared_;
}

const char* to_string(DegradedReason r) {
  switch (r) {
    case DegradedReason::None: return "none";
    case DegradedReason::Backlog: return "backlog beyond the limit";
    case DegradedReason::ConsecutiveMisses: return "consecutive deadline misses";
    case DegradedReason::SolverError: return "solver error (reset to recover)";
  }
  return "?";
}

const char* to_string(SpeedSource s) {
  switch (s) {
    case SpeedSource::Parameter: return "parameter";
    case SpeedSource::Topic: return "topic";
    case SpeedSource::Service: return "service";
    case SpeedSource::Can: return "can";
    case SpeedSource::Scenario: return "scenario";
  }
  return "?";
}

}  // namespace valvetrain_hil::runtime
