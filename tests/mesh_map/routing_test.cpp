#include "deltacast/routing.h"

#include <cstdint>
#include <cstdlib>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "deltacast/check.h"

namespace deltacast {
namespace {

std::vector<MeshShape> test_shapes() {
  return {
      {Topology::Mesh, {1, 1, 1}},   {Topology::Mesh, {7, 1, 1}},   {Topology::Mesh, {1, 5, 1}},
      {Topology::Mesh, {3, 3, 1}},   {Topology::Mesh, {5, 4, 1}},   {Topology::Mesh, {6, 5, 1}},
      {Topology::Torus, {2, 2, 1}},  {Topology::Torus, {3, 3, 1}},  {Topology::Torus, {4, 4, 1}},
      {Topology::Torus, {6, 5, 1}},  {Topology::Torus, {7, 1, 1}},  {Topology::Mesh3d, {4, 3, 2}},
      {Topology::Mesh3d, {3, 3, 3}}, {Topology::Mesh3d, {1, 2, 5}},
  };
}

int axis_of(int link) {
  return static_cast<int>(link_direction(link)) / 2;
}
int sign_of(int link) {
  return static_cast<int>(link_direction(link)) % 2 == 0 ? 1 : -1;
}

// Route length worked out independently of the router.
int expected_hops(const MeshShape& s, int src, int dst) {
  const glm::ivec3 a = s.coords(src);
  const glm::ivec3 b = s.coords(dst);
  int total = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const int d = std::abs(b[axis] - a[axis]);
    const bool wrap = s.topology == Topology::Torus && axis < 2;
    total += wrap ? std::min(d, s.dims[axis] - d) : d;
  }
  return total;
}

TEST(Routing, RoutesAreShortestChainedAndInDimensionOrder) {
  for (const MeshShape& s : test_shapes()) {
    SCOPED_TRACE(to_string(s));
    for (int src = 0; src < s.node_count(); ++src) {
      for (int dst = 0; dst < s.node_count(); ++dst) {
        const std::vector<int> route = route_links(s, src, dst);
        ASSERT_EQ(static_cast<int>(route.size()), expected_hops(s, src, dst)) << src << "->" << dst;
        EXPECT_EQ(hops(s, src, dst), static_cast<int>(route.size()));
        int at = src;
        for (std::size_t i = 0; i < route.size(); ++i) {
          ASSERT_TRUE(link_exists(s, route[i]));
          EXPECT_EQ(link_node(route[i]), at);
          at = link_target(s, route[i]);
          if (i > 0) {
            // All X moves before Y before Z, and one way along each dimension.
            EXPECT_LE(axis_of(route[i - 1]), axis_of(route[i]));
            if (axis_of(route[i - 1]) == axis_of(route[i])) {
              EXPECT_EQ(sign_of(route[i - 1]), sign_of(route[i]));
            }
          }
        }
        EXPECT_EQ(at, dst);
      }
    }
  }
}

TEST(Routing, TorusTiesGoThePositiveWay) {
  const MeshShape s{Topology::Torus, {4, 4, 1}};
  EXPECT_EQ(route_links(s, 0, 2),
            (std::vector<int>{link_index(0, Direction::PosX), link_index(1, Direction::PosX)}));
  EXPECT_EQ(route_links(s, 2, 0),
            (std::vector<int>{link_index(2, Direction::PosX), link_index(3, Direction::PosX)}));
  EXPECT_EQ(route_links(s, 0, 3), (std::vector<int>{link_index(0, Direction::NegX)}));
  EXPECT_EQ(link_target(s, link_index(0, Direction::NegX)), 3);
  EXPECT_EQ(route_links(s, 0, 12), (std::vector<int>{link_index(0, Direction::NegY)}));
}

TEST(Routing, LinksThatExist) {
  const MeshShape mesh{Topology::Mesh, {3, 2, 1}};
  int real = 0;
  for (int link = 0; link < link_count(mesh); ++link) real += link_exists(mesh, link) ? 1 : 0;
  EXPECT_EQ(real, 2 * (2 * 2 + 3 * 1));  // 2 rows of 2 x-channels, 3 columns of 1 y-channel
  EXPECT_FALSE(link_exists(mesh, link_index(2, Direction::PosX)));
  EXPECT_FALSE(link_exists(mesh, link_index(0, Direction::PosZ)));
  const MeshShape torus{Topology::Torus, {3, 2, 1}};
  real = 0;
  for (int link = 0; link < link_count(torus); ++link) real += link_exists(torus, link) ? 1 : 0;
  EXPECT_EQ(real, 6 * 4);
  EXPECT_EQ(link_target(torus, link_index(2, Direction::PosX)), 0);
}

TEST(Routing, PaperIdleNodeStillForwards) {
  // 8 ranks on 3x3: node 8 sends and receives nothing, but as on the Delta its router carries
  // X-first routes from row 2 that turn in column 2.
  const MeshShape s{Topology::Mesh, {3, 3, 1}};
  const std::vector<int> route = route_links(s, 6, 2);
  ASSERT_EQ(route.size(), 4u);
  EXPECT_EQ(link_node(route[2]), 8);
}

TEST(RouteTraffic, LinkLoadsAreConserved) {
  std::mt19937 rng(12345);
  for (const MeshShape& s : test_shapes()) {
    SCOPED_TRACE(to_string(s));
    const int n = std::max(1, s.node_count() - 1);
    std::vector<std::uint64_t> bytes(static_cast<std::size_t>(n * n));
    std::uniform_int_distribution<int> size(0, 5000);
    std::uint64_t byte_hops = 0;
    std::uint64_t moved = 0;
    std::uint64_t local = 0;
    std::uint64_t messages = 0;
    for (int src = 0; src < n; ++src) {
      for (int dst = 0; dst < n; ++dst) {
        const int b = size(rng) < 1000 ? 0 : size(rng);  // some pairs silent
        bytes[static_cast<std::size_t>(src * n + dst)] = static_cast<std::uint64_t>(b);
        if (src == dst) {
          local += static_cast<std::uint64_t>(b);
        } else if (b > 0) {
          moved += static_cast<std::uint64_t>(b);
          byte_hops +=
              static_cast<std::uint64_t>(b) * static_cast<std::uint64_t>(hops(s, src, dst));
          ++messages;
        }
      }
    }
    const TrafficStats t = route_traffic(s, bytes, n);
    std::uint64_t on_links = 0;
    std::uint64_t busiest = 0;
    for (int link = 0; link < link_count(s); ++link) {
      const std::uint64_t b = t.link_bytes[static_cast<std::size_t>(link)];
      if (!link_exists(s, link)) {
        EXPECT_EQ(b, 0u);
      }
      on_links += b;
      busiest = std::max(busiest, b);
    }
    EXPECT_EQ(on_links, byte_hops);
    EXPECT_EQ(t.total_bytes, moved);
    EXPECT_EQ(t.local_bytes, local);
    EXPECT_EQ(t.message_count, messages);
    EXPECT_EQ(t.busiest_link_bytes, busiest);
    if (busiest > 0) {
      EXPECT_EQ(t.link_bytes[static_cast<std::size_t>(t.busiest_link)], busiest);
    }
    if (moved > 0) {
      EXPECT_DOUBLE_EQ(t.mean_hops_by_bytes,
                       static_cast<double>(byte_hops) / static_cast<double>(moved));
    }
  }
}

TEST(RouteTraffic, HandMadeLine) {
  // 1 row x 3 cols: 0 -> 2 (1000 B, 2 hops), 1 -> 2 (500 B, 1 hop), 2 -> 2 (40 B, local).
  const MeshShape s{Topology::Mesh, {3, 1, 1}};
  const std::vector<std::uint64_t> bytes{0, 0, 1000, 0, 0, 500, 0, 0, 40};
  const TrafficStats t = route_traffic(s, bytes, 3);
  EXPECT_EQ(t.link_bytes[static_cast<std::size_t>(link_index(0, Direction::PosX))], 1000u);
  EXPECT_EQ(t.link_bytes[static_cast<std::size_t>(link_index(1, Direction::PosX))], 1500u);
  EXPECT_EQ(t.busiest_link, link_index(1, Direction::PosX));
  EXPECT_EQ(t.busiest_link_bytes, 1500u);
  EXPECT_EQ(t.total_bytes, 1500u);
  EXPECT_EQ(t.local_bytes, 40u);
  EXPECT_EQ(t.message_count, 2u);
  EXPECT_EQ(t.max_hops, 2);
  EXPECT_DOUBLE_EQ(t.mean_hops_by_bytes, 2500.0 / 1500.0);
  EXPECT_DOUBLE_EQ(t.mean_hops_by_messages, 1.5);
  EXPECT_EQ(t.messages_per_sender, (std::vector<int>{1, 1, 0}));
  EXPECT_EQ(t.max_hops_per_sender, (std::vector<int>{2, 1, 0}));
  // The cut of a 3-long line is between x = 0 and x = 1: only the 0 -> 2 message crosses.
  EXPECT_EQ(t.bisection_bytes, 1000u);
  EXPECT_EQ(t.bisection_bytes_one_way, 1000u);
}

TEST(RouteTraffic, BisectionOfAMesh) {
  // 3 rows x 4 cols, cut between columns 1 and 2.
  const MeshShape s{Topology::Mesh, {4, 3, 1}};
  EXPECT_EQ(bisection_axis(s), 0);
  EXPECT_EQ(bisection_width(s), 3);
  const int n = 12;
  std::vector<std::uint64_t> bytes(static_cast<std::size_t>(n * n), 0);
  const auto send = [&](int src, int dst, std::uint64_t b) {
    bytes[static_cast<std::size_t>(src * n + dst)] = b;
  };
  send(0, 3, 100);  // row 0, crosses going up in x
  send(3, 0, 50);   // back
  send(0, 1, 7);    // stays in the lower half
  send(4, 11, 20);  // x first along row 1 (crosses), then y in column 3
  send(2, 10, 9);   // column 2 only: never crosses
  const TrafficStats t = route_traffic(s, bytes, n);
  EXPECT_EQ(t.bisection_bytes, 170u);
  EXPECT_EQ(t.bisection_bytes_one_way, 120u);
}

TEST(RouteTraffic, BisectionOfATorusIncludesTheWrap) {
  const MeshShape s{Topology::Torus, {4, 4, 1}};
  EXPECT_EQ(bisection_width(s), 8);
  int crossing = 0;
  for (int link = 0; link < link_count(s); ++link) crossing += crosses_bisection(s, link) ? 1 : 0;
  EXPECT_EQ(crossing, 2 * bisection_width(s));
  const int n = 16;
  std::vector<std::uint64_t> bytes(static_cast<std::size_t>(n * n), 0);
  const auto send = [&](int src, int dst, std::uint64_t b) {
    bytes[static_cast<std::size_t>(src * n + dst)] = b;
  };
  send(0, 3, 100);   // -x across the wrap: lower half to upper
  send(0, 2, 10);    // tie, + way: crosses the middle, lower to upper
  send(3, 0, 1);     // +x across the wrap: upper to lower
  send(1, 0, 1000);  // stays in the lower half
  const TrafficStats t = route_traffic(s, bytes, n);
  EXPECT_EQ(t.bisection_bytes, 111u);
  EXPECT_EQ(t.bisection_bytes_one_way, 110u);
}

TEST(RouteTraffic, BisectionWidths) {
  EXPECT_EQ(bisection_width({Topology::Mesh, {1, 1, 1}}), 0);
  EXPECT_EQ(bisection_width({Topology::Mesh, {6, 5, 1}}), 5);
  EXPECT_EQ(bisection_width({Topology::Torus, {6, 5, 1}}), 10);
  EXPECT_EQ(bisection_width({Topology::Mesh, {16, 16, 1}}), 16);
  EXPECT_EQ(bisection_width({Topology::Mesh3d, {4, 4, 4}}), 16);
  EXPECT_EQ(bisection_axis({Topology::Mesh3d, {2, 3, 4}}), 2);
  EXPECT_EQ(bisection_width({Topology::Mesh3d, {2, 3, 4}}), 6);
}

TEST(RouteTraffic, ChecksTheMatrix) {
  const MeshShape s{Topology::Mesh, {3, 3, 1}};
  EXPECT_THROW((void)route_traffic(s, std::vector<std::uint64_t>(80, 0), 9), InternalError);
  EXPECT_THROW((void)route_traffic(s, std::vector<std::uint64_t>(100, 0), 10), InternalError);
}

}  // namespace
}  // namespace deltacast
