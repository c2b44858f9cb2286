// The packet floor kernel for AVX2 (dvr_floor.h): eight rays a packet, compiled with -mavx2
// -mno-fma (bench/CMakeLists.txt) and called only where the processor has AVX2.
#include <immintrin.h>

#include <algorithm>

#include "dvr_floor.h"

namespace deltacast::bench {
namespace {

__m256 lerp(__m256 t, __m256 p, __m256 q) {
  return _mm256_add_ps(p, _mm256_mul_ps(t, _mm256_sub_ps(q, p)));
}

// One axis of the caster's locate: the clamped position, its cell and fraction.
void locate(__m256 u, float hi, float cap, __m256i* cell, __m256* frac) {
  const __m256 c = _mm256_min_ps(_mm256_set1_ps(hi), _mm256_max_ps(_mm256_setzero_ps(), u));
  const __m256 i = _mm256_min_ps(_mm256_set1_ps(cap), _mm256_cvtepi32_ps(_mm256_cvttps_epi32(c)));
  *frac = _mm256_sub_ps(c, i);
  *cell = _mm256_cvttps_epi32(i);
}

// Voxels x and x + 1 of the rows at `at`, as two eight-lane registers.
void pairs(const float* base, __m256i at, __m256* first, __m256* second) {
  const double* p = reinterpret_cast<const double*>(base);
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi32(-1)), none = _mm256_setzero_pd();
  const __m256 lo =
      _mm256_castpd_ps(_mm256_mask_i32gather_pd(none, p, _mm256_castsi256_si128(at), all, 4));
  const __m256 hi =
      _mm256_castpd_ps(_mm256_mask_i32gather_pd(none, p, _mm256_extracti128_si256(at, 1), all, 4));
  const auto order = [](__m256 v) {
    return _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(v), _MM_SHUFFLE(3, 1, 2, 0)));
  };
  *first = order(_mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0)));
  *second = order(_mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1)));
}

}  // namespace

std::uint64_t floor_packets8(const FloorBlock& b, const FloorRays& rays, float* rgba) {
  const int dy = b.size_x, dz = b.size_x * b.size_y;
  const __m256i sx = _mm256_set1_epi32(b.size_x), sy = _mm256_set1_epi32(b.size_y);
  std::uint64_t taken = 0;
  for (int p = 0; p < rays.count; p += 8) {
    const __m256 ox = _mm256_loadu_ps(rays.ox.data() + p), oy = _mm256_loadu_ps(rays.oy.data() + p),
                 oz = _mm256_loadu_ps(rays.oz.data() + p);
    const __m256 dx = _mm256_loadu_ps(rays.dx.data() + p),
                 dyv = _mm256_loadu_ps(rays.dy.data() + p),
                 dzv = _mm256_loadu_ps(rays.dz.data() + p);
    const __m256 t0 = _mm256_loadu_ps(rays.t0.data() + p), dt = _mm256_set1_ps(b.dt);
    const __m256i k_lo = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rays.k_lo.data() + p));
    const __m256i k_hi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rays.k_hi.data() + p));
    int steps = 0;
    for (int j = 0; j < 8; ++j)
      steps = std::max(steps, rays.k_hi.data()[p + j] - rays.k_lo.data()[p + j] + 1);
    __m256 r = _mm256_setzero_ps(), g = r, bl = r, a = r;
    __m256 live_rays = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
    if (p + 8 > rays.count) {  // the padding's lanes take nothing
      live_rays = _mm256_castsi256_ps(_mm256_cmpgt_epi32(
          _mm256_set1_epi32(rays.count - p), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
    }
    for (int s = 0; s < steps; ++s) {
      const __m256i k = _mm256_add_epi32(k_lo, _mm256_set1_epi32(s));
      const __m256i past = _mm256_cmpgt_epi32(k, k_hi);
      const __m256 live = _mm256_andnot_ps(_mm256_castsi256_ps(past), live_rays);
      const int live_bits = _mm256_movemask_ps(live);
      if (live_bits == 0) break;
      const __m256i kc = _mm256_blendv_epi8(k, k_hi, past);
      const __m256 t = _mm256_add_ps(t0, _mm256_mul_ps(_mm256_cvtepi32_ps(kc), dt));
      __m256i nx, ny, nz;
      __m256 fx, fy, fz;
      locate(_mm256_add_ps(ox, _mm256_mul_ps(t, dx)), b.hi_x, b.cap_x, &nx, &fx);
      locate(_mm256_add_ps(oy, _mm256_mul_ps(t, dyv)), b.hi_y, b.cap_y, &ny, &fy);
      locate(_mm256_add_ps(oz, _mm256_mul_ps(t, dzv)), b.hi_z, b.cap_z, &nz, &fz);
      const __m256i at = _mm256_add_epi32(
          nx, _mm256_mullo_epi32(_mm256_add_epi32(ny, _mm256_mullo_epi32(nz, sy)), sx));
      __m256 c[8];
      pairs(b.base, at, &c[0], &c[1]);
      pairs(b.base + dy, at, &c[2], &c[3]);
      pairs(b.base + dz, at, &c[4], &c[5]);
      pairs(b.base + dz + dy, at, &c[6], &c[7]);
      const __m256 value = lerp(fz, lerp(fy, lerp(fx, c[0], c[1]), lerp(fx, c[2], c[3])),
                                lerp(fy, lerp(fx, c[4], c[5]), lerp(fx, c[6], c[7])));
      __m256 x = _mm256_mul_ps(_mm256_sub_ps(value, _mm256_set1_ps(b.index_lo)),
                               _mm256_set1_ps(b.index_scale));
      x = _mm256_min_ps(_mm256_set1_ps(b.index_last), _mm256_max_ps(_mm256_setzero_ps(), x));
      const __m256i xi = _mm256_cvttps_epi32(x);
      const __m256 f = _mm256_sub_ps(x, _mm256_cvtepi32_ps(xi));
      const __m256i at4 = _mm256_slli_epi32(xi, 2);
      __m256 e[8];
      for (int ch = 0; ch < 8; ++ch) e[ch] = _mm256_i32gather_ps(b.entries + ch, at4, 4);
      const __m256 w = _mm256_sub_ps(_mm256_set1_ps(1.0f), a);
      const auto add = [&](__m256 acc, int ch) {
        return _mm256_add_ps(acc, _mm256_mul_ps(w, _mm256_and_ps(live, lerp(f, e[ch], e[ch + 4]))));
      };
      r = add(r, 0);
      g = add(g, 1);
      bl = add(bl, 2);
      a = add(a, 3);
      taken += static_cast<unsigned>(__builtin_popcount(static_cast<unsigned>(live_bits)));
      live_rays = _mm256_andnot_ps(_mm256_cmp_ps(a, _mm256_set1_ps(b.art), _CMP_GE_OQ), live_rays);
    }
    alignas(32) float out[4][8];
    _mm256_store_ps(out[0], r);
    _mm256_store_ps(out[1], g);
    _mm256_store_ps(out[2], bl);
    _mm256_store_ps(out[3], a);
    for (int j = 0; j < 8 && p + j < rays.count; ++j) {
      for (int ch = 0; ch < 4; ++ch) rgba[4 * (p + j) + ch] = out[ch][j];
    }
  }
  return taken;
}

}  // namespace deltacast::bench
