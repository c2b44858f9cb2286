// The sixteen-lane dvr kernel (AVX-512 F), unshaded: compiled with its own flags
// (src/render/CMakeLists.txt) and called only when the processor has AVX-512 F
// (BlockCaster::widest_available), so one binary runs everywhere. Everything defined here is
// internal or a BlockCaster member declared for it alone.
#include "block_caster.h"

#if DELTACAST_WIDE_LANES

#if !defined(__AVX512F__)
#error "dvr_kernels_avx512.cpp is compiled with -mavx512f (src/render/CMakeLists.txt)"
#endif

// GCC 12's AVX-512 intrinsics start many results from an undefined register, which it then
// reports as (maybe) uninitialized.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include <immintrin.h>

#include <cassert>
#include <cstdint>

#include "dvr_lanes.h"

namespace deltacast::detail {

// What a sixteen-lane batch reads of the block and the table, in registers, for any ray.
struct Block16 {
  __m512 hi_x, hi_y, hi_z, cap_x, cap_y, cap_z;
  __m512i vlo_x, vlo_y, vlo_z, size_x, size_y, lo_x, lo_y, lo_z, bricks_x, bricks_y;
  __m512 t_lo, t_scale, t_last;
  __m512i clear_below;
  const float* base;
  std::int32_t dy, dz;
  const int* flags;
};

// One ray's walk, sixteen samples a batch: its constants, where it stands (sample k, the
// accumulated colour, the samples taken) and its current batch (batch16).
struct Walk16 {
  __m512 ox, oy, oz, dx, dy, dz, t0s, dts;
  __m512i k_hi16;
  std::int64_t k, k_hi;
  __m128 acc;
  std::uint64_t taken;
  // The batch at k: the leading m samples to accumulate (those before the run's end or the first
  // in a brick that cannot contribute), their table entries e and weights f, those in the table's
  // leading zero stretch in `clear`, and the brick flags (kept when m < 16).
  int m;
  unsigned clear;
  alignas(64) float f[16];
  alignas(64) std::int32_t e[16];
  alignas(64) std::int32_t fl[16];
};

namespace {

#define DELTACAST_AVX512 [[gnu::always_inline]] inline

DELTACAST_AVX512 __m512 lerp16(__m512 t, __m512 p, __m512 q) {
  return _mm512_add_ps(p, _mm512_mul_ps(t, _mm512_sub_ps(q, p)));
}

// Voxels (x, x + 1) of sixteen rows: the local index of x per lane in `at`. Returns the x voxels
// in `first` and the x + 1 ones in `second`, lane by lane.
DELTACAST_AVX512 void gather_pairs16(const float* base, __m512i at, __m512* first, __m512* second) {
  const __m512 lo = _mm512_castpd_ps(
      _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xff, _mm512_castsi512_si256(at), base, 4));
  const __m512 hi = _mm512_castpd_ps(_mm512_mask_i32gather_pd(
      _mm512_setzero_pd(), 0xff, _mm512_extracti64x4_epi64(at, 1), base, 4));
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  *first = _mm512_permutex2var_ps(lo, even, hi);
  *second = _mm512_permutex2var_ps(lo, _mm512_add_epi32(even, _mm512_set1_epi32(1)), hi);
}

DELTACAST_AVX512 void start_walk16(const RaySetup& r, float dt, std::int64_t k_lo,
                                   std::int64_t k_hi, Walk16* w) {
  w->ox = _mm512_set1_ps(r.origin4[0]);
  w->oy = _mm512_set1_ps(r.origin4[1]);
  w->oz = _mm512_set1_ps(r.origin4[2]);
  w->dx = _mm512_set1_ps(r.dir4[0]);
  w->dy = _mm512_set1_ps(r.dir4[1]);
  w->dz = _mm512_set1_ps(r.dir4[2]);
  w->t0s = _mm512_set1_ps(r.t0);
  w->dts = _mm512_set1_ps(dt);
  w->k_hi16 = _mm512_set1_epi32(static_cast<std::int32_t>(k_hi));
  w->k = k_lo;
  w->k_hi = k_hi;
  w->acc = _mm_setzero_ps();
  w->taken = 0;
}

// The batch at w->k (Walk16's batch fields): cast_dvr_lanes8's operations per lane, sixteen lanes.
DELTACAST_AVX512 void batch16(const Block16& b, Walk16* w) {
  const __m512 zero = _mm512_setzero_ps();
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i kj = _mm512_add_epi32(_mm512_set1_epi32(static_cast<std::int32_t>(w->k)), lane);
  const __mmask16 past = _mm512_cmpgt_epi32_mask(kj, w->k_hi16);
  const __m512i kc = _mm512_mask_blend_epi32(past, kj, w->k_hi16);
  const __m512 t = _mm512_add_ps(w->t0s, _mm512_mul_ps(_mm512_cvtepi32_ps(kc), w->dts));
  // CellSampler::locate4, axis by axis.
  const __m512 cx =
      _mm512_min_ps(b.hi_x, _mm512_max_ps(zero, _mm512_add_ps(w->ox, _mm512_mul_ps(t, w->dx))));
  const __m512 cy =
      _mm512_min_ps(b.hi_y, _mm512_max_ps(zero, _mm512_add_ps(w->oy, _mm512_mul_ps(t, w->dy))));
  const __m512 cz =
      _mm512_min_ps(b.hi_z, _mm512_max_ps(zero, _mm512_add_ps(w->oz, _mm512_mul_ps(t, w->dz))));
  const __m512 ix = _mm512_min_ps(b.cap_x, _mm512_cvtepi32_ps(_mm512_cvttps_epi32(cx)));
  const __m512 iy = _mm512_min_ps(b.cap_y, _mm512_cvtepi32_ps(_mm512_cvttps_epi32(cy)));
  const __m512 iz = _mm512_min_ps(b.cap_z, _mm512_cvtepi32_ps(_mm512_cvttps_epi32(cz)));
  const __m512 fx = _mm512_sub_ps(cx, ix), fy = _mm512_sub_ps(cy, iy), fz = _mm512_sub_ps(cz, iz);
  const __m512i nx = _mm512_cvttps_epi32(ix), ny = _mm512_cvttps_epi32(iy),
                nz = _mm512_cvttps_epi32(iz);
  // Bit j: sample k + j is in the run and in a brick that may contribute.
  const __m512i brick = _mm512_add_epi32(
      _mm512_srai_epi32(_mm512_sub_epi32(nx, b.lo_x), MinMaxOctree::kBrickShift),
      _mm512_mullo_epi32(
          _mm512_add_epi32(
              _mm512_srai_epi32(_mm512_sub_epi32(ny, b.lo_y), MinMaxOctree::kBrickShift),
              _mm512_mullo_epi32(
                  _mm512_srai_epi32(_mm512_sub_epi32(nz, b.lo_z), MinMaxOctree::kBrickShift),
                  b.bricks_y)),
          b.bricks_x));
  const __m512i flag = _mm512_and_si512(
      _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), 0xffff, brick, b.flags, 1),
      _mm512_set1_epi32(0xff));
  const unsigned open =
      static_cast<unsigned>(_mm512_cmpeq_epi32_mask(flag, _mm512_setzero_si512()));
  const unsigned keep = open & ~static_cast<unsigned>(past) & 0xffffu;
  w->m = __builtin_ctz(~keep);
  if (w->m < 16) _mm512_store_si512(w->fl, flag);
  if (w->m == 0) return;
  // CellSampler::read4: the corner offset, the eight corners, x, then y, then z.
  const __m512i at = _mm512_add_epi32(
      _mm512_sub_epi32(nx, b.vlo_x),
      _mm512_mullo_epi32(
          _mm512_add_epi32(_mm512_sub_epi32(ny, b.vlo_y),
                           _mm512_mullo_epi32(_mm512_sub_epi32(nz, b.vlo_z), b.size_y)),
          b.size_x));
  __m512 c[8];
  gather_pairs16(b.base, at, &c[0], &c[1]);
  gather_pairs16(b.base + b.dy, at, &c[2], &c[3]);
  gather_pairs16(b.base + b.dz, at, &c[4], &c[5]);
  gather_pairs16(b.base + b.dz + b.dy, at, &c[6], &c[7]);
  const __m512 value = lerp16(fz, lerp16(fy, lerp16(fx, c[0], c[1]), lerp16(fx, c[2], c[3])),
                              lerp16(fy, lerp16(fx, c[4], c[5]), lerp16(fx, c[6], c[7])));
  // StepTable::lookup's table position, clamped as StepTable::entry does.
  __m512 x = _mm512_mul_ps(_mm512_sub_ps(value, b.t_lo), b.t_scale);
  x = _mm512_min_ps(b.t_last, _mm512_max_ps(zero, x));
  const __m512i xi = _mm512_cvttps_epi32(x);
  w->clear = static_cast<unsigned>(_mm512_cmpgt_epi32_mask(b.clear_below, xi));
  _mm512_store_ps(w->f, _mm512_sub_ps(x, _mm512_cvtepi32_ps(xi)));
  _mm512_store_si512(w->e, xi);
}

