#include "deltacast/mesh.h"

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "deltacast/check.h"

namespace deltacast {
namespace {

TEST(NearSquareMesh, HoldsNIsNearSquareAndMinimal) {
  for (int n = 1; n <= 528; ++n) {
    for (Topology t : {Topology::Mesh, Topology::Torus}) {
      const MeshShape s = near_square_mesh(n, t);
      SCOPED_TRACE(n);
      EXPECT_EQ(s.topology, t);
      EXPECT_EQ(s.dims.z, 1);
      EXPECT_GE(s.node_count(), n);
      EXPECT_LE(std::abs(s.dims.x - s.dims.y), 1);
      EXPECT_GE(s.dims.x, s.dims.y);  // the extra column goes to x
      // No smaller near-square mesh holds n.
      for (int r = 1; r * r <= 4 * n; ++r) {
        for (int c = r - 1; c <= r + 1; ++c) {
          if (c >= 1 && r * c >= n) {
            EXPECT_GE(r * c, s.node_count()) << r << "x" << c;
          }
        }
      }
    }
  }
}

TEST(NearSquareMesh, KnownShapes) {
  EXPECT_EQ(near_square_mesh(1, Topology::Mesh).dims, glm::ivec3(1, 1, 1));
  EXPECT_EQ(near_square_mesh(2, Topology::Mesh).dims, glm::ivec3(2, 1, 1));
  EXPECT_EQ(near_square_mesh(8, Topology::Mesh).dims, glm::ivec3(3, 3, 1));
  EXPECT_EQ(near_square_mesh(27, Topology::Mesh).dims, glm::ivec3(6, 5, 1));
  EXPECT_EQ(near_square_mesh(64, Topology::Mesh).dims, glm::ivec3(8, 8, 1));
  EXPECT_EQ(near_square_mesh(216, Topology::Mesh).dims, glm::ivec3(15, 15, 1));
  EXPECT_EQ(near_square_mesh(512, Topology::Torus).dims, glm::ivec3(23, 23, 1));
}

TEST(NearSquareMesh, ThreeDimensionalIsNearCubicAndMinimal) {
  for (int n = 1; n <= 528; ++n) {
    const MeshShape s = near_square_mesh(n, Topology::Mesh3d);
    SCOPED_TRACE(n);
    EXPECT_GE(s.node_count(), n);
    EXPECT_GE(s.dims.x, s.dims.y);
    EXPECT_GE(s.dims.y, s.dims.z);
    EXPECT_LE(s.dims.x - s.dims.z, 1);
    for (int k = 1; k * k * k <= 8 * n; ++k) {
      for (int extra = 0; extra <= 3; ++extra) {
        // k^(3-extra) (k+1)^extra: every near-cubic product.
        int product = 1;
        for (int i = 0; i < 3; ++i) product *= i < extra ? k + 1 : k;
        if (product >= n) {
          EXPECT_GE(product, s.node_count());
        }
      }
    }
  }
  EXPECT_EQ(near_square_mesh(8, Topology::Mesh3d).dims, glm::ivec3(2, 2, 2));
  EXPECT_EQ(near_square_mesh(9, Topology::Mesh3d).dims, glm::ivec3(3, 2, 2));
  EXPECT_EQ(near_square_mesh(216, Topology::Mesh3d).dims, glm::ivec3(6, 6, 6));
}

TEST(MeshShape, CoordsAndNodeAreInverseRowMajor) {
  const MeshShape s{Topology::Mesh3d, {4, 3, 2}};
  for (int node = 0; node < s.node_count(); ++node) {
    const glm::ivec3 c = s.coords(node);
    EXPECT_TRUE(s.contains(c));
    EXPECT_EQ((c.z * 3 + c.y) * 4 + c.x, node);
    EXPECT_EQ(s.node(c), node);
  }
  EXPECT_EQ(s.coords(5), glm::ivec3(1, 1, 0));
  EXPECT_THROW((void)s.coords(24), InternalError);
}

TEST(MeshShape, PaperTwoByTwoByTwoOnThreeByThree) {
  // Sec. 5: blocks <0,0,0> .. <1,1,1> go to nodes 0..7 of a 3x3 mesh; node 8 is idle.
  const MeshShape s = near_square_mesh(8, Topology::Mesh);
  ASSERT_EQ(s.dims, glm::ivec3(3, 3, 1));
  for (int b = 0; b < 8; ++b) EXPECT_EQ(node_of_block(s, b), b);
  EXPECT_EQ(s.coords(8), glm::ivec3(2, 2, 0));
  EXPECT_EQ(s.coords(7), glm::ivec3(1, 2, 0));
  EXPECT_THROW((void)node_of_block(s, 9), InternalError);
}

std::string user_error(const std::string& text, int n, Topology t) {
  try {
    (void)parse_mesh_shape(text, n, t);
  } catch (const UserError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ParseMeshShape, ReadsRowsByColumns) {
  EXPECT_EQ(parse_mesh_shape("auto", 8, Topology::Mesh), near_square_mesh(8, Topology::Mesh));
  EXPECT_EQ(parse_mesh_shape("auto", 27, Topology::Mesh3d).dims, glm::ivec3(3, 3, 3));
  EXPECT_EQ(parse_mesh_shape("3x4", 8, Topology::Mesh).dims, glm::ivec3(4, 3, 1));
  EXPECT_EQ(parse_mesh_shape("16x32", 512, Topology::Torus),
            (MeshShape{Topology::Torus, {32, 16, 1}}));
  EXPECT_EQ(parse_mesh_shape("2X3", 6, Topology::Mesh).dims, glm::ivec3(3, 2, 1));
  EXPECT_EQ(parse_mesh_shape("2x3x4", 24, Topology::Mesh3d).dims, glm::ivec3(4, 3, 2));
  EXPECT_EQ(to_string(parse_mesh_shape("3x4", 8, Topology::Mesh)), "3x4 mesh");
  EXPECT_EQ(to_string(parse_mesh_shape("2x3x4", 8, Topology::Mesh3d)), "2x3x4 mesh3d");
}

TEST(ParseMeshShape, RefusesBadShapesInOneLine) {
  EXPECT_EQ(user_error("2x3", 8, Topology::Mesh), "--mesh 2x3 has 6 nodes, fewer than the 8 ranks");
  EXPECT_EQ(user_error("4x4", 8, Topology::Mesh3d),
            "--mesh 4x4 is not auto or LxRxC (layers x rows x columns, positive integers) as "
            "--topology mesh3d needs");
  EXPECT_EQ(user_error("abc", 8, Topology::Mesh),
            "--mesh abc is not auto or RxC (rows x columns, positive integers) as --topology mesh "
            "needs");
  for (const char* bad : {"", "3", "3x", "x3", "0x4", "-2x4", "3x3x3", "4x4 ", " 4x4", "3*3",
                          "99999999999x2", "3x3.5", "+3x3", "AUTO"}) {
    const std::string what = user_error(bad, 8, Topology::Torus);
    EXPECT_EQ(what.rfind(std::string("--mesh ") + bad + " is not auto or RxC", 0), 0u) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
  EXPECT_EQ(user_error("2048x2048", 8, Topology::Mesh),
            "--mesh 2048x2048 has more than the 1048576 nodes a mesh may have");
  EXPECT_EQ(user_error("1x8", 8, Topology::Mesh), "no error");
}

TEST(ParseTopology, NamesRoundTrip) {
  for (Topology t : {Topology::Mesh, Topology::Torus, Topology::Mesh3d}) {
    EXPECT_EQ(parse_topology(std::string(topology_name(t))), t);
  }
  EXPECT_THROW((void)parse_topology("hypercube"), UserError);
  EXPECT_EQ(parse_topology("Mesh"), Topology::Mesh);  // without regard to case
  EXPECT_THROW((void)parse_topology("mesh2d"), UserError);
}

}  // namespace
}  // namespace deltacast
