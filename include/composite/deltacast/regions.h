// Screen regions and their assignment to compositing ranks (paper Sec. 4.3.2).
//
// Pure functions of integers: no MPI. The screen of width_px x height_px pixels (screen
// coordinates as in image.h: x right, y down) is cut into region_px x region_px squares; the last
// column and row are partial when region_px does not divide the screen. Regions are numbered
// row-major: region = row * columns() + column.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "deltacast/enum_names.h"
#include "deltacast/image.h"

namespace deltacast {

struct RegionGrid {
  int width_px = 0, height_px = 0, region_px = 1;

  int columns() const { return (width_px + region_px - 1) / region_px; }
  int rows() const { return (height_px + region_px - 1) / region_px; }
  int count() const { return columns() * rows(); }
  // The pixels of a region, clipped to the screen; region must be in [0, count()).
  Rect rect(int region) const;
  // The screen as a rectangle, {0, 0, width_px, height_px}.
  Rect screen() const { return Rect{0, 0, width_px, height_px}; }
};

// Throws UserError (one line naming the bad value) unless all three sizes are positive.
RegionGrid make_region_grid(int width_px, int height_px, int region_px);

// The region side `--region auto` takes: the largest side up to kAutoRegionMaxPx that still cuts
// the screen into at least kAutoRegionsPerRank regions per rank, floor(sqrt(w h / (4 n))), at
// least 1 px. The paper's eq. 8 and its load balance assume every node owns many small regions
// (Sec. 4.3.2); a fixed 16 px leaves most ranks without one at 128^2 and 216 ranks (64 regions).
// 16 px is the cap because it was the best or near the best measured at 2-8 ranks.
inline constexpr int kAutoRegionsPerRank = 4;
inline constexpr int kAutoRegionMaxPx = 16;
int auto_region_px(int width_px, int height_px, int ranks);

enum class Assignment {
  // Round robin: region i goes to rank i mod ranks. When columns() is a multiple of ranks every
  // column would belong to one rank (vertical stripes, so a tall narrow local image would talk to
  // few owners); then row r is rotated by r, which keeps each row exactly balanced.
  Interleaved,
  // The paper's random interleaved assignment: a balanced deal (rank k gets the regions k, k+ranks,
  // ... of the round robin, so floor or ceil of count/ranks) shuffled by a seeded splitmix64
  // Fisher-Yates, identical on every platform and standard library.
  Random,
  // Consecutive runs of regions in row-major order: rank k gets [k*count/ranks, (k+1)*count/ranks).
  Contiguous,
};

inline constexpr EnumTable<Assignment, 3> kAssignments{"region assignment",
                                                       {{{Assignment::Interleaved, "interleaved"},
                                                         {Assignment::Random, "random"},
                                                         {Assignment::Contiguous, "contiguous"}}}};

// Owner rank of every region (size grid.count()). ranks >= 1; `seed` only matters for Random.
// Every rank gets floor(count/ranks) or ceil(count/ranks) regions for each assignment.
std::vector<int> assign_regions(const RegionGrid& grid, int ranks, Assignment assignment,
                                std::uint64_t seed);

// The regions whose rect meets `rect` (any rect, clipped to the screen), ascending.
std::vector<int> regions_overlapping(const RegionGrid& grid, const Rect& rect);

// The regions `rank` owns, ascending.
std::vector<int> regions_of(const std::vector<int>& owner, int rank);

// "interleaved" | "random" | "contiguous"; anything else throws UserError naming the value.
Assignment parse_assignment(std::string_view text);
std::string_view to_string(Assignment assignment);

}  // namespace deltacast
