#include "deltacast/wire_format.h"

#include <climits>
#include <cstring>
#include <random>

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

void expect_pixels_from(const Fragment& f, const Image& source) {
  const Rect& r = f.image.rect();
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) ASSERT_EQ(f.image.at(x, y), source.at(x, y));
  }
}

struct TwoFragments {
  Image source = random_image({10, 20, 40, 35}, 9);
  Rect first{10, 20, 16, 28}, second{33, 30, 40, 35};
  std::vector<std::byte> bytes;
  TwoFragments() {
    append_fragment(bytes, 3, 17, source, first);
    append_fragment(bytes, kCompositedBlock, 4, source, second);
  }
};

TEST(WireFormat, SizeIsHeaderPlusSixteenBytesPerPixel) {
  EXPECT_EQ(fragment_wire_bytes({0, 0, 3, 2}), 32u + 6u * 16u);
  TwoFragments m;
  EXPECT_EQ(m.bytes.size(), fragment_wire_bytes(m.first) + fragment_wire_bytes(m.second));
}

TEST(WireFormat, KnownHeaderBytes) {
  Image image({1, 2, 3, 3});
  image.at(1, 2) = {0.25f, 0, 0, 0.5f};
  std::vector<std::byte> bytes;
  append_fragment(bytes, 5, 6, image, image.rect());
  ASSERT_EQ(bytes.size(), 32u + 2u * 16u);
  const unsigned char expected[32] = {'D', 'C', 'F', 'R', 5, 0, 0, 0, 6, 0, 0, 0, 1, 0, 0, 0,
                                      2,   0,   0,   0,   3, 0, 0, 0, 3, 0, 0, 0, 2, 0, 0, 0};
  EXPECT_EQ(std::memcmp(bytes.data(), expected, sizeof expected), 0);
  float r = 0;
  std::memcpy(&r, bytes.data() + 32, sizeof r);
  EXPECT_EQ(r, 0.25f);
}

TEST(WireFormat, RoundTrip) {
  TwoFragments m;
  const std::vector<Fragment> got = decode_fragments(m.bytes);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].block, 3);
  EXPECT_EQ(got[0].region, 17);
  EXPECT_EQ(got[0].image.rect(), m.first);
  expect_pixels_from(got[0], m.source);
  EXPECT_EQ(got[1].block, kCompositedBlock);
  EXPECT_EQ(got[1].region, 4);
  EXPECT_EQ(got[1].image.rect(), m.second);
  expect_pixels_from(got[1], m.source);
  EXPECT_TRUE(decode_fragments({}).empty());
}

TEST(WireFormat, EveryTruncationIsRejected) {
  TwoFragments m;
  const std::size_t boundary = fragment_wire_bytes(m.first);
  for (std::size_t n = 0; n < m.bytes.size(); ++n) {
    // An exact-size copy, so a read past the end would touch memory outside the buffer.
    const std::vector<std::byte> prefix(m.bytes.begin(),
                                        m.bytes.begin() + static_cast<std::ptrdiff_t>(n));
    if (n == 0) {
      EXPECT_TRUE(decode_fragments(prefix).empty());
    } else if (n == boundary) {
      EXPECT_EQ(decode_fragments(prefix).size(), 1u);
    } else {
      EXPECT_THROW(decode_fragments(prefix), InternalError) << "prefix of " << n << " bytes";
    }
  }
}

void set_i32(std::vector<std::byte>& bytes, std::size_t offset, std::int32_t value) {
  std::memcpy(bytes.data() + offset, &value, sizeof value);
}

TEST(WireFormat, CorruptHeadersAreRejected) {
  const TwoFragments m;
  const auto corrupted = [&](std::size_t offset, std::int32_t value) {
    std::vector<std::byte> bytes = m.bytes;
    set_i32(bytes, offset, value);
    return bytes;
  };
  EXPECT_THROW(decode_fragments(corrupted(0, 0x12345678)), InternalError);  // magic
  EXPECT_THROW(decode_fragments(corrupted(8, -1)), InternalError);          // region
  EXPECT_THROW(decode_fragments(corrupted(20, 10)), InternalError);         // x1 == x0
  EXPECT_THROW(decode_fragments(corrupted(20, 17)), InternalError);         // count mismatch
  EXPECT_THROW(decode_fragments(corrupted(28, 47)), InternalError);         // count mismatch
  EXPECT_THROW(decode_fragments(corrupted(28, 1 << 30)), InternalError);    // count mismatch
  EXPECT_THROW(decode_fragments(corrupted(12, INT_MIN)), InternalError);    // huge width
  // The second fragment's header too.
  EXPECT_THROW(decode_fragments(corrupted(fragment_wire_bytes(m.first), 0)), InternalError);
  // A consistent but longer fragment than the buffer holds.
  std::vector<std::byte> longer = corrupted(24, 100);  // y1 = 100: 6 x 80 pixels
  set_i32(longer, 28, 6 * 80);
  EXPECT_THROW(decode_fragments(longer), InternalError);
}

TEST(WireFormat, AppendChecksItsArguments) {
  const Image image = random_image({0, 0, 4, 4}, 1);
  std::vector<std::byte> bytes;
  EXPECT_THROW(append_fragment(bytes, 0, 0, image, {2, 2, 5, 3}), InternalError);
  EXPECT_THROW(append_fragment(bytes, 0, 0, image, {2, 2, 2, 3}), InternalError);
  EXPECT_THROW(append_fragment(bytes, 0, -1, image, {0, 0, 1, 1}), InternalError);
}

}  // namespace
}  // namespace deltacast
