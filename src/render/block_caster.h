// Internal to deltacast::render: the caster of one block's rays, shared by full and adaptive
// image sampling. Everything here is read-only once built, so threads share one BlockCaster.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "deltacast/camera.h"
#include "deltacast/grid.h"
#include "deltacast/image.h"
#include "deltacast/min_max_octree.h"
#include "deltacast/ray_caster.h"
#include "deltacast/sample_range.h"
#include "deltacast/transfer_function.h"
#include "deltacast/voxel_block.h"

namespace deltacast::detail {

// Everything about one ray that does not depend on the block, computed the same way by every
// block so that sample positions agree bit for bit (sample_range.h).
struct RaySetup : SampleRay {
  glm::vec3 inv_u_dir{0.0f};  // 1 / u_dir, for estimates only (never for sample positions)
};

bool setup_ray(const Ray& ray, const GridInfo& grid, float dt, RaySetup* out);

// Trilinear reads of a VoxelBlock in the form the inner loop wants: the cell and fraction of a
// position are found once and serve both the octree lookup and the read. Values equal
// VoxelBlock::sample_index bit for bit (same clamping, same order of operations).
class CellSampler {
 public:
  explicit CellSampler(const VoxelBlock& voxels);

  glm::ivec3 cell(const glm::vec3& u, glm::vec3* frac) const {
    glm::ivec3 i;
    for (int a = 0; a < 3; ++a) {
      const float c = std::min(std::max(u[a], 0.0f), hi_[a]);
      // c >= 0, so truncation is floor.
      i[a] = std::min(static_cast<int>(c), cap_[a]);
      (*frac)[a] = c - static_cast<float>(i[a]);
    }
    return i;
  }

  float at(const glm::ivec3& cell, const glm::vec3& f) const {
    const glm::ivec3 l = cell - lo_;
    const float* p = base_ + l.x + l.y * sy_ + l.z * sz_;
    const float c00 = p[0] + f.x * (p[dx_] - p[0]);
    const float c10 = p[dy_] + f.x * (p[dy_ + dx_] - p[dy_]);
    const float c01 = p[dz_] + f.x * (p[dz_ + dx_] - p[dz_]);
    const float c11 = p[dz_ + dy_] + f.x * (p[dz_ + dy_ + dx_] - p[dz_ + dy_]);
    const float c0 = c00 + f.y * (c10 - c00);
    const float c1 = c01 + f.y * (c11 - c01);
    return c0 + f.z * (c1 - c0);
  }

  float sample(const glm::vec3& u) const {
    glm::vec3 f;
    const glm::ivec3 c = cell(u, &f);
    return at(c, f);
  }

 private:
  const float* base_ = nullptr;
  glm::ivec3 lo_{0};
  std::ptrdiff_t sy_ = 0, sz_ = 0, dx_ = 0, dy_ = 0, dz_ = 0;
  glm::vec3 hi_{0.0f};
  glm::ivec3 cap_{0};
};

class BlockCaster {
 public:
  // `octree` may be null when settings.octree and settings.adaptive are both off.
  BlockCaster(const VoxelBlock& voxels, const MinMaxOctree* octree, const Box3i& owned,
              const RenderSettings& settings);

  Rgba cast(const Ray& ray, RenderStats& stats) const;

  // Per octree node (MinMaxOctree::node_offset order): 0 when a sample in it may contribute;
  // otherwise dvr: kSkipTransparent; iso: kSkipBelow (max < iso) or kSkipAbove (min >= iso).
  static constexpr std::uint8_t kSkipTransparent = 1, kSkipBelow = 1, kSkipAbove = 2;
  const std::vector<std::uint8_t>& skippable() const { return skip_; }
  const MinMaxOctree* octree() const { return octree_; }
  const RenderSettings& settings() const { return settings_; }
  const GridInfo& grid() const { return voxels_.grid(); }

 private:
  glm::vec3 position(const RaySetup& r, std::int64_t k) const {
    const float t = r.t0 + static_cast<float>(k) * dt_;
    return r.u_origin + t * r.u_dir;
  }
  std::uint8_t brick_flag(const glm::ivec3& cell) const {
    const glm::ivec3 b = (cell - lo_) >> MinMaxOctree::kBrickShift;
    return skip_[static_cast<std::size_t>(b.x + counts_[0].x * (b.y + counts_[0].y * b.z))];
  }
  std::int64_t skip_end(const RaySetup& r, std::int64_t k, std::int64_t k_end,
                        const glm::ivec3& cell, std::uint8_t flag) const;
  Rgba cast_dvr(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi, RenderStats& stats) const;
  Rgba cast_iso(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi, RenderStats& stats) const;
  glm::vec3 refine(const RaySetup& r, std::int64_t k, float a, float b) const;

  const VoxelBlock& voxels_;
  const RenderSettings& settings_;
  CellSampler sampler_;
  glm::vec3 box_lo_{0.0f}, box_hi_{0.0f};  // owned, half-open, index space
  float dt_ = 0.0f;
  StepTable table_;

  const MinMaxOctree* octree_ = nullptr;
  bool skipping_ = false;
  std::vector<std::uint8_t> skip_;
  std::vector<glm::ivec3> counts_;
  std::vector<std::size_t> offsets_;
  glm::ivec3 lo_{0};   // the octree's (and the block's) voxel box lo
  glm::ivec3 cap_{0};  // the highest cell along each axis, max(dims - 2, 0)
};

}  // namespace deltacast::detail
