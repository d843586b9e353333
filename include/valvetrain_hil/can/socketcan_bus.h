// The CanBus of a Linux SocketCAN interface (can0, vcan0): PF_CAN / SOCK_RAW / CAN_RAW,
// non-blocking; CAN_RAW_FD_FRAMES when FD is on, and the size of every read checked; kernel
// receive filters for the frames we consume; error frames (CAN_RAW_ERR_FILTER) delivered as
// such; receive stamps from SO_TIMESTAMPNS. A send that finds the interface down or gone
// returns Down and the socket is reopened on a later call (at most every reopen_interval_s), so
// the simulator survives the interface going down and up, or being removed and re-added.
#pragma once

#include "valvetrain_hil/can/can_bus.h"

#include <cstdint>
#include <string>
#include <vector>

namespace valvetrain_hil::can {

struct SocketCanOptions {
  bool fd = true;
  std::vector<std::uint32_t> receive_ids;  ///< kernel filters: these standard IDs only
  double reopen_interval_s = 0.5;
};

class SocketCanBus : public CanBus {
 public:
  /// @throws std::invalid_argument for a name that is not an interface name (1..15 characters)
  /// @throws std::runtime_error naming the interface and why it cannot be opened (no CAN
  ///         support in the kernel, no such interface, no FD support)
  SocketCanBus(std::string interface, SocketCanOptions options = SocketCanOptions());
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  SendResult send(const CanFrame& frame) override;
  bool receive(CanFrame& frame) override;
  std::string name() const override { return interface_; }
  /// Sockets reopened after the interface went away.
  std::uint64_t reopens() const { return reopens_; }

 private:
  void open_socket();  // throws std::runtime_error
  bool try_reopen();
  std::string interface_;
  SocketCanOptions options_;
  int fd_ = -1;
  double last_reopen_try_s_ = 0.0;
  std::uint64_t reopens_ = 0;
};

}  // namespace valvetrain_hil::can
