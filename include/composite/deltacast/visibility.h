// Front-to-back order of the blocks of a bx*by*bz block grid (DESIGN.md invariant 4).
//
// No MPI. Only eye_slab() sees world coordinates, to find the eye's block; the order itself is a
// pure function of integers. Blocks are numbered in x,y,z order, b = (i * by + j) * bz + k, as in
// block_decomposition.h.
//
// Why Manhattan distance works: along a ray leaving the eye, each coordinate is monotonic, so the
// block index along each axis only moves away from the eye's (clamped) block index. Every block
// change therefore increases |i - ex| + |j - ey| + |k - ez| by at least one, and sorting by that
// distance visits the blocks of every ray front to back. The same holds for an orthographic camera
// when the caller places the eye far behind the image plane along the view direction.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "deltacast/block_decomposition.h"
#include "deltacast/grid.h"

namespace deltacast {

// The block slab index of a world position along each axis (-1 before the first slab, counts
// after the last): the ray caster's arithmetic (voxel centres at integers, block faces at
// begin - 0.5), so that an eye on a block face falls in the block that owns its rays' first
// samples.
glm::ivec3 eye_slab(const BlockGrid& blocks, const GridInfo& grid, const glm::vec3& world);

// `eye_slab` is, per axis, the index of the block slab containing the eye: -1 when the eye is
// before the first slab, counts when it is past the last one (any value outside is clamped the same
// way). Returns the block index nearest to the eye, each axis clamped to [0, counts - 1].
glm::ivec3 clamp_eye_block(const glm::ivec3& eye_slab, const glm::ivec3& counts);

// Block numbers sorted by the Manhattan distance of their block index from `eye_block` (already
// clamped), ties by block number, so the order is deterministic. counts > 0 on every axis.
std::vector<int> visibility_order(const glm::ivec3& counts, const glm::ivec3& eye_block);

// The inverse permutation: position of each block in `order` (0 = front). This is what
// composite() takes.
std::vector<int> visibility_rank(const std::vector<int>& order);

}  // namespace deltacast
