#include "deltacast/min_max_octree.h"

#include <algorithm>
#include <limits>

namespace deltacast {

namespace {

// Cells of the block along each axis: a cell needs its upper voxel inside the box, except along an
// axis one voxel thick, where sampling reads the single voxel twice.
glm::ivec3 cell_counts(const Box3i& box) {
  return glm::max(box.size() - 1, glm::ivec3(1));
}

glm::ivec3 ceil_div(const glm::ivec3& a, int b) {
  return (a + (b - 1)) / b;
}

}  // namespace

MinMaxOctree::MinMaxOctree(const VoxelBlock& voxels) : box_(voxels.box()) {
  if (box_.empty()) return;
  const glm::ivec3 cells = cell_counts(box_);
  glm::ivec3 n = ceil_div(cells, kBrickCells);
  std::size_t total = 0;
  for (;;) {
    counts_.push_back(n);
    offsets_.push_back(total);
    total += static_cast<std::size_t>(n.x) * static_cast<std::size_t>(n.y) *
             static_cast<std::size_t>(n.z);
    if (n == glm::ivec3(1)) break;
    n = ceil_div(n, 2);
  }
  ranges_.assign(total, ValueRange{std::numeric_limits<float>::infinity(),
                                   -std::numeric_limits<float>::infinity()});

  // Level 0: each brick reads the voxels of its cells, one more than its cells per axis, so
  // neighbouring bricks share a plane of voxels.
  const glm::ivec3 size = box_.size();
  const std::vector<float>& v = voxels.values();
  const glm::ivec3 n0 = counts_[0];
  for (int bz = 0; bz < n0.z; ++bz) {
    const int z0 = bz * kBrickCells, z1 = std::min(z0 + kBrickCells, size.z - 1);
    for (int by = 0; by < n0.y; ++by) {
      const int y0 = by * kBrickCells, y1 = std::min(y0 + kBrickCells, size.y - 1);
      for (int bx = 0; bx < n0.x; ++bx) {
        const int x0 = bx * kBrickCells, x1 = std::min(x0 + kBrickCells, size.x - 1);
        float mn = std::numeric_limits<float>::infinity();
        float mx = -mn;
        bool nan = false;
        for (int z = z0; z <= z1; ++z) {
          for (int y = y0; y <= y1; ++y) {
            const std::size_t row =
                (static_cast<std::size_t>(z) * static_cast<std::size_t>(size.y) +
                 static_cast<std::size_t>(y)) *
                static_cast<std::size_t>(size.x);
            for (int x = x0; x <= x1; ++x) {
              const float s = v[row + static_cast<std::size_t>(x)];
              nan |= s != s;
              mn = std::min(mn, s);
              mx = std::max(mx, s);
            }
          }
        }
        // A NaN voxel makes the brick unskippable: no range test can pass for it.
        if (nan) {
          mn = -std::numeric_limits<float>::infinity();
          mx = std::numeric_limits<float>::infinity();
        }
        ranges_[node_offset(0, {bx, by, bz})] = {mn, mx};
      }
    }
  }
  for (int level = 1; level < levels(); ++level) {
    const glm::ivec3 nc = counts_[static_cast<std::size_t>(level - 1)];
    for (int z = 0; z < nc.z; ++z) {
      for (int y = 0; y < nc.y; ++y) {
        for (int x = 0; x < nc.x; ++x) {
          const ValueRange c = ranges_[node_offset(level - 1, {x, y, z})];
          ValueRange& p = ranges_[node_offset(level, glm::ivec3(x, y, z) / 2)];
          p.min = std::min(p.min, c.min);
          p.max = std::max(p.max, c.max);
        }
      }
    }
  }
}

Box3f MinMaxOctree::node_world_box(const GridInfo& grid, int level, const glm::ivec3& node) const {
  const int cells_per_node = kBrickCells << level;
  const glm::ivec3 last_cell = box_.lo + cell_counts(box_);  // one past the block's last cell
  glm::vec3 u_lo, u_hi;
  for (int a = 0; a < 3; ++a) {
    const int c_lo = box_.lo[a] + node[a] * cells_per_node;
    const int c_hi = std::min(c_lo + cells_per_node, last_cell[a]);
    // Positions clamped at the volume's faces read the edge cells.
    u_lo[a] = c_lo <= 0 ? -0.5f : static_cast<float>(c_lo);
    u_hi[a] = c_hi >= grid.dims[a] - 1 ? static_cast<float>(grid.dims[a]) - 0.5f
                                       : static_cast<float>(c_hi);
  }
  return {grid.origin + (u_lo + 0.5f) * grid.spacing, grid.origin + (u_hi + 0.5f) * grid.spacing};
}

}  // namespace deltacast
