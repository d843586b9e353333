#include "valvetrain_hil/runtime/bench_controller_stub.h"

#include "valvetrain_hil/can/crc8_j1850.h"

#include "valvetrain_hil.h"

namespace valvetrain_hil::runtime {

void BenchControllerStub::check(Stream& s, const can::CanFrame& f, std::size_t length) {
  ++status_.frames_checked;
  const double t = f.receive_time_s;
  if (f.length != length || f.data[0] != can::frame_crc(s.data_id, f.data.data(), f.length)) {
    fault(bad_crc_at_, t);  // a frame that cannot be trusted: its CRC (or length) is wrong
    return;
  }
  const std::uint8_t c = f.data[1] & 0x0F;
  if (s.seen_counter && c != ((s.counter + 1) & 0x0F)) fault(counter_at_, t);
  s.seen_counter = true;
  s.counter = c;
  s.last_valid_s = t;
}

void BenchControllerStub::on_frame(const can::CanFrame& f) {
  if (f.error_frame) return;
  if (std::isnan(started_s_)) started_s_ = f.receive_time_s;
  if (f.id == VALVETRAIN_HIL_VT_STATUS_FRAME_ID) check(heartbeat_, f, VALVETRAIN_HIL_VT_STATUS_LENGTH);
  if (f.id == VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID) check(cam_, f, VALVETRAIN_HIL_VT_CAM_STATE_LENGTH);
}

bool BenchControllerStub::poll(double now, can::CanFrame& out) {
  if (std::isnan(started_s_)) started_s_ = now;
  const auto late = [&](const Stream& s, double timeout) {
    const double since = std::isnan(s.last_valid_s) ? started_s_ : s.last_valid_s;
    return now - since > timeout;
  };
  BenchStatus next = status_;
  next.heartbeat_lost = late(heartbeat_, o_.heartbeat_timeout_s);
  next.cam_state_late = late(cam_, o_.cam_state_timeout_s);
  next.bad_crc = now - bad_crc_at_ <= o_.latch_s;
  next.counter = now - counter_at_ <= o_.latch_s;
  const std::pair<bool, bool> pairs[] = {{status_.heartbeat_lost, next.heartbeat_lost},
                                          {status_.cam_state_late, next.cam_state_late},
                                          {status_.bad_crc, next.bad_crc},
                                          {status_.counter, next.counter}};
  const char* names[] = {"heartbeat_lost", "cam_state_late", "bad_crc", "counter"};
  for (int k = 0; k < 4; ++k)
    if (pairs[k].first != pairs[k].second) events_.push_back({now, std::string(names[k]) + (pairs[k].second ? " 1" : " 0")});
  status_ = next;
  if (std::isnan(next_status_s_)) next_status_s_ = now;
  if (now < next_status_s_) return false;
  next_status_s_ += o_.status_period_s;
  if (next_status_s_ < now) next_status_s_ = now + o_.status_period_s;  // after a stall: no burst
  valvetrain_hil_bench_status_t m{};
  m.alive_counter = alive_;
  alive_ = static_cast<std::uint8_t>((alive_ + 1) & 0x0F);
  m.alarm_heartbeat_lost = status_.heartbeat_lost;
  m.alarm_bad_crc = status_.bad_crc;
  m.alarm_counter = status_.counter;
  m.alarm_cam_state_late = status_.cam_state_late;
  m.frames_checked = status_.frames_checked;
  m.faults_seen = status_.faults_seen;
  out = can::CanFrame();
  out.id = VALVETRAIN_HIL_BENCH_STATUS_FRAME_ID;
  out.length = VALVETRAIN_HIL_BENCH_STATUS_LENGTH;
  out.fd = true;
  valvetrain_hil_bench_status_pack(out.data.data(), &m, out.length);
  out.data[0] = can::frame_crc(kBenchStatusDataId, out.data.data(), out.length);
  return true;
}

std::vector<BenchControllerStub::Event> BenchControllerStub::take_events() {
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

}  // namespace valvetrain_hil::runtime
