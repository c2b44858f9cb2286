// Internal to deltacast::render: the caster of one block's rays, shared by full and adaptive
// image sampling. Everything here is read-only once built, so threads share one BlockCaster.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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
  // u_origin and u_dir again, padded to four lanes for vector code.
  alignas(16) float origin4[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  alignas(16) float dir4[4] = {0.0f, 0.0f, 0.0f, 0.0f};
};

bool setup_ray(const Ray& ray, const GridInfo& grid, float dt, RaySetup* out);

// Trilinear reads of a VoxelBlock in the form the inner loop wants: the cell and fraction of a
// position are found once and serve both the octree lookup and the read. Values equal
// VoxelBlock::sample_index bit for bit (same clamping, same order of operations).
class CellSampler {
 public:
  explicit CellSampler(const VoxelBlock& voxels);

  // A position's cell (global index) and the fraction within it, per axis.
  struct Cell {
    int x, y, z;
    float fx, fy, fz;
  };

  Cell locate(float ux, float uy, float uz) const {
    // c >= 0, so truncation is floor.
    const float cx = std::min(std::max(ux, 0.0f), hi_x_);
    const float cy = std::min(std::max(uy, 0.0f), hi_y_);
    const float cz = std::min(std::max(uz, 0.0f), hi_z_);
    Cell c;
    c.x = std::min(static_cast<int>(cx), cap_x_);
    c.y = std::min(static_cast<int>(cy), cap_y_);
    c.z = std::min(static_cast<int>(cz), cap_z_);
    c.fx = cx - static_cast<float>(c.x);
    c.fy = cy - static_cast<float>(c.y);
    c.fz = cz - static_cast<float>(c.z);
    return c;
  }

#if defined(__SSE2__)
  // The same as locate(u.x, u.y, u.z) (lane 3 ignored), with the per-axis work done at once:
  // max/min in the operand order that matches std::max/std::min for every input, and the cap
  // applied to the truncated cell in float, where every value involved is an exact integer.
  Cell locate(__m128 u) const {
    const __m128 c = _mm_min_ps(hi4_, _mm_max_ps(_mm_setzero_ps(), u));
    const __m128 i = _mm_min_ps(cap4_, _mm_cvtepi32_ps(_mm_cvttps_epi32(c)));
    const __m128 f = _mm_sub_ps(c, i);
    const __m128i n = _mm_cvttps_epi32(i);
    Cell out;
    out.x = _mm_cvtsi128_si32(n);
    out.y = _mm_cvtsi128_si32(_mm_shuffle_epi32(n, 0x55));
    out.z = _mm_cvtsi128_si32(_mm_shuffle_epi32(n, 0xaa));
    out.fx = _mm_cvtss_f32(f);
    out.fy = _mm_cvtss_f32(_mm_shuffle_ps(f, f, 0x55));
    out.fz = _mm_cvtss_f32(_mm_movehl_ps(f, f));
    return out;
  }
#endif

#if defined(__SSE2__)
  // The same cell as locate(u), kept in vector registers for the inner loops: the cell's global
  // index in lanes 0-2 of `cell` (lane 3 zero) and the fraction in lanes 0-2 of `frac`.
  void locate_lanes(__m128 u, __m128i* cell, __m128* frac) const {
    const __m128 c = _mm_min_ps(hi4_, _mm_max_ps(_mm_setzero_ps(), u));
    const __m128 i = _mm_min_ps(cap4_, _mm_cvtepi32_ps(_mm_cvttps_epi32(c)));
    *frac = _mm_sub_ps(c, i);
    *cell = _mm_cvttps_epi32(i);
  }

  // True when a cell's two x corners are adjacent floats (dims.x >= 2), what read_lanes needs.
  bool pairs() const {
    return dx_ == 1;
  }

  // read() of the cell from locate_lanes, in lane 0, bit for bit: the four x interpolations in
  // one register, then the two y ones, then z, each lane doing read()'s operations in its order.
  // Requires pairs().
  __m128 read_lanes(__m128i cell, __m128 frac) const {
    const std::ptrdiff_t x = _mm_cvtsi128_si32(cell);
    const std::ptrdiff_t y = _mm_cvtsi128_si32(_mm_shuffle_epi32(cell, 0x55));
    const std::ptrdiff_t z = _mm_cvtsi128_si32(_mm_shuffle_epi32(cell, 0xaa));
    const float* p = base_ + (offset0_ + x + y * sy_ + z * sz_);
    // Corner pairs (x, x + 1) of the rows (y, z), (y + 1, z), (y, z + 1), (y + 1, z + 1).
    const __m128 r0 =
        _mm_loadh_pi(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p))),
                     reinterpret_cast<const __m64*>(p + dy_));
    const __m128 r1 =
        _mm_loadh_pi(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + dz_))),
                     reinterpret_cast<const __m64*>(p + dz_ + dy_));
    const __m128 lo = _mm_shuffle_ps(r0, r1, _MM_SHUFFLE(2, 0, 2, 0));  // c00 c10 c01 c11 at x
    const __m128 hi = _mm_shuffle_ps(r0, r1, _MM_SHUFFLE(3, 1, 3, 1));  // and at x + 1
    const __m128 fx = _mm_shuffle_ps(frac, frac, 0x00);
    const __m128 cx = _mm_add_ps(lo, _mm_mul_ps(fx, _mm_sub_ps(hi, lo)));
    const __m128 y0 = _mm_shuffle_ps(cx, cx, _MM_SHUFFLE(2, 0, 2, 0));  // c00 c01
    const __m128 y1 = _mm_shuffle_ps(cx, cx, _MM_SHUFFLE(3, 1, 3, 1));  // c10 c11
    const __m128 fy = _mm_shuffle_ps(frac, frac, 0x55);
    const __m128 cy = _mm_add_ps(y0, _mm_mul_ps(fy, _mm_sub_ps(y1, y0)));  // c0 c1
    const __m128 c1 = _mm_shuffle_ps(cy, cy, 0x55);
    const __m128 fz = _mm_shuffle_ps(frac, frac, 0xaa);
    return _mm_add_ss(cy, _mm_mul_ss(fz, _mm_sub_ss(c1, cy)));
  }
