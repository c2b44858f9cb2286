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

#undef DELTACAST_AVX512

}  // namespace

// cast_dvr_lanes8 with sixteen samples per register, unshaded: the same operations per lane in
// the same order (no fused multiply-add: -ffp-contract=off), the corner pairs and the flags
// fetched by gathers. Only used with skipping on and shading off.
Rgba BlockCaster::cast_dvr_lanes16(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                                   RenderStats& stats) const {
  const CellSampler::Layout& v = layout_;
  const __m512 ox = _mm512_set1_ps(r.origin4[0]), oy = _mm512_set1_ps(r.origin4[1]),
               oz = _mm512_set1_ps(r.origin4[2]);
  const __m512 dx = _mm512_set1_ps(r.dir4[0]), dy = _mm512_set1_ps(r.dir4[1]),
               dz = _mm512_set1_ps(r.dir4[2]);
  const __m512 t0s = _mm512_set1_ps(r.t0), dts = _mm512_set1_ps(dt_);
  const __m512 zero = _mm512_setzero_ps();
  const __m512 hi_x = _mm512_set1_ps(v.hi.x), hi_y = _mm512_set1_ps(v.hi.y),
               hi_z = _mm512_set1_ps(v.hi.z);
  const __m512 cap_x = _mm512_set1_ps(static_cast<float>(v.cap.x)),
               cap_y = _mm512_set1_ps(static_cast<float>(v.cap.y)),
               cap_z = _mm512_set1_ps(static_cast<float>(v.cap.z));
  const __m512i vlo_x = _mm512_set1_epi32(v.lo.x), vlo_y = _mm512_set1_epi32(v.lo.y),
                vlo_z = _mm512_set1_epi32(v.lo.z);
  const __m512i size_x = _mm512_set1_epi32(v.size.x), size_y = _mm512_set1_epi32(v.size.y);
  const __m512i lo_x = _mm512_set1_epi32(lo_.x), lo_y = _mm512_set1_epi32(lo_.y),
                lo_z = _mm512_set1_epi32(lo_.z);
  const __m512i bricks_x = _mm512_set1_epi32(bricks_x_), bricks_y = _mm512_set1_epi32(bricks_y_);
  const __m512i low_byte = _mm512_set1_epi32(0xff);
  const __m512 t_lo = _mm512_set1_ps(table_.index_lo()),
               t_scale = _mm512_set1_ps(table_.index_scale()),
               t_last = _mm512_set1_ps(table_.index_last());
  const float* base = v.base;
  const int* flags = brick_flags_;
  const __m512i clear_below = _mm512_set1_epi32(table_.clear_below());
  const float art = settings_.art_threshold;
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i k_hi16 = _mm512_set1_epi32(static_cast<std::int32_t>(k_hi));
  __m128 acc = _mm_setzero_ps();
  std::uint64_t taken = 0;
  std::int64_t k = k_lo;
  for (;;) {
    assert(inside(position(r, k), box_lo_, box_hi_));
    const __m512i kj = _mm512_add_epi32(_mm512_set1_epi32(static_cast<std::int32_t>(k)), lane);
    const __mmask16 past = _mm512_cmpgt_epi32_mask(kj, k_hi16);
    const __m512i kc = _mm512_mask_blend_epi32(past, kj, k_hi16);
    const __m512 t = _mm512_add_ps(t0s, _mm512_mul_ps(_mm512_cvtepi32_ps(kc), dts));
    // CellSampler::locate4, axis by axis.
    const __m512 cx =
        _mm512_min_ps(hi_x, _mm512_max_ps(zero, _mm512_add_ps(ox, _mm512_mul_ps(t, dx))));
    const __m512 cy =
        _mm512_min_ps(hi_y, _mm512_max_ps(zero, _mm512_add_ps(oy, _mm512_mul_ps(t, dy))));
    const __m512 cz =
        _mm512_min_ps(hi_z, _mm512_max_ps(zero, _mm512_add_ps(oz, _mm512_mul_ps(t, dz))));
    const __m512 ix = _mm512_min_ps(cap_x, _mm512_cvtepi32_ps(_mm512_cvttps_epi32(cx)));
    const __m512 iy = _mm512_min_ps(cap_y, _mm512_cvtepi32_ps(_mm512_cvttps_epi32(cy)));
    const __m512 iz = _mm512_min_ps(cap_z, _mm512_cvtepi32_ps(_mm512_cvttps_epi32(cz)));
    const __m512 fx = _mm512_sub_ps(cx, ix), fy = _mm512_sub_ps(cy, iy), fz = _mm512_sub_ps(cz, iz);
    const __m512i nx = _mm512_cvttps_epi32(ix), ny = _mm512_cvttps_epi32(iy),
                  nz = _mm512_cvttps_epi32(iz);
    // Bit j: sample k + j is in the run and in a brick that may contribute.
    const __m512i brick = _mm512_add_epi32(
        _mm512_srai_epi32(_mm512_sub_epi32(nx, lo_x), MinMaxOctree::kBrickShift),
        _mm512_mullo_epi32(
            _mm512_add_epi32(
                _mm512_srai_epi32(_mm512_sub_epi32(ny, lo_y), MinMaxOctree::kBrickShift),
                _mm512_mullo_epi32(
                    _mm512_srai_epi32(_mm512_sub_epi32(nz, lo_z), MinMaxOctree::kBrickShift),
                    bricks_y)),
            bricks_x));
    const __m512i flag = _mm512_and_si512(
        _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), 0xffff, brick, flags, 1), low_byte);
    const unsigned open =
        static_cast<unsigned>(_mm512_cmpeq_epi32_mask(flag, _mm512_setzero_si512()));
    const unsigned keep = open & ~static_cast<unsigned>(past) & 0xffffu;
    // The leading samples to accumulate.
    const int m = __builtin_ctz(~keep);
    bool done = false;
    if (m > 0) {
      // CellSampler::read4: the corner offset, the eight corners, x, then y, then z.
      const __m512i at = _mm512_add_epi32(
          _mm512_sub_epi32(nx, vlo_x),
          _mm512_mullo_epi32(
              _mm512_add_epi32(_mm512_sub_epi32(ny, vlo_y),
                               _mm512_mullo_epi32(_mm512_sub_epi32(nz, vlo_z), size_y)),
              size_x));
      __m512 c[8];
      gather_pairs16(base, at, &c[0], &c[1]);
      gather_pairs16(base + v.dy, at, &c[2], &c[3]);
      gather_pairs16(base + v.dz, at, &c[4], &c[5]);
      gather_pairs16(base + v.dz + v.dy, at, &c[6], &c[7]);
      const __m512 value = lerp16(fz, lerp16(fy, lerp16(fx, c[0], c[1]), lerp16(fx, c[2], c[3])),
                                  lerp16(fy, lerp16(fx, c[4], c[5]), lerp16(fx, c[6], c[7])));
      // StepTable::lookup's table position, clamped as StepTable::entry does.
      __m512 x = _mm512_mul_ps(_mm512_sub_ps(value, t_lo), t_scale);
      x = _mm512_min_ps(t_last, _mm512_max_ps(zero, x));
      const __m512i xi = _mm512_cvttps_epi32(x);
      const unsigned clear = static_cast<unsigned>(_mm512_cmpgt_epi32_mask(clear_below, xi));
      alignas(64) float f[16];
      alignas(64) std::int32_t e[16];
      _mm512_store_ps(f, _mm512_sub_ps(x, _mm512_cvtepi32_ps(xi)));
      _mm512_store_si512(e, xi);
      const int j = accumulate_leading_unshaded(table_entries_, e, f, m, clear, art, &acc, &done);
      taken += static_cast<std::uint64_t>(j);
      k += j;
    }
    if (done || k > k_hi) break;
    if (m < 16) {
      // Sample k is in a brick that cannot contribute.
      alignas(64) std::int32_t fl[16];
      _mm512_store_si512(fl, flag);
      k = skip_end(r, k, k_hi, static_cast<std::uint8_t>(fl[m]));
      if (k > k_hi) break;
    }
  }
  stats.samples += taken;
  alignas(16) float rgba[4];
  _mm_store_ps(rgba, acc);
  return {rgba[0], rgba[1], rgba[2], rgba[3]};
}

}  // namespace deltacast::detail

#endif  // DELTACAST_WIDE_LANES
