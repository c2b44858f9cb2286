// Min/max octree over the trilinear cells of one VoxelBlock, for exact empty-space skipping.
//
// Cell c (a global index triple) is the footprint of every sample that VoxelBlock::sample_index
// interpolates from voxels c .. c + 1: the cell of a continuous index position u is
// min(floor(clamp(u, 0, dims - 1)), max(dims - 2, 0)) per axis. A level-0 node (a brick) holds
// kBrickCells^3 cells starting at the block box's lo corner; node n of level L holds bricks
// [n * 2^L, (n + 1) * 2^L) per axis, and the top level is one node. Each node stores the min and
// max over every voxel its cells read (ghost voxels included), so a value interpolated anywhere
// in the node lies in [min, max]: a node whose range cannot contribute can be skipped exactly.
//
// The octree depends on the voxels only; build it once per block and reuse it for every frame,
// mode, isovalue and transfer function. It keeps no reference to the VoxelBlock.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "deltacast/grid.h"
#include "deltacast/value_range.h"
#include "deltacast/voxel_block.h"

namespace deltacast {

class MinMaxOctree {
 public:
  static constexpr int kBrickShift = 2;
  static constexpr int kBrickCells = 1 << kBrickShift;

  MinMaxOctree() = default;
  explicit MinMaxOctree(const VoxelBlock& voxels);

  // The voxel box of the block it was built from.
  const Box3i& box() const { return box_; }
  int levels() const { return static_cast<int>(counts_.size()); }
  glm::ivec3 node_counts(int level) const { return counts_[static_cast<std::size_t>(level)]; }
  // Node index in level-major, x-fastest order, for per-node tables indexed like the octree.
  std::size_t node_offset(int level, const glm::ivec3& node) const {
    const glm::ivec3 n = counts_[static_cast<std::size_t>(level)];
    return offsets_[static_cast<std::size_t>(level)] +
           static_cast<std::size_t>(node.x + n.x * (node.y + n.y * node.z));
  }
  std::size_t node_total() const { return ranges_.size(); }
  ValueRange range(int level, const glm::ivec3& node) const {
    return ranges_[node_offset(level, node)];
  }
  const std::vector<ValueRange>& ranges() const { return ranges_; }

  // The world box in which a sample position reads only cells of this node (positions clamped at
  // the volume's faces count as inside the edge nodes). For conservative screen footprints.
  Box3f node_world_box(const GridInfo& grid, int level, const glm::ivec3& node) const;

 private:
  Box3i box_;
  std::vector<glm::ivec3> counts_;
  std::vector<std::size_t> offsets_;
  std::vector<ValueRange> ranges_;
};

}  // namespace deltacast
