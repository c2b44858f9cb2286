#include "deltacast/wire_format.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <utility>

#include <gtest/gtest.h>

namespace deltacast {
namespace {

Image random_image(const Rect& rect, unsigned seed) {
  Image image(rect);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (Rgba& p : image.pixels()) {
    p.a = unit(rng);
    p.r = unit(rng) * p.a;
    p.g = unit(rng) * p.a;
    p.b = unit(rng) * p.a;
  }
  return image;
}

// Decoded pixels are exactly what the format makes of the source's.
void expect_pixels_from(const Fragment& f, const Image& source, WirePixelFormat format) {
  const Rect& r = f.image.rect();
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) {
      ASSERT_EQ(f.image.at(x, y), wire_rounded(source.at(x, y), format)) << x << ", " << y;
    }
  }
}

constexpr WirePixelFormat kFormats[] = {WirePixelFormat::Float32, WirePixelFormat::Half,
                                        WirePixelFormat::Unorm8};

struct TwoFragments {
  explicit TwoFragments(WirePixelFormat f) : format(f) {
    append_fragment(bytes, 3, 17, source, first, format);
    append_fragment(bytes, kCompositedBlock, 4, source, second, format);
  }
  WirePixelFormat format;
  Image source = random_image({10, 20, 40, 35}, 9);
  Rect first{10, 20, 16, 28}, second{33, 30, 40, 35};
  std::vector<std::byte> bytes;
};

TEST(WireFormat, SizeIsHeaderPlusBytesPerPixelOfTheFormat) {
  EXPECT_EQ(fragment_wire_bytes({0, 0, 3, 2}, WirePixelFormat::Float32), 32u + 6u * 16u);
  EXPECT_EQ(fragment_wire_bytes({0, 0, 3, 2}, WirePixelFormat::Half), 32u + 6u * 8u);
  EXPECT_EQ(fragment_wire_bytes({0, 0, 3, 2}, WirePixelFormat::Unorm8), 32u + 6u * 4u);
  for (WirePixelFormat format : kFormats) {
    TwoFragments m(format);
    EXPECT_EQ(m.bytes.size(),
              fragment_wire_bytes(m.first, format) + fragment_wire_bytes(m.second, format));
  }
}

TEST(WireFormat, KnownHeaderBytes) {
  Image image({1, 2, 3, 3});
  image.at(1, 2) = {0.25f, 0, 0, 0.5f};
  std::vector<std::byte> bytes;
  append_fragment(bytes, 5, 6, image, image.rect(), WirePixelFormat::Float32);
  ASSERT_EQ(bytes.size(), 32u + 2u * 16u);
  const unsigned char expected[32] = {'D', 'C', 2, 0, 5, 0, 0, 0, 6, 0, 0, 0, 1, 0, 0, 0,
                                      2,   0,   0, 0, 3, 0, 0, 0, 3, 0, 0, 0, 2, 0, 0, 0};
  EXPECT_EQ(std::memcmp(bytes.data(), expected, sizeof expected), 0);
  float r = 0;
  std::memcpy(&r, bytes.data() + 32, sizeof r);
  EXPECT_EQ(r, 0.25f);
}

TEST(WireFormat, KnownPixelBytesOfTheSmallFormats) {
  Image image({0, 0, 1, 1});
  image.at(0, 0) = {0.25f, 1.0f, 0, 0.5f};
  std::vector<std::byte> half, unorm8;
  append_fragment(half, 0, 0, image, image.rect(), WirePixelFormat::Half);
  append_fragment(unorm8, 0, 0, image, image.rect(), WirePixelFormat::Unorm8);
  ASSERT_EQ(half.size(), 32u + 8u);
  ASSERT_EQ(unorm8.size(), 32u + 4u);
  EXPECT_EQ(half[3], std::byte{1});
  EXPECT_EQ(unorm8[3], std::byte{2});
  std::uint16_t h[4];
  std::memcpy(h, half.data() + 32, sizeof h);
  EXPECT_EQ(h[0], 0x3400u);
  EXPECT_EQ(h[1], 0x3C00u);
  EXPECT_EQ(h[2], 0x0000u);
  EXPECT_EQ(h[3], 0x3800u);
  const unsigned char q[4] = {64, 255, 0, 128};  // 63.75 rounds up, 127.5 half away from zero
  EXPECT_EQ(std::memcmp(unorm8.data() + 32, q, sizeof q), 0);
}

