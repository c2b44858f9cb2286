// The virtual Touchstone Delta's network: a 2D mesh, a 2D torus or a 3D mesh of nodes, and where
// each rank's block sits on it (paper Sec. 5).
//
// Pure functions of integers: no MPI, no I/O, no global state.
//
// Node numbering is row-major on the mesh: node = (z * rows + y) * cols + x, with
// dims = {cols, rows, layers} (layers == 1 for the 2D topologies). Block b of the block
// decomposition (blocks enumerated in x,y,z order, i.e. block b is rank b) goes to node b, exactly
// as the paper maps a 2x2x2 partition onto nodes 0..7 of a 3x3 mesh, leaving node 8 idle.
#pragma once

#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "deltacast/enum_names.h"

namespace deltacast {

enum class Topology {
  Mesh,    // 2D mesh, no wrap-around links (the Delta)
  Torus,   // 2D torus: a 2D mesh plus wrap-around links in x and y
  Mesh3d,  // 3D mesh, no wrap-around links
};

inline constexpr EnumTable<Topology, 3> kTopologies{
    "topology",
    {{{Topology::Mesh, "mesh"}, {Topology::Torus, "torus"}, {Topology::Mesh3d, "mesh3d"}}}};

// "mesh", "torus", "mesh3d": the spelling used by --topology and in reports.
std::string_view topology_name(Topology t);
// Inverse of topology_name (without regard to case); throws UserError naming --topology, the bad
// value and the accepted ones.
Topology parse_topology(const std::string& text);

// Largest node count a shape may have: keeps node * 6 link indices and n*n traffic matrices in
// range of int and of memory.
inline constexpr int kMaxMeshNodes = 1 << 20;

struct MeshShape {
  Topology topology = Topology::Mesh;
  glm::ivec3 dims{1};  // x = columns, y = rows, z = layers (1 for Mesh and Torus)

  int node_count() const { return dims.x * dims.y * dims.z; }
  // Mesh coordinates of a node in [0, node_count()).
  glm::ivec3 coords(int node) const;
  // Node number of mesh coordinates inside dims.
  int node(const glm::ivec3& c) const;
  bool contains(const glm::ivec3& c) const {
    return c.x >= 0 && c.y >= 0 && c.z >= 0 && c.x < dims.x && c.y < dims.y && c.z < dims.z;
  }
  friend bool operator==(const MeshShape&, const MeshShape&) = default;
};

// "3x3 mesh", "5x6 torus", "2x3x4 mesh3d": rows x cols (layers x rows x cols in 3D), the order
// parse_mesh_shape reads.
std::string to_string(const MeshShape& shape);

// The smallest near-square shape holding at least n >= 1 nodes.
//  - Mesh, Torus: rows R and columns C with |R - C| <= 1 and R * C minimal; when R != C the
//    extra column goes to x (cols = rows + 1), so the longest dimension, the one the bisection
//    cuts, is x. n = 8 -> 3x3, n = 27 -> 5 rows x 6 cols, n = 216 -> 15x15.
//  - Mesh3d: near-cubic rather than the smallest k^3 >= n, the 3D analogue of the 2D rule: every
//    dimension is k or k + 1, the product is minimal, and x >= y >= z (n = 9 -> 3x2x2 = 12 nodes
//    instead of 27). n = k^3 still gives k x k x k.
MeshShape near_square_mesh(int n, Topology t);

// The shape given by --mesh for n ranks:
//  - "auto": near_square_mesh(n, t);
//  - "RxC" (Mesh, Torus): R rows, C columns;
//  - "LxRxC" (Mesh3d): L layers, R rows, C columns (the last number always varies fastest).
// Throws UserError, one line naming the value and what is accepted, when the text does not
// parse, a number is not positive, the dimension count does not match the topology, the shape
// exceeds kMaxMeshNodes, or it has fewer nodes than the n ranks.
MeshShape parse_mesh_shape(const std::string& text, int n, Topology t);

// Node that holds block (= rank) `block` of a run with shape.node_count() >= ranks: block b goes
// to node b (paper Sec. 5). Checks 0 <= block < node_count().
int node_of_block(const MeshShape& shape, int block);

}  // namespace deltacast
