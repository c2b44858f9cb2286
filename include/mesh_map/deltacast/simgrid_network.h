// Builds a SimgridNetwork (simgrid_platform.h) in SimGrid: only in the SMPI build, where it is
// the platform plugin smpirun loads (simgrid_platform_plugin.cpp) and what the platform check
// (tests/smpi) loads.
#pragma once

#include <string>

#include "deltacast/simgrid_platform.h"

namespace deltacast {

// Creates the torus zone "delta" in the running SimGrid engine, before its platform is sealed:
// per node, a zone holding host "node-ID" (at 1 Gflop/s; the injected compute is in seconds, so
// the speed does not matter) and the router "node-ID-router", joined by the split-duplex link
// "node-ID-channel"; the routers are the torus's leaves.
void build_simgrid_network(const SimgridNetwork& network);

// The environment variable naming the network file of a run (scripts/delta.sh sets it).
inline constexpr const char* kSimgridNetworkVariable = "DELTACAST_SIMGRID_NETWORK";

}  // namespace deltacast
