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

// Sparse fragments (wire_format.h, the active-pixel layout).

std::vector<std::uint32_t> runs_of(const std::vector<std::byte>& bytes) {
  std::uint32_t pairs = 0;
  std::memcpy(&pairs, bytes.data() + 32, sizeof pairs);
  std::vector<std::uint32_t> runs(2 * std::size_t{pairs});
  std::memcpy(runs.data(), bytes.data() + 36, runs.size() * sizeof(std::uint32_t));
  return runs;
}

// Encodes `image` whole in both layouts; the sparse one must decode to the dense one bit for bit.
std::vector<std::byte> sparse_round_trip(const Image& image, WirePixelFormat format) {
  std::vector<std::byte> dense, sparse;
  append_fragment(dense, 2, 9, image, image.rect(), format);
  const std::size_t n =
      append_fragment(sparse, 2, 9, image, image.rect(), format, FragmentEncoding::Sparse);
  EXPECT_EQ(n, sparse.size());
  EXPECT_LE(n, fragment_max_bytes(image.rect(), format, FragmentEncoding::Sparse));
  EXPECT_EQ(static_cast<unsigned>(sparse[3]), static_cast<unsigned>(format) | 0x80u);
  const std::vector<Fragment> a = decode_fragments(dense, format);
  const std::vector<Fragment> b = decode_fragments(sparse, format);
  EXPECT_EQ(a.size(), 1u);
  EXPECT_EQ(b.size(), 1u);
  if (a.size() == 1 && b.size() == 1) {
    EXPECT_EQ(b[0].encoding, FragmentEncoding::Sparse);
    EXPECT_EQ(a[0].encoding, FragmentEncoding::Dense);
    EXPECT_EQ(b[0].block, 2);
    EXPECT_EQ(b[0].region, 9);
    EXPECT_EQ(b[0].image.rect(), image.rect());
    EXPECT_EQ(std::memcmp(a[0].image.pixels().data(), b[0].image.pixels().data(),
                          a[0].image.pixels().size() * sizeof(Rgba)),
              0);
    // Encoding what was decoded gives back the same bytes.
    std::vector<std::byte> again;
    append_fragment(again, 2, 9, b[0].image, image.rect(), format, FragmentEncoding::Sparse);
    EXPECT_EQ(again, sparse);
  }
  return sparse;
}

TEST(SparseWireFormat, AllEmptyIsOneEmptyRun) {
  for (WirePixelFormat format : kFormats) {
    const Image image({3, 4, 10, 9});
    const std::vector<std::byte> bytes = sparse_round_trip(image, format);
    EXPECT_EQ(bytes.size(), 32u + 4u + 8u);
    EXPECT_EQ(runs_of(bytes), (std::vector<std::uint32_t>{35, 0}));
  }
}

TEST(SparseWireFormat, AllActiveIsOneActiveRunAndEveryPixel) {
  for (WirePixelFormat format : kFormats) {
    Image image({0, 0, 6, 5});
    for (Rgba& p : image.pixels()) p = {0.5f, 0.25f, 0.125f, 0.75f};
    const std::vector<std::byte> bytes = sparse_round_trip(image, format);
    EXPECT_EQ(bytes.size(), 32u + 4u + 8u + 30u * wire_pixel_bytes(format));
    EXPECT_EQ(runs_of(bytes), (std::vector<std::uint32_t>{0, 30}));
  }
}

TEST(SparseWireFormat, AlternatingPixelsAcrossRows) {
  // 5 x 3: active where x + y is even, so rows continue each other's alternation.
  for (WirePixelFormat format : kFormats) {
    Image image({0, 0, 5, 3});
    for (int y = 0; y < 3; ++y) {
      for (int x = 0; x < 5; ++x) {
        if ((x + y) % 2 == 0) image.at(x, y) = {0.1f, 0.2f, 0.3f, 0.4f};
      }
    }
    const std::vector<std::byte> bytes = sparse_round_trip(image, format);
    // 15 pixels a-e-a-...-a: 8 active, 7 empty, 8 pairs (0,1), (1,1) x 7.
    std::vector<std::uint32_t> expected{0, 1};
    for (int i = 0; i < 7; ++i) expected.insert(expected.end(), {1, 1});
    EXPECT_EQ(runs_of(bytes), expected);
    EXPECT_EQ(bytes.size(), 32u + 4u + 8u * 8u + 8u * wire_pixel_bytes(format));
  }
  // Starting and ending empty: the last pair's active run is 0.
  Image image({0, 0, 4, 1});
  image.at(1, 0) = {0.5f, 0.5f, 0.5f, 0.5f};
  EXPECT_EQ(runs_of(sparse_round_trip(image, WirePixelFormat::Float32)),
            (std::vector<std::uint32_t>{1, 1, 2, 0}));
}

TEST(SparseWireFormat, EmptyMeansZeroOnTheWire) {
  Image image({0, 0, 3, 1});
  image.at(0, 0) = {-0.0f, 0, 0, 0};          // -0 has a bit set: active in float32 and half
  image.at(1, 0) = {1e-6f, 1e-6f, 0, 1e-6f};  // rounds to 0 in unorm8 only
  image.at(2, 0) = {0, 0, 0, 0};              // empty everywhere
  EXPECT_EQ(runs_of(sparse_round_trip(image, WirePixelFormat::Float32)),
            (std::vector<std::uint32_t>{0, 2, 1, 0}));
  EXPECT_EQ(runs_of(sparse_round_trip(image, WirePixelFormat::Half)),
            (std::vector<std::uint32_t>{0, 2, 1, 0}));
  EXPECT_EQ(runs_of(sparse_round_trip(image, WirePixelFormat::Unorm8)),
            (std::vector<std::uint32_t>{3, 0}));
}

