#include "deltacast/compositing.h"

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "deltacast/exchange.h"
#include "deltacast/gather.h"
#include "deltacast/serial_communicator.h"

namespace deltacast {
namespace {

Fragment solid(int block, int region, const Rect& rect, const Rgba& colour) {
  Fragment f{block, region, Image(rect)};
  for (Rgba& p : f.image.pixels()) p = colour;
  return f;
}

const Rgba kHalfRed{0.5f, 0, 0, 0.5f};
const Rgba kBlue{0, 0, 1, 1};
const RegionGrid kGrid{4, 4, 2};  // four 2x2 regions

TEST(Composite, FrontToBackByVisibilityRank) {
  const std::vector<Fragment> fragments = {solid(0, 0, {0, 0, 2, 1}, kHalfRed),
                                           solid(1, 0, {0, 0, 2, 2}, kBlue)};
  // Block 0 in front of block 1: half red over blue in row 0, blue in row 1; region 3 empty.
  auto images = composite(fragments, {0, 3}, kGrid, {0, 1});
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(images[0].rect(), (Rect{0, 0, 2, 2}));
  EXPECT_EQ(images[0].at(1, 0), (Rgba{0.5f, 0, 0.5f, 1}));
  EXPECT_EQ(images[0].at(0, 1), kBlue);
  EXPECT_EQ(images[1].rect(), (Rect{2, 2, 4, 4}));
  for (const Rgba& p : images[1].pixels()) EXPECT_EQ(p, Rgba{});

  // Block 1 in front: the opaque blue hides the red everywhere.
  images = composite(fragments, {0, 3}, kGrid, {1, 0});
  for (const Rgba& p : images[0].pixels()) EXPECT_EQ(p, kBlue);
}

TEST(Composite, UncoveredPixelsStayZero) {
  const auto images = composite({solid(0, 1, {3, 1, 4, 2}, kHalfRed)}, {1}, kGrid, {0});
  ASSERT_EQ(images.size(), 1u);
  EXPECT_EQ(images[0].at(3, 1), kHalfRed);
  EXPECT_EQ(images[0].at(2, 0), Rgba{});
  EXPECT_EQ(images[0].at(3, 0), Rgba{});
  EXPECT_EQ(images[0].at(2, 1), Rgba{});
}

TEST(Composite, FrontFragmentCoveringItsRegionIsBlendedOverTransparent) {
  // Region 0 wholly covered by block 0 in front, with a -0 channel: over() of it on a transparent
  // image gives +0, which a plain copy of the fragment would not; block 1 behind shows through.
  const Rgba front{-0.0f, 0.25f, 0, 0.5f};
  const std::vector<Fragment> fragments = {solid(0, 0, {0, 0, 2, 2}, front),
                                           solid(1, 0, {0, 1, 2, 2}, kBlue)};
  CompositeStats stats;
  const auto images = composite(fragments, {0}, kGrid, {0, 1}, &stats);
  ASSERT_EQ(images.size(), 1u);
  EXPECT_EQ(images[0].rect(), (Rect{0, 0, 2, 2}));
  EXPECT_EQ(stats.over_px, 6u);
  for (int x = 0; x < 2; ++x) {
    const Rgba top = images[0].at(x, 0);
    EXPECT_FALSE(std::signbit(top.r)) << x;
    EXPECT_EQ(top, over(Rgba{}, front));
    EXPECT_EQ(images[0].at(x, 1), over(over(Rgba{}, front), kBlue));
  }
}

TEST(Composite, RefusesInconsistentFragments) {
  // Not my region.
  EXPECT_THROW(composite({solid(0, 1, {2, 0, 3, 1}, kBlue)}, {0}, kGrid, {0}), InternalError);
  // Outside its region's rect.
  EXPECT_THROW(composite({solid(0, 0, {1, 1, 3, 2}, kBlue)}, {0}, kGrid, {0}), InternalError);
  // Unknown block.
  EXPECT_THROW(composite({solid(2, 0, {0, 0, 1, 1}, kBlue)}, {0}, kGrid, {0, 1}), InternalError);
  // Two fragments of one (block, region).
  EXPECT_THROW(composite({solid(0, 0, {0, 0, 1, 1}, kBlue), solid(0, 0, {1, 1, 2, 2}, kBlue)}, {0},
                         kGrid, {0}),
               InternalError);
}

TEST(SerialPipeline, RedistributeCompositeGatherReproducesTheLocalImage) {
  const RegionGrid grid{37, 29, 8};
  LocalImage mine{0, Image(Rect{-5, 3, 30, 40})};  // partly off screen
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (Rgba& p : mine.image.pixels()) p = {unit(rng) * 0.5f, 0.25f, 0, 0.5f};
  const auto owner = assign_regions(grid, 1, Assignment::Random, 1);
  // On one rank every fragment is kept local; it is still rounded through the wire format, so
  // the frame does not depend on which rank owns a region.
  for (WirePixelFormat format :
       {WirePixelFormat::Float32, WirePixelFormat::Half, WirePixelFormat::Unorm8}) {
    for (ExchangeMethod method : {ExchangeMethod::Alltoallv, ExchangeMethod::PointToPoint}) {
      SCOPED_TRACE(std::string(to_string(format)) + " " + std::string(to_string(method)));
      SerialCommunicator comm;
      ExchangeStats stats;
      const auto fragments = redistribute(comm, mine, grid, owner, method, &stats, format);
      EXPECT_EQ(stats.bytes_sent, 0u);
      EXPECT_EQ(stats.messages_sent, 0u);
      EXPECT_EQ(stats.pixels_sent, 0u);
      EXPECT_EQ(stats.bytes_to, (std::vector<std::uint64_t>{0}));
      std::uint64_t kept = 0;
      for (const Fragment& f : fragments) kept += fragment_wire_bytes(f.image.rect(), format);
      EXPECT_EQ(stats.bytes_kept_local, kept);
      const Image frame =
          gather(comm, grid, owner, composite(fragments, regions_of(owner, 0), grid, {0}));
      ASSERT_EQ(frame.rect(), grid.screen());
      for (int y = 0; y < grid.height_px; ++y) {
        for (int x = 0; x < grid.width_px; ++x) {
          const Rgba expected =
              mine.image.rect().contains(x, y) ? wire_rounded(mine.image.at(x, y), format) : Rgba{};
          ASSERT_EQ(frame.at(x, y), expected) << x << "," << y;
        }
      }
    }
  }
}

TEST(SerialPipeline, GatherRoundsTheRootsOwnRegionsAsTheWireWould) {
  // Composited values need not be representable in the wire format: the root's own regions,
  // which do not travel, must still come out as they would after the wire.
  const RegionGrid grid{19, 11, 4};
  const auto owner = assign_regions(grid, 1, Assignment::Random, 3);
  const std::vector<int> mine = regions_of(owner, 0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<Image> regions;
  for (int region : mine) {
    regions.emplace_back(grid.rect(region));
    for (Rgba& p : regions.back().pixels()) {
      p = unit(rng) < 0.3f ? Rgba{} : Rgba{unit(rng), unit(rng), unit(rng), unit(rng)};
    }
  }
  for (WirePixelFormat format :
       {WirePixelFormat::Float32, WirePixelFormat::Half, WirePixelFormat::Unorm8}) {
    for (FragmentEncoding encoding : {FragmentEncoding::Dense, FragmentEncoding::Sparse}) {
      SCOPED_TRACE(std::string(to_string(format)) +
                   (encoding == FragmentEncoding::Sparse ? " sparse" : " dense"));
      SerialCommunicator comm;
      const Image frame = gather(comm, grid, owner, regions, 0, format, encoding);
      EXPECT_EQ(comm.counters().bytes_sent, 0u);
      ASSERT_EQ(frame.rect(), grid.screen());
      for (std::size_t i = 0; i < mine.size(); ++i) {
        const Rect r = grid.rect(mine[i]);
        for (int y = r.y0; y < r.y1; ++y) {
          for (int x = r.x0; x < r.x1; ++x) {
            ASSERT_EQ(frame.at(x, y), wire_rounded(regions[i].at(x, y), format)) << x << "," << y;
          }
        }
      }
    }
  }
}

TEST(ParseExchangeMethod, AcceptsTheTwoNamesOnly) {
  EXPECT_EQ(parse_exchange_method("alltoallv"), ExchangeMethod::Alltoallv);
  EXPECT_EQ(parse_exchange_method("p2p"), ExchangeMethod::PointToPoint);
  EXPECT_EQ(parse_exchange_method(to_string(ExchangeMethod::PointToPoint)),
            ExchangeMethod::PointToPoint);
  EXPECT_THROW(parse_exchange_method("mpi"), UserError);
}

}  // namespace
}  // namespace deltacast
