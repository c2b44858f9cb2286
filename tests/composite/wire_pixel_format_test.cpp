// The pixel conversions of the wire formats, against known bit patterns and against oracles that
// compute the same roundings a different way (in double, by search over every half value).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "deltacast/check.h"
#include "deltacast/wire_format.h"

namespace deltacast {
namespace {

// The value of a binary16 bit pattern from its definition, in double.
double half_value(std::uint16_t h) {
  const int exponent = (h >> 10) & 0x1F;
  const int mantissa = h & 0x3FF;
  const double magnitude = exponent == 0 ? std::ldexp(mantissa, -24)
                           : exponent == 31
                               ? (mantissa == 0 ? std::numeric_limits<double>::infinity()
                                                : std::numeric_limits<double>::quiet_NaN())
                               : std::ldexp(1024 + mantissa, exponent - 25);
  return (h & 0x8000) != 0 ? -magnitude : magnitude;
}

// Round to nearest, ties to even, by search: the positive finite halves 0 .. 0x7BFF are in
// increasing order of value, and one more step (0x7C00) is infinity, reached at 65520.
std::uint16_t half_by_search(float x) {
  const double v = std::abs(double{x});
  const std::uint16_t sign = std::signbit(x) ? 0x8000 : 0;
  if (v >= 65520.0) return static_cast<std::uint16_t>(sign | 0x7C00);
  std::uint16_t lo = 0, hi = 0x7BFF;  // half_value(lo) <= v < half_value(hi + 1)
  while (lo < hi) {
    const auto mid = static_cast<std::uint16_t>((lo + hi + 1) / 2);
    if (half_value(mid) <= v) {
      lo = mid;
    } else {
      hi = static_cast<std::uint16_t>(mid - 1);
    }
  }
  const double below = half_value(lo);
  const double above = lo == 0x7BFF ? 65536.0 : half_value(static_cast<std::uint16_t>(lo + 1));
  const double down = v - below, up = above - v;
  const bool round_up = up < down || (up == down && (lo & 1) != 0);
  return static_cast<std::uint16_t>(sign | (round_up ? lo + 1 : lo));
}

TEST(WirePixelFormat, ParseAndName) {
  for (WirePixelFormat f :
       {WirePixelFormat::Float32, WirePixelFormat::Half, WirePixelFormat::Unorm8}) {
    EXPECT_EQ(parse_wire_pixel_format(to_string(f)), f);
  }
  EXPECT_EQ(to_string(WirePixelFormat::Half), "half");
  EXPECT_EQ(wire_pixel_bytes(WirePixelFormat::Float32), 16u);
  EXPECT_EQ(wire_pixel_bytes(WirePixelFormat::Half), 8u);
  EXPECT_EQ(wire_pixel_bytes(WirePixelFormat::Unorm8), 4u);
  EXPECT_EQ(wire_pixel_bytes(WirePixelFormat::Float32), kFragmentPixelBytes);
  EXPECT_EQ(parse_wire_pixel_format("Half"), WirePixelFormat::Half);  // without regard to case
  for (const char* bad : {"", "float", "unorm16", "float32 "}) {
    try {
      parse_wire_pixel_format(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const UserError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(std::string("'") + bad + "'"), std::string::npos) << message;
      EXPECT_NE(message.find("float32, half or unorm8"), std::string::npos) << message;
    }
  }
}

TEST(Half, KnownBitPatterns) {
  EXPECT_EQ(half_from_float(0.0f), 0x0000u);
  EXPECT_EQ(half_from_float(-0.0f), 0x8000u);
  EXPECT_EQ(half_from_float(1.0f), 0x3C00u);
  EXPECT_EQ(half_from_float(-1.0f), 0xBC00u);
  EXPECT_EQ(half_from_float(0.5f), 0x3800u);
  EXPECT_EQ(half_from_float(2.0f), 0x4000u);
  EXPECT_EQ(half_from_float(65504.0f), 0x7BFFu);     // largest finite
  EXPECT_EQ(half_from_float(0x1p-14f), 0x0400u);     // smallest normal
  EXPECT_EQ(half_from_float(0x1p-24f), 0x0001u);     // smallest subnormal
  EXPECT_EQ(half_from_float(0x3FFp-24f), 0x03FFu);   // largest subnormal
  EXPECT_EQ(half_from_float(1.0f / 3.0f), 0x3555u);  // 0x3555 = 0.333251953125
  EXPECT_EQ(half_from_float(std::numeric_limits<float>::infinity()), 0x7C00u);
  EXPECT_EQ(half_from_float(-std::numeric_limits<float>::infinity()), 0xFC00u);
  EXPECT_EQ(half_from_float(1e10f), 0x7C00u);
  EXPECT_EQ(half_from_float(std::numeric_limits<float>::denorm_min()), 0x0000u);

  EXPECT_EQ(float_from_half(0x3C00), 1.0f);
  EXPECT_EQ(float_from_half(0x3800), 0.5f);
  EXPECT_EQ(float_from_half(0x7BFF), 65504.0f);
  EXPECT_EQ(float_from_half(0x0001), 0x1p-24f);
  EXPECT_EQ(float_from_half(0x8001), -0x1p-24f);
  EXPECT_EQ(float_from_half(0x7C00), std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::signbit(float_from_half(0x8000)));
}

TEST(Half, TiesRoundToEven) {
  // 1 + 2^-11 lies halfway between 1 (0x3C00, even) and 1 + 2^-10 (0x3C01): down to even.
  EXPECT_EQ(half_from_float(1.0f + 0x1p-11f), 0x3C00u);
  // 1 + 3 * 2^-11 lies halfway between 0x3C01 (odd) and 0x3C02: up to even.
  EXPECT_EQ(half_from_float(1.0f + 3 * 0x1p-11f), 0x3C02u);
  // Just off the ties, the nearer neighbour wins.
  EXPECT_EQ(half_from_float(std::nextafter(1.0f + 0x1p-11f, 2.0f)), 0x3C01u);
  EXPECT_EQ(half_from_float(std::nextafter(1.0f + 3 * 0x1p-11f, 0.0f)), 0x3C01u);
  // Subnormal ties: 2^-25 between 0 and 0x0001 goes to 0; 3 * 2^-25 between 1 and 2 goes to 2.
  EXPECT_EQ(half_from_float(0x1p-25f), 0x0000u);
  EXPECT_EQ(half_from_float(std::nextafter(0x1p-25f, 1.0f)), 0x0001u);
  EXPECT_EQ(half_from_float(3 * 0x1p-25f), 0x0002u);
  EXPECT_EQ(half_from_float(5 * 0x1p-25f), 0x0002u);
  // A carry out of the mantissa: the largest subnormal plus half a step is the smallest normal.
  EXPECT_EQ(half_from_float(0x7FFp-25f), 0x0400u);
  // 65520 is halfway from 65504 (odd mantissa) to 65536, which is out of range: infinity.
  EXPECT_EQ(half_from_float(65520.0f), 0x7C00u);
  EXPECT_EQ(half_from_float(std::nextafter(65520.0f, 0.0f)), 0x7BFFu);
}

TEST(Half, NanStaysNan) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const float x : {nan, -nan, std::bit_cast<float>(0x7F800001u),  // signalling, low payload
                        std::bit_cast<float>(0xFFC00000u)}) {
    const std::uint16_t h = half_from_float(x);
    EXPECT_EQ(h & 0x7C00u, 0x7C00u);
    EXPECT_NE(h & 0x03FFu, 0u);
    EXPECT_EQ((h & 0x8000u) != 0, std::signbit(x));
    EXPECT_TRUE(std::isnan(float_from_half(h)));
  }
}