// Accumulates two batches (accumulate_leading_unshaded of each), the samples of one beside the
// other's so that the two in-order chains overlap: each with the same operations, in the same
// order, as alone. Returns the samples taken of each in ja and jb.
DELTACAST_AVX512 void accumulate_two(const float* entries, float art, Walk16* a, Walk16* b,
                                     bool* done_a, bool* done_b, int* ja, int* jb) {
  const unsigned lead_a = (1u << a->m) - 1u, lead_b = (1u << b->m) - 1u;
  const bool skip_a = (a->clear & lead_a) == lead_a, skip_b = (b->clear & lead_b) == lead_b;
  __m128 acc_a = a->acc, acc_b = b->acc;
  // The smaller of the two counts, without std::min: a template the sanitizers' -O1 could leave
  // out of line, a weak AVX-512 copy (render_avx512_object).
  const int both = skip_a || skip_b ? 0 : (a->m < b->m ? a->m : b->m);
  for (int i = 0; i < both; ++i) {
    acc_a = over_lanes(acc_a, table_sample(entries, a->e[i], a->f[i]));
    acc_b = over_lanes(acc_b, table_sample(entries, b->e[i], b->f[i]));
  }
  if (!skip_a) {
    for (int i = both; i < a->m; ++i)
      acc_a = over_lanes(acc_a, table_sample(entries, a->e[i], a->f[i]));
  }
  if (!skip_b) {
    for (int i = both; i < b->m; ++i)
      acc_b = over_lanes(acc_b, table_sample(entries, b->e[i], b->f[i]));
  }
  // As accumulate_leading_unshaded: a batch whose last sample leaves the ray below `art` is
  // taken whole; otherwise it is accumulated again with the termination test after each sample.
  const auto settle = [&](Walk16* w, __m128 acc, bool* done) {
    if (alpha_of(acc) < art) {
      w->acc = acc;
      return w->m;
    }
    return accumulate_leading(entries, w->e, w->f, w->m, w->clear, art, &w->acc, done,
                              [](int, __m128 s) { return s; });
  };
  *ja = skip_a ? a->m : settle(a, acc_a, done_a);
  *jb = skip_b ? b->m : settle(b, acc_b, done_b);
}

