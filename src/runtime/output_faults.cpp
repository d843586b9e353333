#include "valvetrain_hil/runtime/output_faults.h"

#include "valvetrain_hil/can/crc8_j1850.h"
#include "valvetrain_hil/runtime/can_frames.h"

#include "valvetrain_hil.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace valvetrain_hil::runtime {

namespace {
using config::OutputFaultKind;

// The frames the simulator sends, by their DBC names.
const std::vector<std::pair<const char*, std::uint32_t>>& sent_frames() {
  static const std::vector<std::pair<const char*, std::uint32_t>> frames = {
      {"vt_cam_state", VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID},
      {"vt_cam_state_classic", VALVETRAIN_HIL_VT_CAM_STATE_CLASSIC_FRAME_ID},
      {"vt_cam_time_classic", VALVETRAIN_HIL_VT_CAM_TIME_CLASSIC_FRAME_ID},
      {"vt_status", VALVETRAIN_HIL_VT_STATUS_FRAME_ID},
      {"vt_phase_lock", VALVETRAIN_HIL_VT_PHASE_LOCK_FRAME_ID},
      {"vt_contact_in_1", VALVETRAIN_HIL_VT_CONTACT_IN_1_FRAME_ID},
      {"vt_contact_ex_1", VALVETRAIN_HIL_VT_CONTACT_EX_1_FRAME_ID},
      {"vt_contact_in_2", VALVETRAIN_HIL_VT_CONTACT_IN_2_FRAME_ID},
      {"vt_contact_ex_2", VALVETRAIN_HIL_VT_CONTACT_EX_2_FRAME_ID},
      {"vt_contact_in_3", VALVETRAIN_HIL_VT_CONTACT_IN_3_FRAME_ID},
      {"vt_contact_ex_3", VALVETRAIN_HIL_VT_CONTACT_EX_3_FRAME_ID},
      {"vt_contact_in_4", VALVETRAIN_HIL_VT_CONTACT_IN_4_FRAME_ID},
      {"vt_contact_ex_4", VALVETRAIN_HIL_VT_CONTACT_EX_4_FRAME_ID},
      {"vt_accel_in_1", VALVETRAIN_HIL_VT_ACCEL_IN_1_FRAME_ID},
      {"vt_accel_ex_1", VALVETRAIN_HIL_VT_ACCEL_EX_1_FRAME_ID},
      {"vt_accel_in_2", VALVETRAIN_HIL_VT_ACCEL_IN_2_FRAME_ID},
      {"vt_accel_ex_2", VALVETRAIN_HIL_VT_ACCEL_EX_2_FRAME_ID},
      {"vt_accel_in_3", VALVETRAIN_HIL_VT_ACCEL_IN_3_FRAME_ID},
      {"vt_accel_ex_3", VALVETRAIN_HIL_VT_ACCEL_EX_3_FRAME_ID},
      {"vt_accel_in_4", VALVETRAIN_HIL_VT_ACCEL_IN_4_FRAME_ID},
      {"vt_accel_ex_4", VALVETRAIN_HIL_VT_ACCEL_EX_4_FRAME_ID},
      {"vt_accel_classic_in_1", VALVETRAIN_HIL_VT_ACCEL_CLASSIC_IN_1_FRAME_ID},
      {"vt_accel_classic_ex_1", VALVETRAIN_HIL_VT_ACCEL_CLASSIC_EX_1_FRAME_ID},
      {"vt_accel_classic_in_2", VALVETRAIN_HIL_VT_ACCEL_CLASSIC_IN_2_FRAME_ID},
      {"vt_accel_classic_ex_2", VALVETRAIN_HIL_VT_ACCEL_CLASSIC_EX_2_FRAME_ID},
      {"vt_accel_classic_in_3", VALVETRAIN_HIL_VT_ACCEL_CLASSIC_IN_3_FRAME_ID},
      {"vt_accel_classic_ex_3", VALVETRAIN_HIL_VT_ACCEL_CLASSIC_EX_3_FRAME_ID},
      {"vt_accel_classic_in_4", VALVETRAIN_HIL_VT_ACCEL_CLASSIC_IN_4_FRAME_ID},
      {"vt_accel_classic_ex_4", VALVETRAIN_HIL_VT_ACCEL_CLASSIC_EX_4_FRAME_ID},
  };
  return frames;
}

/// The data ID of a protected frame (its CRC covers it), 0 for the unprotected ones.
std::uint8_t data_id(std::uint32_t id) {
  switch (id) {
    case VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID: return kCamStateDataId;
    case VALVETRAIN_HIL_VT_STATUS_FRAME_ID: return kStatusDataId;
    case VALVETRAIN_HIL_VT_CAM_STATE_CLASSIC_FRAME_ID: return kCamStateClassicDataId;
    case VALVETRAIN_HIL_VT_CAM_TIME_CLASSIC_FRAME_ID: return kCamTimeClassicDataId;
    default: return 0;
  }
}

const char* name_of(std::uint32_t id) {
  for (const auto& [n, i] : sent_frames())
    if (i == id) return n;
  return "filler";
}

/// The next valid length below n (FD: 64 48 32 24 20 16 12 8 .. 0).
std::uint8_t shorter_length(std::uint8_t n) {
  static const std::uint8_t fd[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  std::uint8_t best = 0;
  for (std::uint8_t l : fd)
    if (l < n) best = l;
  return best;
}

bool valid_length(int n, CanBusKind kind) {
  if (n < 0) return false;
  if (n <= 8) return true;
  return kind == CanBusKind::Fd && (n == 12 || n == 16 || n == 20 || n == 24 || n == 32 || n == 48 || n == 64);
}

std::uint64_t splitmix(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

bool acts_on_one_frame(OutputFaultKind k) { return k != OutputFaultKind::Silence && k != OutputFaultKind::BusLoad; }
}  // namespace

std::uint32_t fault_frame_id(const config::OutputFaultSpec& f, CanBusKind kind) {
  if (f.kind == OutputFaultKind::BusLoad) return f.filler_id;
  if (f.kind == OutputFaultKind::Silence) return 0;
  if (f.frame.empty()) {
    if (f.kind == OutputFaultKind::HeartbeatStop) return VALVETRAIN_HIL_VT_STATUS_FRAME_ID;
    return kind == CanBusKind::Fd ? VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID : VALVETRAIN_HIL_VT_CAM_STATE_CLASSIC_FRAME_ID;
  }
  for (const auto& [n, id] : sent_frames())
    if (f.frame == n) {
      if ((f.kind == OutputFaultKind::FreezeCounter || f.kind == OutputFaultKind::BadCrc) && data_id(id) == 0)
        throw std::invalid_argument(std::string(config::to_string(f.kind)) + " needs a frame with an alive counter and a CRC (vt_cam_state, vt_status, vt_cam_state_classic, vt_cam_time_classic), not " + f.frame);
      return id;
    }
  std::string known;
  for (const auto& [n, id] : sent_frames()) known += (known.empty() ? "" : ", ") + std::string(n);
  throw std::invalid_argument("frame '" + f.frame + "' is not one the simulator sends (" + known + ")");
}

void OutputFaultInjector::schedule(const config::OutputFaultSpec& spec, config::ScenarioTime at, const std::string& where) {
  schedule(spec, at, where, seed_);
}

void OutputFaultInjector::schedule(const config::OutputFaultSpec& spec, config::ScenarioTime at, const std::string& where,
                                   std::uint64_t seed) {
  Window w;
  w.spec = spec;
  w.at = at;
  w.where = where;
  w.number = static_cast<int>(windows_.size()) + 1;
  w.id = fault_frame_id(spec, kind_);
  if (spec.kind == OutputFaultKind::WrongLength && spec.length >= 0 && !valid_length(spec.length, kind_))
    throw std::invalid_argument("wrong_length " + std::to_string(spec.length) + " bytes is no valid " +
                                std::string(kind_ == CanBusKind::Fd ? "CAN FD" : "classic CAN") +
                                " length (0-8, and on FD 12 16 20 24 32 48 64)");
  std::uint64_t s = seed * 0x100000001B3ull + static_cast<std::uint64_t>(w.number);
  w.rng = splitmix(s);
  if (spec.kind == OutputFaultKind::BusLoad) {
    const int bytes = kind_ == CanBusKind::Fd ? 64 : 8;
    const CanProfile p = kind_ == CanBusKind::Fd ? CanProfile::fd() : CanProfile::classic();
    const FrameBits b = frame_bits(kind_, bytes);
    w.filler_rate_hz = spec.load / (b.nominal / p.nominal_bitrate + (kind_ == CanBusKind::Fd ? b.data / p.data_bitrate : 0.0));
  }
  windows_.push_back(std::move(w));
}

std::string OutputFaultInjector::describe(const Window& w) const {
  char text[256];
  const auto& s = w.spec;
  std::string target = s.kind == OutputFaultKind::Silence ? "every frame" : std::string(name_of(w.id));
  char id[16];
  std::snprintf(id, sizeof id, "0x%03X", static_cast<unsigned>(w.id));
  if (s.kind != OutputFaultKind::Silence) target += std::string(" (") + id + ")";
  std::string how;
  if (s.kind == OutputFaultKind::Delay) how += " by " + std::to_string(s.delay_s * 1e3).substr(0, 6) + " ms";
  if (s.kind == OutputFaultKind::BusLoad) how += " at " + std::to_string(s.load * 100.0).substr(0, 5) + " % of the bus";
  if (acts_on_one_frame(s.kind) && s.once) how += ", once";
  if (acts_on_one_frame(s.kind) && s.rate < 1.0) how += ", rate " + std::to_string(s.rate).substr(0, 5);
  std::snprintf(text, sizeof text, "fault %d %s on %s%s (%s)", w.number, config::to_string(s.kind), target.c_str(),
                how.c_str(), w.where.c_str());
  return text;
}

void OutputFaultInjector::event(const Window& w, const char* what) {
  events_.push_back({t_, wall_, describe(w) + " " + what});
}

std::vector<OutputFaultInjector::Event> OutputFaultInjector::take_events() {
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

void OutputFaultInjector::advance(double t, double cycles, double wall, const Emit& emit) {
  t_ = t;
  wall_ = wall;
  for (auto& w : windows_) {
    if (w.phase == Phase::Waiting && (w.at.cycles ? cycles >= w.at.value : t >= w.at.value - 1e-12)) {
      w.phase = Phase::Active;
      w.start_t = t;
      w.start_cycles = cycles;
      ++active_count_;
      event(w, "starts");
    }
    if (w.phase != Phase::Active) continue;
    const auto& d = w.spec.duration;
    if (d.cycles ? cycles >= w.start_cycles + d.value : t >= w.start_t + d.value - 1e-12) {
      w.phase = Phase::Done;
      --active_count_;
      char what[96];
      std::snprintf(what, sizeof what, "ends: %llu of %llu frames hit", static_cast<unsigned long long>(w.hits),
                    static_cast<unsigned long long>(w.seen));
      event(w, w.spec.kind == OutputFaultKind::BusLoad
                   ? ("ends: " + std::to_string(w.hits) + " filler frames sent").c_str()
                   : what);
      continue;
    }
    if (w.spec.kind == OutputFaultKind::BusLoad) {
      // Filler frames by model time, at the rate that takes `load` of the bus.
      const auto due = static_cast<std::uint64_t>(std::floor((t - w.start_t) * w.filler_rate_hz));
      while (w.hits < due) {
        can::CanFrame f;
        f.id = w.id;
        f.fd = kind_ == CanBusKind::Fd;
        f.length = f.fd ? 64 : 8;
        for (std::size_t i = 0; i < f.length; ++i) f.data[i] = static_cast<std::uint8_t>(filler_sequence_ >> (8 * (i % 4)));
        ++filler_sequence_;
        ++w.hits;
        emit(f, "bus_load", true);
      }
    }
  }
  // Delayed frames whose time has come, in the order they were held.
  while (!delayed_.empty() && delayed_.front().due_t <= t + 1e-12) {
    const Held h = delayed_.front();
    delayed_.pop_front();
    emit(h.frame, h.mark, true);
  }
}

bool OutputFaultInjector::draw(Window& w) {
  if (w.spec.once) return w.hits == 0;
  if (w.spec.rate >= 1.0) return true;
  const double u = static_cast<double>(splitmix(w.rng) >> 11) * 0x1.0p-53;
  return u < w.spec.rate;
}

void OutputFaultInjector::process(const can::CanFrame& in, const Emit& emit) {
  if (active_count_ == 0) {
    emit(in, nullptr, true);
    return;
  }
  can::CanFrame f = in;
  const char* mark = nullptr;
  for (auto& w : windows_) {
    if (w.phase != Phase::Active) continue;
    const OutputFaultKind k = w.spec.kind;
    if (k == OutputFaultKind::BusLoad) continue;
    if (k == OutputFaultKind::Silence) {
      ++w.seen;
      ++w.hits;
      return;  // nothing leaves: not even a mark in the log (the window's events say it)
    }
    if (f.id != w.id) continue;
    ++w.seen;
    if (k == OutputFaultKind::FreezeCounter) {
      // Every frame of the window, not a draw: the counter stays where it was when it began.
      if (!w.counter_frozen) {
        w.counter_frozen = true;
        w.frozen_counter = f.data[1] & 0x0F;
      }
      f.data[1] = static_cast<std::uint8_t>((f.data[1] & 0xF0) | w.frozen_counter);
      f.data[0] = can::frame_crc(data_id(f.id), f.data.data(), f.length);
      ++w.hits;
      mark = config::to_string(k);
      continue;
    }
    if (!draw(w)) continue;
    ++w.hits;
    mark = config::to_string(k);
    switch (k) {
      case OutputFaultKind::HeartbeatStop:
      case OutputFaultKind::Drop: emit(f, mark, false); return;
      case OutputFaultKind::BadCrc: f.data[0] = static_cast<std::uint8_t>(f.data[0] ^ 0xA5); break;
      case OutputFaultKind::WrongLength:
        f.length = w.spec.length >= 0 ? static_cast<std::uint8_t>(w.spec.length) : shorter_length(f.length);
        if (f.length > 8 && !f.fd) f.length = 8;
        break;
      case OutputFaultKind::Delay:
        delayed_.push_back({f, t_ + w.spec.delay_s, mark});
        return;
      default: break;
    }
  }
  emit(f, mark, true);
}

}  // namespace valvetrain_hil::runtime
