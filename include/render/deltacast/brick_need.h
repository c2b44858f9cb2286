// The bricks a set of screen tiles needs under image partition (paper Sec. 4.2): the blocks of the
// decomposition whose owned box some ray of a tile's pixels enters.
//
// Bricks are the blocks themselves (one per rank, each rank's home data), so a fetched brick is a
// whole block with its ghost voxels, rendered by the same BlockRenderer as a home block. The set is
// geometric only: the min/max octree is not consulted, so a brick whose every node is transparent
// is still needed (the paper's bound, eq. 5, ignores such pruning too; the home rank's octree
// would have to travel with the request to use it).
#pragma once

#include <span>
#include <vector>

#include "deltacast/block_decomposition.h"
#include "deltacast/camera.h"
#include "deltacast/grid.h"
#include "deltacast/image.h"

namespace deltacast {

// The blocks whose owned world box camera.bounding_rect meets some tile (ascending): conservative,
// the rectangle of a block's projection overlapping a tile without a ray entering the block.
std::vector<int> bricks_by_rect(const Camera& camera, const GridInfo& grid, const BlockGrid& blocks,
                                std::span<const Rect> tiles);

// The blocks that some pixel's ray in the tiles enters ahead of the eye (ascending): for each
// pixel of a tile inside a block's bounding rectangle, the ray against the block's owned world
// box grown by a thousandth of a voxel (so that a ray the renderer's rounding puts inside the box
// is never left out). A subset of bricks_by_rect, and a superset of the blocks in which the
// renderer takes a sample for those pixels.
std::vector<int> bricks_needed(const Camera& camera, const GridInfo& grid, const BlockGrid& blocks,
                               std::span<const Rect> tiles);

}  // namespace deltacast
