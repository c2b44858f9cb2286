// The eight-lane dvr kernel (AVX2): compiled with its own flags (src/render/CMakeLists.txt) and
// called only when the processor has AVX2 (BlockCaster::wide_available), so one binary runs
// everywhere. Everything defined here is internal or a BlockCaster member declared for it alone.
#include "block_caster.h"

#if DELTACAST_WIDE_LANES

#if !defined(__AVX2__)
#error "dvr_kernels_avx2.cpp is compiled with -mavx2 (src/render/CMakeLists.txt)"
#endif

#include <immintrin.h>

#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>

#include "dvr_avx2.h"
#include "dvr_lanes.h"

namespace deltacast::detail {

namespace {

#define DELTACAST_AVX2 [[gnu::always_inline]] inline

// The leading m lanes but those in `clear` whose step-table sample (entries e[b], e[b] + 1 of
// StepTable::data(), weight f[b]) has some opacity, alpha interpolated as accumulate_leading does.
DELTACAST_AVX2 unsigned seen_lanes(const float* entries, const std::int32_t* e, const float* f,
                                   int m, unsigned clear) {
  // All eight tested without a branch, a lane not asked about reading entry 0 (whatever its own
  // entry), then masked.
  const unsigned asked = ((1u << m) - 1u) & ~clear;
  unsigned lanes = 0;
  for (int b = 0; b < 8; ++b) {
    const std::ptrdiff_t i = ((asked >> b) & 1u) != 0 ? e[b] : 0;
    const float* p = entries + 4 * i;
    lanes |= static_cast<unsigned>(p[3] + f[b] * (p[7] - p[3]) > 0.0f) << b;
  }
  return lanes & asked;
}

#undef DELTACAST_AVX2

}  // namespace

// What an eight-lane batch reads of the block and the table, in registers, for any ray.
struct Block8 {
  __m256 hi_x, hi_y, hi_z, cap_x, cap_y, cap_z, dts;
  __m256i vlo_x, vlo_y, vlo_z, size_x, size_y, lo_x, lo_y, lo_z, bricks_x, bricks_y;
  __m256 t_lo, t_scale, t_last;
  __m256i clear_below;
  const float* base;
  std::int32_t dy, dz;
  const int* flags;
  // The step table's entries, the termination threshold and, shaded, what the lighting reads.
  const float* entries;
  float art;
  bool shade;
  CellSampler::Layout layout;
  glm::ivec3 dims;
  glm::vec3 half_inv_spacing;
  const IsoSettings* iso;
  float specular_floor;
};

// One ray's walk, eight samples a batch: its constants, where it stands (sample k, the
// accumulated colour, the samples taken) and its batch at k: the leading m samples to accumulate,
// their cells and fractions per lane (CellSampler::locate4, axis by axis, for the lighting), table
// entries e and weights f, those in the table's leading zero stretch in `clear`, the brick flags
// (kept when m < 8).
struct Walk8 {
  const RaySetup* ray;
  __m256 ox, oy, oz, dx, dy, dz, t0s;
  __m256i k_hi8;
  std::int64_t k, k_hi;
  __m128 acc;
  std::uint64_t taken;
  int m;
  unsigned clear;
  __m256i nx, ny, nz;
  __m256 fx, fy, fz;
  alignas(32) float f[8];
  alignas(32) std::int32_t e[8];
  alignas(32) std::int32_t fl[8];
  // Shaded: the lanes lit (light_batch8) and their terms.
  unsigned lit;
  alignas(32) float colour[8];
  alignas(32) float specular[8];
};

namespace {

#define DELTACAST_AVX2 [[gnu::always_inline]] inline

DELTACAST_AVX2 void start_walk8(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi, Walk8* w) {
  w->ray = &r;
  w->ox = _mm256_set1_ps(r.origin4[0]);
  w->oy = _mm256_set1_ps(r.origin4[1]);
  w->oz = _mm256_set1_ps(r.origin4[2]);
  w->dx = _mm256_set1_ps(r.dir4[0]);
  w->dy = _mm256_set1_ps(r.dir4[1]);
  w->dz = _mm256_set1_ps(r.dir4[2]);
  w->t0s = _mm256_set1_ps(r.t0);
  w->k_hi8 = _mm256_set1_epi32(static_cast<std::int32_t>(k_hi));
  w->k = k_lo;
  w->k_hi = k_hi;
  w->acc = _mm_setzero_ps();
  w->taken = 0;
}

// The batch at w->k: cast_dvr_lanes's operations per lane, eight lanes.
DELTACAST_AVX2 void batch8(const Block8& b, Walk8* w) {
  const __m256 zero = _mm256_setzero_ps();
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i kj = _mm256_add_epi32(_mm256_set1_epi32(static_cast<std::int32_t>(w->k)), lane);
  const __m256i past = _mm256_cmpgt_epi32(kj, w->k_hi8);
  const __m256i kc = _mm256_blendv_epi8(kj, w->k_hi8, past);
  const __m256 t = _mm256_add_ps(w->t0s, _mm256_mul_ps(_mm256_cvtepi32_ps(kc), b.dts));
  // CellSampler::locate4, axis by axis.
  const __m256 ux = _mm256_add_ps(w->ox, _mm256_mul_ps(t, w->dx));
  const __m256 uy = _mm256_add_ps(w->oy, _mm256_mul_ps(t, w->dy));
  const __m256 uz = _mm256_add_ps(w->oz, _mm256_mul_ps(t, w->dz));
  const __m256 cx = _mm256_min_ps(b.hi_x, _mm256_max_ps(zero, ux));
  const __m256 cy = _mm256_min_ps(b.hi_y, _mm256_max_ps(zero, uy));
  const __m256 cz = _mm256_min_ps(b.hi_z, _mm256_max_ps(zero, uz));
  const __m256 ix = _mm256_min_ps(b.cap_x, _mm256_cvtepi32_ps(_mm256_cvttps_epi32(cx)));
  const __m256 iy = _mm256_min_ps(b.cap_y, _mm256_cvtepi32_ps(_mm256_cvttps_epi32(cy)));
  const __m256 iz = _mm256_min_ps(b.cap_z, _mm256_cvtepi32_ps(_mm256_cvttps_epi32(cz)));
  w->fx = _mm256_sub_ps(cx, ix);
  w->fy = _mm256_sub_ps(cy, iy);
  w->fz = _mm256_sub_ps(cz, iz);
  const __m256i nx = _mm256_cvttps_epi32(ix), ny = _mm256_cvttps_epi32(iy),
                nz = _mm256_cvttps_epi32(iz);
  w->nx = nx;
  w->ny = ny;
  w->nz = nz;
  // Bit j: sample k + j is in the run and in a brick that may contribute.
  const __m256i brick = _mm256_add_epi32(
      _mm256_srai_epi32(_mm256_sub_epi32(nx, b.lo_x), MinMaxOctree::kBrickShift),
      _mm256_mullo_epi32(
          _mm256_add_epi32(
              _mm256_srai_epi32(_mm256_sub_epi32(ny, b.lo_y), MinMaxOctree::kBrickShift),
              _mm256_mullo_epi32(
                  _mm256_srai_epi32(_mm256_sub_epi32(nz, b.lo_z), MinMaxOctree::kBrickShift),
                  b.bricks_y)),
          b.bricks_x));
  const __m256i flag =
      _mm256_and_si256(_mm256_i32gather_epi32(b.flags, brick, 1), _mm256_set1_epi32(0xff));
  const unsigned open = static_cast<unsigned>(
      _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(flag, _mm256_setzero_si256()))));
  const unsigned keep =
      open & ~static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(past))) & 0xffu;
  w->m = __builtin_ctz(~keep);
  if (w->m < 8) _mm256_store_si256(reinterpret_cast<__m256i*>(w->fl), flag);
  if (w->m == 0) return;
  // CellSampler::read4: the corner offset, the eight corners, x, then y, then z.
  const __m256i at = _mm256_add_epi32(
      _mm256_sub_epi32(nx, b.vlo_x),
      _mm256_mullo_epi32(
          _mm256_add_epi32(_mm256_sub_epi32(ny, b.vlo_y),
                           _mm256_mullo_epi32(_mm256_sub_epi32(nz, b.vlo_z), b.size_y)),
          b.size_x));
  // Corners x and x + 1 are adjacent: each of the four rows in 64-bit pairs.
  __m256 corner[8];
  gather_pairs(b.base, at, &corner[0], &corner[1]);
  gather_pairs(b.base + b.dy, at, &corner[2], &corner[3]);
  gather_pairs(b.base + b.dz, at, &corner[4], &corner[5]);
  gather_pairs(b.base + b.dz + b.dy, at, &corner[6], &corner[7]);
  const __m256 value = trilinear8(corner, w->fx, w->fy, w->fz);
  // StepTable::lookup's table position, clamped as StepTable::entry does.
  __m256 x = _mm256_mul_ps(_mm256_sub_ps(value, b.t_lo), b.t_scale);
  x = _mm256_min_ps(b.t_last, _mm256_max_ps(zero, x));
  const __m256i xi = _mm256_cvttps_epi32(x);
  w->clear = static_cast<unsigned>(
      _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(b.clear_below, xi))));
  _mm256_store_ps(w->f, _mm256_sub_ps(x, _mm256_cvtepi32_ps(xi)));
  _mm256_store_si256(reinterpret_cast<__m256i*>(w->e), xi);
}

