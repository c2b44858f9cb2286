// A test hook: a Communicator that forwards to another one and makes one rank die abruptly,
// std::_Exit(9) without MPI_Finalize, as a crashed or killed node would, before its (after+1)-th
// collective call. What it tests is the job's answer to a lost rank: the MPI launcher must end
// every rank within seconds and name the one that died, and rank 0 must leave no output file.
//
// deltacast's main wraps its MPI communicator in one only when DELTACAST_FAULT_RANK is set in the
// environment (DELTACAST_FAULT_AFTER, default 0, is the number of collective calls let through).
// Every call of the Communicator interface except rank(), size() and the counters counts as one.
// The dying rank writes one line naming itself to stderr first.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "deltacast/communicator.h"

namespace deltacast {

struct FaultPlan {
  int rank = 0;                   // the rank that dies
  std::uint64_t after_calls = 0;  // collective calls it completes first
};

// From the values of DELTACAST_FAULT_RANK and DELTACAST_FAULT_AFTER (null when unset). No plan
// when rank_text is null; UserError when either is not a non-negative integer.
std::optional<FaultPlan> parse_fault_plan(const char* rank_text, const char* after_text);

// Forwards every call to `inner` (which it owns). The traffic counters of the returned object
// count the same payload as inner's. A plan whose rank is not in [0, inner->size()) never fires.
std::unique_ptr<Communicator> make_fault_injecting_communicator(std::unique_ptr<Communicator> inner,
                                                                FaultPlan plan);

}  // namespace deltacast
