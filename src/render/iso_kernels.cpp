// The iso kernels: the first crossings of the isovalue along a ray, scalar and with the cell kept
// in SSE2 registers, each crossing refined and shaded.
#include <cassert>
#include <cstdint>

#include "block_caster.h"

namespace deltacast::detail {

// A crossing lies between samples k-1 and k when they fall on different sides of the isovalue.
// Only the side of k-1 is needed to test; its value is read again only to refine a crossing.
// A run of samples inside a node whose whole range lies on the previous sample's side holds no
// crossing, so it is jumped over unread.
Rgba BlockCaster::cast_iso(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                           RenderStats& stats) const {
  const IsoSettings& iso = settings_.iso;
  Rgba acc;
  std::uint64_t taken = 0;
  bool have_prev = false;   // the side of sample k-1 is known
  bool prev_value = false;  // and so is its value, in prev
  bool prev_below = false;
  float prev = 0.0f;
  for (std::int64_t k = k_lo; k <= k_hi;) {
    assert(inside(position(r, k), box_lo_, box_hi_));
    const CellSampler::Cell c = locate(r, k);
    if (skipping_ && have_prev) {
      const std::uint8_t flag = brick_flag(c);
      if (flag != 0 && (flag == kSkipBelow) == prev_below) {
        k = skip_end(r, k, k_hi, flag);
        prev_value = false;
        continue;
      }
    }
    if (!have_prev && k > 0) {
      prev = sampler_.sample(position(r, k - 1));
      prev_below = prev < iso.value;
      have_prev = prev_value = true;
    }
    const float v = sampler_.read(c);
    const bool below = v < iso.value;
    ++taken;
    if (have_prev && prev_below != below && add_crossing(r, k, prev_value, prev, v, &acc, stats))
      break;
    prev = v;
    prev_below = below;
    have_prev = prev_value = true;
    ++k;
  }
  stats.samples += taken;
  return acc;
}

bool BlockCaster::add_crossing(const RaySetup& r, std::int64_t k, bool prev_known, float prev,
                               float v, Rgba* acc, RenderStats& stats) const {
  ++stats.shadings;
  const IsoSettings& iso = settings_.iso;
  if (!prev_known) prev = sampler_.sample(position(r, k - 1));
  const glm::vec3 hit = refine(r, k, prev, v);
  const glm::vec3 gradient = sampler_.quads() ? gradient_lanes(sampler_, hit, half_inv_spacing_)
                                              : voxels_.gradient_index(hit);
  const glm::vec3 colour = shade_surface(gradient, r.dir, iso);
  const float a = iso.opacity;
  *acc = over(*acc, {colour.r * a, colour.g * a, colour.b * a, a});  // front to back
  return acc->a >= settings_.art_threshold;
}

Rgba BlockCaster::cast_iso_lanes(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                                 RenderStats& stats) const {
  const __m128 o = _mm_load_ps(r.origin4), d = _mm_load_ps(r.dir4);
  const float t0 = r.t0, dt = dt_;
  const auto at = [&](std::int64_t k) {
    return _mm_add_ps(o, _mm_mul_ps(_mm_set1_ps(t0 + static_cast<float>(k) * dt), d));
  };
  const float iso = settings_.iso.value;
  const bool skipping = skipping_;
  Rgba acc;
  std::uint64_t taken = 0;
  bool have_prev = false;   // the side of sample k-1 is known
  bool prev_value = false;  // and so is its value, in prev
  bool prev_below = false;
  float prev = 0.0f;
  std::int64_t k = k_lo;
  __m128i cell;
  __m128 frac;
  sampler_.locate_lanes(at(k), &cell, &frac);
  bool done = false;
  while (!done) {
    assert(inside(position(r, k), box_lo_, box_hi_));
    __m128i brick = _mm_setzero_si128();
    std::uint8_t flag = 0;
    if (skipping) {
      brick = brick_lanes(cell);
      flag = brick_flag(brick);
      if (have_prev && flag != 0 && (flag == kSkipBelow) == prev_below) {
        k = skip_end(r, k, k_hi, flag);
        prev_value = false;
        if (k > k_hi) break;
        sampler_.locate_lanes(at(k), &cell, &frac);
        continue;
      }
    }
    if (!have_prev && k > 0) {
      prev = sampler_.sample(position(r, k - 1));
      prev_below = prev < iso;
      have_prev = prev_value = true;
    }
    // The samples up to the next brick, or up to the next change of side: in a brick all on one
    // side (flag != 0) the first sample sets that side and the rest can be skipped, so only
    // bricks with flag 0 are read on.
    for (;;) {
      const float v = _mm_cvtss_f32(sampler_.read_lanes(cell, frac));
      const bool below = v < iso;
      ++taken;
      const bool crossed = have_prev && prev_below != below;
      if (crossed && add_crossing(r, k, prev_value, prev, v, &acc, stats)) {
        done = true;
        break;
      }
      prev = v;
      prev_below = below;
      have_prev = prev_value = true;
      if (++k > k_hi) {
        done = true;
        break;
      }
      sampler_.locate_lanes(at(k), &cell, &frac);
      if (skipping &&
          (crossed || flag != 0 ||
           _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(brick_lanes(cell), brick))) != 0xf)) {
        break;
      }
    }
  }
  stats.samples += taken;
  return acc;
}

// The crossing between samples k-1 (value a) and k (value b): a linear estimate improved by one
// step of regula falsi on the interpolated field.
glm::vec3 BlockCaster::refine(const RaySetup& r, std::int64_t k, float a, float b) const {
  const float iso = settings_.iso.value;
  const float t_a = r.t0 + static_cast<float>(k - 1) * dt_;
  float lo = 0.0f, hi = 1.0f, f_lo = a - iso, f_hi = b - iso;
  float f = f_lo / (f_lo - f_hi);
  const float v = sampler_.sample(r.u_origin + (t_a + f * dt_) * r.u_dir) - iso;
  if ((v < 0.0f) == (f_lo < 0.0f)) {
    lo = f;
    f_lo = v;
  } else {
    hi = f;
    f_hi = v;
  }
  if (f_lo != f_hi) f = lo + (hi - lo) * f_lo / (f_lo - f_hi);
  return r.u_origin + (t_a + f * dt_) * r.u_dir;
}

}  // namespace deltacast::detail