Rgba colour_of(__m128 acc) {
  alignas(16) float rgba[4];
  _mm_store_ps(rgba, acc);
  return {rgba[0], rgba[1], rgba[2], rgba[3]};
}

#undef DELTACAST_AVX512

}  // namespace

Block16 BlockCaster::block16() const {
  const CellSampler::Layout& v = layout_;
  Block16 b;
  b.hi_x = _mm512_set1_ps(v.hi.x);
  b.hi_y = _mm512_set1_ps(v.hi.y);
  b.hi_z = _mm512_set1_ps(v.hi.z);
  b.cap_x = _mm512_set1_ps(static_cast<float>(v.cap.x));
  b.cap_y = _mm512_set1_ps(static_cast<float>(v.cap.y));
  b.cap_z = _mm512_set1_ps(static_cast<float>(v.cap.z));
  b.vlo_x = _mm512_set1_epi32(v.lo.x);
  b.vlo_y = _mm512_set1_epi32(v.lo.y);
  b.vlo_z = _mm512_set1_epi32(v.lo.z);
  b.size_x = _mm512_set1_epi32(v.size.x);
  b.size_y = _mm512_set1_epi32(v.size.y);
  b.lo_x = _mm512_set1_epi32(lo_.x);
  b.lo_y = _mm512_set1_epi32(lo_.y);
  b.lo_z = _mm512_set1_epi32(lo_.z);
  b.bricks_x = _mm512_set1_epi32(bricks_x_);
  b.bricks_y = _mm512_set1_epi32(bricks_y_);
  b.t_lo = _mm512_set1_ps(table_.index_lo());
  b.t_scale = _mm512_set1_ps(table_.index_scale());
  b.t_last = _mm512_set1_ps(table_.index_last());
  b.clear_below = _mm512_set1_epi32(table_.clear_below());
  b.base = v.base;
  b.dy = v.dy;
  b.dz = v.dz;
  b.flags = brick_flags_;
  return b;
}

