#include "valvetrain_hil/runtime/realtime_setup.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/utsname.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace valvetrain_hil::runtime {

namespace {
std::string limit_text(int resource) {
  rlimit r{};
  if (getrlimit(resource, &r) != 0) return "unknown";
  return r.rlim_cur == RLIM_INFINITY ? "unlimited" : std::to_string(r.rlim_cur);
}
}  // namespace

RealtimeSetupReport apply_realtime_setup(const RealtimeSetupRequest& q) {
  RealtimeSetupReport r;
  utsname u{};
  if (uname(&u) == 0) {
    r.kernel = std::string(u.release) + " " + u.version;
    r.preempt_rt = std::strstr(u.version, "PREEMPT_RT") != nullptr;
  }
  std::ifstream rt_flag("/sys/kernel/realtime");
  int flag = 0;
  if (rt_flag >> flag && flag == 1) r.preempt_rt = true;

  if (q.fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = q.fifo_priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    int policy = 0;
    sched_param got{};
    pthread_getschedparam(pthread_self(), &policy, &got);
    if (err == 0 && policy == SCHED_FIFO && got.sched_priority == q.fifo_priority)
      r.applied.push_back("SCHED_FIFO priority " + std::to_string(got.sched_priority));
    else
      r.refused.push_back("SCHED_FIFO priority " + std::to_string(q.fifo_priority) + ": " + std::strerror(err) +
                          " (RLIMIT_RTPRIO is " + limit_text(RLIMIT_RTPRIO) +
                          "; allow it with an rtprio line in /etc/security/limits.conf)");
  }
  if (q.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(q.cpu, &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    cpu_set_t got;
    CPU_ZERO(&got);
    pthread_getaffinity_np(pthread_self(), sizeof got, &got);
    if (err == 0 && CPU_COUNT(&got) == 1 && CPU_ISSET(q.cpu, &got))
      r.applied.push_back("pinned to CPU " + std::to_string(q.cpu));
    else
      r.refused.push_back("CPU affinity " + std::to_string(q.cpu) + ": " + std::strerror(err));
  }
  if (q.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
      r.applied.push_back("memory locked (mlockall)");
    else
      r.refused.push_back(std::string("mlockall: ") + std::strerror(errno) + " (RLIMIT_MEMLOCK is " +
                          limit_text(RLIMIT_MEMLOCK) + "; raise memlock in /etc/security/limits.conf)");
  }
  return r;
}

}  // namespace valvetrain_hil::runtime
