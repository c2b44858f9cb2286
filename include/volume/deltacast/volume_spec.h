// The analytic volume named on the command line: "gaussian", "gaussian:SIZE" or "gaussian:XxYxZ".
//
// Pure string parsing, no I/O. The volume fills the unit cube (see unit_cube_grid) with dims
// voxels.
#pragma once

#include <cstdint>
#include <string>

#include <glm/glm.hpp>

namespace deltacast {

inline constexpr int kDefaultGaussianSize = 128;
inline constexpr int kMaxVolumeSize = 65536;  // voxels along one axis

// Voxel spacings (NRRD spacings and space directions, --spacing) and space-origin coordinates
// accepted from input: within these bounds every world length, squared length and extent the
// camera and the renderer compute from them stays a normal, finite float.
inline constexpr double kMinSpacing = 1e-12;
inline constexpr double kMaxSpacing = 1e12;
inline constexpr double kMaxOriginMagnitude = 1e12;
// Bytes a file may ask to be skipped before its samples (NRRD byte skip, --header-skip): 1 PiB,
// so that skip + data size never overflows.
inline constexpr std::int64_t kMaxSkipBytes = std::int64_t{1} << 50;
inline bool is_voxel_spacing(double v) {
  return v >= kMinSpacing && v <= kMaxSpacing;  // false for NaN
}

struct GaussianSpec {
  glm::ivec3 dims{kDefaultGaussianSize};
};

// True when `text` names the analytic volume ("gaussian" or "gaussian:..."), so a caller can tell
// it from a file name before parsing it.
bool names_gaussian_volume(const std::string& text);

// "gaussian" -> 128^3, "gaussian:SIZE" -> SIZE^3, "gaussian:XxYxZ" -> X*Y*Z; each size an integer
// in 1..kMaxVolumeSize. Throws UserError, one line naming the text and the accepted forms.
GaussianSpec parse_gaussian_spec(const std::string& text);

}  // namespace deltacast
