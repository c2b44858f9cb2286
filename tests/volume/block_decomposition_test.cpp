#include "deltacast/block_decomposition.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deltacast/check.h"

namespace deltacast {
namespace {

// The ordering near_cubic_factorization promises, written out independently: ratio max/min first
// (as doubles here, exact enough for n <= 576), then the sum of squares.
bool strictly_better(const glm::ivec3& f, const glm::ivec3& g) {
  const double rf = static_cast<double>(f.x) / f.z, rg = static_cast<double>(g.x) / g.z;
  if (rf != rg) return rf < rg;
  return f.x * f.x + f.y * f.y + f.z * f.z < g.x * g.x + g.y * g.y + g.z * g.z;
}

TEST(NearCubicFactorization, IsTheMostNearlyCubicForEveryNUpTo576) {
  for (int n = 1; n <= 576; ++n) {
    const glm::ivec3 f = near_cubic_factorization(n);
    ASSERT_EQ(f.x * f.y * f.z, n) << "n=" << n;
    ASSERT_GE(f.x, f.y) << "n=" << n;
    ASSERT_GE(f.y, f.z) << "n=" << n;
    ASSERT_GE(f.z, 1) << "n=" << n;
    for (int a = 1; a <= n; ++a) {
      if (n % a != 0) continue;
      for (int b = 1; b <= a; ++b) {
        if ((n / a) % b != 0) continue;
        const int c = n / a / b;
        if (c > b) continue;
        const glm::ivec3 g(a, b, c);
        EXPECT_FALSE(strictly_better(g, f)) << "n=" << n << ": " << a << "," << b << "," << c
                                            << " beats " << f.x << "," << f.y << "," << f.z;
      }
    }
  }
}

TEST(NearCubicFactorization, KnownValues) {
  EXPECT_EQ(near_cubic_factorization(1), glm::ivec3(1, 1, 1));
  EXPECT_EQ(near_cubic_factorization(2), glm::ivec3(2, 1, 1));
  EXPECT_EQ(near_cubic_factorization(4), glm::ivec3(2, 2, 1));
  EXPECT_EQ(near_cubic_factorization(7), glm::ivec3(7, 1, 1));
  EXPECT_EQ(near_cubic_factorization(8), glm::ivec3(2, 2, 2));
  EXPECT_EQ(near_cubic_factorization(12), glm::ivec3(3, 2, 2));
  EXPECT_EQ(near_cubic_factorization(16), glm::ivec3(4, 2, 2));
  EXPECT_EQ(near_cubic_factorization(27), glm::ivec3(3, 3, 3));
  EXPECT_EQ(near_cubic_factorization(64), glm::ivec3(4, 4, 4));
  EXPECT_EQ(near_cubic_factorization(216), glm::ivec3(6, 6, 6));
  EXPECT_EQ(near_cubic_factorization(211), glm::ivec3(211, 1, 1));
  EXPECT_EQ(near_cubic_factorization(576), glm::ivec3(9, 8, 8));
}

TEST(BlockBegin, SplitsWithTheRemainderInTheFirstBlocks) {
  EXPECT_EQ(block_begin(10, 3, 0), 0);
  EXPECT_EQ(block_begin(10, 3, 1), 4);
  EXPECT_EQ(block_begin(10, 3, 2), 7);
  EXPECT_EQ(block_begin(10, 3, 3), 10);
  for (int dim = 1; dim <= 40; ++dim) {
    for (int count = 1; count <= dim; ++count) {
      EXPECT_EQ(block_begin(dim, count, 0), 0);
      EXPECT_EQ(block_begin(dim, count, count), dim);
      for (int i = 0; i < count; ++i) {
        const int size = block_begin(dim, count, i + 1) - block_begin(dim, count, i);
        EXPECT_EQ(size, dim / count + (i < dim % count ? 1 : 0)) << dim << " " << count << " " << i;
      }
    }
  }
}

TEST(BlockGrid, NumbersBlocksWithZFastest) {
  const BlockGrid g = make_block_grid({8, 8, 8}, {2, 2, 2});
  EXPECT_EQ(g.block_index(0), glm::ivec3(0, 0, 0));
  EXPECT_EQ(g.block_index(1), glm::ivec3(0, 0, 1));
  EXPECT_EQ(g.block_index(2), glm::ivec3(0, 1, 0));
  EXPECT_EQ(g.block_index(4), glm::ivec3(1, 0, 0));
  EXPECT_EQ(g.block_index(7), glm::ivec3(1, 1, 1));
  const BlockGrid h = make_block_grid({20, 20, 20}, {4, 3, 5});
  for (int b = 0; b < h.block_count(); ++b) EXPECT_EQ(h.block_number(h.block_index(b)), b);
}

void expect_partition(const glm::ivec3& dims, const glm::ivec3& counts) {
  SCOPED_TRACE("dims " + std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" +
               std::to_string(dims.z) + " blocks " + std::to_string(counts.x) + "," +
               std::to_string(counts.y) + "," + std::to_string(counts.z));
  const BlockGrid g = make_block_grid(dims, counts);
  ASSERT_EQ(g.block_count(), counts.x * counts.y * counts.z);
  std::vector<int> owner(static_cast<std::size_t>(std::int64_t{dims.x} * dims.y * dims.z), -1);
  const auto at = [&](const glm::ivec3& v) {
    return static_cast<std::size_t>((std::int64_t{v.z} * dims.y + v.y) * dims.x + v.x);
  };
  for (int b = 0; b < g.block_count(); ++b) {
    const Box3i o = g.owned(b);
    ASSERT_FALSE(o.empty()) << "block " << b;
    for (int z = o.lo.z; z < o.hi.z; ++z) {
      for (int y = o.lo.y; y < o.hi.y; ++y) {
        for (int x = o.lo.x; x < o.hi.x; ++x) {
          ASSERT_TRUE(glm::all(glm::greaterThanEqual(glm::ivec3(x, y, z), glm::ivec3(0))));
          ASSERT_TRUE(glm::all(glm::lessThan(glm::ivec3(x, y, z), dims)));
          ASSERT_EQ(owner[at({x, y, z})], -1) << "voxel owned twice";
          owner[at({x, y, z})] = b;
        }
      }
    }
    for (const int ghost : {0, 1, 3}) {
      const Box3i s = g.stored(b, ghost);
      EXPECT_EQ(s.lo, glm::max(o.lo - ghost, glm::ivec3(0)));
      EXPECT_EQ(s.hi, glm::min(o.hi + ghost, dims));
    }
  }
  for (int z = 0; z < dims.z; ++z) {
    for (int y = 0; y < dims.y; ++y) {
      for (int x = 0; x < dims.x; ++x) {
        const int b = owner[at({x, y, z})];
        ASSERT_NE(b, -1) << "voxel " << x << "," << y << "," << z << " owned by no block";
        ASSERT_EQ(g.block_of_voxel({x, y, z}), g.block_index(b));
      }
    }
  }
}

TEST(BlockGrid, EveryVoxelIsOwnedByExactlyOneBlock) {
  const std::vector<glm::ivec3> dims_list = {{1, 1, 1},   {8, 8, 8},  {7, 5, 3},    {17, 13, 11},
                                             {64, 30, 9}, {10, 1, 6}, {36, 36, 36}, {100, 7, 7}};
  for (const glm::ivec3& dims : dims_list) {
    for (int n = 1; n <= 216; ++n) {
      const glm::ivec3 f = near_cubic_factorization(n);
      // Try the factorization in two axis orders; skip those that do not fit the volume.
      for (const glm::ivec3& counts : {f, glm::ivec3(f.z, f.x, f.y)}) {
        if (glm::any(glm::greaterThan(counts, dims))) continue;
        expect_partition(dims, counts);
      }
    }
    for (const glm::ivec3& counts :
         {glm::ivec3(3, 2, 5), glm::ivec3(1, 1, 7), glm::ivec3(6, 1, 1)}) {
      if (glm::any(glm::greaterThan(counts, dims))) continue;
      expect_partition(dims, counts);
    }
  }
}

TEST(BlockGrid, BlockOfVoxelClampsToTheGrid) {
  const BlockGrid g = make_block_grid({10, 10, 10}, {3, 2, 4});
  EXPECT_EQ(g.block_of_voxel({-5, -1, -100}), glm::ivec3(0, 0, 0));
  EXPECT_EQ(g.block_of_voxel({10, 50, 10}), glm::ivec3(2, 1, 3));
  EXPECT_EQ(g.block_of_voxel({3, 4, 2}), glm::ivec3(0, 0, 0));
  EXPECT_EQ(g.block_of_voxel({4, 5, 3}), glm::ivec3(1, 1, 1));
}

void expect_user_error(const glm::ivec3& dims, const glm::ivec3& counts,
                       const std::vector<std::string>& must_contain) {
  try {
    make_block_grid(dims, counts);
    ADD_FAILURE() << "no UserError";
  } catch (const UserError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    for (const std::string& s : must_contain) EXPECT_NE(m.find(s), std::string::npos) << m;
  }
}

TEST(MakeBlockGrid, RefusesImpossibleDecompositions) {
  expect_user_error({8, 8, 8}, {9, 1, 1}, {"9,1,1", "9 blocks along x", "only 8 voxels"});
  expect_user_error({8, 4, 8}, {1, 5, 1}, {"1,5,1", "along y", "only 4 voxels"});
  expect_user_error({8, 8, 1}, {1, 1, 2}, {"along z", "only 1 voxels"});
  expect_user_error({8, 8, 8}, {0, 1, 1}, {"0,1,1", "positive"});
  expect_user_error({8, 8, 8}, {2, -3, 1}, {"2,-3,1", "-3 blocks along y", "positive"});
  expect_user_error({0, 8, 8}, {1, 1, 1}, {"0x8x8", "at least 1"});
  EXPECT_NO_THROW(make_block_grid({8, 8, 8}, {8, 8, 8}));
}

TEST(DefaultBlockCounts, CubesGetTheNearCubicFactorization) {
  for (int n = 1; n <= 216; ++n) {
    EXPECT_EQ(default_block_counts(glm::ivec3(256), n), near_cubic_factorization(n)) << n;
  }
}

TEST(DefaultBlockCounts, FollowsTheVolumesShape) {
  EXPECT_EQ(default_block_counts({1, 1, 2}, 2), glm::ivec3(1, 1, 2));
  EXPECT_EQ(default_block_counts({512, 512, 64}, 8), glm::ivec3(4, 2, 1));
  EXPECT_EQ(default_block_counts({64, 256, 64}, 4), glm::ivec3(1, 4, 1));
  EXPECT_EQ(default_block_counts({37, 29, 23}, 8), glm::ivec3(2, 2, 2));
  // Nothing fits: the near-cubic factorization, which make_block_grid then refuses.
  EXPECT_EQ(default_block_counts({1, 1, 2}, 3), near_cubic_factorization(3));
}

TEST(DefaultBlockCounts, AlwaysAFactorizationThatFitsWhenOneExists) {
  for (const glm::ivec3 dims :
       {glm::ivec3(3, 50, 7), glm::ivec3(100, 2, 1), glm::ivec3(5, 5, 40)}) {
    for (int n = 1; n <= 216; ++n) {
      const glm::ivec3 f = default_block_counts(dims, n);
      EXPECT_EQ(f.x * f.y * f.z, n);
      bool any_fits = false;
      for (int a = 1; a <= n; ++a)
        for (int b = 1; b <= n; ++b)
          if (n % (a * b) == 0 && a <= dims.x && b <= dims.y && n / (a * b) <= dims.z)
            any_fits = true;
      if (any_fits) {
        EXPECT_TRUE(f.x <= dims.x && f.y <= dims.y && f.z <= dims.z) << n;
      }
    }
  }
}

}  // namespace
}  // namespace deltacast
