// The two clocks every layer reads: this thread's CPU time and the real steady clock.
//
// On a laptop running 216 ranks by time-slicing, wall time says little about a 216-node machine;
// thread CPU time is what one node would have spent (DESIGN.md "Time on a virtual multicomputer").
#pragma once

#include <time.h>

#include <chrono>

namespace deltacast {

inline double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

inline double wall_seconds() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

}  // namespace deltacast
