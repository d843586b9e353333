#include "valvetrain_hil/can/socketcan_bus.h"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace valvetrain_hil::can {

namespace {
// The can layer sees no runtime headers (DESIGN.md): its own two clock reads.
double now_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double realtime_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

SocketCanBus::SocketCanBus(std::string interface, SocketCanOptions options)
    : interface_(std::move(interface)), options_(std::move(options)) {
  if (interface_.empty() || interface_.size() >= IFNAMSIZ)
    throw std::invalid_argument("CAN interface '" + interface_ + "': a name of 1 to " + std::to_string(IFNAMSIZ - 1) +
                                " characters is expected (e.g. can0, vcan0)");
  open_socket();
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) close(fd_);
}

void SocketCanBus::open_socket() {
  const int s = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) {
    const int e = errno;
    throw std::runtime_error("CAN interface " + interface_ + ": cannot open a CAN_RAW socket: " + std::strerror(e) +
                             (e == EAFNOSUPPORT ? " (this kernel has no CAN support: load the can and can-raw modules)" : ""));
  }
  const auto fail = [&](const std::string& what) {
    const int e = errno;
    close(s);
    throw std::runtime_error("CAN interface " + interface_ + ": " + what + ": " + std::strerror(e));
  };
  if (options_.fd) {
    const int on = 1;
    if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0) fail("no CAN FD support (CAN_RAW_FD_FRAMES)");
  }
  std::vector<can_filter> filters;
  for (std::uint32_t id : options_.receive_ids) filters.push_back({id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
  if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, filters.empty() ? nullptr : filters.data(),
                 static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0)
    fail("cannot set the receive filters");
  const can_err_mask_t errors = CAN_ERR_MASK;
  if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) != 0) fail("cannot receive error frames");
  const int on = 1;
  if (setsockopt(s, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0) fail("cannot stamp received frames");
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface_.c_str(), IFNAMSIZ - 1);
  if (ioctl(s, SIOCGIFINDEX, &ifr) != 0) fail("no such interface");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) fail("cannot bind");
  fd_ = s;
}

bool SocketCanBus::try_reopen() {
  const double t = now_s();
  if (t - last_reopen_try_s_ < options_.reopen_interval_s) return false;
  last_reopen_try_s_ = t;
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
  try {
    open_socket();
  } catch (const std::runtime_error&) {
    return false;
  }
  ++reopens_;
  return true;
}

SendResult SocketCanBus::send(const CanFrame& f) {
  if (fd_ < 0 && !try_reopen()) return SendResult::Down;
  canfd_frame frame{};
  frame.can_id = f.id & CAN_SFF_MASK;
  frame.len = f.length;
  std::memcpy(frame.data, f.data.data(), f.length);
  const bool fd = f.fd && options_.fd;
  if (fd) frame.flags = CANFD_BRS;
  const std::size_t size = fd ? CANFD_MTU : CAN_MTU;
  if (!fd && f.length > CAN_MAX_DLEN) return SendResult::Down;  // an FD frame on a classic socket
  const ssize_t n = write(fd_, &frame, size);
  if (n == static_cast<ssize_t>(size)) return SendResult::Sent;
  if (n < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EWOULDBLOCK)) return SendResult::Backpressure;
  // ENETDOWN, ENODEV, ENXIO: the interface went down or away: reopen later.
  close(fd_);
  fd_ = -1;
  return SendResult::Down;
}

bool SocketCanBus::receive(CanFrame& f) {
  if (fd_ < 0 && !try_reopen()) return false;
  canfd_frame frame{};
  iovec iov{&frame, sizeof frame};
  char control[CMSG_SPACE(sizeof(timespec))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      close(fd_);
      fd_ = -1;
    }
    return false;
  }
  if (n != static_cast<ssize_t>(CAN_MTU) && n != static_cast<ssize_t>(CANFD_MTU)) return false;  // not a frame
  f = CanFrame();
  f.fd = n == static_cast<ssize_t>(CANFD_MTU);
  f.error_frame = (frame.can_id & CAN_ERR_FLAG) != 0;
  f.id = frame.can_id & (f.error_frame ? CAN_ERR_MASK : CAN_SFF_MASK);
  f.length = frame.len <= (f.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN) ? frame.len : 0;
  std::memcpy(f.data.data(), frame.data, f.length);
  f.receive_time_s = realtime_s();
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      f.receive_time_s = static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    }
  return true;
}

}  // namespace valvetrain_hil::can
