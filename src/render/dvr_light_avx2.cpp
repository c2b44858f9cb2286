// Shaded dvr's lighting for the eight-lane kernel (AVX2): the central differences of eight
// samples at once. Compiled with dvr_kernels_avx2.cpp's flags and under its rules
// (src/render/CMakeLists.txt): everything here is internal but dvr_light8.
#include "block_caster.h"

#if DELTACAST_WIDE_LANES

#include "dvr_avx2.h"

#include <cmath>
#include <cstdint>
#include <limits>

namespace deltacast::detail {

namespace {

#define DELTACAST_AVX2 [[gnu::always_inline]] inline

// Four voxels (x - 1 .. x + 2) of a row for each of eight lanes, lane l's row starting at
// p[l] + off: loaded lane by lane (128 bits each) and transposed, voxel x - 1 + i of every lane in
// out[i].
DELTACAST_AVX2 void rows4(const float* const* p, std::ptrdiff_t off, __m256* out) {
  __m256 r[4];
  for (int l = 0; l < 4; ++l)
    r[l] = _mm256_set_m128(_mm_loadu_ps(p[l + 4] + off), _mm_loadu_ps(p[l] + off));
  const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
  const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
  out[0] = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));
  out[1] = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
  out[2] = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
  out[3] = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
}

// Two voxels (x, x + 1) of a row for each of eight lanes, lane l's at p[l] + off: loaded lane by
// lane (64 bits each), the x voxels in `first` and the x + 1 ones in `second`.
DELTACAST_AVX2 void rows2(const float* const* p, std::ptrdiff_t off, __m256* first,
                          __m256* second) {
  const auto two = [&](int l, int n) {
    return _mm_loadh_pi(
        _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p[l] + off))),
        reinterpret_cast<const __m64*>(p[n] + off));
  };
  const __m256 a = _mm256_set_m128(two(4, 5), two(0, 1));
  const __m256 b = _mm256_set_m128(two(6, 7), two(2, 3));
  *first = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0));
  *second = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1));
}

// The neighbourhood's rows (the 4 x 4 x 4 voxels around each lane's cell less their edges and
// corners, at[k][j][i] the voxel (x - 1 + i, y - 1 + j, z - 1 + k)) where no lane is clamped on
// any axis: each lane's rows are its own voxels' neighbours in the block, loaded lane by lane from
// its corner (x, y, z).
DELTACAST_AVX2 void load_neighbourhood8(const CellSampler::Layout& v, __m256i nx, __m256i ny,
                                        __m256i nz, __m256 (*at)[4][4]) {
  const std::ptrdiff_t sy = v.size.x, sz = static_cast<std::ptrdiff_t>(v.size.x) * v.size.y;
  const __m256i local = _mm256_add_epi32(
      _mm256_sub_epi32(nx, _mm256_set1_epi32(v.lo.x)),
      _mm256_mullo_epi32(
          _mm256_add_epi32(_mm256_sub_epi32(ny, _mm256_set1_epi32(v.lo.y)),
                           _mm256_mullo_epi32(_mm256_sub_epi32(nz, _mm256_set1_epi32(v.lo.z)),
                                              _mm256_set1_epi32(v.size.y))),
          _mm256_set1_epi32(v.size.x)));
  alignas(32) std::int32_t corner[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(corner), local);
  const float* p[8];
  for (int l = 0; l < 8; ++l) p[l] = v.base + corner[l];
  for (int k = 0; k < 4; ++k) {
    for (int j = 0; j < 4; ++j) {
      const bool mid_j = j == 1 || j == 2, mid_k = k == 1 || k == 2;
      if (!mid_j && !mid_k) continue;  // an edge row
      const std::ptrdiff_t off = (j - 1) * sy + (k - 1) * sz;
      if (mid_j && mid_k) {
        rows4(p, off - 1, at[k][j]);
      } else {
        rows2(p, off, &at[k][j][1], &at[k][j][2]);
      }
    }
  }
}

// The same rows, each lane's neighbours clamped to the volume (CellSampler::central_differences),
// gathered; where no lane's x neighbours are clamped (cell - 1 >= 0, cell + 2 < dims) they are
// adjacent and go in pairs: half the elements to gather.
DELTACAST_AVX2 void gather_neighbourhood8(const CellSampler::Layout& v, const glm::ivec3& dims,
                                          __m256i nx, __m256i ny, __m256i nz, __m256 (*at)[4][4]) {
  __m256i xs[4], ys[4], zs[4];  // index 1 is the cell's own corner, 2 the one above it
  clamped_around(nx, v.lo.x, dims.x - 1, xs);
  clamped_around(ny, v.lo.y, dims.y - 1, ys);
  clamped_around(nz, v.lo.z, dims.z - 1, zs);
  const __m256i size_x = _mm256_set1_epi32(v.size.x), size_y = _mm256_set1_epi32(v.size.y);
  const bool unclamped_x = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_or_si256(
                               _mm256_cmpgt_epi32(_mm256_set1_epi32(1), nx),
                               _mm256_cmpgt_epi32(nx, _mm256_set1_epi32(dims.x - 3))))) == 0;
  for (int k = 0; k < 4; ++k) {
    for (int j = 0; j < 4; ++j) {
      const bool inner = (j == 1 || j == 2) && (k == 1 || k == 2);
      if (!inner && !((j == 1 || j == 2) || (k == 1 || k == 2))) continue;  // an edge row
      if (unclamped_x) {
        const __m256i row =
            _mm256_mullo_epi32(_mm256_add_epi32(ys[j], _mm256_mullo_epi32(zs[k], size_y)), size_x);
        if (inner) {
          gather_pairs(v.base, _mm256_add_epi32(xs[0], row), &at[k][j][0], &at[k][j][1]);
          gather_pairs(v.base, _mm256_add_epi32(xs[2], row), &at[k][j][2], &at[k][j][3]);
        } else {
          gather_pairs(v.base, _mm256_add_epi32(xs[1], row), &at[k][j][1], &at[k][j][2]);
        }
        continue;
      }
      for (int i = inner ? 0 : 1; i < (inner ? 4 : 3); ++i) {
        at[k][j][i] = gather_voxels(v.base, xs[i], ys[j], zs[k], size_x, size_y);
      }
    }
  }
}

