// A CAN (FD) bus as the simulator sees it: non-blocking send and receive of frames. The
// SocketCAN transport and the in-memory bus of the unit tests implement it.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace valvetrain_hil::can {

struct CanFrame {
  std::uint32_t id = 0;    ///< 11-bit standard identifier
  std::uint8_t length = 0;  ///< data bytes: 0..8, or an FD length up to 64
  bool fd = false;
  bool error_frame = false;        ///< an error frame from the controller (receive only)
  std::array<std::uint8_t, 64> data{};
  double receive_time_s = 0.0;     ///< CLOCK_REALTIME stamp of reception (receive only)
};

enum class SendResult {
  Sent,
  Backpressure,  ///< the transmit queue is full (ENOBUFS / EAGAIN): count it, not fatal
  Down,          ///< the interface is down or gone: the transport retries later
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  virtual SendResult send(const CanFrame& frame) = 0;
  /// The next received frame, if any (never blocks).
  virtual bool receive(CanFrame& frame) = 0;
  virtual std::string name() const = 0;
};

}  // namespace valvetrain_hil::can
