// Internal to deltacast::render: floor of four floats at once in SSE2 (which has no rounding
// instruction), for pixel bounds.
#pragma once

#include <emmintrin.h>

namespace deltacast::detail {

// std::floor of each lane, as an int32; the lanes must be finite and within int32's range. The
// truncation toward zero, stepped down by one where it rose above the value.
inline __m128i floor_lanes(__m128 v) {
  const __m128i t = _mm_cvttps_epi32(v);
  return _mm_add_epi32(t, _mm_castps_si128(_mm_cmpgt_ps(_mm_cvtepi32_ps(t), v)));
}

}  // namespace deltacast::detail