TEST(SparseWireFormat, RandomHolesAndSubRects) {
  std::mt19937 rng(5);
  for (WirePixelFormat format : kFormats) {
    Image image = random_image({-3, 2, 37, 29}, 11);
    for (Rgba& p : image.pixels()) {
      if (rng() % 3 != 0) p = Rgba{};
    }
    sparse_round_trip(image, format);
    // Two sparse fragments of parts of the image, back to back, and a dense one after them.
    std::vector<std::byte> bytes;
    const Rect a{0, 5, 9, 6}, b{30, 20, 37, 29}, c{-3, 2, 1, 4};
    append_fragment(bytes, 1, 0, image, a, format, FragmentEncoding::Sparse);
    append_fragment(bytes, 1, 1, image, b, format, FragmentEncoding::Sparse);
    append_fragment(bytes, 1, 2, image, c, format);
    const std::vector<Fragment> got = decode_fragments(bytes, format);
    ASSERT_EQ(got.size(), 3u);
    EXPECT_EQ(got[1].image.rect(), b);
    EXPECT_EQ(got[2].encoding, FragmentEncoding::Dense);
    for (const Fragment& f : got) expect_pixels_from(f, image, format);
    // Every truncation of the message is refused or ends at a fragment boundary.
    for (std::size_t n = 1; n < bytes.size(); ++n) {
      const std::vector<std::byte> prefix(bytes.begin(),
                                          bytes.begin() + static_cast<std::ptrdiff_t>(n));
      try {
        const std::size_t count = decode_fragments(prefix, format).size();
        EXPECT_TRUE(count == 1 || count == 2) << n;
      } catch (const InternalError&) {
      }
    }
  }
}

TEST(SparseWireFormat, MaxBytesBoundsTheWorstCase) {
  // Alternating single pixels give the most pairs: area / 2 + 1 with an odd start.
  for (const Rect& r : {Rect{0, 0, 1, 1}, Rect{0, 0, 4, 1}, Rect{0, 0, 7, 3}, Rect{0, 0, 8, 8}}) {
    for (int start = 0; start < 2; ++start) {
      Image image(r);
      for (std::size_t i = 0; i < image.pixels().size(); ++i) {
        if ((i + static_cast<std::size_t>(start)) % 2 == 0) image.pixels()[i] = {1, 1, 1, 1};
      }
      for (WirePixelFormat format : kFormats) {
        const std::vector<std::byte> bytes = sparse_round_trip(image, format);
        EXPECT_LE(bytes.size(), fragment_max_bytes(r, format, FragmentEncoding::Sparse));
      }
    }
  }
  EXPECT_EQ(fragment_max_bytes({0, 0, 3, 2}, WirePixelFormat::Half, FragmentEncoding::Dense),
            fragment_wire_bytes({0, 0, 3, 2}, WirePixelFormat::Half));
}

TEST(SparseWireFormat, NonCanonicalOrCorruptRunsAreRejected) {
  Image image({0, 0, 4, 1});
  image.at(1, 0) = {0.5f, 0.5f, 0.5f, 0.5f};
  image.at(2, 0) = {0.5f, 0.5f, 0.5f, 0.5f};
  const WirePixelFormat f = WirePixelFormat::Float32;
  std::vector<std::byte> good;
  append_fragment(good, 0, 0, image, image.rect(), f, FragmentEncoding::Sparse);
  ASSERT_EQ(runs_of(good), (std::vector<std::uint32_t>{1, 2, 1, 0}));
  const auto with_u32 = [&](std::size_t offset, std::uint32_t value) {
    std::vector<std::byte> bytes = good;
    std::memcpy(bytes.data() + offset, &value, sizeof value);
    return bytes;
  };
  EXPECT_NO_THROW(decode_fragments(good, f));
  EXPECT_THROW(decode_fragments(with_u32(32, 0), f), InternalError);  // no pairs
  EXPECT_THROW(decode_fragments(with_u32(32, 4), f), InternalError);  // more than area/2+1
  EXPECT_THROW(decode_fragments(with_u32(32, 3), f), InternalError);  // runs past the end
  EXPECT_THROW(decode_fragments(with_u32(40, 1), f), InternalError);  // sum 3, not 4
  EXPECT_THROW(decode_fragments(with_u32(44, 0), f), InternalError);  // inner run of 0
  EXPECT_THROW(decode_fragments(with_u32(36, 0xFFFFFFFFu), f), InternalError);  // huge run
  // A trailing active run past the pixel count.
  EXPECT_THROW(decode_fragments(with_u32(48, 1), f), InternalError);
  // An active pixel of zero bytes is not canonical (it would be encoded as empty).
  std::vector<std::byte> zero = good;
  std::memset(zero.data() + 52, 0, 16);
  EXPECT_THROW(decode_fragments(zero, f), InternalError);
  // Truncated inside the count, the runs and the pixels.
  for (std::size_t n : {33u, 40u, 52u, 60u, 83u}) {
    const std::vector<std::byte> prefix(good.begin(),
                                        good.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_THROW(decode_fragments(prefix, f), InternalError) << n;
  }
  // The sparse bit on another format than expected is still that format.
  EXPECT_THROW(decode_fragments(good, WirePixelFormat::Half), InternalError);
}

}  // namespace
}  // namespace deltacast
