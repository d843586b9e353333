// Optional real-time set-up of the calling thread: SCHED_FIFO priority, CPU affinity, locked
// memory. Each is read back after it is set; what the system refused is reported in words
// (no permission, an rlimit), so the caller can say it once and run on, or refuse.
#pragma once

#include <string>
#include <vector>

namespace valvetrain_hil::runtime {

struct RealtimeSetupRequest {
  int fifo_priority = 0;  ///< 1..99 for SCHED_FIFO; 0 leaves the scheduler alone
  int cpu = -1;           ///< pin to this CPU; -1 leaves the affinity alone
  bool lock_memory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
};

struct RealtimeSetupReport {
  std::vector<std::string> applied;  ///< what holds, as read back
  std::vector<std::string> refused;  ///< what the system refused, with its reason and the fix
  bool preempt_rt = false;           ///< the kernel is PREEMPT_RT
  std::string kernel;                ///< uname -r -v
};

/// Applies what was requested to the calling thread (the RT thread calls it at its start).
RealtimeSetupReport apply_realtime_setup(const RealtimeSetupRequest& request);

}  // namespace valvetrain_hil::runtime