bool BlockCaster::step16(const RaySetup& r, Walk16* w, int taken, bool done) const {
  w->taken += static_cast<std::uint64_t>(taken);
  w->k += taken;
  if (done || w->k > w->k_hi) return false;
  if (w->m < 16) {
    // Sample k is in a brick that cannot contribute.
    w->k = skip_end(r, w->k, w->k_hi, static_cast<std::uint8_t>(w->fl[w->m]));
    if (w->k > w->k_hi) return false;
  }
  return true;
}

bool BlockCaster::walk16(const Block16& b, const RaySetup& r, Walk16* w) const {
  assert(inside(position(r, w->k), box_lo_, box_hi_));
  batch16(b, w);
  bool done = false;
  const int j = w->m > 0 ? accumulate_leading_unshaded(table_entries_, w->e, w->f, w->m, w->clear,
                                                       settings_.art_threshold, &w->acc, &done)
                         : 0;
  return step16(r, w, j, done);
}

// cast_dvr_lanes8 with sixteen samples per register, unshaded: the same operations per lane in
// the same order (no fused multiply-add: -ffp-contract=off), the corner pairs and the flags
// fetched by gathers. Only used with skipping on and shading off.
Rgba BlockCaster::cast_dvr_lanes16(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                                   RenderStats& stats) const {
  const Block16 b = block16();
  Walk16 w;
  start_walk16(r, dt_, k_lo, k_hi, &w);
  while (walk16(b, r, &w)) {
  }
  stats.samples += w.taken;
  return colour_of(w.acc);
}

// Two rays' walks side by side: a batch of the one and of the other computed, then the two
// accumulated together (accumulate_two); each ray takes the same samples with the same operations
// as alone. Once one ray is done the other goes on alone.
void BlockCaster::cast_dvr_lanes16_pair(const RaySetup& ra, std::int64_t a_lo, std::int64_t a_hi,
                                        const RaySetup& rb, std::int64_t b_lo, std::int64_t b_hi,
                                        RenderStats& stats, Rgba* out_a, Rgba* out_b) const {
  const Block16 b = block16();
  Walk16 wa, wb;
  start_walk16(ra, dt_, a_lo, a_hi, &wa);
  start_walk16(rb, dt_, b_lo, b_hi, &wb);
  bool live_a = true, live_b = true;
  while (live_a && live_b) {
    assert(inside(position(ra, wa.k), box_lo_, box_hi_));
    assert(inside(position(rb, wb.k), box_lo_, box_hi_));
    batch16(b, &wa);
    batch16(b, &wb);
    bool done_a = false, done_b = false;
    int ja = 0, jb = 0;
    if (wa.m > 0 && wb.m > 0) {
      accumulate_two(table_entries_, settings_.art_threshold, &wa, &wb, &done_a, &done_b, &ja, &jb);
    } else if (wa.m > 0) {
      ja = accumulate_leading_unshaded(table_entries_, wa.e, wa.f, wa.m, wa.clear,
                                       settings_.art_threshold, &wa.acc, &done_a);
    } else if (wb.m > 0) {
      jb = accumulate_leading_unshaded(table_entries_, wb.e, wb.f, wb.m, wb.clear,
                                       settings_.art_threshold, &wb.acc, &done_b);
    }
    live_a = step16(ra, &wa, ja, done_a);
    live_b = step16(rb, &wb, jb, done_b);
  }
  while (live_a && walk16(b, ra, &wa)) {
  }
  while (live_b && walk16(b, rb, &wb)) {
  }
  stats.samples += wa.taken + wb.taken;
  *out_a = colour_of(wa.acc);
  *out_b = colour_of(wb.acc);
}

}  // namespace deltacast::detail

#endif  // DELTACAST_WIDE_LANES
