// Image partition with dynamic data distribution (paper Sec. 4.2.1, Figs. 7-9).
//
// The image lattice is the screen-aligned cube [0, data_voxels]^3 (voxel units) cut into a grid of
// subsets (BlockGrid owned boxes); before the view change the data points (voxel centres,
// i + 0.5) coincide with it. The data is turned by `rotation` about the volume centre and a point
// whose subset after the rotation differs from its subset before must migrate to another node.
// Points rotated out of the lattice stay with the outermost subset along that axis (the outer
// subsets reach to infinity), so only crossings of inner boundaries count. A move is to an
// adjacent subset when each subset index changes by at most one (the paper's adjacent nodes on a
// matching mesh). Serial and deterministic: counts, no clock.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

namespace deltacast {

struct ImagePartitionSpec {
  int data_voxels = 64;
  glm::ivec3 counts{1};      // subsets along x, y, z (sim_subsets.h)
  glm::dmat3 rotation{1.0};  // data rotation about the volume centre (sim_rotation.h)
};

struct ImagePartitionCount {
  int n = 0;                         // number of subsets
  std::int64_t points = 0;           // data points, data_voxels^3
  std::int64_t moved = 0;            // points whose subset changed
  std::int64_t beyond_adjacent = 0;  // of those, points leaving the adjacent subsets
  std::int64_t max_node_moved = 0;   // the most points leaving one subset
  double per_node() const { return static_cast<double>(moved) / n; }
};

// Throws UserError for a non-positive size or a grid with more subsets than voxels along an axis.
ImagePartitionCount count_image_partition(const ImagePartitionSpec& spec);

}  // namespace deltacast