TEST(WireFormat, RoundTrip) {
  for (WirePixelFormat format : kFormats) {
    SCOPED_TRACE(std::string(to_string(format)));
    TwoFragments m(format);
    const std::vector<Fragment> got = decode_fragments(m.bytes, format);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0].block, 3);
    EXPECT_EQ(got[0].region, 17);
    EXPECT_EQ(got[0].image.rect(), m.first);
    expect_pixels_from(got[0], m.source, format);
    EXPECT_EQ(got[1].block, kCompositedBlock);
    EXPECT_EQ(got[1].region, 4);
    EXPECT_EQ(got[1].image.rect(), m.second);
    expect_pixels_from(got[1], m.source, format);
    EXPECT_TRUE(decode_fragments({}, format).empty());
  }
}

TEST(WireFormat, Float32IsLossless) {
  TwoFragments m(WirePixelFormat::Float32);
  const std::vector<Fragment> got = decode_fragments(m.bytes, WirePixelFormat::Float32);
  ASSERT_EQ(got.size(), 2u);
  const Rect& r = got[0].image.rect();
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) ASSERT_EQ(got[0].image.at(x, y), m.source.at(x, y));
  }
}

TEST(WireFormat, RoundTripErrorIsWithinTheFormatsBound) {
  // Channels in [0, 1]: half rounds to 11 significant bits (absolute <= 2^-12 below 1), unorm8
  // to steps of 1/255 (<= 1/510, plus half an ulp of the decoded float).
  const Image source = random_image({0, 0, 64, 64}, 4);
  const std::pair<WirePixelFormat, double> bounds[] = {
      {WirePixelFormat::Float32, 0.0},
      {WirePixelFormat::Half, 0x1p-12},
      {WirePixelFormat::Unorm8, 1.0 / 510.0 + 0x1p-25}};
  for (const auto& [format, bound] : bounds) {
    std::vector<std::byte> bytes;
    append_fragment(bytes, 0, 0, source, source.rect(), format);
    const std::vector<Fragment> got = decode_fragments(bytes, format);
    ASSERT_EQ(got.size(), 1u);
    double worst = 0;
    for (std::size_t i = 0; i < source.pixels().size(); ++i) {
      const Rgba& p = source.pixels()[i];
      const Rgba& q = got[0].image.pixels()[i];
      for (const auto& [a, b] : {std::pair{p.r, q.r}, {p.g, q.g}, {p.b, q.b}, {p.a, q.a}}) {
        worst = std::max(worst, std::abs(double{a} - double{b}));
      }
    }
    EXPECT_LE(worst, bound) << to_string(format);
    if (format != WirePixelFormat::Float32) {
      EXPECT_GT(worst, 0.0) << to_string(format);
    }
  }
}

TEST(WireFormat, EveryTruncationIsRejected) {
  for (WirePixelFormat format : kFormats) {
    TwoFragments m(format);
    const std::size_t boundary = fragment_wire_bytes(m.first, format);
    for (std::size_t n = 0; n < m.bytes.size(); ++n) {
      // An exact-size copy, so a read past the end would touch memory outside the buffer.
      const std::vector<std::byte> prefix(m.bytes.begin(),
                                          m.bytes.begin() + static_cast<std::ptrdiff_t>(n));
      if (n == 0) {
        EXPECT_TRUE(decode_fragments(prefix, format).empty());
      } else if (n == boundary) {
        EXPECT_EQ(decode_fragments(prefix, format).size(), 1u);
      } else {
        EXPECT_THROW(decode_fragments(prefix, format), InternalError)
            << to_string(format) << ": prefix of " << n << " bytes";
      }
    }
  }
}