// Shaded: w's batch lit, the lanes accumulated whose sample has some opacity (alpha as
// accumulate_leading interpolates it) in w->lit, their terms by dvr_light8 (none lit: often, at the
// edges of what may contribute).
DELTACAST_AVX2 void light_batch8(const Block8& b, Walk8* w) {
  w->lit = seen_lanes(b.entries, w->e, w->f, w->m, w->clear);
  if (w->lit == 0) return;
  const Headlight8 headlight{b.layout,    b.dims, b.half_inv_spacing,
                             w->ray->dir, *b.iso, b.specular_floor};
  dvr_light8(headlight, w->nx, w->ny, w->nz, w->fx, w->fy, w->fz, w->lit, w->colour, w->specular);
}

// The accumulation of w's batch once lit (light_batch8).
DELTACAST_AVX2 int accumulate_lit8(const Block8& b, Walk8* w, bool* done, RenderStats& stats) {
  // None lit: every sample adds exactly zero.
  if (w->lit == 0) {
    return accumulate_leading_unshaded(b.entries, w->e, w->f, w->m, w->clear, b.art, &w->acc, done);
  }
  return accumulate_leading_lit(b.entries, w->e, w->f, w->m, w->clear, w->lit, w->colour,
                                w->specular, b.art, &w->acc, done, stats);
}

