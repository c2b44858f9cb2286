#include "deltacast/simgrid_platform.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "deltacast/check.h"

namespace deltacast {
namespace {

TEST(SimgridPlatform, MeshIsTheCornerOfATorusTwiceItsSize) {
  // 3 rows x 4 columns: rank r on host (r / 4) * 8 + r % 4 of an 8 x 6 torus.
  const SimgridTorus t = simgrid_torus(parse_mesh_shape("3x4", 12, Topology::Mesh));
  EXPECT_EQ(t.dims, glm::ivec3(8, 6, 1));
  EXPECT_EQ(t.host_count(), 48);
  for (int r = 0; r < 12; ++r) EXPECT_EQ(simgrid_host(t, r), (r / 4) * 8 + r % 4) << r;
  EXPECT_EQ(simgrid_hostfile(t, 3), "node-0\nnode-1\nnode-2\n");
  EXPECT_EQ(simgrid_host_name(17), "node-17");
}

TEST(SimgridPlatform, TorusIsItselfAndMesh3dDoublesEveryDimension) {
  const SimgridTorus torus = simgrid_torus(parse_mesh_shape("3x5", 15, Topology::Torus));
  EXPECT_EQ(torus.dims, glm::ivec3(5, 3, 1));
  for (int r = 0; r < 15; ++r) EXPECT_EQ(simgrid_host(torus, r), r);
  const SimgridTorus cube = simgrid_torus(parse_mesh_shape("2x3x4", 24, Topology::Mesh3d));
  EXPECT_EQ(cube.dims, glm::ivec3(8, 6, 4));
  // Node 23 is (x 3, y 2, z 1).
  EXPECT_EQ(simgrid_host(cube, 23), (1 * 6 + 2) * 8 + 3);
  // A dimension of one node is not doubled: no route moves along it.
  EXPECT_EQ(simgrid_torus(parse_mesh_shape("1x7", 7, Topology::Mesh)).dims, glm::ivec3(14, 1, 1));
}

TEST(SimgridPlatform, WholeDeltaHoldsAnyMeshThatFitsIt) {
  const MachineParams params;  // 16 x 32
  const SimgridTorus t = simgrid_delta_torus(near_square_mesh(216, Topology::Mesh), params);
  EXPECT_EQ(t.dims, glm::ivec3(64, 32, 1));
  EXPECT_EQ(simgrid_host(t, 16), 64 + 1);  // 15 x 15: node 16 is (x 1, y 1)
  EXPECT_THROW(simgrid_delta_torus(parse_mesh_shape("17x2", 34, Topology::Mesh), params),
               UserError);
  EXPECT_THROW(simgrid_delta_torus(parse_mesh_shape("3x3", 9, Topology::Torus), params), UserError);
}

TEST(SimgridPlatform, NetworkFileRoundTripsTheMachine) {
  MachineParams params;
  params.link_bytes_per_s = 17.5e6;
  params.hop_latency_s = 0.3e-6;
  params.node_channel_bytes_per_s = 1.0 / 3.0 * 1e7;
  const SimgridNetwork n =
      simgrid_network(simgrid_torus(parse_mesh_shape("4x5", 20, Topology::Mesh)), params);
  EXPECT_EQ(parse_simgrid_network(simgrid_network_text(n)), n);
  EXPECT_EQ(n.node_channel_bytes_per_s, params.node_channel_bytes_per_s);
  const std::string text = simgrid_network_text(n);
  for (const std::string& bad :
       {std::string("torus 1 2\n"), text + "torus 1 1 1\n", text + "colour red\n",
        std::string("link_bytes_per_s 1\n"), text.substr(0, text.rfind("node_channel"))}) {
    EXPECT_THROW(parse_simgrid_network(bad), UserError) << bad;
  }
}

TEST(SimgridPlatform, ConfigChargesTheSoftwareCostOfBothSides) {
  MachineParams params;
  params.message_overhead_s = 40e-6;
  params.receive_overhead_s = 12.5e-6;
  const std::vector<std::string> cfg = simgrid_config(params);
  const auto has = [&cfg](const std::string& s) {
    return std::find(cfg.begin(), cfg.end(), s) != cfg.end();
  };
  EXPECT_TRUE(has("network/model:CM02"));
  EXPECT_TRUE(has("network/crosstraffic:0"));
  EXPECT_TRUE(has("network/optim:Full"));
  EXPECT_TRUE(has("smpi/os:0:40us:0"));
  EXPECT_TRUE(has("smpi/ois:0:40us:0"));
  EXPECT_TRUE(has("smpi/or:0:12.5us:0"));
  EXPECT_TRUE(has("smpi/coll-selector:ompi"));
  EXPECT_TRUE(has("smpi/simulate-computation:no"));
}

}  // namespace
}  // namespace deltacast