#undef DELTACAST_AVX2

}  // namespace

void dvr_light8(const Headlight8& h, __m256i nx, __m256i ny, __m256i nz, __m256 fx, __m256 fy,
                __m256 fz, unsigned lanes, float* colour, float* specular) {
  const CellSampler::Layout& v = h.v;
  const glm::ivec3 dims = h.dims;
  // The 4 x 4 x 4 neighbourhood less its edges and corners: what the differences read.
  __m256 at[4][4][4];
  const auto outside = [](__m256i n, int last) {
    return _mm256_or_si256(_mm256_cmpgt_epi32(_mm256_set1_epi32(1), n),
                           _mm256_cmpgt_epi32(n, _mm256_set1_epi32(last - 2)));
  };
  if (_mm256_movemask_ps(_mm256_castsi256_ps(
          _mm256_or_si256(_mm256_or_si256(outside(nx, dims.x - 1), outside(ny, dims.y - 1)),
                          outside(nz, dims.z - 1)))) == 0) {
    load_neighbourhood8(v, nx, ny, nz, at);
  } else {
    gather_neighbourhood8(v, dims, nx, ny, nz, at);
  }
  // One axis at a time: its eight corners' differences, interpolated.
  __m256 dv[8];
  for (int n = 0; n < 8; ++n) {
    const int a = 1 + (n & 1), b = 1 + ((n >> 1) & 1), d = 1 + (n >> 2);
    dv[n] = _mm256_sub_ps(at[d][b][a + 1], at[d][b][a - 1]);
  }
  const __m256 gx = _mm256_mul_ps(trilinear8(dv, fx, fy, fz), _mm256_set1_ps(h.half_inv_spacing.x));
  for (int n = 0; n < 8; ++n) {
    const int a = 1 + (n & 1), b = 1 + ((n >> 1) & 1), d = 1 + (n >> 2);
    dv[n] = _mm256_sub_ps(at[d][b + 1][a], at[d][b - 1][a]);
  }
  const __m256 gy = _mm256_mul_ps(trilinear8(dv, fx, fy, fz), _mm256_set1_ps(h.half_inv_spacing.y));
  for (int n = 0; n < 8; ++n) {
    const int a = 1 + (n & 1), b = 1 + ((n >> 1) & 1), d = 1 + (n >> 2);
    dv[n] = _mm256_sub_ps(at[d + 1][b][a], at[d - 1][b][a]);
  }
  const __m256 gz = _mm256_mul_ps(trilinear8(dv, fx, fy, fz), _mm256_set1_ps(h.half_inv_spacing.z));
  const __m256 len2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(gx, gx), _mm256_mul_ps(gy, gy)),
                                    _mm256_mul_ps(gz, gz));
  const __m256 along = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(gx, _mm256_set1_ps(h.dir.x)),
                                                   _mm256_mul_ps(gy, _mm256_set1_ps(h.dir.y))),
                                     _mm256_mul_ps(gz, _mm256_set1_ps(h.dir.z)));
  const __m256 magnitude = _mm256_andnot_ps(_mm256_set1_ps(-0.0f), along);
  // std::min(x, 1) is x unless 1 < x, as here; x is never NaN (|g.l| <= |g|).
  const __m256 facing =
      _mm256_min_ps(_mm256_div_ps(magnitude, _mm256_sqrt_ps(len2)), _mm256_set1_ps(1.0f));
  const IsoSettings& w = h.w;
  const __m256 lit =
      _mm256_add_ps(_mm256_set1_ps(w.ambient), _mm256_mul_ps(_mm256_set1_ps(w.diffuse), facing));
  // A direction only where 0 < len2 < infinity (dvr_light_terms).
  const __m256 directed = _mm256_and_ps(
      _mm256_cmp_ps(len2, _mm256_setzero_ps(), _CMP_GT_OQ),
      _mm256_cmp_ps(len2, _mm256_set1_ps(std::numeric_limits<float>::infinity()), _CMP_LT_OQ));
  _mm256_store_ps(colour, _mm256_blendv_ps(_mm256_set1_ps(w.ambient + w.diffuse), lit, directed));
  alignas(32) float d[8];
  _mm256_store_ps(d, facing);
  // The highlight where directed, asked for and not below the floor (!(d < floor): not-less-than,
  // unordered true); zero elsewhere. One loop over those lanes, no test per lane.
  const __m256 above = _mm256_cmp_ps(facing, _mm256_set1_ps(h.specular_floor), _CMP_NLT_UQ);
  const unsigned shine =
      lanes & static_cast<unsigned>(_mm256_movemask_ps(_mm256_and_ps(directed, above)));
  _mm256_store_ps(specular, _mm256_setzero_ps());
  for (unsigned todo = shine; todo != 0; todo &= todo - 1u) {
    const int j = __builtin_ctz(todo);
    specular[j] = w.specular * std::pow(d[j], w.shininess);
  }
}

}  // namespace deltacast::detail

#endif  // DELTACAST_WIDE_LANES
