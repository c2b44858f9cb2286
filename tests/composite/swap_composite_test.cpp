#include "deltacast/swap_composite.h"

#include <gtest/gtest.h>

#include <vector>

#include "deltacast/check.h"
#include "deltacast/serial_communicator.h"

namespace deltacast {
namespace {

const CompositeChoice kBinarySwap{CompositeScheme::BinarySwap, {}};

TEST(SwapComposite, ParsesItsSchemes) {
  EXPECT_EQ(parse_composite_choice("direct").scheme, CompositeScheme::Direct);
  EXPECT_EQ(parse_composite_choice("binary-swap").scheme, CompositeScheme::BinarySwap);
  const CompositeChoice auto_k = parse_composite_choice("radix-k");
  EXPECT_EQ(auto_k.scheme, CompositeScheme::RadixK);
  EXPECT_TRUE(auto_k.factors.empty());
  const CompositeChoice given = parse_composite_choice("radix-k:4,2,3");
  EXPECT_EQ(given.factors, (std::vector<int>{4, 2, 3}));
  EXPECT_EQ(to_string(given), "radix-k:4,2,3");
  EXPECT_EQ(to_string(kBinarySwap), "binary-swap");
  for (const char* bad : {"binary", "radix-k:", "radix-k:1", "radix-k:4,", "radix-k:x",
                          "radix-k:2,,2", "radix-k:99999999999", "radix-k4"}) {
    EXPECT_THROW(parse_composite_choice(bad), UserError) << bad;
  }
  EXPECT_NO_THROW(check_composite_choice(given, 24));
  EXPECT_THROW(check_composite_choice(given, 12), UserError);
  EXPECT_NO_THROW(check_composite_choice(auto_k, 7));
}

// IceT's rule: 8 while it divides, else the largest factor below 8, else the smallest above.
TEST(SwapComposite, RadixKFactorsAsIceTChoosesThem) {
  EXPECT_TRUE(radix_k_factors(1).empty());
  EXPECT_EQ(radix_k_factors(8), (std::vector<int>{8}));
  EXPECT_EQ(radix_k_factors(64), (std::vector<int>{8, 8}));
  EXPECT_EQ(radix_k_factors(12), (std::vector<int>{6, 2}));
  EXPECT_EQ(radix_k_factors(27), (std::vector<int>{3, 3, 3}));
  EXPECT_EQ(radix_k_factors(125), (std::vector<int>{5, 5, 5}));
  EXPECT_EQ(radix_k_factors(216), (std::vector<int>{8, 3, 3, 3}));
  EXPECT_EQ(radix_k_factors(22), (std::vector<int>{2, 11}));
  EXPECT_EQ(radix_k_factors(13), (std::vector<int>{13}));
  EXPECT_EQ(to_string(resolved_composite({CompositeScheme::RadixK, {}}, 216)), "radix-k:8,3,3,3");
}

TEST(SwapComposite, BinarySwapRoundsAreLog2PlusAFoldRound) {
  const int expected[] = {0, 1, 2, 2, 3, 3, 3, 3, 4, 4};  // 1..10 ranks
  for (int n = 1; n <= 10; ++n) EXPECT_EQ(swap_round_count(kBinarySwap, n), expected[n - 1]) << n;
  EXPECT_EQ(swap_round_count(kBinarySwap, 216), 8);
  EXPECT_EQ(swap_round_count({CompositeScheme::RadixK, {}}, 216), 4);
  EXPECT_EQ(swap_round_count({CompositeScheme::Direct, {}}, 216), 0);
}

// Every pixel of `screen` in exactly one of the n parts.
void expect_tiling(const Rect& screen, const CompositeChoice& c, int n) {
  std::vector<int> cover(static_cast<std::size_t>(screen.area()), 0);
  for (int p = 0; p < n; ++p) {
    const Rect part = swap_part(screen, c, n, p);
    for (int y = part.y0; y < part.y1; ++y) {
      for (int x = part.x0; x < part.x1; ++x) {
        ++cover[static_cast<std::size_t>(y * screen.width() + x)];
      }
    }
  }
  for (int v : cover) EXPECT_EQ(v, 1) << to_string(c) << " on " << n;
}

TEST(SwapComposite, RadixKPartsTileTheScreen) {
  for (const Rect screen : {Rect{0, 0, 72, 64}, Rect{0, 0, 5, 3}}) {
    for (int n : {1, 5, 8, 12, 27}) expect_tiling(screen, {CompositeScheme::RadixK, {}}, n);
    for (const auto& factors : std::vector<std::vector<int>>{{3}, {2, 3}, {3, 2, 2}, {7}}) {
      int n = 1;
      for (int k : factors) n *= k;
      expect_tiling(screen, {CompositeScheme::RadixK, factors}, n);
    }
  }
}

// Binary swap's parts tile the screen: every pixel belongs to exactly one position, the folded
// positions (odd ones below 2e) hold none, and the others hold an m-th of it within a row or
// column of pixels.
TEST(SwapComposite, BinarySwapPartsTileTheScreen) {
  for (const Rect screen : {Rect{0, 0, 72, 64}, Rect{0, 0, 5, 3}, Rect{0, 0, 1, 1}}) {
    for (int n = 1; n <= 17; ++n) {
      int m = 1;
      while (2 * m <= n) m *= 2;
      std::vector<int> cover(static_cast<std::size_t>(screen.area()), 0);
      for (int p = 0; p < n; ++p) {
        const Rect part = swap_part(screen, kBinarySwap, n, p);
        if (p < 2 * (n - m) && p % 2 == 1) {
          EXPECT_TRUE(part.empty()) << n << " " << p;
          continue;
        }
        EXPECT_LE(part.area(), screen.area() / m + screen.width() + screen.height());
        for (int y = part.y0; y < part.y1; ++y) {
          for (int x = part.x0; x < part.x1; ++x) {
            ++cover[static_cast<std::size_t>(y * screen.width() + x)];
          }
        }
      }
      for (int c : cover) EXPECT_EQ(c, 1) << n;
    }
  }
}

// One rank: no rounds, nothing sent, the part is the screen and holds the local image (rounded
// to the wire format) with transparent pixels around it; the gather returns it.
TEST(SwapComposite, OneRankKeepsItsImage) {
  SerialCommunicator comm;
  const Rect screen{0, 0, 8, 6};
  LocalImage local{0, Image(Rect{2, 1, 5, 4})};
  for (Rgba& p : local.image.pixels()) p = Rgba{0.1f, 0.2f, 0.3f, 0.4f};
  SwapStats stats;
  const SwapResult r =
      swap_composite(comm, local, screen, {0}, kBinarySwap, WirePixelFormat::Half, &stats);
  EXPECT_TRUE(stats.rounds.empty());
  EXPECT_EQ(stats.bytes_sent, 0u);
  ASSERT_EQ(r.part.rect(), screen);
  const Image frame = gather_swap_parts(comm, screen, kBinarySwap, r, 0, WirePixelFormat::Half);
  ASSERT_EQ(frame.rect(), screen);
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < 8; ++x) {
      const Rgba want = local.image.rect().contains(x, y)
                            ? wire_rounded(Rgba{0.1f, 0.2f, 0.3f, 0.4f}, WirePixelFormat::Half)
                            : Rgba{};
      EXPECT_EQ(frame.at(x, y), want) << x << " " << y;
    }
  }
}

}  // namespace
}  // namespace deltacast