// The accumulation of w's batch, each sample lit first when shading: the samples taken; *done set
// at the termination.
DELTACAST_AVX2 int accumulate8(const Block8& b, Walk8* w, bool* done, RenderStats& stats) {
  if (w->m == 0) return 0;
  if (!b.shade) {
    return accumulate_leading_unshaded(b.entries, w->e, w->f, w->m, w->clear, b.art, &w->acc, done);
  }
  light_batch8(b, w);
  return accumulate_lit8(b, w, done, stats);
}

// Two rays' batches accumulated (accumulate8 of each): shaded with both lit, the samples of one
// beside the other's so that the two in-order chains overlap, each with the same operations in
// the same order as alone (accumulate_leading_lit's). The samples taken of each in taken[i].
DELTACAST_AVX2 void accumulate8_two(const Block8& b, Walk8* w, bool* done, int* taken,
                                    RenderStats& stats) {
  if (!b.shade || w[0].m == 0 || w[1].m == 0) {
    for (int i = 0; i < 2; ++i) taken[i] = accumulate8(b, &w[i], &done[i], stats);
    return;
  }
  light_batch8(b, &w[0]);
  light_batch8(b, &w[1]);
  if (w[0].lit == 0 || w[1].lit == 0) {
    for (int i = 0; i < 2; ++i) taken[i] = accumulate_lit8(b, &w[i], &done[i], stats);
    return;
  }
  const auto lit = [&](const Walk8& v, int i) {
    return lit_table_sample(b.entries, v.e, v.f, v.colour, v.specular, i);
  };
  __m128 a0 = w[0].acc, a1 = w[1].acc;
  // The smaller count without std::min (no standard-library template in this object).
  const int both = w[0].m < w[1].m ? w[0].m : w[1].m;
  for (int i = 0; i < both; ++i) {
    a0 = over_lanes(a0, lit(w[0], i));
    a1 = over_lanes(a1, lit(w[1], i));
  }
  for (int i = both; i < w[0].m; ++i) a0 = over_lanes(a0, lit(w[0], i));
  for (int i = both; i < w[1].m; ++i) a1 = over_lanes(a1, lit(w[1], i));
  const __m128 a[2] = {a0, a1};
  for (int i = 0; i < 2; ++i) {
    Walk8& v = w[i];
    taken[i] = settle_lit(b.entries, v.e, v.f, v.m, v.clear, v.lit, v.colour, v.specular, b.art,
                          a[i], &v.acc, &done[i], stats);
  }
}

Rgba colour_of(__m128 acc) {
  alignas(16) float rgba[4];
  _mm_store_ps(rgba, acc);
  return {rgba[0], rgba[1], rgba[2], rgba[3]};
}

#undef DELTACAST_AVX2

}  // namespace

