// Scalar voxels of one box of the lattice (a block and its ghost voxels), and how to sample them.
//
// Values are float32, x fastest, then y, then z. Sampling is trilinear between voxel centres with
// clamp-to-edge at the faces of the whole volume. Positions are given either in world space or in
// continuous index space u, where voxel i's centre is at u = i (u = (world - origin) / spacing -
// 0.5). A VoxelBlock only holds its box: a caller must keep sample positions within reach of it
// (ghosts), which DELTACAST_CHECK guards in debug builds only because it sits in the innermost
// loop.
#pragma once

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "deltacast/check.h"
#include "deltacast/grid.h"

namespace deltacast {

class VoxelBlock {
 public:
  VoxelBlock() = default;
  VoxelBlock(const GridInfo& grid, const Box3i& box, std::vector<float> values)
      : grid_(grid), box_(box), values_(std::move(values)) {
    DELTACAST_CHECK_EQ(static_cast<std::int64_t>(values_.size()), box_.count());
    const glm::ivec3 s = box_.size();
    stride_y_ = static_cast<std::ptrdiff_t>(s.x);
    stride_z_ = static_cast<std::ptrdiff_t>(s.x) * s.y;
    inv_spacing_ = 1.0f / grid_.spacing;
  }

  const GridInfo& grid() const { return grid_; }
  const Box3i& box() const { return box_; }
  const std::vector<float>& values() const { return values_; }

  // Voxel at a global index inside box().
  float voxel(const glm::ivec3& i) const {
    assert(box_.contains(i));
    return values_[index(i)];
  }

  glm::vec3 index_of_world(const glm::vec3& world) const {
    return (world - grid_.origin) * inv_spacing_ - 0.5f;
  }

  // Trilinear interpolation at continuous index position u, clamped to the volume's edge voxels.
  float sample_index(const glm::vec3& u) const {
    const glm::vec3 hi = glm::vec3(grid_.dims - 1);
    const glm::vec3 c = glm::clamp(u, glm::vec3(0.0f), hi);
    const glm::vec3 f0 = glm::floor(c);
    glm::ivec3 i0(f0);
    // On the upper face the cell would start at dims-1; step back so i0+1 stays in range.
    i0 = glm::min(i0, glm::max(grid_.dims - 2, glm::ivec3(0)));
    const glm::vec3 f = c - glm::vec3(i0);
    const glm::ivec3 step = glm::min(grid_.dims - 1, glm::ivec3(1));
    assert(box_.contains(i0) && box_.contains(i0 + step));
    const float* p = values_.data() + index(i0);
    const std::ptrdiff_t dx = step.x, dy = step.y * stride_y_, dz = step.z * stride_z_;
    const float c00 = p[0] + f.x * (p[dx] - p[0]);
    const float c10 = p[dy] + f.x * (p[dy + dx] - p[dy]);
    const float c01 = p[dz] + f.x * (p[dz + dx] - p[dz]);
    const float c11 = p[dz + dy] + f.x * (p[dz + dy + dx] - p[dz + dy]);
    const float c0 = c00 + f.y * (c10 - c00);
    const float c1 = c01 + f.y * (c11 - c01);
    return c0 + f.z * (c1 - c0);
  }

  float sample(const glm::vec3& world) const { return sample_index(index_of_world(world)); }

  // Gradient of the interpolated field in world units, by central differences one voxel apart.
  glm::vec3 gradient_index(const glm::vec3& u) const {
    const float gx = sample_index(u + glm::vec3(1, 0, 0)) - sample_index(u - glm::vec3(1, 0, 0));
    const float gy = sample_index(u + glm::vec3(0, 1, 0)) - sample_index(u - glm::vec3(0, 1, 0));
    const float gz = sample_index(u + glm::vec3(0, 0, 1)) - sample_index(u - glm::vec3(0, 0, 1));
    return glm::vec3(gx, gy, gz) * (0.5f * inv_spacing_);
  }

  // How many voxels of ghost a block needs around its owned voxels so that every read of a sample
  // within `reach_voxels` of the owned box (the previous sample, refinement, gradients) stays
  // inside.
  static int ghost_for_reach(float reach_voxels) {
    return static_cast<int>(std::ceil(reach_voxels)) + 2;
  }

 private:
  std::size_t index(const glm::ivec3& i) const {
    const glm::ivec3 l = i - box_.lo;
    return static_cast<std::size_t>(l.x + l.y * stride_y_ + l.z * stride_z_);
  }

  GridInfo grid_;
  Box3i box_;
  std::vector<float> values_;
  std::ptrdiff_t stride_y_ = 0, stride_z_ = 0;
  glm::vec3 inv_spacing_{1.0f};
};

}  // namespace deltacast
