#include "deltacast/sim_subsets.h"

#include <gtest/gtest.h>

#include "deltacast/check.h"

namespace deltacast {
namespace {

TEST(NearSquareFactorization, ProductIsNAndFactorsAreClosest) {
  for (int n = 1; n <= 600; ++n) {
    const glm::ivec2 f = near_square_factorization(n);
    ASSERT_EQ(f.x * f.y, n) << n;
    ASSERT_GE(f.x, f.y) << n;
    // No divisor of n lies strictly between f.y and sqrt(n).
    for (int d = f.y + 1; d * d <= n; ++d) ASSERT_NE(n % d, 0) << n << " " << d;
  }
  EXPECT_EQ(near_square_factorization(16), glm::ivec2(4, 4));
  EXPECT_EQ(near_square_factorization(8), glm::ivec2(4, 2));
  EXPECT_EQ(near_square_factorization(13), glm::ivec2(13, 1));
}

TEST(SubsetCounts, ShapesOrientedAsDocumented) {
  EXPECT_EQ(subset_counts(SubsetShape::kSlab, 16), glm::ivec3(1, 16, 1));
  EXPECT_EQ(subset_counts(SubsetShape::kShaft, 8), glm::ivec3(4, 2, 1));
  EXPECT_EQ(subset_counts(SubsetShape::kShaft, 64), glm::ivec3(8, 8, 1));
  EXPECT_EQ(subset_counts(SubsetShape::kBlock, 27), glm::ivec3(3, 3, 3));
  EXPECT_EQ(subset_counts(SubsetShape::kBlock, 8), glm::ivec3(2, 2, 2));
  for (const SubsetShape s : {SubsetShape::kSlab, SubsetShape::kShaft, SubsetShape::kBlock}) {
    for (int n = 1; n <= 216; ++n) {
      const glm::ivec3 c = subset_counts(s, n);
      ASSERT_EQ(c.x * c.y * c.z, n);
    }
  }
  EXPECT_THROW(subset_counts(SubsetShape::kBlock, 0), UserError);
}

TEST(SubsetShapeNames, RoundTripAndRefuseOthers) {
  for (const SubsetShape s : {SubsetShape::kSlab, SubsetShape::kShaft, SubsetShape::kBlock}) {
    EXPECT_EQ(parse_subset_shape(subset_shape_name(s)), s);
  }
  EXPECT_EQ(parse_subset_shape("blocks"), SubsetShape::kBlock);
  EXPECT_THROW(parse_subset_shape("cube"), UserError);
  EXPECT_THROW(parse_subset_shape(""), UserError);
}

}  // namespace
}  // namespace deltacast