TEST(Half, EveryHalfDecodesExactlyAndEncodesBack) {
  for (std::uint32_t i = 0; i <= 0xFFFF; ++i) {
    const auto h = static_cast<std::uint16_t>(i);
    const float f = float_from_half(h);
    const double expected = half_value(h);
    if (std::isnan(expected)) {
      ASSERT_TRUE(std::isnan(f)) << std::hex << i;
      continue;
    }
    ASSERT_EQ(double{f}, expected) << std::hex << i;
    ASSERT_EQ(std::signbit(f), (i & 0x8000u) != 0) << std::hex << i;
    ASSERT_EQ(half_from_float(f), h) << std::hex << i;
  }
}

TEST(Half, EncodingMatchesTheSearchOracle) {
  std::vector<float> xs;
  // Every midpoint between neighbouring positive finite halves (a float: halves have 11 bits)
  // and its two float neighbours, which is where roundings go wrong.
  for (std::uint16_t h = 0; h < 0x7BFF; ++h) {
    const auto mid =
        static_cast<float>((half_value(h) + half_value(static_cast<std::uint16_t>(h + 1))) / 2.0);
    xs.insert(xs.end(), {mid, std::nextafter(mid, 0.0f), std::nextafter(mid, 1e9f)});
  }
  // A sweep of float bit patterns from 0 to past the overflow threshold, and below the smallest
  // subnormal half.
  for (std::uint32_t bits = 0; bits < 0x47900000u; bits += 997)
    xs.push_back(std::bit_cast<float>(bits));
  for (std::uint32_t bits = 0x32F00000u; bits < 0x33900000u; bits += 3) {
    xs.push_back(std::bit_cast<float>(bits));
  }
  for (const float x : xs) {
    ASSERT_EQ(half_from_float(x), half_by_search(x)) << x;
    ASSERT_EQ(half_from_float(-x), half_by_search(-x)) << -x;
  }
}

