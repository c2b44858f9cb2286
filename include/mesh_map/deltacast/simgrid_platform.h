// The virtual Delta as a SimGrid platform, for running deltacast under SMPI (scripts/delta.sh).
//
// SimGrid has no plain mesh, but its torus zone routes in dimension order (x, then y, then z)
// and takes the shorter way round each ring, ties the + way, as routing.h does. A mesh of
// C columns x R rows is therefore the lower-left corner of a 2C x 2R torus: between two nodes of
// the corner the way without wrap-around is never longer, so every route stays in the corner and
// crosses the links route_links() names. Mesh3d doubles all three dimensions the same way; a
// torus is itself. The extra hosts of the doubled torus are never given a rank.
//
// Every link is one direction of one channel (split duplex: the two directions do not share
// bandwidth) with the machine's channel bandwidth and per-hop latency. Each node is a small zone
// of its host and a router on the torus, joined by the node's own channel (split duplex too:
// injection and ejection apart) at params.node_channel_bytes_per_s, so a message crosses its
// sender's injection channel, the mesh links of its route and its receiver's ejection channel.
// The per-message software costs go to SMPI's smpi/os and smpi/ois (per send) and smpi/or (per
// receive). Pure functions.
#pragma once

#include <string>
#include <vector>

#include "deltacast/mesh.h"
#include "deltacast/network_model.h"

namespace deltacast {

// Where the ranks' nodes sit in SimGrid's cluster.
struct SimgridTorus {
  glm::ivec3 dims{1};        // the cluster's torus, x fastest (SimGrid's topo_parameters order)
  glm::ivec3 shape_dims{1};  // the shape whose nodes are its lower corner
  int host_count() const { return dims.x * dims.y * dims.z; }
  friend bool operator==(const SimgridTorus&, const SimgridTorus&) = default;
};

// The torus that holds `shape` (see the header comment).
SimgridTorus simgrid_torus(const MeshShape& shape);
// The torus that holds `shape` inside the Delta's whole 2D mesh (params.delta_mesh, rows x cols,
// in its lower-left corner): the shape must fit that mesh as it stands (rows <= 16, cols <= 32 for
// the default); throws UserError naming both otherwise.
SimgridTorus simgrid_delta_torus(const MeshShape& shape, const MachineParams& params);

// Host number in the cluster of mesh node `node` of the shape the torus was made for.
int simgrid_host(const SimgridTorus& torus, int node);
// SimGrid's name for host number `host`: "node-HOST".
std::string simgrid_host_name(int host);

// What SimGrid is told to build (simgrid_network.h builds it): the torus, its links, and each
// node's own channel to its router.
struct SimgridNetwork {
  SimgridTorus torus;
  double link_bytes_per_s = 0.0;
  double hop_latency_s = 0.0;
  double node_channel_bytes_per_s = 0.0;
  friend bool operator==(const SimgridNetwork&, const SimgridNetwork&) = default;
};
SimgridNetwork simgrid_network(const SimgridTorus& torus, const MachineParams& params);
// The file scripts/delta.sh hands the platform plugin: "key value" lines, doubles written so
// they read back exactly. parse_simgrid_network is its inverse; it throws UserError on a file it
// did not write (naming the line).
std::string simgrid_network_text(const SimgridNetwork& network);
SimgridNetwork parse_simgrid_network(const std::string& text);

// smpirun's hostfile: one line per rank, rank r on the host of node r (block r goes to node r).
std::string simgrid_hostfile(const SimgridTorus& torus, int ranks);
// The smpirun --cfg options that make SimGrid's network the one routed_time_s() describes: plain
// channels (CM02, no cross traffic, no TCP window limit), the per-message software cost on both
// sides, Open MPI's collective algorithms, and no computation but what deltacast injects.
std::vector<std::string> simgrid_config(const MachineParams& params);

}  // namespace deltacast
