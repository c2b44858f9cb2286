// The dvr kernels: front-to-back accumulation of transfer-function samples along a ray, scalar and
// four lanes at a time (SSE2); the eight-lane kernel is in dvr_kernels_avx2.cpp.
#include <cassert>
#include <cstdint>
#include <limits>

#include "block_caster.h"
#include "dvr_lanes.h"

namespace deltacast::detail {

namespace {

// Front-to-back accumulation of premultiplied RGBA, four channels at once (over_lanes).
class Accumulator {
 public:
  // `light(s)` returns the sample s lit (or s itself, unshaded).
  template <class Light>
  void add_lookup(const StepTable& table, float value, const Light& light) {
    const StepTable::Entry e = table.entry(value);
    acc_ = over_lanes(acc_, light(table_sample(table.data(), e.i, e.f)));
  }
  float alpha() const { return alpha_of(acc_); }
  Rgba rgba() const {
    alignas(16) float v[4];
    _mm_store_ps(v, acc_);
    return {v[0], v[1], v[2], v[3]};
  }

 private:
  __m128 acc_ = _mm_setzero_ps();
};

}  // namespace

Rgba BlockCaster::cast_dvr(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                           RenderStats& stats) const {
  Accumulator acc;
  std::uint64_t taken = 0;
  const float art = settings_.art_threshold;
  for (std::int64_t k = k_lo; k <= k_hi;) {
    assert(inside(position(r, k), box_lo_, box_hi_));
    const CellSampler::Cell c = locate(r, k);
    if (skipping_) {
      if (const std::uint8_t flag = brick_flag(c); flag != 0) {
        k = skip_end(r, k, k_hi, flag);
        continue;
      }
    }
    ++taken;
    if (shade_) {
      // Only samples that add something are lit: a transparent one adds zero either way.
      acc.add_lookup(table_, sampler_.read(c), [&](__m128 s) {
        return lit_if_seen(s, stats, [&] { return dvr_light(r, k); });
      });
    } else {
      acc.add_lookup(table_, sampler_.read(c), [](const auto& s) { return s; });
    }
    if (acc.alpha() >= art) break;
    ++k;
  }
  stats.samples += taken;
  return acc.rgba();
}

LightTerms BlockCaster::dvr_light(const RaySetup& r, std::int64_t k) const {
  const glm::vec3 g = sampler_.central_differences(locate(r, k));
  return dvr_light_terms(g * half_inv_spacing_, r.dir, settings_.iso, specular_floor_);
}

int BlockCaster::accumulate_batch(const RaySetup& r, std::int64_t k, const std::int32_t* e,
                                  const float* f, int m, unsigned clear, float art, __m128* acc,
                                  bool* done, RenderStats& stats) const {
  if (!shade_) {
    return accumulate_leading(table_.data(), e, f, m, clear, art, acc, done,
                              [](int, __m128 s) { return s; });
  }
  return accumulate_leading(table_.data(), e, f, m, clear, art, acc, done, [&](int b, __m128 s) {
    return lit_if_seen(s, stats, [&] { return dvr_light(r, k + b); });
  });
}

// Samples go four at a time, sample k + j in lane j: their positions, cells, bricks, reads and
// table entries do not depend on the accumulator, so they are computed together, four
// independent chains in the same instructions, and then accumulated in sample order with the
// termination test after each. Only the leading samples of the four that lie in the run and in
// bricks that may contribute are accumulated; the first in a brick that cannot starts a skip,
// and the ones after it were computed for nothing. Each sample's operations are those of
// Accumulator::add_lookup(table_, read(locate(r, k))), lane by lane.
Rgba BlockCaster::cast_dvr_lanes(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                                 RenderStats& stats) const {
  const float t0 = r.t0, dt = dt_;
  const __m128 ox = _mm_set1_ps(r.origin4[0]), oy = _mm_set1_ps(r.origin4[1]),
               oz = _mm_set1_ps(r.origin4[2]);
  const __m128 dx = _mm_set1_ps(r.dir4[0]), dy = _mm_set1_ps(r.dir4[1]),
               dz = _mm_set1_ps(r.dir4[2]);
  const __m128 t0s = _mm_set1_ps(t0), dts = _mm_set1_ps(dt);
  const __m128i clear_below = _mm_set1_epi32(table_.clear_below());
  const __m128 t_lo = _mm_set1_ps(table_.index_lo()), t_scale = _mm_set1_ps(table_.index_scale());
  const __m128 t_last = _mm_set1_ps(table_.index_last());
  const float art = settings_.art_threshold;
  const bool skipping = skipping_;
  // k fits 32 bits (cast() checks), so converting it from 32 bits gives the same float.
  const __m128i lane = _mm_setr_epi32(0, 1, 2, 3);
  const __m128i k_hi4 = _mm_set1_epi32(static_cast<std::int32_t>(k_hi));
  const __m128i lo_x = _mm_set1_epi32(lo_.x), lo_y = _mm_set1_epi32(lo_.y),
                lo_z = _mm_set1_epi32(lo_.z);
  const __m128i bricks_x = _mm_set1_epi32(bricks_x_), bricks_y = _mm_set1_epi32(bricks_y_);
  const std::uint8_t* skip = skip_.data();
  __m128 acc = _mm_setzero_ps();
  std::uint64_t taken = 0;
  std::int64_t k = k_lo;
  for (;;) {
    assert(inside(position(r, k), box_lo_, box_hi_));
    const __m128i kj = _mm_add_epi32(_mm_set1_epi32(static_cast<std::int32_t>(k)), lane);
    const __m128i past = _mm_cmpgt_epi32(kj, k_hi4);
    // Past the run's end the last sample is read again (a read outside the run could fall
    // outside the block), never accumulated.
    const __m128i kc = _mm_or_si128(_mm_and_si128(past, k_hi4), _mm_andnot_si128(past, kj));
    const __m128 t = _mm_add_ps(t0s, _mm_mul_ps(_mm_cvtepi32_ps(kc), dts));
    const CellSampler::Cells4 c =
        sampler_.locate4(_mm_add_ps(ox, _mm_mul_ps(t, dx)), _mm_add_ps(oy, _mm_mul_ps(t, dy)),
                         _mm_add_ps(oz, _mm_mul_ps(t, dz)));
    // Bit j: sample k + j is in the run and, skipping, in a brick that may contribute.
    unsigned keep = ~static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(past))) & 0xfu;
    alignas(16) std::int32_t brick[4];
    if (skipping) {
      const auto axis = [](__m128i cell, __m128i lo) {
        return _mm_srai_epi32(_mm_sub_epi32(cell, lo), MinMaxOctree::kBrickShift);
      };
      const __m128i w = _mm_add_epi32(axis(c.y, lo_y), mul32(axis(c.z, lo_z), bricks_y));
      _mm_store_si128(reinterpret_cast<__m128i*>(brick),
                      _mm_add_epi32(axis(c.x, lo_x), mul32(w, bricks_x)));
      unsigned open = 0;
      for (int b = 0; b < 4; ++b) open |= static_cast<unsigned>(skip[brick[b]] == 0) << b;
      keep &= open;
    }
    // The leading samples to accumulate.
    const int m = __builtin_ctz(~keep);
    bool done = false;
    if (m > 0) {
      // StepTable::lookup of each lane's value: the clamped table position, then the entries.
      __m128 x = _mm_mul_ps(_mm_sub_ps(sampler_.read4(c), t_lo), t_scale);
      x = _mm_min_ps(t_last, _mm_max_ps(_mm_setzero_ps(), x));  // StepTable::entry's clamp
      const __m128i xi = _mm_cvttps_epi32(x);
      alignas(16) float f[4];
      alignas(16) std::int32_t e[4];
      _mm_store_ps(f, _mm_sub_ps(x, _mm_cvtepi32_ps(xi)));
      _mm_store_si128(reinterpret_cast<__m128i*>(e), xi);
      // Samples in the table's leading zero stretch add exactly nothing (acc + w * 0 == acc).
      const unsigned clear = static_cast<unsigned>(
          _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(clear_below, xi))));
      const int j = accumulate_batch(r, k, e, f, m, clear, art, &acc, &done, stats);
      taken += static_cast<std::uint64_t>(j);
      k += j;
    }
    if (done || k > k_hi) break;
    if (m < 4) {
      // Sample k is in a brick that cannot contribute.
      k = skip_end(r, k, k_hi, skip[brick[m]]);
      if (k > k_hi) break;
    }
  }
  stats.samples += taken;
  alignas(16) float rgba[4];
  _mm_store_ps(rgba, acc);
  return {rgba[0], rgba[1], rgba[2], rgba[3]};
}

}  // namespace deltacast::detail
