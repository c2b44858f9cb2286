// Internal to deltacast::render: the caster of one block's rays, shared by full and adaptive
// image sampling. Everything here is read-only once built, so threads share one BlockCaster. Its
// members are defined by concern: block_caster.cpp (set-up and the dispatch of a ray),
// octree_skip.cpp (skip tables, skip_end), dvr_kernels.cpp, dvr_kernels_avx2.cpp,
// dvr_light_avx2.cpp and dvr_kernels_avx512.cpp (dvr), iso_kernels.cpp (iso, refinement and
// shading).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

#include <emmintrin.h>

#include "cell_sampler.h"
#include "deltacast/camera.h"
#include "deltacast/grid.h"
#include "deltacast/image.h"
#include "deltacast/min_max_octree.h"
#include "deltacast/ray_caster.h"
#include "deltacast/sample_range.h"
#include "deltacast/transfer_function.h"
#include "deltacast/voxel_block.h"
#include "shading.h"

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
// The same with inv_spacing = 1.0f / grid.spacing given.
bool setup_ray(const Ray& ray, const GridInfo& grid, const glm::vec3& inv_spacing, float dt,
               RaySetup* out);

// VoxelBlock::gradient_index(u) bit for bit, its six reads taken four at a time
// (CellSampler::locate4 and read4, whose lanes read as sample_index does): each lane's position
// is u plus or minus one voxel along one axis, each coordinate computed as gradient_index
// computes it (u - 0 as u + -0). `half_inv_spacing` is 0.5 * (1 / spacing). Requires
// sampler.quads() and the six cells inside the block.
inline glm::vec3 gradient_lanes(const CellSampler& sampler, const glm::vec3& u,
                                const glm::vec3& half_inv_spacing) {
  const __m128 x = _mm_set1_ps(u.x), y = _mm_set1_ps(u.y), z = _mm_set1_ps(u.z);
  const __m128 zero = _mm_setr_ps(0.0f, -0.0f, 0.0f, -0.0f);
  // x + 1, x - 1, y + 1, y - 1; then z + 1, z - 1 (twice).
  const __m128 xy = sampler.read4(
      sampler.locate4(_mm_add_ps(x, _mm_setr_ps(1.0f, -1.0f, 0.0f, -0.0f)),
                      _mm_add_ps(y, _mm_setr_ps(0.0f, -0.0f, 1.0f, -1.0f)), _mm_add_ps(z, zero)));
  const __m128 zz =
      sampler.read4(sampler.locate4(_mm_add_ps(x, zero), _mm_add_ps(y, zero),
                                    _mm_add_ps(z, _mm_setr_ps(1.0f, -1.0f, 1.0f, -1.0f))));
  alignas(16) float a[4], b[4];
  _mm_store_ps(a, xy);
  _mm_store_ps(b, zz);
  return glm::vec3(a[0] - a[1], a[2] - a[3], b[0] - b[1]) * half_inv_spacing;
}

// Whether u lies in the half-open box [lo, hi) (the kernels' assertions).
inline bool inside(const glm::vec3& u, const glm::vec3& lo, const glm::vec3& hi) {
  return u.x >= lo.x && u.y >= lo.y && u.z >= lo.z && u.x < hi.x && u.y < hi.y && u.z < hi.z;
}

// Eight samples per register (AVX2) where the processor has it: x86-64 builds with GCC or Clang,
// chosen at run time, so that one binary runs everywhere.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define DELTACAST_WIDE_LANES 1
#else
#define DELTACAST_WIDE_LANES 0
#endif

#if DELTACAST_WIDE_LANES
// The eight- and sixteen-lane kernels' registers and one ray's walk (dvr_kernels_avx2.cpp,
// dvr_kernels_avx512.cpp).
struct Block8;
struct Walk8;
struct Block16;
struct Walk16;
#endif