Block8 BlockCaster::block8() const {
  const CellSampler::Layout& v = layout_;
  Block8 b;
  b.hi_x = _mm256_set1_ps(v.hi.x);
  b.hi_y = _mm256_set1_ps(v.hi.y);
  b.hi_z = _mm256_set1_ps(v.hi.z);
  b.cap_x = _mm256_set1_ps(static_cast<float>(v.cap.x));
  b.cap_y = _mm256_set1_ps(static_cast<float>(v.cap.y));
  b.cap_z = _mm256_set1_ps(static_cast<float>(v.cap.z));
  b.dts = _mm256_set1_ps(dt_);
  b.vlo_x = _mm256_set1_epi32(v.lo.x);
  b.vlo_y = _mm256_set1_epi32(v.lo.y);
  b.vlo_z = _mm256_set1_epi32(v.lo.z);
  b.size_x = _mm256_set1_epi32(v.size.x);
  b.size_y = _mm256_set1_epi32(v.size.y);
  b.lo_x = _mm256_set1_epi32(lo_.x);
  b.lo_y = _mm256_set1_epi32(lo_.y);
  b.lo_z = _mm256_set1_epi32(lo_.z);
  b.bricks_x = _mm256_set1_epi32(bricks_x_);
  b.bricks_y = _mm256_set1_epi32(bricks_y_);
  b.t_lo = _mm256_set1_ps(table_.index_lo());
  b.t_scale = _mm256_set1_ps(table_.index_scale());
  b.t_last = _mm256_set1_ps(table_.index_last());
  b.clear_below = _mm256_set1_epi32(table_.clear_below());
  b.base = v.base;
  b.dy = v.dy;
  b.dz = v.dz;
  b.flags = brick_flags_;
  b.entries = table_entries_;
  b.art = settings_.art_threshold;
  b.shade = shade_;
  b.layout = v;
  b.dims = voxels_.grid().dims;
  b.half_inv_spacing = half_inv_spacing_;
  b.iso = &settings_.iso;
  b.specular_floor = specular_floor_;
  return b;
}

bool BlockCaster::step8(Walk8* w, int taken, bool done) const {
  w->taken += static_cast<std::uint64_t>(taken);
  w->k += taken;
  if (done || w->k > w->k_hi) return false;
  if (w->m < 8) {
    // Sample k is in a brick that cannot contribute.
    w->k = skip_end(*w->ray, w->k, w->k_hi, static_cast<std::uint8_t>(w->fl[w->m]));
    if (w->k > w->k_hi) return false;
  }
  return true;
}

// cast_dvr_lanes with sample k + j in lane j of eight: the same operations per lane in the same
// order (no fused multiply-add: this file is compiled for AVX2 alone, not FMA), the corner values
// and the flags fetched by gathers. Only used with skipping on (the flags come from brick_skip_).
Rgba BlockCaster::cast_dvr_lanes8(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                                  RenderStats& stats) const {
  const Block8 b = block8();
  Walk8 w;
  start_walk8(r, k_lo, k_hi, &w);
  bool live = true;
  while (live) {
    assert(inside(position(r, w.k), box_lo_, box_hi_));
    batch8(b, &w);
    bool done = false;
    const int j = accumulate8(b, &w, &done, stats);
    live = step8(&w, j, done);
  }
  stats.samples += w.taken;
  return colour_of(w.acc);
}

// Two rays' eight-lane walks side by side: a batch of each (their gathers in flight together),
// then each accumulated; each ray takes the same samples with the same operations as alone.
void BlockCaster::cast_dvr_lanes8_pair(const RaySetup& ra, std::int64_t a_lo, std::int64_t a_hi,
                                       const RaySetup& rb, std::int64_t b_lo, std::int64_t b_hi,
                                       RenderStats& stats, Rgba* out_a, Rgba* out_b) const {
  const Block8 b = block8();
  Walk8 w[2];
  start_walk8(ra, a_lo, a_hi, &w[0]);
  start_walk8(rb, b_lo, b_hi, &w[1]);
  bool live[2] = {true, true};
  while (live[0] && live[1]) {
    assert(inside(position(ra, w[0].k), box_lo_, box_hi_));
    assert(inside(position(rb, w[1].k), box_lo_, box_hi_));
    batch8(b, &w[0]);
    batch8(b, &w[1]);
    bool done[2] = {false, false};
    int taken[2];
    accumulate8_two(b, w, done, taken, stats);
    live[0] = step8(&w[0], taken[0], done[0]);
    live[1] = step8(&w[1], taken[1], done[1]);
  }
  for (int i = 0; i < 2; ++i) {
    while (live[i]) {
      assert(inside(position(*w[i].ray, w[i].k), box_lo_, box_hi_));
      batch8(b, &w[i]);
      bool done = false;
      const int j = accumulate8(b, &w[i], &done, stats);
      live[i] = step8(&w[i], j, done);
    }
    stats.samples += w[i].taken;
  }
  *out_a = colour_of(w[0].acc);
  *out_b = colour_of(w[1].acc);
}

}  // namespace deltacast::detail

#endif  // DELTACAST_WIDE_LANES
