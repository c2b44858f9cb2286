// Internal to deltacast::render: what the four- and eight-lane dvr kernels share, the lit sample
// and the in-order accumulation of a batch. Internal linkage: the eight-lane file is compiled for
// AVX2, and its copies must not stand in for the others.
#pragma once

#include <cstddef>
#include <cstdint>

#include <emmintrin.h>

#include "deltacast/ray_caster.h"
#include "deltacast/transfer_function.h"
#include "shading.h"

namespace deltacast::detail {
namespace {

// A premultiplied sample in a register lit by the headlight's terms: light_premultiplied's
// operations on the colour lanes (rgb * colour + alpha * specular, then the smaller of that and
// alpha), alpha kept.
inline __m128 lit_sample(__m128 s, const detail::LightTerms& t) {
  const __m128 alpha = _mm_shuffle_ps(s, s, 0xff);
  const __m128 rgb = _mm_min_ps(
      _mm_add_ps(_mm_mul_ps(s, _mm_set1_ps(t.colour)), _mm_mul_ps(alpha, _mm_set1_ps(t.specular))),
      alpha);
  const __m128 colour_lanes = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
  return _mm_or_ps(_mm_and_ps(colour_lanes, rgb), _mm_andnot_ps(colour_lanes, s));
}

inline float alpha_of(__m128 s) {
  return _mm_cvtss_f32(_mm_shuffle_ps(s, s, 0xff));
}

// Shaded dvr: s lit by the terms `terms()` gives, counted in stats, when it adds something; a
// transparent sample adds zero either way and is neither lit nor counted.
template <class Terms>
inline __m128 lit_if_seen(__m128 s, RenderStats& stats, const Terms& terms) {
  if (!(alpha_of(s) > 0.0f)) return s;
  ++stats.shadings;
  return lit_sample(s, terms());
}

// StepTable::lookup's sample between entries i and i + 1 with weight f, four channels at once;
// `entries` is StepTable::data().
inline __m128 table_sample(const float* entries, std::ptrdiff_t i, float f) {
  const float* p = entries + 4 * i;
  const __m128 lo = _mm_loadu_ps(p), hi = _mm_loadu_ps(p + 4);
  return _mm_add_ps(lo, _mm_mul_ps(_mm_set1_ps(f), _mm_sub_ps(hi, lo)));
}

// over() (image.h) of the accumulated acc in front of the premultiplied sample s, four channels
// at once: acc + (1 - acc.a) * s per channel.
inline __m128 over_lanes(__m128 acc, __m128 s) {
  return _mm_add_ps(acc,
                    _mm_mul_ps(_mm_sub_ps(_mm_set1_ps(1.0f), _mm_shuffle_ps(acc, acc, 0xff)), s));
}

// The accumulation of a batch of samples (cast_dvr_lanes and cast_dvr_lanes8): the leading m,
// in order, but for those marked in `clear`, which add nothing; sample b's table entries are e[b]
// and e[b] + 1 of `entries` (StepTable::data()) with weight f[b] (StepTable::lookup). Returns the
// samples taken: m, or up to the one whose opacity reached `art`, which sets *done. `light(b, s)`
// returns sample b's s lit (shaded dvr) or s itself.
template <class Light>
inline int accumulate_leading(const float* entries, const std::int32_t* e, const float* f, int m,
                              unsigned clear, float art, __m128* acc, bool* done,
                              const Light& light) {
  __m128 a = *acc;
  int taken = m;
  for (unsigned todo = ((1u << m) - 1u) & ~clear; todo != 0; todo &= todo - 1u) {
    const int b = __builtin_ctz(todo);
    a = over_lanes(a, light(b, table_sample(entries, e[b], f[b])));
    if (alpha_of(a) >= art) {
      *done = true;
      taken = b + 1;
      break;
    }
  }
  *acc = a;
  return taken;
}

// accumulate_leading unshaded, with the same result bit for bit, without its per-sample branches:
// every one of the leading m samples is accumulated, those marked in `clear` too, since they are
// exactly zero (their entries are) and acc + (1 - acc.a) * 0 is acc (acc is never -0). Opacity
// never decreases along the ray (acc.a + (1 - acc.a) * s.a with 0 <= s.a, rounding monotone), so
// when the batch's last sample leaves it below `art` none before reached it; otherwise the batch is
// accumulated again with the termination test after each sample. A batch that is all clear only
// advances.
inline int accumulate_leading_unshaded(const float* entries, const std::int32_t* e, const float* f,
                                       int m, unsigned clear, float art, __m128* acc, bool* done) {
  const unsigned leading = (1u << m) - 1u;
  if ((clear & leading) == leading) return m;
  __m128 a = *acc;
  for (int b = 0; b < m; ++b) a = over_lanes(a, table_sample(entries, e[b], f[b]));
  if (alpha_of(a) < art) {
    *acc = a;
    return m;
  }
  return accumulate_leading(entries, e, f, m, clear, art, acc, done,
                            [](int, __m128 s) { return s; });
}

// Sample b of a batch lit by its terms: table_sample, then lit_sample.
inline __m128 lit_table_sample(const float* entries, const std::int32_t* e, const float* f,
                               const float* colour, const float* specular, int b) {
  return lit_sample(table_sample(entries, e[b], f[b]), detail::LightTerms{colour[b], specular[b]});
}

// The end of accumulate_leading_lit once `a` holds *acc with all m lit samples added: the batch
// taken whole while `a` stays below `art`, its lit samples counted at once; otherwise the batch
// again sample by sample up to the termination, each lit sample counted as it is taken.
inline int settle_lit(const float* entries, const std::int32_t* e, const float* f, int m,
                      unsigned clear, unsigned lit, const float* colour, const float* specular,
                      float art, __m128 a, __m128* acc, bool* done, RenderStats& stats) {
  if (alpha_of(a) < art) {
    *acc = a;
    stats.shadings += static_cast<std::uint64_t>(__builtin_popcount(lit));
    return m;
  }
  return accumulate_leading(entries, e, f, m, clear, art, acc, done, [&](int b, __m128 s) {
    return lit_if_seen(s, stats, [&] { return detail::LightTerms{colour[b], specular[b]}; });
  });
}

// accumulate_leading shaded, with the same result and count bit for bit, without its per-sample
// branches: `lit` marks the leading samples with some opacity (those outside `clear` whose alpha
// is above zero), colour[b] and specular[b] the terms of sample b (finite in every lane). Every
// one of the leading m samples is lit and accumulated: a sample of zero opacity is all zero
// (premultiplied, the table's colours non-negative, so +0), lit it stays +0 (+0 * colour +
// 0 * specular, at most 0), and acc + (1 - acc.a) * 0 is acc. As in
// accumulate_leading_unshaded, one termination test for the batch (settle_lit).
inline int accumulate_leading_lit(const float* entries, const std::int32_t* e, const float* f,
                                  int m, unsigned clear, unsigned lit, const float* colour,
                                  const float* specular, float art, __m128* acc, bool* done,
                                  RenderStats& stats) {
  __m128 a = *acc;
  for (int b = 0; b < m; ++b)
    a = over_lanes(a, lit_table_sample(entries, e, f, colour, specular, b));
  return settle_lit(entries, e, f, m, clear, lit, colour, specular, art, a, acc, done, stats);
}

}  // namespace
}  // namespace deltacast::detail