class BlockCaster {
 public:
  // `octree` may be null when settings.octree and settings.adaptive are both off.
  BlockCaster(const VoxelBlock& voxels, const MinMaxOctree* octree, const Box3i& owned,
              const RenderSettings& settings);
  // It holds pointers into its own tables.
  BlockCaster(const BlockCaster&) = delete;
  BlockCaster& operator=(const BlockCaster&) = delete;

  // With `depths` (ContributionMask::depths), only the samples within them (and two more on either
  // side, for rounding) are visited: the others lie in skippable nodes, so the result is the same.
  Rgba cast(const Ray& ray, RenderStats& stats,
            glm::vec2 depths = glm::vec2(-std::numeric_limits<float>::infinity(),
                                         std::numeric_limits<float>::infinity())) const;

  // cast() of two rays, a's colour in *out_a and b's in *out_b, the same bits and counts: dvr rays
  // that both go eight or sixteen samples at a time are cast together, a batch of each in turn
  // (their gathers in flight together), unshaded sixteen-lane batches accumulated sample beside
  // sample so that the two in-order chains overlap.
  void cast_pair(const Ray& a, glm::vec2 depths_a, const Ray& b, glm::vec2 depths_b,
                 RenderStats& stats, Rgba* out_a, Rgba* out_b) const;

  // Per octree node (MinMaxOctree::node_offset order): 0 when a sample in it may contribute;
  // otherwise dvr: kSkipTransparent; iso: kSkipBelow (max < iso) or kSkipAbove (min >= iso).
  static constexpr std::uint8_t kSkipTransparent = 1, kSkipBelow = 1, kSkipAbove = 2;
  const std::vector<std::uint8_t>& skippable() const { return skip_; }
  // Per octree node: 1 when every brick in it may contribute (skippable() == 0 throughout).
  const std::vector<std::uint8_t>& whole() const { return whole_; }
  const MinMaxOctree* octree() const { return octree_; }
  // octree()->node_world_box(grid(), level, node), from per-axis tables made with the skip tables.
  Box3f node_box(int level, const glm::ivec3& node) const {
    const std::vector<glm::vec2>* c = node_coords_[static_cast<std::size_t>(level)].data();
    const glm::vec2 x = c[0][static_cast<std::size_t>(node.x)];
    const glm::vec2 y = c[1][static_cast<std::size_t>(node.y)];
    const glm::vec2 z = c[2][static_cast<std::size_t>(node.z)];
    return {{x.x, y.x, z.x}, {x.y, y.y, z.y}};
  }

