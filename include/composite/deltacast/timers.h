// Thread CPU time and wall time of a phase, read together (the clocks: clocks.h).
//
// The wall part of a PhaseClock reads a clock it is given, the Communicator's now(), which is
// simulated under SMPI; wall_seconds() is the real steady clock.
#pragma once

#include "deltacast/clocks.h"
#include "deltacast/communicator.h"

namespace deltacast {

struct PhaseTime {
  double cpu_s = 0.0;
  double wall_s = 0.0;
};

// `clock` must outlive the PhaseClock.
class PhaseClock {
 public:
  explicit PhaseClock(const Communicator& clock)
      : clock_(clock), cpu0_(thread_cpu_seconds()), wall0_(clock.now()) {}
  PhaseTime elapsed() const { return {thread_cpu_seconds() - cpu0_, clock_.now() - wall0_}; }

 private:
  const Communicator& clock_;
  double cpu0_, wall0_;
};

}  // namespace deltacast
