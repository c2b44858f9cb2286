#include "deltacast/mesh.h"

#include <charconv>
#include <cstdint>
#include <sstream>
#include <vector>

#include "deltacast/check.h"

namespace deltacast {

std::string_view topology_name(Topology t) {
  return name_of(kTopologies, t);
}

Topology parse_topology(const std::string& text) {
  return parse_enum(kTopologies, text, "--topology");
}

glm::ivec3 MeshShape::coords(int node_number) const {
  DELTACAST_CHECK_GE(node_number, 0);
  DELTACAST_CHECK_LT(node_number, node_count());
  const int cols = dims.x;
  const int rows = dims.y;
  return {node_number % cols, (node_number / cols) % rows, node_number / (cols * rows)};
}

int MeshShape::node(const glm::ivec3& c) const {
  DELTACAST_CHECK(contains(c));
  return (c.z * dims.y + c.y) * dims.x + c.x;
}

std::string to_string(const MeshShape& shape) {
  std::ostringstream s;
  if (shape.topology == Topology::Mesh3d) s << shape.dims.z << "x";
  s << shape.dims.y << "x" << shape.dims.x << " " << topology_name(shape.topology);
  return s.str();
}

MeshShape near_square_mesh(int n, Topology t) {
  DELTACAST_CHECK_GE(n, 1);
  DELTACAST_CHECK_LE(n, kMaxMeshNodes);
  const std::int64_t need = n;
  if (t == Topology::Mesh3d) {
    int k = 1;
    while (std::int64_t{k} * k * k < need) ++k;
    // The smallest k with k^3 >= n; then the candidates in increasing size.
    --k;
    const int k1 = k + 1;
    if (k > 0) {
      if (std::int64_t{k} * k * k1 >= need) return {t, {k1, k, k}};
      if (std::int64_t{k} * k1 * k1 >= need) return {t, {k1, k1, k}};
    }
    return {t, {k1, k1, k1}};
  }
  int k = 1;
  while (std::int64_t{k} * k < need) ++k;
  // k x k holds n; (k-1) x k might too and is smaller.
  if (k > 1 && std::int64_t{k - 1} * k >= need) return {t, {k, k - 1, 1}};
  return {t, {k, k, 1}};
}

namespace {

[[noreturn]] void bad_mesh(const std::string& text, Topology t) {
  const bool three_d = t == Topology::Mesh3d;
  throw UserError("--mesh " + text + " is not auto or " +
                  (three_d ? "LxRxC (layers x rows x columns" : "RxC (rows x columns") +
                  ", positive integers) as --topology " + std::string(topology_name(t)) + " needs");
}

}  // namespace

MeshShape parse_mesh_shape(const std::string& text, int n, Topology t) {
  DELTACAST_CHECK_GE(n, 1);
  if (text == "auto") {
    if (n > kMaxMeshNodes) {
      throw UserError(std::to_string(n) + " ranks exceed the largest mesh of " +
                      std::to_string(kMaxMeshNodes) + " nodes");
    }
    return near_square_mesh(n, t);
  }
  std::vector<int> numbers;
  const char* p = text.data();
  const char* end = p + text.size();
  while (true) {
    int value = 0;
    const auto [next, ec] = std::from_chars(p, end, value);
    if (ec != std::errc() || value <= 0) bad_mesh(text, t);
    numbers.push_back(value);
    p = next;
    if (p == end) break;
    if (*p != 'x' && *p != 'X') bad_mesh(text, t);
    ++p;
  }
  const std::size_t expected = t == Topology::Mesh3d ? 3 : 2;
  if (numbers.size() != expected) bad_mesh(text, t);
  std::int64_t count = 1;
  for (int v : numbers) {
    count *= v;
    if (count > kMaxMeshNodes) {
      throw UserError("--mesh " + text + " has more than the " + std::to_string(kMaxMeshNodes) +
                      " nodes a mesh may have");
    }
  }
  if (count < n) {
    throw UserError("--mesh " + text + " has " + std::to_string(count) + " nodes, fewer than the " +
                    std::to_string(n) + " ranks");
  }
  // The last number is the fastest-varying dimension, x.
  if (t == Topology::Mesh3d) return {t, {numbers[2], numbers[1], numbers[0]}};
  return {t, {numbers[1], numbers[0], 1}};
}

int node_of_block(const MeshShape& shape, int block) {
  DELTACAST_CHECK_GE(block, 0);
  DELTACAST_CHECK_LT(block, shape.node_count());
  return block;
}

}  // namespace deltacast
