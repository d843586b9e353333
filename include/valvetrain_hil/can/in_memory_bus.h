// Two ends of a bus in memory, for unit tests: what one end sends the other receives, in
// order. A test can make sends fail (back-pressure, interface down) and inject error frames.
#pragma once

#include "valvetrain_hil/can/can_bus.h"

#include <deque>
#include <memory>
#include <mutex>

namespace valvetrain_hil::can {

class InMemoryBus {
 public:
  class End : public CanBus {
   public:
    SendResult send(const CanFrame& frame) override;
    bool receive(CanFrame& frame) override;
    std::string name() const override { return name_; }

   private:
    friend class InMemoryBus;
    End(InMemoryBus& bus, int side, std::string name) : bus_(bus), side_(side), name_(std::move(name)) {}
    InMemoryBus& bus_;
    int side_;
    std::string name_;
  };

  InMemoryBus();
  End& a() { return *a_; }
  End& b() { return *b_; }
  /// The next `count` sends from either end fail with `result`.
  void fail_sends(int count, SendResult result);
  /// An error frame arrives at end `side` (0: a, 1: b).
  void inject_error_frame(int side, const CanFrame& frame);

 private:
  std::mutex mutex_;
  std::deque<CanFrame> queue_[2];  // frames waiting at side 0 (a) and side 1 (b)
  int failing_ = 0;
  SendResult failure_ = SendResult::Backpressure;
  std::unique_ptr<End> a_, b_;
};

}  // namespace valvetrain_hil::can
