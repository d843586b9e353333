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

/// Error frames as SocketCAN encodes them (linux/can/error.h): the class in the identifier's
/// bits, the controller's state in data[1] for a controller error.
namespace error_class {
inline constexpr std::uint32_t kController = 0x004, kBusOff = 0x040, kRestarted = 0x100;
}
namespace controller_status {
inline constexpr std::uint8_t kRxWarning = 0x04, kTxWarning = 0x08, kRxPassive = 0x10, kTxPassive = 0x20, kActive = 0x40;
}
/// The controller's state as the error frames tell it.
enum class BusState : std::uint8_t { Active = 0, Warning = 1, Passive = 2, BusOff = 3 };
inline const char* to_string(BusState s) {
  switch (s) {
    case BusState::Active: return "error-active";
    case BusState::Warning: return "error-warning";
    case BusState::Passive: return "error-passive";
    case BusState::BusOff: return "bus-off";
  }
  return "?";
}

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