void set_i32(std::vector<std::byte>& bytes, std::size_t offset, std::int32_t value) {
  std::memcpy(bytes.data() + offset, &value, sizeof value);
}

TEST(WireFormat, CorruptHeadersAreRejected) {
  for (WirePixelFormat format : kFormats) {
    SCOPED_TRACE(std::string(to_string(format)));
    const TwoFragments m(format);
    const auto decode = [format](const std::vector<std::byte>& bytes) {
      return decode_fragments(bytes, format);
    };
    const auto corrupted = [&](std::size_t offset, std::int32_t value) {
      std::vector<std::byte> bytes = m.bytes;
      set_i32(bytes, offset, value);
      return bytes;
    };
    const auto byte_set = [&](std::size_t offset, unsigned char value) {
      std::vector<std::byte> bytes = m.bytes;
      bytes[offset] = std::byte{value};
      return bytes;
    };
    EXPECT_THROW(decode(corrupted(0, 0x12345678)), InternalError);  // magic
    EXPECT_THROW(decode(byte_set(1, 'X')), InternalError);          // magic
    EXPECT_THROW(decode(byte_set(2, 1)), InternalError);            // version 1
    EXPECT_THROW(decode(byte_set(2, 3)), InternalError);            // version 3
    EXPECT_THROW(decode(byte_set(3, 3)), InternalError);            // unknown format
    EXPECT_THROW(decode(byte_set(3, 255)), InternalError);          // unknown format
    EXPECT_THROW(decode(corrupted(8, -1)), InternalError);          // region
    EXPECT_THROW(decode(corrupted(20, 10)), InternalError);         // x1 == x0
    EXPECT_THROW(decode(corrupted(20, 17)), InternalError);         // count mismatch
    EXPECT_THROW(decode(corrupted(28, 47)), InternalError);         // count mismatch
    EXPECT_THROW(decode(corrupted(28, 1 << 30)), InternalError);    // count mismatch
    EXPECT_THROW(decode(corrupted(12, INT_MIN)), InternalError);    // huge width
    // The second fragment's header too.
    EXPECT_THROW(decode(corrupted(fragment_wire_bytes(m.first, format), 0)), InternalError);
    EXPECT_THROW(decode(byte_set(fragment_wire_bytes(m.first, format) + 3, 7)), InternalError);
    // A consistent but longer fragment than the buffer holds.
    std::vector<std::byte> longer = corrupted(24, 100);  // y1 = 100: 6 x 80 pixels
    set_i32(longer, 28, 6 * 80);
    EXPECT_THROW(decode(longer), InternalError);
    // A well-formed message in another format than the receiver expects.
    for (WirePixelFormat other : kFormats) {
      if (other != format) {
        EXPECT_THROW(decode_fragments(m.bytes, other), InternalError);
      }
    }
  }
}

TEST(WireFormat, VersionOneMessagesAreRejected) {
  // The version 1 header began with the magic "DCFR"; the rest of the layout was the same.
  TwoFragments m(WirePixelFormat::Float32);
  m.bytes[2] = std::byte{'F'};
  m.bytes[3] = std::byte{'R'};
  EXPECT_THROW(decode_fragments(m.bytes, WirePixelFormat::Float32), InternalError);
}

TEST(WireFormat, AppendChecksItsArguments) {
  const Image image = random_image({0, 0, 4, 4}, 1);
  std::vector<std::byte> bytes;
  const WirePixelFormat f = WirePixelFormat::Float32;
  EXPECT_THROW(append_fragment(bytes, 0, 0, image, {2, 2, 5, 3}, f), InternalError);
  EXPECT_THROW(append_fragment(bytes, 0, 0, image, {2, 2, 2, 3}, f), InternalError);
  EXPECT_THROW(append_fragment(bytes, 0, -1, image, {0, 0, 1, 1}, f), InternalError);
  EXPECT_TRUE(bytes.empty());
}

}  // namespace
}  // namespace deltacast
