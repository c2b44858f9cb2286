// Internal to deltacast::render, for the files compiled with -mavx2 alone (dvr_kernels_avx2.cpp,
// dvr_light_avx2.cpp): the eight-lane reads and interpolation both use, and the shaded kernel's
// lighting. Its helpers have internal linkage (static, always inlined) so that no object emits
// AVX2 code the linker could take for another object's copy (render_avx2_object and
// render_light_avx2_object check the objects).
#pragma once

#if !defined(__AVX2__)
#error "dvr_avx2.h is for the files compiled with -mavx2 (src/render/CMakeLists.txt)"
#endif

#include <immintrin.h>

#include "cell_sampler.h"
#include "deltacast/ray_caster.h"

namespace deltacast::detail {

#define DELTACAST_AVX2 [[gnu::always_inline]] static inline

// Local indices of cell - 1 .. cell + 2 along one axis, clamped to [0, last] in global terms.
DELTACAST_AVX2 void clamped_around(__m256i cell, int lo, int last, __m256i* out) {
  const __m256i top = _mm256_set1_epi32(last), base = _mm256_set1_epi32(lo);
  for (int i = 0; i < 4; ++i) {
    const __m256i n = _mm256_add_epi32(cell, _mm256_set1_epi32(i - 1));
    out[i] =
        _mm256_sub_epi32(_mm256_min_epi32(_mm256_max_epi32(n, _mm256_setzero_si256()), top), base);
  }
}

DELTACAST_AVX2 __m256 gather_voxels(const float* base, __m256i x, __m256i y, __m256i z,
                                    __m256i size_x, __m256i size_y) {
  const __m256i at = _mm256_add_epi32(
      x, _mm256_mullo_epi32(_mm256_add_epi32(y, _mm256_mullo_epi32(z, size_y)), size_x));
  return _mm256_i32gather_ps(base, at, 4);
}

DELTACAST_AVX2 __m256 lerp8(__m256 t, __m256 p, __m256 q) {
  return _mm256_add_ps(p, _mm256_mul_ps(t, _mm256_sub_ps(q, p)));
}

// CellSampler::read's interpolation of eight corner values g[n], corner n = (n & 1, (n >> 1) & 1,
// n >> 2).
DELTACAST_AVX2 __m256 trilinear8(const __m256* g, __m256 fx, __m256 fy, __m256 fz) {
  const __m256 c00 = lerp8(fx, g[0], g[1]), c10 = lerp8(fx, g[2], g[3]);
  const __m256 c01 = lerp8(fx, g[4], g[5]), c11 = lerp8(fx, g[6], g[7]);
  return lerp8(fz, lerp8(fy, c00, c10), lerp8(fy, c01, c11));
}

// 64-bit lanes 0 2 1 3 of v: the order _mm256_shuffle_ps of two pair gathers leaves undone.
DELTACAST_AVX2 __m256 lanes_in_order(__m256 v) {
  return _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(v), _MM_SHUFFLE(3, 1, 2, 0)));
}

// Voxels (x, x + 1) of eight rows: the local index of x per lane in `at`. Returns the x voxels in
// `first` and the x + 1 ones in `second`, lane by lane.
DELTACAST_AVX2 void gather_pairs(const float* base, __m256i at, __m256* first, __m256* second) {
  // The masked form, every lane on: the plain one starts from an undefined register, which GCC
  // reports as maybe uninitialized.
  const double* pairs = reinterpret_cast<const double*>(base);
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi32(-1)), none = _mm256_setzero_pd();
  const __m256 lo =
      _mm256_castpd_ps(_mm256_mask_i32gather_pd(none, pairs, _mm256_castsi256_si128(at), all, 4));
  const __m256 hi = _mm256_castpd_ps(
      _mm256_mask_i32gather_pd(none, pairs, _mm256_extracti128_si256(at, 1), all, 4));
  // Lanes 0 1 4 5 | 2 3 6 7 after the shuffles.
  *first = lanes_in_order(_mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0)));
  *second = lanes_in_order(_mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1)));
}

#undef DELTACAST_AVX2

// What the shaded kernel's lighting reads of the caster: the block's layout, the volume's dims,
// 0.5 / spacing (central differences in world units), the ray's heading and the light's settings.
struct Headlight8 {
  CellSampler::Layout v;
  glm::ivec3 dims;
  glm::vec3 half_inv_spacing;
  glm::vec3 dir;
  const IsoSettings& w;
  float specular_floor;
};

// Per lane: the cell's neighbours from cell - 1 to cell + 2 clamped to the volume, as
// CellSampler::central_differences takes them, their 32 voxels loaded lane by lane
// (load_neighbourhood8) or gathered (gather_neighbourhood8); the corners' differences,
// interpolated x, then y, then z, an axis at a time; then dvr_light_terms' operations.
//
// Shaded dvr: dvr_light for eight samples at once, lane j of the cells and fractions (as
// CellSampler::locate4 gives them, axis by axis) giving colour[j] and specular[j]; the same
// operations per lane as dvr_light, so the same bits. specular is computed only for the lanes
// set in `lanes`.
void dvr_light8(const Headlight8& h, __m256i nx, __m256i ny, __m256i nz, __m256 fx, __m256 fy,
                __m256 fz, unsigned lanes, float* colour, float* specular);

}  // namespace deltacast::detail