TEST(Half, RoundTripRelativeErrorIsAtMostTwoToTheMinusEleven) {
  // Normal range: |x - rounded| <= 2^-11 |x|; subnormal range: <= 2^-25 absolute.
  for (std::uint32_t bits = 0; bits < 0x477FF000u; bits += 211) {
    const float x = std::bit_cast<float>(bits);
    const double error = std::abs(double{float_from_half(half_from_float(x))} - double{x});
    if (x >= 0x1p-14f) {
      ASSERT_LE(error, 0x1p-11 * double{x}) << x;
    } else {
      ASSERT_LE(error, 0x1p-25) << x;
    }
  }
}

TEST(Unorm8, KnownValues) {
  EXPECT_EQ(unorm8_from_float(0.0f), 0u);
  EXPECT_EQ(unorm8_from_float(1.0f), 255u);
  EXPECT_EQ(unorm8_from_float(0.5f), 128u);  // 127.5: ties away from zero
  EXPECT_EQ(unorm8_from_float(std::nextafter(0.5f, 0.0f)), 127u);
  EXPECT_EQ(unorm8_from_float(0.25f), 64u);  // 63.75
  EXPECT_EQ(unorm8_from_float(0.5f / 255.0f), 1u);
  EXPECT_EQ(unorm8_from_float(std::nextafter(0.5f / 255.0f, 0.0f)), 0u);
  EXPECT_EQ(float_from_unorm8(0), 0.0f);
  EXPECT_EQ(float_from_unorm8(255), 1.0f);
  EXPECT_EQ(float_from_unorm8(51), 0.2f);
}

TEST(Unorm8, Clamps) {
  EXPECT_EQ(unorm8_from_float(-0.0f), 0u);
  EXPECT_EQ(unorm8_from_float(-0.3f), 0u);
  EXPECT_EQ(unorm8_from_float(-std::numeric_limits<float>::infinity()), 0u);
  EXPECT_EQ(unorm8_from_float(1.7f), 255u);
  EXPECT_EQ(unorm8_from_float(std::nextafter(1.0f, 2.0f)), 255u);
  EXPECT_EQ(unorm8_from_float(std::numeric_limits<float>::infinity()), 255u);
  EXPECT_EQ(unorm8_from_float(std::numeric_limits<float>::quiet_NaN()), 0u);
}

TEST(Unorm8, EveryCodeRoundTripsAndTiesGoUp) {
  for (int q = 0; q <= 255; ++q) {
    const auto code = static_cast<std::uint8_t>(q);
    ASSERT_EQ(unorm8_from_float(float_from_unorm8(code)), code);
    // The float nearest the tie (q + 0.5) / 255 sits on one side of it; each side is checked.
    if (q < 255) {
      const double tie = (q + 0.5) / 255.0;
      const auto near_tie = static_cast<float>(tie);
      const int expected = double{near_tie} >= tie ? q + 1 : q;
      ASSERT_EQ(unorm8_from_float(near_tie), expected) << q;
      ASSERT_EQ(unorm8_from_float(std::nextafter(near_tie, 0.0f)),
                double{std::nextafter(near_tie, 0.0f)} >= tie ? q + 1 : q);
      ASSERT_EQ(unorm8_from_float(std::nextafter(near_tie, 1.0f)),
                double{std::nextafter(near_tie, 1.0f)} >= tie ? q + 1 : q);
    }
  }
}

TEST(Unorm8, RoundTripErrorIsAtMostOneOver510) {
  // Every float in [0, 1] below 2^-8 in steps, and every 37th above: the decoded value is within
  // 1/510 of the input, plus half an ulp (<= 2^-25) from rounding q / 255 to float.
  const std::uint32_t one = std::bit_cast<std::uint32_t>(1.0f);
  for (std::uint32_t bits = 0; bits <= one; bits += (bits < 0x3B800000u ? 4099 : 37)) {
    const float x = std::bit_cast<float>(bits);
    const double error = std::abs(double{float_from_unorm8(unorm8_from_float(x))} - double{x});
    ASSERT_LE(error, 1.0 / 510.0 + 0x1p-25) << x;
  }
}

TEST(WireRounded, AppliesTheFormatsConversionPerChannel) {
  const Rgba p{0.1f, 0.2f, 0.25f, 0.5f};
  EXPECT_EQ(wire_rounded(p, WirePixelFormat::Float32), p);
  const Rgba h = wire_rounded(p, WirePixelFormat::Half);
  EXPECT_EQ(h.r, float_from_half(half_from_float(0.1f)));
  EXPECT_NE(h.r, 0.1f);
  EXPECT_EQ(h.g, float_from_half(half_from_float(0.2f)));
  EXPECT_EQ(h.b, 0.25f);
  EXPECT_EQ(h.a, 0.5f);
  const Rgba q = wire_rounded(p, WirePixelFormat::Unorm8);
  EXPECT_EQ(q.r, float_from_unorm8(26));  // 25.5000004
  EXPECT_EQ(q.g, float_from_unorm8(51));
  EXPECT_EQ(q.b, float_from_unorm8(64));
  EXPECT_EQ(q.a, float_from_unorm8(128));
}

}  // namespace
}  // namespace deltacast
