// Splitting the volume into bx*by*bz blocks, one per rank, enumerated in x,y,z order.
//
// Pure functions of integers: no MPI, no I/O. Block b has index (i, j, k) with
// b = (i * by + j) * bz + k, i.e. the z index varies fastest, as in the paper's Sec. 5 example
// (blocks <0,0,0>, <0,0,1>, ..., <1,1,1> go to nodes 0, 1, ..., 7).
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "deltacast/grid.h"

namespace deltacast {

// The most nearly cubic factorization bx*by*bz == n (smallest max/min ratio of the factors,
// ties broken by the smallest sum of squares), ordered bx >= by >= bz. For a prime n: (n, 1, 1).
glm::ivec3 near_cubic_factorization(int n);

// The block counts a run uses when the user gives no --blocks: of all bx*by*bz == n that put at
// most dims[a] blocks along each axis, the one whose blocks are most nearly cubic in voxels (the
// smallest ratio of the longest to the shortest block extent, dims[a] / counts[a]), ties broken by
// the smallest sum of squared counts and then the larger count first along x, y, z. For a cube this
// is near_cubic_factorization(n). When no factorization fits, near_cubic_factorization(n).
glm::ivec3 default_block_counts(const glm::ivec3& dims, int n);

// Voxel range [lo, hi) of block index i along an axis of `dim` voxels cut into `count` blocks:
// the first (dim % count) blocks get one voxel more.
int block_begin(int dim, int count, int i);

struct BlockGrid {
  glm::ivec3 counts{1};  // blocks along x, y, z
  glm::ivec3 dims{1};    // voxels along x, y, z

  int block_count() const { return counts.x * counts.y * counts.z; }
  int block_number(const glm::ivec3& index) const {
    return (index.x * counts.y + index.y) * counts.z + index.z;
  }
  glm::ivec3 block_index(int number) const;
  // Owned voxels of a block: half-open, disjoint, covering the volume.
  Box3i owned(int number) const;
  // Owned voxels grown by `ghost` on every side, clamped to the volume.
  Box3i stored(int number, int ghost) const;
  // The block index whose owned voxel range along each axis contains voxel v (clamped to the grid).
  glm::ivec3 block_of_voxel(const glm::ivec3& v) const;
};

// Throws UserError when the counts are not positive or a block would own no voxel
// (more blocks along an axis than voxels).
BlockGrid make_block_grid(const glm::ivec3& dims, const glm::ivec3& counts);

}  // namespace deltacast
