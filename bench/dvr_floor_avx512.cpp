// The packet floor kernel for AVX-512 (dvr_floor.h): sixteen rays a packet, compiled with
// -mavx512f -mavx512dq (bench/CMakeLists.txt) and called only where the processor has
// AVX-512 F and DQ.
// GCC 12's AVX-512 intrinsics start many results from an undefined register, which it then
// reports as (maybe) uninitialized.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <immintrin.h>

#include <algorithm>

#include "dvr_floor.h"

namespace deltacast::bench {
namespace {

__m512 lerp(__m512 t, __m512 p, __m512 q) {
  return _mm512_add_ps(p, _mm512_mul_ps(t, _mm512_sub_ps(q, p)));
}

void locate(__m512 u, float hi, float cap, __m512i* cell, __m512* frac) {
  const __m512 c = _mm512_min_ps(_mm512_set1_ps(hi), _mm512_max_ps(_mm512_setzero_ps(), u));
  const __m512 i = _mm512_min_ps(_mm512_set1_ps(cap), _mm512_cvtepi32_ps(_mm512_cvttps_epi32(c)));
  *frac = _mm512_sub_ps(c, i);
  *cell = _mm512_cvttps_epi32(i);
}

// Voxels x and x + 1 of the rows at `at`, as two sixteen-lane registers.
void pairs(const float* base, __m512i at, __m512* first, __m512* second) {
  const __m512 lo = _mm512_castpd_ps(
      _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xff, _mm512_castsi512_si256(at), base, 4));
  const __m512 hi = _mm512_castpd_ps(_mm512_mask_i32gather_pd(
      _mm512_setzero_pd(), 0xff, _mm512_extracti64x4_epi64(at, 1), base, 4));
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  const __m512i odd = _mm512_add_epi32(even, _mm512_set1_epi32(1));
  *first = _mm512_permutex2var_ps(lo, even, hi);
  *second = _mm512_permutex2var_ps(lo, odd, hi);
}

}  // namespace

std::uint64_t floor_packets16(const FloorBlock& b, const FloorRays& rays, float* rgba) {
  const int dy = b.size_x, dz = b.size_x * b.size_y;
  const __m512i sx = _mm512_set1_epi32(b.size_x), sy = _mm512_set1_epi32(b.size_y);
  std::uint64_t taken = 0;
  for (int p = 0; p < rays.count; p += 16) {
    const __m512 ox = _mm512_loadu_ps(rays.ox.data() + p), oy = _mm512_loadu_ps(rays.oy.data() + p),
                 oz = _mm512_loadu_ps(rays.oz.data() + p);
    const __m512 dx = _mm512_loadu_ps(rays.dx.data() + p),
                 dyv = _mm512_loadu_ps(rays.dy.data() + p),
                 dzv = _mm512_loadu_ps(rays.dz.data() + p);
    const __m512 t0 = _mm512_loadu_ps(rays.t0.data() + p), dt = _mm512_set1_ps(b.dt);
    const __m512i k_lo = _mm512_loadu_si512(rays.k_lo.data() + p);
    const __m512i k_hi = _mm512_loadu_si512(rays.k_hi.data() + p);
    int steps = 0;
    for (int j = 0; j < 16; ++j)
      steps = std::max(steps, rays.k_hi.data()[p + j] - rays.k_lo.data()[p + j] + 1);
    __m512 r = _mm512_setzero_ps(), g = r, bl = r, a = r;
    __mmask16 live_rays =
        static_cast<__mmask16>(rays.count - p >= 16 ? 0xffff : (1u << (rays.count - p)) - 1u);
    for (int s = 0; s < steps; ++s) {
      const __m512i k = _mm512_add_epi32(k_lo, _mm512_set1_epi32(s));
      const __mmask16 past = _mm512_cmpgt_epi32_mask(k, k_hi);
      const __mmask16 live = static_cast<__mmask16>(live_rays & ~past);
      if (live == 0) break;
      const __m512i kc = _mm512_mask_blend_epi32(past, k, k_hi);
      const __m512 t = _mm512_add_ps(t0, _mm512_mul_ps(_mm512_cvtepi32_ps(kc), dt));
      __m512i nx, ny, nz;
      __m512 fx, fy, fz;
      locate(_mm512_add_ps(ox, _mm512_mul_ps(t, dx)), b.hi_x, b.cap_x, &nx, &fx);
      locate(_mm512_add_ps(oy, _mm512_mul_ps(t, dyv)), b.hi_y, b.cap_y, &ny, &fy);
      locate(_mm512_add_ps(oz, _mm512_mul_ps(t, dzv)), b.hi_z, b.cap_z, &nz, &fz);
      const __m512i at = _mm512_add_epi32(
          nx, _mm512_mullo_epi32(_mm512_add_epi32(ny, _mm512_mullo_epi32(nz, sy)), sx));
      __m512 c[8];
      pairs(b.base, at, &c[0], &c[1]);
      pairs(b.base + dy, at, &c[2], &c[3]);
      pairs(b.base + dz, at, &c[4], &c[5]);
      pairs(b.base + dz + dy, at, &c[6], &c[7]);
      const __m512 value = lerp(fz, lerp(fy, lerp(fx, c[0], c[1]), lerp(fx, c[2], c[3])),
                                lerp(fy, lerp(fx, c[4], c[5]), lerp(fx, c[6], c[7])));
      __m512 x = _mm512_mul_ps(_mm512_sub_ps(value, _mm512_set1_ps(b.index_lo)),
                               _mm512_set1_ps(b.index_scale));
      x = _mm512_min_ps(_mm512_set1_ps(b.index_last), _mm512_max_ps(_mm512_setzero_ps(), x));
      const __m512i xi = _mm512_cvttps_epi32(x);
      const __m512 f = _mm512_sub_ps(x, _mm512_cvtepi32_ps(xi));
      const __m512i at4 = _mm512_slli_epi32(xi, 2);
      __m512 e[8];
      for (int ch = 0; ch < 8; ++ch)
        e[ch] = _mm512_mask_i32gather_ps(_mm512_setzero_ps(), 0xffff, at4, b.entries + ch, 4);
      const __m512 w = _mm512_sub_ps(_mm512_set1_ps(1.0f), a);
      const auto add = [&](__m512 acc, int ch) {
        return _mm512_add_ps(
            acc, _mm512_mul_ps(w, _mm512_maskz_mov_ps(live, lerp(f, e[ch], e[ch + 4]))));
      };
      r = add(r, 0);
      g = add(g, 1);
      bl = add(bl, 2);
      a = add(a, 3);
      taken += static_cast<unsigned>(__builtin_popcount(live));
      live_rays = static_cast<__mmask16>(live_rays &
                                         ~_mm512_cmp_ps_mask(a, _mm512_set1_ps(b.art), _CMP_GE_OQ));
    }
    alignas(64) float out[4][16];
    _mm512_store_ps(out[0], r);
    _mm512_store_ps(out[1], g);
    _mm512_store_ps(out[2], bl);
    _mm512_store_ps(out[3], a);
    for (int j = 0; j < 16 && p + j < rays.count; ++j) {
      for (int ch = 0; ch < 4; ++ch) rgba[4 * (p + j) + ch] = out[ch][j];
    }
  }
  return taken;
}

}  // namespace deltacast::bench
