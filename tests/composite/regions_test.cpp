#include "deltacast/regions.h"

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace deltacast {
namespace {

// Computed independently (a Python transcription of splitmix64 + Fisher-Yates over the round-robin
// deal i mod 4); splitmix64's first output for seed 0, 0xe220a8397b1dcdaf, checked the
// transcription.
const std::vector<int> kPinnedRandom4x4 = {0, 1, 0, 2, 2, 2, 3, 0, 3, 3, 1, 2, 3, 0, 1, 1};

const RegionGrid kGrids[] = {{256, 256, 16}, {61, 47, 7}, {100, 30, 10}, {17, 3, 1}, {5, 9, 64}};

TEST(RegionGrid, KnownShape) {
  const RegionGrid g{257, 100, 32};
  EXPECT_EQ(g.columns(), 9);
  EXPECT_EQ(g.rows(), 4);
  EXPECT_EQ(g.count(), 36);
  EXPECT_EQ(g.rect(0), (Rect{0, 0, 32, 32}));
  EXPECT_EQ(g.rect(10), (Rect{32, 32, 64, 64}));
  EXPECT_EQ(g.rect(35), (Rect{256, 96, 257, 100}));
}

TEST(RegionGrid, RectsCoverTheScreenExactlyOnce) {
  for (int w : {1, 2, 3, 7, 16, 31, 61, 256, 257}) {
    for (int h : {1, 5, 16, 33, 100}) {
      for (int px : {1, 2, 3, 7, 16, 32, 64, 300}) {
        const RegionGrid g{w, h, px};
        std::vector<int> hits(static_cast<std::size_t>(w * h), 0);
        for (int region = 0; region < g.count(); ++region) {
          const Rect r = g.rect(region);
          ASSERT_FALSE(r.empty());
          ASSERT_LE(r.width(), px);
          ASSERT_LE(r.height(), px);
          for (int y = r.y0; y < r.y1; ++y) {
            for (int x = r.x0; x < r.x1; ++x) {
              ASSERT_TRUE(g.screen().contains(x, y));
              ++hits[static_cast<std::size_t>(y * w + x)];
            }
          }
        }
        ASSERT_EQ(std::count(hits.begin(), hits.end(), 1), w * h) << w << "x" << h << " px " << px;
      }
    }
  }
}

TEST(RegionGrid, MakeRefusesNonPositiveSizes) {
  EXPECT_THROW(make_region_grid(0, 10, 4), UserError);
  EXPECT_THROW(make_region_grid(10, -1, 4), UserError);
  EXPECT_THROW(make_region_grid(10, 10, 0), UserError);
  EXPECT_EQ(make_region_grid(10, 11, 4).count(), 9);
}

TEST(RegionGrid, AutoSideGivesEveryRankSeveralRegions) {
  // floor(sqrt(w h / (4 n))), capped at 16: 128^2 at 216 ranks: sqrt(16384 / 864) = 4.35 -> 4
  // (1024 regions, 4.7 per rank); 256^2: 8.7 -> 8; 512^2: 17.4 -> 16; few ranks: 16.
  EXPECT_EQ(auto_region_px(128, 128, 216), 4);
  EXPECT_EQ(auto_region_px(256, 256, 216), 8);
  EXPECT_EQ(auto_region_px(512, 512, 216), 16);
  EXPECT_EQ(auto_region_px(256, 256, 8), 16);
  EXPECT_EQ(auto_region_px(128, 128, 125), 5);
  // More ranks than a quarter of the pixels: 1 px, the smallest region.
  EXPECT_EQ(auto_region_px(8, 8, 64), 1);
  for (int w : {16, 100, 128, 256, 511}) {
    for (int n : {1, 2, 8, 27, 64, 125, 216, 512}) {
      const int side = auto_region_px(w, w, n);
      const RegionGrid grid = make_region_grid(w, w, side);
      ASSERT_GE(side, 1);
      ASSERT_LE(side, kAutoRegionMaxPx);
      // At least 4 regions per rank unless the side is already 1 px; one more pixel per side
      // would give fewer than 4 (or pass the cap).
      if (side > 1) {
        EXPECT_GE(grid.count(), kAutoRegionsPerRank * n) << w << " " << n;
      }
      if (side < kAutoRegionMaxPx) {
        EXPECT_GT(std::int64_t{side + 1} * (side + 1) * kAutoRegionsPerRank * n,
                  std::int64_t{w} * w)
            << w << " " << n;
      }
    }
  }
}

TEST(AssignRegions, EveryRegionOwnedOnceAndBalanced) {
  for (const RegionGrid& g : kGrids) {
    for (int ranks = 1; ranks <= 216; ++ranks) {
      for (Assignment a : {Assignment::Interleaved, Assignment::Random, Assignment::Contiguous}) {
        const std::vector<int> owner = assign_regions(g, ranks, a, 12345);
        ASSERT_EQ(owner.size(), static_cast<std::size_t>(g.count()));
        std::vector<int> owned(static_cast<std::size_t>(ranks), 0);
        for (int o : owner) {
          ASSERT_GE(o, 0);
          ASSERT_LT(o, ranks);
          ++owned[static_cast<std::size_t>(o)];
        }
        const auto [lo, hi] = std::minmax_element(owned.begin(), owned.end());
        ASSERT_LE(*hi - *lo, 1) << to_string(a) << " ranks " << ranks << " regions " << g.count();
        ASSERT_EQ(*lo, g.count() / ranks);
      }
    }
  }
}

TEST(AssignRegions, InterleavedKnownAnswers) {
  // 3 columns, 2 ranks: plain round robin drifts between rows by itself.
  EXPECT_EQ(assign_regions({6, 4, 2}, 2, Assignment::Interleaved, 0),
            (std::vector<int>{0, 1, 0, 1, 0, 1}));
  // 4 columns, 2 ranks: row r rotated by r, so columns are not owned by one rank.
  EXPECT_EQ(assign_regions({8, 4, 2}, 2, Assignment::Interleaved, 0),
            (std::vector<int>{0, 1, 0, 1, 1, 0, 1, 0}));
}

TEST(AssignRegions, InterleavedHasNoVerticalStripes) {
  for (int ranks = 2; ranks <= 16; ++ranks) {
    const RegionGrid g{ranks * 3 * 4, 4 * 5, 4};  // columns a multiple of ranks, 5 rows
    const std::vector<int> owner = assign_regions(g, ranks, Assignment::Interleaved, 0);
    for (int column = 0; column < g.columns(); ++column) {
      bool same = true;
      for (int row = 1; row < g.rows(); ++row) {
        same = same && owner[static_cast<std::size_t>(row * g.columns() + column)] ==
                           owner[static_cast<std::size_t>(column)];
      }
      EXPECT_FALSE(same) << "ranks " << ranks << " column " << column;
    }
  }
}

TEST(AssignRegions, RandomIsDeterministicAndSeedDependent) {
  const RegionGrid g{256, 256, 16};
  const auto a = assign_regions(g, 8, Assignment::Random, 7);
  EXPECT_EQ(a, assign_regions(g, 8, Assignment::Random, 7));
  EXPECT_NE(a, assign_regions(g, 8, Assignment::Random, 8));
  EXPECT_NE(a, assign_regions(g, 8, Assignment::Interleaved, 7));
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    EXPECT_NE(assign_regions(g, 4, Assignment::Random, seed),
              assign_regions(g, 4, Assignment::Random, seed + 1));
  }
}

TEST(AssignRegions, RandomPinnedAcrossPlatforms) {
  // splitmix64 and the Fisher-Yates walk are fully specified: this must hold on any platform.
  EXPECT_EQ(assign_regions({4, 4, 1}, 4, Assignment::Random, 42), kPinnedRandom4x4);
}

TEST(AssignRegions, ContiguousRuns) {
  for (const RegionGrid& g : kGrids) {
    for (int ranks : {1, 2, 3, 7, 64}) {
      const auto owner = assign_regions(g, ranks, Assignment::Contiguous, 0);
      EXPECT_TRUE(std::is_sorted(owner.begin(), owner.end()));
    }
  }
  EXPECT_EQ(assign_regions({5, 1, 1}, 2, Assignment::Contiguous, 0),
            (std::vector<int>{0, 0, 1, 1, 1}));
}

TEST(RegionsOf, PartitionsAllRegionsAscending) {
  const RegionGrid g{61, 47, 7};
  const auto owner = assign_regions(g, 5, Assignment::Random, 3);
  std::vector<int> seen(static_cast<std::size_t>(g.count()), 0);
  for (int rank = 0; rank < 5; ++rank) {
    const auto mine = regions_of(owner, rank);
    EXPECT_TRUE(std::is_sorted(mine.begin(), mine.end()));
    for (int region : mine) {
      EXPECT_EQ(owner[static_cast<std::size_t>(region)], rank);
      ++seen[static_cast<std::size_t>(region)];
    }
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), g.count());
}

TEST(RegionsOverlapping, MatchesBruteForce) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> coord(-30, 90);
  for (const RegionGrid& g : kGrids) {
    for (int trial = 0; trial < 300; ++trial) {
      const Rect r{coord(rng), coord(rng), coord(rng), coord(rng)};
      std::vector<int> expected;
      for (int region = 0; region < g.count(); ++region) {
        if (!intersect(r, g.rect(region)).empty()) expected.push_back(region);
      }
      ASSERT_EQ(regions_overlapping(g, r), expected);
    }
  }
}

TEST(ParseAssignment, AcceptsTheThreeNamesOnly) {
  EXPECT_EQ(parse_assignment("Random"), Assignment::Random);  // without regard to case
  for (Assignment a : {Assignment::Interleaved, Assignment::Random, Assignment::Contiguous}) {
    EXPECT_EQ(parse_assignment(to_string(a)), a);
  }
  try {
    parse_assignment("Randomly");
    FAIL() << "accepted 'Randomly'";
  } catch (const UserError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'Randomly'"), std::string::npos) << what;
    EXPECT_NE(what.find("interleaved"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_THROW(parse_assignment(""), UserError);
}

}  // namespace
}  // namespace deltacast