  // Whether dvr rays go eight samples at a time (AVX2, when the processor has it; the default)
  // or four (SSE2). Both give bit-identical results; this is for tests and benchmarks to compare.
  bool wide_lanes() const { return wide_; }
  void use_wide_lanes(bool on) { wide_ = on && wide_available(); }
  static bool wide_available();
  // Whether unshaded dvr rays with wide lanes go sixteen samples at a time (AVX-512 F, when the
  // processor has it; the default) rather than eight. The same bits either way.
  bool widest_lanes() const { return widest_; }
  void use_widest_lanes(bool on) { widest_ = on && widest_available(); }
  static bool widest_available();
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
    return sampler_.locate(
        _mm_add_ps(_mm_load_ps(r.origin4), _mm_mul_ps(_mm_set1_ps(t), _mm_load_ps(r.dir4))));
  }
  std::size_t brick_index(const CellSampler::Cell& c) const {
    const int bx = (c.x - lo_.x) >> MinMaxOctree::kBrickShift;
    const int by = (c.y - lo_.y) >> MinMaxOctree::kBrickShift;
    const int bz = (c.z - lo_.z) >> MinMaxOctree::kBrickShift;
    return static_cast<std::size_t>(bx + bricks_x_ * (by + bricks_y_ * bz));
  }
  std::uint8_t brick_flag(const CellSampler::Cell& c) const { return skip_[brick_index(c)]; }
  // The brick (level-0 node, per axis in lanes 0-2) of a cell from CellSampler::locate_lanes.
  __m128i brick_lanes(__m128i cell) const {
    return _mm_srai_epi32(_mm_sub_epi32(cell, lo4_), MinMaxOctree::kBrickShift);
  }
  std::size_t brick_index(__m128i brick) const {
    const int bx = _mm_cvtsi128_si32(brick);
    const int by = _mm_cvtsi128_si32(_mm_shuffle_epi32(brick, 0x55));
    const int bz = _mm_cvtsi128_si32(_mm_shuffle_epi32(brick, 0xaa));
    return static_cast<std::size_t>(bx + bricks_x_ * (by + bricks_y_ * bz));
  }
  std::uint8_t brick_flag(__m128i brick) const { return skip_[brick_index(brick)]; }
  // The ray's samples to visit (cast's depths, owned): false when there are none.
  bool find_samples(const Ray& ray, glm::vec2 depths, RaySetup* r, std::int64_t* k_lo,
                    std::int64_t* k_hi) const;
  // cast() of the run [k_lo, k_hi] of a set-up ray, by the kernel for the mode and the lanes.
  Rgba cast_run(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi, RenderStats& stats) const;
  // Whether cast_run takes the run to cast_dvr_lanes8 or cast_dvr_lanes16.
  bool wide_run(std::int64_t k_lo, std::int64_t k_hi) const;
  // Of those, whether the sixteen-lane kernel (unshaded only) takes it.
  bool sixteen_lanes() const { return widest_ && !shade_; }
  // The same loops as cast_dvr and cast_iso, in vector registers, with the brick's skip flag
  // looked up only when a sample enters another brick. cast_dvr_lanes requires
  // sampler_.quads() and k_lo, k_hi within 32 bits with room for 4 more; cast_iso_lanes
  // requires sampler_.pairs().
  Rgba cast_dvr_lanes(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                      RenderStats& stats) const;
  Rgba cast_iso_lanes(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                      RenderStats& stats) const;
  // The accumulation of a batch of the lane loops' samples k, k + 1, ... (dvr_lanes.h,
  // accumulate_leading), each lit first when shading.
  int accumulate_batch(const RaySetup& r, std::int64_t k, const std::int32_t* e, const float* f,
                       int m, unsigned clear, float art, __m128* acc, bool* done,
                       RenderStats& stats) const;
#if DELTACAST_WIDE_LANES
  // cast_dvr_lanes with eight samples per register; the same requirements, room for 8 more.
  // Defined in dvr_kernels_avx2.cpp, compiled for AVX2: call only when wide_available().
  Rgba cast_dvr_lanes8(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                       RenderStats& stats) const;
  // cast_dvr_lanes8 of two rays at once (cast_pair), each with the same bits and counts.
  void cast_dvr_lanes8_pair(const RaySetup& a, std::int64_t a_lo, std::int64_t a_hi,
                            const RaySetup& b, std::int64_t b_lo, std::int64_t b_hi,
                            RenderStats& stats, Rgba* out_a, Rgba* out_b) const;
  // cast_dvr_lanes8's parts (dvr_kernels_avx2.cpp): the block's registers and what a batch's
  // accumulation reads; the step past a batch's taken samples and the skip after it, false when
  // the ray is done.
  Block8 block8() const;
  bool step8(Walk8* w, int taken, bool done) const;
  // cast_dvr_lanes8 unshaded with sixteen samples per register; room for 16 more. Defined in
  // dvr_kernels_avx512.cpp, compiled for AVX-512 F: call only when widest_available().
  Rgba cast_dvr_lanes16(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                        RenderStats& stats) const;
  // cast_dvr_lanes16's parts (dvr_kernels_avx512.cpp): the block's registers; one batch of a
  // walk, accumulated, and the step past it (step16: past the `taken` samples, then past the skip
  // that follows the batch), each false when the ray is done.
  Block16 block16() const;
  bool walk16(const Block16& b, const RaySetup& r, Walk16* w) const;
  bool step16(const RaySetup& r, Walk16* w, int taken, bool done) const;
  // cast_dvr_lanes16 of two rays at once (cast_pair), each with the same bits and counts.
  void cast_dvr_lanes16_pair(const RaySetup& a, std::int64_t a_lo, std::int64_t a_hi,
                             const RaySetup& b, std::int64_t b_lo, std::int64_t b_hi,
                             RenderStats& stats, Rgba* out_a, Rgba* out_b) const;