#endif

  float read(const Cell& c) const {
    const float* p = base_ + (offset0_ + c.x + c.y * sy_ + c.z * sz_);
    const float c00 = p[0] + c.fx * (p[dx_] - p[0]);
    const float c10 = p[dy_] + c.fx * (p[dy_ + dx_] - p[dy_]);
    const float c01 = p[dz_] + c.fx * (p[dz_ + dx_] - p[dz_]);
    const float c11 = p[dz_ + dy_] + c.fx * (p[dz_ + dy_ + dx_] - p[dz_ + dy_]);
    const float c0 = c00 + c.fy * (c10 - c00);
    const float c1 = c01 + c.fy * (c11 - c01);
    return c0 + c.fz * (c1 - c0);
  }

  glm::ivec3 cell(const glm::vec3& u, glm::vec3* frac) const {
    const Cell c = locate(u.x, u.y, u.z);
    *frac = {c.fx, c.fy, c.fz};
    return {c.x, c.y, c.z};
  }

  float at(const glm::ivec3& cell, const glm::vec3& f) const {
    return read({cell.x, cell.y, cell.z, f.x, f.y, f.z});
  }

  float sample(const glm::vec3& u) const {
    return read(locate(u.x, u.y, u.z));
  }

 private:
  const float* base_ = nullptr;
  std::ptrdiff_t offset0_ = 0;  // minus the offset of the box's lo corner
  std::ptrdiff_t sy_ = 0, sz_ = 0, dx_ = 0, dy_ = 0, dz_ = 0;
  float hi_x_ = 0.0f, hi_y_ = 0.0f, hi_z_ = 0.0f;
  int cap_x_ = 0, cap_y_ = 0, cap_z_ = 0;
#if defined(__SSE2__)
  __m128 hi4_ = _mm_setzero_ps(), cap4_ = _mm_setzero_ps();
#endif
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
  // Sample k's cell, the position computed exactly as SampleRay::position does.
  CellSampler::Cell locate(const RaySetup& r, std::int64_t k) const {
    const float t = r.t0 + static_cast<float>(k) * dt_;
#if defined(__SSE2__)
    return sampler_.locate(
        _mm_add_ps(_mm_load_ps(r.origin4), _mm_mul_ps(_mm_set1_ps(t), _mm_load_ps(r.dir4))));
#else
    return sampler_.locate(r.u_origin.x + t * r.u_dir.x, r.u_origin.y + t * r.u_dir.y,
                           r.u_origin.z + t * r.u_dir.z);
#endif
  }
  std::size_t brick_index(const CellSampler::Cell& c) const {
    const int bx = (c.x - lo_.x) >> MinMaxOctree::kBrickShift;
    const int by = (c.y - lo_.y) >> MinMaxOctree::kBrickShift;
    const int bz = (c.z - lo_.z) >> MinMaxOctree::kBrickShift;
    return static_cast<std::size_t>(bx + bricks_x_ * (by + bricks_y_ * bz));
  }
  std::uint8_t brick_flag(const CellSampler::Cell& c) const {
    return skip_[brick_index(c)];
  }
#if defined(__SSE2__)
  // The brick (level-0 node, per axis in lanes 0-2) of a cell from CellSampler::locate_lanes.
  __m128i brick_lanes(__m128i cell) const {
    return _mm_srai_epi32(_mm_sub_epi32(cell, lo4_), MinMaxOctree::kBrickShift);
  }
  std::uint8_t brick_flag(__m128i brick) const {
    const int bx = _mm_cvtsi128_si32(brick);
    const int by = _mm_cvtsi128_si32(_mm_shuffle_epi32(brick, 0x55));
    const int bz = _mm_cvtsi128_si32(_mm_shuffle_epi32(brick, 0xaa));
    return skip_[static_cast<std::size_t>(bx + bricks_x_ * (by + bricks_y_ * bz))];
  }
  // The same loops as cast_dvr and cast_iso, in vector registers, with the brick's skip flag
  // looked up only when a sample enters another brick. Require sampler_.pairs().
  Rgba cast_dvr_lanes(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                      RenderStats& stats) const;
  Rgba cast_iso_lanes(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                      RenderStats& stats) const;
#endif
  // Adds the surface crossed between samples k-1 (value prev, read when prev_known, else read
  // here) and k (value v) to acc; true when that ends the ray (adaptive termination).
  bool add_crossing(const RaySetup& r, std::int64_t k, bool prev_known, float prev, float v,
                    glm::vec4* acc) const;
  // Recomputes sample k's cell rather than taking it, so the inner loops keep theirs in registers.
  std::int64_t skip_end(const RaySetup& r, std::int64_t k, std::int64_t k_end,
                        std::uint8_t flag) const;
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
  std::vector<std::uint8_t> skip_level_;  // per brick (level-0 order), see the constructor
  std::vector<glm::ivec3> counts_;
  std::vector<std::size_t> offsets_;
  int bricks_x_ = 0, bricks_y_ = 0;  // level-0 node counts
  glm::ivec3 lo_{0};                 // the octree's (and the block's) voxel box lo
  glm::ivec3 cap_{0};                // the highest cell along each axis, max(dims - 2, 0)
#if defined(__SSE2__)
  __m128i lo4_ = _mm_setzero_si128();  // lo_, lane 3 zero
#endif
};

}  // namespace deltacast::detail
