// What a bench controller checks of the simulator's frames, as a stand-in for one (`valvetrain
// bench-stub`, the example integration test, test/python/test_can_vm.py): the heartbeat
// (vt_status) and the cam state (vt_cam_state) must come within their timeouts with a valid
// length, CRC and alive counter; each fault seen latches its alarm for `latch_s`. It reports
// what it saw in bench_status frames (config/valvetrain_hil.dbc) at 10 Hz, and every change of
// its alarms as an event. A user's own controller is what this stands in for: README,
// "Testing your controller against the simulator".
#pragma once

#include "valvetrain_hil/can/can_bus.h"
#include "valvetrain_hil/runtime/can_frames.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace valvetrain_hil::runtime {

struct BenchControllerStubOptions {
  double heartbeat_timeout_s = 0.3;   ///< vt_status at 10 Hz: three missing frames
  double cam_state_timeout_s = 0.02;  ///< vt_cam_state at 1 kHz
  double latch_s = 0.1;               ///< a bad CRC / counter / length stays alarmed this long
  double status_period_s = 0.1;       ///< bench_status
};

class BenchControllerStub {
 public:
  explicit BenchControllerStub(BenchControllerStubOptions o = BenchControllerStubOptions()) : o_(o) {}

  /// A received frame, stamped (receive_time_s, wall clock).
  void on_frame(const can::CanFrame& f);
  /// The alarms at `now_s`; true (with out filled) when a bench_status frame is due.
  bool poll(double now_s, can::CanFrame& out);
  const BenchStatus& status() const { return status_; }

  struct Event {
    double time_s;
    std::string text;  ///< "heartbeat_lost 1"
  };
  /// Alarm changes since the last call.
  std::vector<Event> take_events();

 private:
  struct Stream {
    std::uint8_t data_id;
    double last_valid_s = NAN;
    bool seen_counter = false;
    std::uint8_t counter = 0;
  };
  void check(Stream& s, const can::CanFrame& f, std::size_t length);
  void fault(double& latch, double t) { latch = t; ++status_.faults_seen; }

  BenchControllerStubOptions o_;
  Stream heartbeat_{kStatusDataId}, cam_{kCamStateDataId};
  double bad_crc_at_ = -INFINITY, counter_at_ = -INFINITY, started_s_ = NAN, next_status_s_ = NAN;
  BenchStatus status_;
  std::uint8_t alive_ = 0;
  std::vector<Event> events_;
};

}  // namespace valvetrain_hil::runtime
