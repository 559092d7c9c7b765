#pragma once
// CPU time of the calling thread, for compute-time figures that a loaded
// machine must not inflate: wall time counts the time the thread was preempted
// (on 2 cores beside two other jobs, 10 ms slices), CPU time does not.

#include <ctime>

namespace waco::common {

// Milliseconds of CPU time this thread has used (CLOCK_THREAD_CPUTIME_ID).
inline double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

}  // namespace waco::common
