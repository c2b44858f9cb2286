#include "deltacast/sim_image_partition.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "deltacast/check.h"
#include "deltacast/sim_rotation.h"
#include "deltacast/sim_subsets.h"

namespace deltacast {
namespace {

constexpr std::int64_t kPoints = 64 * 64 * 64;

ImagePartitionCount count(const glm::ivec3& counts, const glm::dmat3& rotation) {
  ImagePartitionSpec spec;
  spec.counts = counts;
  spec.rotation = rotation;
  return count_image_partition(spec);
}

TEST(ImagePartition, NoRotationMovesNothing) {
  for (const SubsetShape shape : {SubsetShape::kSlab, SubsetShape::kShaft, SubsetShape::kBlock}) {
    for (const int n : {1, 2, 7, 16, 27, 64}) {
      const ImagePartitionCount c = count(subset_counts(shape, n), glm::dmat3(1.0));
      EXPECT_EQ(c.points, kPoints);
      EXPECT_EQ(c.moved, 0) << subset_shape_name(shape) << " " << n;
      EXPECT_EQ(c.max_node_moved, 0);
    }
  }
}

TEST(ImagePartition, RotationAboutTheSlabNormalMovesNothing) {
  for (const int n : {2, 3, 16, 64}) {
    for (double a = -30.0; a <= 30.0; a += 2.5) {
      const ImagePartitionCount c =
          count({1, n, 1}, image_partition_rotation(RotationKind::kAboutY, a));
      EXPECT_EQ(c.moved, 0) << n << " " << a;
    }
  }
}

TEST(ImagePartition, OneSubsetMovesNothing) {
  EXPECT_EQ(count({1, 1, 1}, image_partition_rotation(RotationKind::k3d, 10.0)).moved, 0);
}

TEST(ImagePartition, QuarterTurnMapsTheLatticeOntoItself) {
  const glm::dmat3 about_z = image_partition_rotation(RotationKind::kAboutZ, 90.0);
  for (const int n : {2, 4, 8, 16, 64}) {
    // The slab index after the turn is the one of the point's x: points with slab(x) == slab(y)
    // stay, n * w^2 * 64 of them (w = 64/n); (n-1)(n-2) of the n^2 pairs are not adjacent.
    const std::int64_t w = 64 / n;
    const ImagePartitionCount c = count({1, n, 1}, about_z);
    EXPECT_EQ(c.moved, kPoints - n * w * w * 64) << n;
    EXPECT_EQ(c.beyond_adjacent, std::int64_t{n - 1} * (n - 2) * w * w * 64) << n;
    EXPECT_EQ(count({1, n, 1}, image_partition_rotation(RotationKind::kAboutX, 90.0)).moved,
              c.moved);
  }
  // Quadrants all move, to adjacent blocks.
  const ImagePartitionCount eight = count({2, 2, 2}, about_z);
  EXPECT_EQ(eight.moved, kPoints);
  EXPECT_EQ(eight.beyond_adjacent, 0);
  EXPECT_EQ(eight.max_node_moved, kPoints / 8);
  // 4x4 columns: (i, j) -> (3 - j, i) never stays; 4 of the 16 columns move to an adjacent one.
  const ImagePartitionCount sixty_four = count({4, 4, 4}, about_z);
  EXPECT_EQ(sixty_four.moved, kPoints);
  EXPECT_EQ(sixty_four.beyond_adjacent, 12 * 16 * 16 * 64);
  // A half turn about x maps the slabs in reverse order: slab k -> n-1-k, none stays for even n.
  EXPECT_EQ(count({1, 8, 1}, image_partition_rotation(RotationKind::kAboutX, 180.0)).moved,
            kPoints);
}

TEST(ImagePartition, SymmetricUnderOppositeAngles) {
  for (const glm::ivec3 counts : {glm::ivec3(1, 2, 1), glm::ivec3(1, 16, 1), glm::ivec3(4, 2, 1),
                                  glm::ivec3(2, 2, 2), glm::ivec3(4, 4, 4)}) {
    for (const double a : {1.0, 3.5, 10.0}) {
      const ImagePartitionCount plus =
          count(counts, image_partition_rotation(RotationKind::k1d, a));
      const ImagePartitionCount minus =
          count(counts, image_partition_rotation(RotationKind::k1d, -a));
      EXPECT_EQ(plus.moved, minus.moved) << a;
      EXPECT_EQ(plus.beyond_adjacent, minus.beyond_adjacent) << a;
      EXPECT_GT(plus.moved, 0) << a;
    }
  }
}

TEST(ImagePartition, TwoSlabsSmallAngleMatchesTheBoundaryFlux) {
  // About x by a small angle, a point crosses the plane y = 32 when it lies within
  // |z - 32| tan(a) of it: about 64 * tan(a) * 2 * sum_{m<32} (m + 0.5) = 65536 tan(a) points.
  for (const double a : {2.0, 5.0, 10.0}) {
    const double expected = 65536.0 * std::tan(a * std::numbers::pi / 180.0);
    const ImagePartitionCount c = count({1, 2, 1}, image_partition_rotation(RotationKind::k1d, a));
    EXPECT_NEAR(static_cast<double>(c.moved), expected, 0.05 * expected) << a;
    EXPECT_EQ(c.beyond_adjacent, 0);
  }
}

TEST(ImagePartition, MoreRotationAxesMoveMore) {
  for (const glm::ivec3 counts : {glm::ivec3(4, 4, 1), glm::ivec3(4, 4, 4)}) {
    const std::int64_t one = count(counts, image_partition_rotation(RotationKind::k1d, 5.0)).moved;
    const std::int64_t three =
        count(counts, image_partition_rotation(RotationKind::k3d, 5.0)).moved;
    EXPECT_LT(one, three);
  }
}

TEST(ImagePartition, RefusesImpossibleGrids) {
  ImagePartitionSpec spec;
  spec.data_voxels = 4;
  spec.counts = {1, 8, 1};
  EXPECT_THROW(count_image_partition(spec), UserError);
}

}  // namespace
}  // namespace deltacast
