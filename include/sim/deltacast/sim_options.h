// Command line of deltacast-sim, the serial redistribution simulations of the paper's Figs. 7-12.
//
//   deltacast-sim object --subsets slab|shaft|block --n N --rotation 1d|2d|3d|x|y|z
//                        --angles A:B:S --data D --screen P --view face|whole
//   deltacast-sim image  --subsets slab|shaft|block --n N --rotation 1d|2d|3d|x|y|z
//                        --angles A:B:S --data D
//
// Each run prints one CSV table (header line, then one row per angle) on the given stream.
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "deltacast/sim_object_partition.h"
#include "deltacast/sim_rotation.h"
#include "deltacast/sim_subsets.h"

namespace deltacast {

enum class SimExperiment { kObjectPartition, kImagePartition };

struct SimOptions {
  SimExperiment experiment = SimExperiment::kObjectPartition;
  SubsetShape shape = SubsetShape::kBlock;
  int n = 8;
  RotationKind rotation = RotationKind::k1d;
  std::vector<double> angles_deg{0.0};
  int data_voxels = 64;
  int screen_px = 128;
  SimView view = SimView::kFace;  // object partition only
};

struct SimParseResult {
  SimOptions options;
  bool exit_now = false;  // help was asked for: print `message` and exit 0
  std::string message;
};

// Throws UserError (one line naming the bad value and what is accepted) for any bad option,
// including a decomposition the data cannot hold (more subsets than voxels along an axis).
SimParseResult parse_sim_options(int argc, const char* const* argv);

// "A:B:S" (A, A+S, ... up to B inclusive), or a comma-separated list of angles; in degrees.
// Throws UserError for text that is neither, a non-positive step, B < A or more than 100000 angles.
std::vector<double> parse_angle_list(std::string_view text);

// Runs the experiment and writes its CSV table to `out`.
void run_sim(const SimOptions& options, std::ostream& out);

}  // namespace deltacast