#endif
  // Adds the surface crossed between samples k-1 (value prev, read when prev_known, else read
  // here) and k (value v) to acc, counting one shading in stats; true when that ends the ray
  // (adaptive termination).
  bool add_crossing(const RaySetup& r, std::int64_t k, bool prev_known, float prev, float v,
                    Rgba* acc, RenderStats& stats) const;
  // Recomputes sample k's cell rather than taking it, so the inner loops keep theirs in registers.
  std::int64_t skip_end(const RaySetup& r, std::int64_t k, std::int64_t k_end,
                        std::uint8_t flag) const;
  // The octree's tables (octree_skip.cpp): counts_, skip_, skip_level_, brick_skip_ and whole_.
  void build_skip_tables();
  void set_skip_flags();
  void set_skip_levels();
  void set_whole();
  Rgba cast_dvr(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi, RenderStats& stats) const;
  // Shaded dvr: the headlight's terms for sample k (dvr_light_terms), from the gradient at its
  // position (CellSampler::central_differences: the same global reads in every block, within the
  // ghost voxels) in world units.
  LightTerms dvr_light(const RaySetup& r, std::int64_t k) const;
  Rgba cast_iso(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi, RenderStats& stats) const;
  glm::vec3 refine(const RaySetup& r, std::int64_t k, float a, float b) const;

  const VoxelBlock& voxels_;
  RenderSettings settings_;
  CellSampler sampler_;
  // sampler_.layout(), table_.data() (dvr) and brick_skip_.data() (with the octree), taken once so
  // that the AVX2 kernel calls no inline function of another header (render_avx2_object).
  CellSampler::Layout layout_;
  const float* table_entries_ = nullptr;
  const int* brick_flags_ = nullptr;
  glm::vec3 box_lo_{0.0f}, box_hi_{0.0f};  // owned, half-open, index space
  float dt_ = 0.0f;
  float inv_dt_ = 0.0f;          // 1 / dt_, for estimates only
  glm::vec3 inv_spacing_{0.0f};  // 1.0f / grid().spacing, as make_sample_ray takes it
  StepTable table_;
  bool shade_ = false;                // dvr with gradient shading
  glm::vec3 half_inv_spacing_{0.0f};  // 0.5 * (1 / spacing): central differences in world units
  float specular_floor_ = 0.0f;       // below it no highlight (shading.h, specular_floor)

  const MinMaxOctree* octree_ = nullptr;
  bool skipping_ = false;
  std::vector<std::uint8_t> skip_;
  std::vector<std::uint8_t> skip_level_;  // per brick (level-0 order), see the constructor
  std::vector<std::uint8_t> whole_;
  // The bricks' flags (level-0 part of skip_) with 3 bytes of padding, so that a 32-bit gather
  // at any brick stays inside.
  std::vector<std::uint8_t> brick_skip_;
  bool wide_ = false;
  bool widest_ = false;
  std::vector<glm::ivec3> counts_;
  // Per level and axis, per node index along it: the node's world box (lo, hi) on that axis.
  std::vector<std::array<std::vector<glm::vec2>, 3>> node_coords_;
  int bricks_x_ = 0, bricks_y_ = 0;    // level-0 node counts
  glm::ivec3 lo_{0};                   // the octree's (and the block's) voxel box lo
  __m128i lo4_ = _mm_setzero_si128();  // lo_, lane 3 zero
  // The highest cell along each axis, max(dims - 2, 0), lane 3 zero.
  __m128i cap4i_ = _mm_setzero_si128();
};

}  // namespace deltacast::detail
