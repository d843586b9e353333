#include "valvetrain_hil/can/in_memory_bus.h"

namespace valvetrain_hil::can {

InMemoryBus::InMemoryBus()
    : a_(new End(*this, 0, "memory-a")), b_(new End(*this, 1, "memory-b")) {}

SendResult InMemoryBus::End::send(const CanFrame& frame) {
  std::lock_guard<std::mutex> lock(bus_.mutex_);
  if (bus_.failing_ > 0) {
    --bus_.failing_;
    return bus_.failure_;
  }
  bus_.queue_[1 - side_].push_back(frame);
  return SendResult::Sent;
}

bool InMemoryBus::End::receive(CanFrame& frame) {
  std::lock_guard<std::mutex> lock(bus_.mutex_);
  auto& q = bus_.queue_[side_];
  if (q.empty()) return false;
  frame = q.front();
  q.pop_front();
  return true;
}

void InMemoryBus::fail_sends(int count, SendResult result) {
  std::lock_guard<std::mutex> lock(mutex_);
  failing_ = count;
  failure_ = result;
}

void InMemoryBus::inject_error_frame(int side, const CanFrame& frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  CanFrame f = frame;
  f.error_frame = true;
  queue_[side].push_back(f);
}

}  // namespace valvetrain_hil::can
