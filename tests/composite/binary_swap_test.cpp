#include "deltacast/binary_swap.h"

#include <gtest/gtest.h>

#include <vector>

#include "deltacast/check.h"
#include "deltacast/serial_communicator.h"

namespace deltacast {
namespace {

TEST(BinarySwap, ParsesItsSchemes) {
  EXPECT_EQ(parse_composite_scheme("direct"), CompositeScheme::Direct);
  EXPECT_EQ(parse_composite_scheme("binary-swap"), CompositeScheme::BinarySwap);
  EXPECT_EQ(to_string(CompositeScheme::BinarySwap), "binary-swap");
  EXPECT_THROW(parse_composite_scheme("binary"), UserError);
}

TEST(BinarySwap, RoundsAreLog2PlusAFoldRound) {
  const int expected[] = {0, 1, 2, 2, 3, 3, 3, 3, 4, 4};  // 1..10 ranks
  for (int n = 1; n <= 10; ++n) EXPECT_EQ(swap_round_count(n), expected[n - 1]) << n;
  EXPECT_EQ(swap_round_count(216), 8);
}

// The final parts tile the screen: every pixel belongs to exactly one position, the folded
// positions (odd ones below 2e) hold none, and the others hold an m-th of it within a row or
// column of pixels.
TEST(BinarySwap, PartsTileTheScreen) {
  for (const Rect screen : {Rect{0, 0, 72, 64}, Rect{0, 0, 5, 3}, Rect{0, 0, 1, 1}}) {
    for (int n = 1; n <= 17; ++n) {
      int m = 1;
      while (2 * m <= n) m *= 2;
      std::vector<int> cover(static_cast<std::size_t>(screen.area()), 0);
      for (int p = 0; p < n; ++p) {
        const Rect part = swap_part(screen, n, p);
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
TEST(BinarySwap, OneRankKeepsItsImage) {
  SerialCommunicator comm;
  const Rect screen{0, 0, 8, 6};
  LocalImage local{0, Image(Rect{2, 1, 5, 4})};
  for (Rgba& p : local.image.pixels()) p = Rgba{0.1f, 0.2f, 0.3f, 0.4f};
  SwapStats stats;
  const SwapResult r = binary_swap(comm, local, screen, {0}, WirePixelFormat::Half, &stats);
  EXPECT_TRUE(stats.rounds.empty());
  EXPECT_EQ(stats.bytes_sent, 0u);
  ASSERT_EQ(r.part.rect(), screen);
  const Image frame = gather_swap_parts(comm, screen, r, 0, WirePixelFormat::Half);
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
