// The overload policy of the paced loop: a tick whose compute runs past its deadline is a
// miss; model time is never skipped, so what a late tick did not integrate is backlog for the
// following ticks. Past max_backlog_s of backlog or max_consecutive_misses misses in a row the
// run is degraded, with the reason; it clears when the backlog is gone and a tick is on time.
#pragma once

#include <cstdint>

namespace valvetrain_hil::runtime {

struct OverloadPolicy {
  double max_backlog_s = 0.010;     ///< model time behind the wall clock
  int max_consecutive_misses = 10;  ///< ticks in a row past their deadline
};

enum class DegradedReason : std::uint8_t { None = 0, Backlog = 1, ConsecutiveMisses = 2, SolverError = 3 };
const char* to_string(DegradedReason r);

class OverloadMonitor {
 public:
  explicit OverloadMonitor(OverloadPolicy p = OverloadPolicy()) : policy_(p) {}
  /// After each tick: was it past its deadline, and the model time still to integrate.
  void tick(bool missed, double backlog_s) {
    if (missed) {
      ++misses_;
      ++consecutive_;
    } else {
      consecutive_ = 0;
    }
    backlog_s_ = backlog_s;
    if (backlog_s > policy_.max_backlog_s)
      reason_ = DegradedReason::Backlog;
    else if (consecutive_ >= policy_.max_consecutive_misses)
      reason_ = DegradedReason::ConsecutiveMisses;
    else if (reason_ != DegradedReason::SolverError && !missed && backlog_s <= 0.0)
      reason_ = DegradedReason::None;  // caught up
  }
  void solver_error() { reason_ = DegradedReason::SolverError; }
  void clear_solver_error() {
    if (reason_ == DegradedReason::SolverError) reason_ = DegradedReason::None;
  }
  bool degraded() const { return reason_ != DegradedReason::None; }
  DegradedReason reason() const { return reason_; }
  std::uint64_t misses() const { return misses_; }
  int consecutive_misses() const { return consecutive_; }
  double backlog_s() const { return backlog_s_; }

 private:
  OverloadPolicy policy_;
  DegradedReason reason_ = DegradedReason::None;
  std::uint64_t misses_ = 0;
  int consecutive_ = 0;
  double backlog_s_ = 0.0;
};

}  // namespace valvetrain_hil::runtime
