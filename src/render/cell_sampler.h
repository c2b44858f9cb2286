// Internal to deltacast::render: the one trilinear interpolation of a block's voxels that every
// sample of the caster goes through, in scalar form and in the lane forms the vector kernels use
// (each lane's operations those of the scalar read, in its order, so the bits agree).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

#include <emmintrin.h>

// The caster's loops are written for SSE2 registers (every x86-64 processor has them), its scalar
// reads kept beside them for the cases the lanes do not cover and as their tests' reference.
#if !defined(__SSE2__)
#error "deltacast's ray caster needs SSE2 (x86-64)"
#endif

#include "deltacast/voxel_block.h"

namespace deltacast::detail {

// The low 32 bits of a * b per lane, for b the same in every lane (SSE2 has no pmulld).
inline __m128i mul32(__m128i a, __m128i b) {
  const __m128i even = _mm_mul_epu32(a, b), odd = _mm_mul_epu32(_mm_srli_epi64(a, 32), b);
  return _mm_unpacklo_epi32(_mm_shuffle_epi32(even, _MM_SHUFFLE(0, 0, 2, 0)),
                            _mm_shuffle_epi32(odd, _MM_SHUFFLE(0, 0, 2, 0)));
}

// The trilinear interpolation of a cell's eight corner values, corner n at (n & 1, (n >> 1) & 1,
// n >> 2) of the cell, with the fractions (fx, fy, fz): along x, then y, then z, each step
// a + f * (b - a). Every scalar read of the caster goes through it; the lane forms below do its
// operations in its order per lane.
inline float trilinear(const float* v, float fx, float fy, float fz) {
  const auto lerp = [](float f, float a, float b) { return a + f * (b - a); };
  const float c00 = lerp(fx, v[0], v[1]), c10 = lerp(fx, v[2], v[3]);
  const float c01 = lerp(fx, v[4], v[5]), c11 = lerp(fx, v[6], v[7]);
  return lerp(fz, lerp(fy, c00, c10), lerp(fy, c01, c11));
}

// trilinear in lane 0 for corner values given in pairs along x: `a` holds the pairs (x, x + 1) of
// the rows (y, z) and (y + 1, z), `b` those of (y, z + 1) and (y + 1, z + 1); the fractions in
// lane 0 (at least) of fx, fy and fz. The four x steps in one register, then the two y ones, then
// z.
inline __m128 trilinear_pairs(__m128 a, __m128 b, __m128 fx, __m128 fy, __m128 fz) {
  const __m128 lo = _mm_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0));  // c00 c10 c01 c11 at x
  const __m128 hi = _mm_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1));  // and at x + 1
  const __m128 cx = _mm_add_ps(lo, _mm_mul_ps(fx, _mm_sub_ps(hi, lo)));
  const __m128 y0 = _mm_shuffle_ps(cx, cx, _MM_SHUFFLE(2, 0, 2, 0));     // c00 c01
  const __m128 y1 = _mm_shuffle_ps(cx, cx, _MM_SHUFFLE(3, 1, 3, 1));     // c10 c11
  const __m128 cy = _mm_add_ps(y0, _mm_mul_ps(fy, _mm_sub_ps(y1, y0)));  // c0 c1
  const __m128 c1 = _mm_shuffle_ps(cy, cy, 0x55);
  return _mm_add_ss(cy, _mm_mul_ss(fz, _mm_sub_ss(c1, cy)));
}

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

  // The same cell as locate(u), kept in vector registers for the inner loops: the cell's global
  // index in lanes 0-2 of `cell` (lane 3 zero) and the fraction in lanes 0-2 of `frac`.
  void locate_lanes(__m128 u, __m128i* cell, __m128* frac) const {
    const __m128 c = _mm_min_ps(hi4_, _mm_max_ps(_mm_setzero_ps(), u));
    const __m128 i = _mm_min_ps(cap4_, _mm_cvtepi32_ps(_mm_cvttps_epi32(c)));
    *frac = _mm_sub_ps(c, i);
    *cell = _mm_cvttps_epi32(i);
  }

  // True when a cell's two x corners are adjacent floats (dims.x >= 2), what read_lanes needs.
  bool pairs() const { return dx_ == 1; }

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
    return trilinear_pairs(r0, r1, _mm_shuffle_ps(frac, frac, 0x00),
                           _mm_shuffle_ps(frac, frac, 0x55), _mm_shuffle_ps(frac, frac, 0xaa));
  }
  // Four samples at once, sample j in lane j of every register (structure of arrays).
  struct Cells4 {
    __m128i x, y, z;    // the cell's global index per axis
    __m128 fx, fy, fz;  // the fraction within it
  };

  // locate_lanes for four positions given per axis: lane j of each result is what locate_lanes
  // gives for the position (ux, uy, uz) of lane j, by the same operations in the same order.
  Cells4 locate4(__m128 ux, __m128 uy, __m128 uz) const {
    Cells4 c;
    locate_axis(ux, hi4_x_, cap4_x_, &c.x, &c.fx);
    locate_axis(uy, hi4_y_, cap4_y_, &c.y, &c.fy);
    locate_axis(uz, hi4_z_, cap4_z_, &c.z, &c.fz);
    return c;
  }

  // True when read4 applies: pairs(), and every index inside the block fits 32 bits.
  bool quads() const { return pairs() && count_ < (std::ptrdiff_t{1} << 31); }

  // read_lanes for the four cells, lane j for cell j, bit for bit: the same interpolations of
  // the same corner values in the same order, done for four cells at once. Requires quads() and
  // every cell inside the block.
  __m128 read4(const Cells4& c) const {
    // The offset of each cell's corner from the block's first voxel, in 32 bits: the local
    // coordinates are non-negative and the offset is below count_.
    const __m128i w =
        _mm_add_epi32(_mm_sub_epi32(c.y, lo4_y_), mul32(_mm_sub_epi32(c.z, lo4_z_), size4_y_));
    const __m128i i = _mm_add_epi32(_mm_sub_epi32(c.x, lo4_x_), mul32(w, size4_x_));
    alignas(16) std::int32_t at[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(at), i);
    __m128 r0[4], r1[4];  // per cell: rows (y, z), (y + 1, z) and (y, z + 1), (y + 1, z + 1)
    for (int j = 0; j < 4; ++j) {
      const float* p = base_ + at[j];
      r0[j] = _mm_loadh_pi(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p))),
                           reinterpret_cast<const __m64*>(p + dy_));
      r1[j] =
          _mm_loadh_pi(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + dz_))),
                       reinterpret_cast<const __m64*>(p + dz_ + dy_));
    }
    // Per corner, the four cells' values: v000 v100 v010 v110, and v001 v101 v011 v111.
    _MM_TRANSPOSE4_PS(r0[0], r0[1], r0[2], r0[3]);
    _MM_TRANSPOSE4_PS(r1[0], r1[1], r1[2], r1[3]);
    const auto lerp = [](__m128 f, __m128 a, __m128 b) {
      return _mm_add_ps(a, _mm_mul_ps(f, _mm_sub_ps(b, a)));
    };
    const __m128 c00 = lerp(c.fx, r0[0], r0[1]), c10 = lerp(c.fx, r0[2], r0[3]);
    const __m128 c01 = lerp(c.fx, r1[0], r1[1]), c11 = lerp(c.fx, r1[2], r1[3]);
    const __m128 c0 = lerp(c.fy, c00, c10), c1 = lerp(c.fy, c01, c11);
    return lerp(c.fz, c0, c1);
  }

  // What vector code elsewhere needs to read the block as read4 does: the first voxel, the
  // strides of y and z, the block's lo corner and size, and locate's clamp (hi) and cap per axis.
  struct Layout {
    const float* base;
    std::int32_t dy, dz;
    glm::ivec3 lo, size, cap;
    glm::vec3 hi;
  };
  Layout layout() const {
    return {base_, static_cast<std::int32_t>(dy_), static_cast<std::int32_t>(dz_), lo_,
            size_, {cap_x_, cap_y_, cap_z_},       {hi_x_, hi_y_, hi_z_}};
  }

  float read(const Cell& c) const {
    const float* p = base_ + (offset0_ + c.x + c.y * sy_ + c.z * sz_);
    const float corners[8] = {p[0],   p[dx_],       p[dy_],       p[dy_ + dx_],
                              p[dz_], p[dz_ + dx_], p[dz_ + dy_], p[dz_ + dy_ + dx_]};
    return trilinear(corners, c.fx, c.fy, c.fz);
  }

  // The gradient of the field at a located position, in index units and doubled (no 0.5): the
  // trilinear interpolation, with the position's fractions, of every cell corner's central
  // differences v[i + 1] - v[i - 1] along each axis, the neighbours' indices clamped to the volume.
  // Inside the volume this is the central difference, one voxel either side, of the interpolated
  // field itself (a shift by one voxel keeps the fractions); at its faces it is one-sided. Reads
  // voxels from cell - 1 to cell + 2 on each axis.
  glm::vec3 central_differences(const Cell& c) const {
    if (c.x >= 1 && c.y >= 1 && c.z >= 1 && c.x + 3 <= dims_.x && c.y + 3 <= dims_.y &&
        c.z + 3 <= dims_.z) {
      return central_differences_inside(c);
    }
    // Offsets of the voxels cell - 1 .. cell + 2 along each axis (index 1 is the cell's corner).
    std::ptrdiff_t ox[4], oy[4], oz[4];
    for (int i = 0; i < 4; ++i) {
      ox[i] = std::clamp(c.x - 1 + i, 0, dims_.x - 1);
      oy[i] = std::clamp(c.y - 1 + i, 0, dims_.y - 1) * sy_;
      oz[i] = std::clamp(c.z - 1 + i, 0, dims_.z - 1) * sz_;
    }
    // A dims-1 axis has one corner (read() steps by 0 there): its second corner is its first.
    if (dx_ == 0) ox[2] = ox[1];
    if (dy_ == 0) oy[2] = oy[1];
    if (dz_ == 0) oz[2] = oz[1];
    const float* p = base_ + offset0_;
    const auto v = [&](int i, int j, int k) { return p[ox[i] + oy[j] + oz[k]]; };
    // Corner (a, b, d) of the cell, each 0 or 1, its differences along x, y and z.
    float gx[8], gy[8], gz[8];
    for (int n = 0; n < 8; ++n) {
      const int a = 1 + (n & 1), b = 1 + ((n >> 1) & 1), d = 1 + (n >> 2);
      gx[n] = v(a + 1, b, d) - v(a - 1, b, d);
      gy[n] = v(a, b + 1, d) - v(a, b - 1, d);
      gz[n] = v(a, b, d + 1) - v(a, b, d - 1);
    }
    return {trilinear(gx, c.fx, c.fy, c.fz), trilinear(gy, c.fx, c.fy, c.fz),
            trilinear(gz, c.fx, c.fy, c.fz)};
  }

  // central_differences for a cell whose neighbours are all inside the volume (no clamping), bit
  // for bit: the same differences, each interpolated as read_lanes interpolates corner values.
  glm::vec3 central_differences_inside(const Cell& c) const {
    const float* p = base_ + (offset0_ + c.x + c.y * sy_ + c.z * sz_);
    const std::ptrdiff_t y = sy_, z = sz_;
    // The pair of voxels (x, x + 1) of a row.
    const auto pairs = [](const float* a, const float* b) {
      return _mm_loadh_pi(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(a))),
                          reinterpret_cast<const __m64*>(b));
    };
    // Per axis, the differences at the corners (x, y, z) (x + 1, y, z) (x, y + 1, z)
    // (x + 1, y + 1, z) in `a` and the same at z + 1 in `b`.
    const auto along_x = [&](const float* row0, const float* row1) {
      const __m128 l0 = _mm_loadu_ps(row0 - 1), l1 = _mm_loadu_ps(row1 - 1);
      return _mm_sub_ps(_mm_shuffle_ps(l0, l1, _MM_SHUFFLE(3, 2, 3, 2)),
                        _mm_shuffle_ps(l0, l1, _MM_SHUFFLE(1, 0, 1, 0)));
    };
    const __m128 xa = along_x(p, p + y), xb = along_x(p + z, p + z + y);
    const __m128 ya = _mm_sub_ps(pairs(p + y, p + 2 * y), pairs(p - y, p));
    const __m128 yb = _mm_sub_ps(pairs(p + z + y, p + z + 2 * y), pairs(p + z - y, p + z));
    const __m128 za = _mm_sub_ps(pairs(p + z, p + z + y), pairs(p - z, p - z + y));
    const __m128 zb = _mm_sub_ps(pairs(p + 2 * z, p + 2 * z + y), pairs(p, p + y));
    const __m128 fx = _mm_set1_ps(c.fx), fy = _mm_set1_ps(c.fy), fz = _mm_set1_ps(c.fz);
    const auto lerp = [&](__m128 a, __m128 b) {
      return _mm_cvtss_f32(trilinear_pairs(a, b, fx, fy, fz));
    };
    return {lerp(xa, xb), lerp(ya, yb), lerp(za, zb)};
  }

  glm::ivec3 cell(const glm::vec3& u, glm::vec3* frac) const {
    const Cell c = locate(u.x, u.y, u.z);
    *frac = {c.fx, c.fy, c.fz};
    return {c.x, c.y, c.z};
  }

  float at(const glm::ivec3& cell, const glm::vec3& f) const {
    return read({cell.x, cell.y, cell.z, f.x, f.y, f.z});
  }

  float sample(const glm::vec3& u) const { return read(locate(u.x, u.y, u.z)); }

 private:
  const float* base_ = nullptr;
  std::ptrdiff_t offset0_ = 0;  // minus the offset of the box's lo corner
  std::ptrdiff_t sy_ = 0, sz_ = 0, dx_ = 0, dy_ = 0, dz_ = 0;
  float hi_x_ = 0.0f, hi_y_ = 0.0f, hi_z_ = 0.0f;
  int cap_x_ = 0, cap_y_ = 0, cap_z_ = 0;
  // One axis of locate_lanes, four positions at once.
  static void locate_axis(__m128 u, __m128 hi, __m128 cap, __m128i* cell, __m128* frac) {
    const __m128 c = _mm_min_ps(hi, _mm_max_ps(_mm_setzero_ps(), u));
    const __m128 i = _mm_min_ps(cap, _mm_cvtepi32_ps(_mm_cvttps_epi32(c)));
    *frac = _mm_sub_ps(c, i);
    *cell = _mm_cvttps_epi32(i);
  }
  __m128 hi4_ = _mm_setzero_ps(), cap4_ = _mm_setzero_ps();
  // Per axis, in every lane: hi and cap as above, the block's lo corner and size.
  __m128 hi4_x_ = _mm_setzero_ps(), hi4_y_ = _mm_setzero_ps(), hi4_z_ = _mm_setzero_ps();
  __m128 cap4_x_ = _mm_setzero_ps(), cap4_y_ = _mm_setzero_ps(), cap4_z_ = _mm_setzero_ps();
  __m128i lo4_x_ = _mm_setzero_si128(), lo4_y_ = _mm_setzero_si128(), lo4_z_ = _mm_setzero_si128();
  __m128i size4_x_ = _mm_setzero_si128(), size4_y_ = _mm_setzero_si128();
  std::ptrdiff_t count_ = 0;  // voxels in the block
  glm::ivec3 lo_{0}, size_{0};
  glm::ivec3 dims_{0};  // the volume's
};

}  // namespace deltacast::detail
