#include "valvetrain_hil/runtime/phase_lock.h"

#include <algorithm>

namespace valvetrain_hil::runtime {

double wrap_pi(double x) {
  const double two_pi = 2.0 * M_PI;
  x = std::fmod(x + M_PI, two_pi);
  if (x < 0.0) x += two_pi;
  return x - M_PI;
}

const char* to_string(PhaseLock::State s) {
  switch (s) {
    case PhaseLock::State::Off: return "off";
    case PhaseLock::State::Locking: return "locking";
    case PhaseLock::State::Locked: return "locked";
    case PhaseLock::State::Lost: return "lost";
  }
  return "?";
}

void PhaseLock::on_angle(double received_s, double angle_rad) {
  ++counts_.angles;
  const double stamp_s = received_s - o_.angle_latency_s;
  if (seen_ == 0) {
    angle_ = angle_rad;
    stamp_ = stamp_s;
    seen_ = 1;
    return;
  }
  if (state_ == State::Lost) {
    // Angles again: the tracker re-anchors on this one and refines its held speed from here.
    angle_ = angle_rad;
    stamp_ = stamp_s;
    state_ = State::Locking;
    return;
  }
  const double dt = stamp_s - stamp_;
  if (!(dt > 0.0)) return;  // a stamp out of order: the tracker already stands later
  if (seen_ == 1) {
    speed_ = wrap_pi(angle_rad - angle_) / dt;
    angle_ += wrap_pi(angle_rad - angle_);
    stamp_ = stamp_s;
    seen_ = 2;
    return;
  }
  const double predicted = angle_ + speed_ * dt;
  const double e = wrap_pi(angle_rad - predicted);
  angle_ = predicted;
  stamp_ = stamp_s;
  if (std::abs(e) > o_.reindex_rad) {
    // The encoder re-indexed (or skipped): its angle is the truth from here; the speed stands.
    ++counts_.reindexes;
    angle_ += e;
    return;
  }
  // Second-order tracking loop, discretised per measurement: the gains of
  // theta' = w + 2 zeta wn e, w' = wn^2 e over dt (dt wn << 1 at 1 kHz frames and 20 Hz).
  const double wn = 2.0 * M_PI * o_.tracker_bandwidth_hz, zeta = 0.7;
  const double k_angle = std::min(1.0, 2.0 * zeta * wn * dt), k_speed = wn * wn * dt;
  angle_ += k_angle * e;
  speed_ += k_speed * e;
}

PhaseLock::Output PhaseLock::update(double now_s, double model_angle_rad, double model_stamp_s) {
  Output out;
  if (seen_ < 2) {
    last_ = out;
    return out;
  }
  if (now_s - stamp_ > o_.timeout_s) {
    if (state_ != State::Lost) ++counts_.losses;
    state_ = State::Lost;
  }
  out.phase_error_rad = wrap_pi(bench_angle_at(model_stamp_s) - model_angle_rad);
  const double dt = std::isnan(last_update_s_) ? 0.0 : std::clamp(now_s - last_update_s_, 0.0, 0.1);
  last_update_s_ = now_s;
  if (state_ != State::Lost) {
    out.commanding = true;
    const double wanted = o_.gain_1_s * out.phase_error_rad + o_.integral_gain_1_s2 * (integral_ + out.phase_error_rad * dt);
    out.correction_rad_s = std::clamp(wanted, -o_.max_correction_rad_s, o_.max_correction_rad_s);
    out.speed_rad_s = std::max(0.0, speed_ + out.correction_rad_s);
    // The integral held while the command is bounded (by the correction limit, or at rest:
    // the input does not turn backwards).
    if (out.correction_rad_s == wanted && speed_ + wanted >= 0.0) integral_ += out.phase_error_rad * dt;
    state_ = std::abs(out.phase_error_rad) < o_.lock_band_rad ? State::Locked : State::Locking;
  } else {
    out.speed_rad_s = std::max(0.0, speed_);
    integral_ = 0.0;
  }
  last_ = out;
  return out;
}

}  // namespace valvetrain_hil::runtime
