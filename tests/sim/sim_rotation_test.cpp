#include "deltacast/sim_rotation.h"

#include <gtest/gtest.h>

#include "deltacast/check.h"

namespace deltacast {
namespace {

void expect_near(const glm::dvec3& a, const glm::dvec3& b) {
  EXPECT_NEAR(a.x, b.x, 1e-12);
  EXPECT_NEAR(a.y, b.y, 1e-12);
  EXPECT_NEAR(a.z, b.z, 1e-12);
}

TEST(AxisRotation, QuarterTurnsAreRightHandedAndExact) {
  // x -> y about z, y -> z about x, z -> x about y.
  EXPECT_EQ(axis_rotation(2, 90.0) * glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0));
  EXPECT_EQ(axis_rotation(0, 90.0) * glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
  EXPECT_EQ(axis_rotation(1, 90.0) * glm::dvec3(0, 0, 1), glm::dvec3(1, 0, 0));
  EXPECT_EQ(axis_rotation(1, -90.0) * glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1));
  EXPECT_EQ(axis_rotation(0, 180.0) * glm::dvec3(0, 1, 0), glm::dvec3(0, -1, 0));
  EXPECT_EQ(axis_rotation(0, 0.0), glm::dmat3(1.0));
}

TEST(AxisRotation, IsOrthonormalAndInverseIsNegativeAngle) {
  for (int axis = 0; axis < 3; ++axis) {
    for (double a = -180.0; a <= 180.0; a += 7.5) {
      const glm::dmat3 r = axis_rotation(axis, a);
      const glm::dmat3 back = axis_rotation(axis, -a) * r;
      for (int c = 0; c < 3; ++c) expect_near(back[c], glm::dmat3(1.0)[c]);
      EXPECT_NEAR(glm::determinant(r), 1.0, 1e-12);
    }
  }
}

TEST(PaperRotations, CompositionOrder) {
  const glm::dvec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  // Object 2D: 90 degrees about y first (z -> x), then the angle about x leaves x alone.
  expect_near(object_partition_rotation(RotationKind::k2d, 30.0) * z, x);
  // Image 2D: about x (y -> z at 90), then about z leaves z alone.
  expect_near(image_partition_rotation(RotationKind::k2d, 90.0) * y, z);
  // 3D at 90: x -> x (about x) -> -z (about y) -> -z (about z).
  expect_near(object_partition_rotation(RotationKind::k3d, 90.0) * x, -z);
  expect_near(image_partition_rotation(RotationKind::k3d, 90.0) * x, -z);
  expect_near(object_partition_rotation(RotationKind::k1d, 90.0) * y, z);
  expect_near(image_partition_rotation(RotationKind::kAboutY, 90.0) * z, x);
}

TEST(RotationKindNames, RoundTripAndRefuseOthers) {
  for (const RotationKind k : {RotationKind::kAboutX, RotationKind::kAboutY, RotationKind::kAboutZ,
                               RotationKind::k1d, RotationKind::k2d, RotationKind::k3d}) {
    EXPECT_EQ(parse_rotation_kind(rotation_kind_name(k)), k);
  }
  EXPECT_THROW(parse_rotation_kind("4d"), UserError);
}

}  // namespace
}  // namespace deltacast
