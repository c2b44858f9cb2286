// Deterministic dimension-order routing on a MeshShape and the link loads of a traffic matrix.
//
// The Delta's mesh routing chips route obliviously (a fixed path per source/destination pair) by
// wormhole: a message first moves along x until its column is right, then along y, then along z.
// On a torus each dimension takes the shorter way round; when both ways are equally long (the
// offset is exactly half an even ring) it goes the + way. Pure functions; no MPI.
//
// Links are directed: the channel that leaves `node` in `direction`. Its dense index is
// node * kDirections + direction, so there are link_count(shape) indices. Indices of channels a
// shape lacks (a mesh's boundary, any z channel in 2D, any channel along a dimension of length 1)
// exist but no route uses them; link_exists() tells which are real.
#pragma once

#include <cstdint>
#include <vector>

#include "deltacast/mesh.h"

namespace deltacast {

enum class Direction { PosX = 0, NegX = 1, PosY = 2, NegY = 3, PosZ = 4, NegZ = 5 };
inline constexpr int kDirections = 6;

inline int link_index(int node, Direction d) {
  return node * kDirections + static_cast<int>(d);
}
inline int link_node(int link) {
  return link / kDirections;
}
inline Direction link_direction(int link) {
  return static_cast<Direction>(link % kDirections);
}
inline int link_count(const MeshShape& shape) {
  return shape.node_count() * kDirections;
}

// Whether the channel is part of the shape (see the header comment).
bool link_exists(const MeshShape& shape, int link);
// The node a real link leads to (on a torus, across the wrap-around where it applies).
int link_target(const MeshShape& shape, int link);

// The links a message from src to dst crosses, in order; empty when src == dst.
std::vector<int> route_links(const MeshShape& shape, int src, int dst);
// route_links(shape, src, dst).size(), in closed form: the Manhattan distance on a mesh, the sum
// over dimensions of min(|d|, L - |d|) on a torus.
int hops(const MeshShape& shape, int src, int dst);

// The bisection: the cut across the shape's longest dimension (the lowest axis among equally long
// ones, which with near_square_mesh's convention is x) between coordinates L/2 - 1 and L/2,
// L/2 rounded down, so the halves hold floor(L/2) and ceil(L/2) slices (equal when L is even, as
// the paper's model assumes). On a torus the cut also severs the wrap-around channels between
// L - 1 and 0, which is what doubles its bisection (paper eq. 2).
int bisection_axis(const MeshShape& shape);
// Whether a real link crosses the bisection (in either direction).
bool crosses_bisection(const MeshShape& shape, int link);
// Channels crossing the bisection in one direction: node_count / L on a mesh, twice that on a
// torus, 0 when every dimension is 1. The paper's n / k (eq. 1) and 2 n / k (eq. 2).
int bisection_width(const MeshShape& shape);

// What one frame's traffic does to the network. A message is one nonzero entry bytes[src*n+dst]
// with src != dst; the src == dst entries never enter the network and are counted apart.
struct TrafficStats {
  std::vector<std::uint64_t> link_bytes;  // bytes over each link index, size link_count(shape)
  std::uint64_t busiest_link_bytes = 0;   // max of link_bytes
  int busiest_link = -1;                  // lowest index among the busiest; -1 if no link is used
  // Bytes over the bisection's links, both directions added together, and in the busier of the
  // two directions alone (lower half to upper, or back: each has its own channels).
  std::uint64_t bisection_bytes = 0;
  std::uint64_t bisection_bytes_one_way = 0;
  std::uint64_t total_bytes = 0;  // sum of messages' bytes: the redistribution size m
  std::uint64_t local_bytes = 0;  // sum of the src == dst entries
  std::uint64_t message_count = 0;
  // Mean route length weighted by bytes (sum bytes*hops / total_bytes: how far the average byte
  // travels, what loads links) and by messages (sum hops / message_count). 0 with no messages.
  double mean_hops_by_bytes = 0.0;
  double mean_hops_by_messages = 0.0;
  int max_hops = 0;
  // Per sending rank (size n): messages it sends and the longest route among them.
  std::vector<int> messages_per_sender;
  std::vector<int> max_hops_per_sender;
  // Per rank (size n): messages it receives, and the bytes that cross its own channels to the
  // router: injected (sent to other ranks) and ejected (received from them).
  std::vector<int> messages_per_receiver;
  std::vector<std::uint64_t> injected_bytes;
  std::vector<std::uint64_t> ejected_bytes;
  // The largest of all injected and ejected bytes, and the lowest rank that has it (-1 when no
  // message is sent).
  std::uint64_t busiest_node_channel_bytes = 0;
  int busiest_node_channel_rank = -1;
};

// Routes every message of an n x n traffic matrix, row-major: bytes[src * n + dst] is what rank
// src sends rank dst, rank r sitting on node r (node_of_block). Checks bytes.size() == n * n and
// 1 <= n <= shape.node_count().
TrafficStats route_traffic(const MeshShape& shape, const std::vector<std::uint64_t>& bytes, int n);

}  // namespace deltacast
