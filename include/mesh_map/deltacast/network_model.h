// The paper's network model (Neumann, Secs. 3, 4.1.1, 4.3.2) and two predictions of what one
// frame's measured traffic would have cost on a Touchstone Delta-like machine.
//
// Units: sizes in bytes, bandwidths in bytes per second, times in seconds (`_s`). The paper counts
// pixels (p) and samples (d); a pixel count becomes bytes as pixels * bytes_per_pixel, which is
// what the `_bytes` arguments below take, so c must be in bytes/s for a time in seconds.
// The model is continuous: n is a node count and k the network's edge length with n = k^a for an
// a-dimensional network; for any other n, k = n^(1/a) (edge_length). Pure functions; no MPI.
//
// Sec. 3 assumes c keeps the normalized load at or below 0.3 on a mesh and 0.6 on a torus, where
// average latency is about the same in both; with twice the bisection (eq. 2) at twice the load,
// a torus carries four times a mesh's throughput (Sec. 4.3.2).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "deltacast/mesh.h"
#include "deltacast/routing.h"

namespace deltacast {

// Figures of the machine being emulated; every one is overridable (e.g. --link-mbps).
//
// The paper gives none of the network's figures (it names c, q and the load limits, Sec. 3, but
// no values), so they come from descriptions and measurements of the Delta published elsewhere:
// - The machine's own description (the dedication brochure of May 1991, quoted in J. Kubicky,
//   "Intel Touchstone Delta Info", comp.arch, 2 June 1991): 25 MB/s per channel between the
//   mesh routing chips, internode latency 75-150 ns through the routers.
// - Measured NX figures for node-to-node messages: R. J. Littlefield, "Characterizing and tuning
//   communications performance on the Touchstone DELTA and iPSC/860", Proc. Intel Supercomputer
//   Users' Group (1992), and T. H. Dunigan's ORNL reports on the Delta and the iPSC/860
//   (e.g. ORNL/TM-11983, 1992). As they are recalled here (the reports were not at hand to
//   check the exact numbers): a short message's one-way time is of the order of 70-80 us, almost
//   all of it software at the two ends, and a long message moves at a rate well below the
//   25 MB/s channel, of the order of 8-10 MB/s, set by the node's interface to its router rather
//   than by the mesh. The defaults below take 75 us and 10 MB/s from those ranges.
struct MachineParams {
  // c, one channel between routers, one direction (the brochure's 25 MB/s).
  double link_bytes_per_s = 25e6;
  // A node's own channel to its router, each direction (injection and ejection are separate):
  // the long-message NX rate between two nodes, ~10 MB/s (see above). Every byte a node sends
  // to other nodes goes out through it and every byte it receives comes in through it.
  double node_channel_bytes_per_s = 10e6;
  // Routing latency per hop of a wormhole header (the brochure's 75-150 ns; 0.1 us is taken).
  double hop_latency_s = 0.1e-6;
  // NX software cost of one message at the sending node (per send) and at the receiving node
  // (per receive). Together they make the ~75 us one-way time of a short message; the reports
  // give no split between the two ends, so it is taken as even.
  double message_overhead_s = 37.5e-6;
  double receive_overhead_s = 37.5e-6;
  // The Delta's i860 compute partition, {rows, cols}: commonly described as a 16 x 32 mesh
  // (512 nodes; the whole machine's mesh, service and I/O nodes included, was larger). The
  // paper's runs used near-square partitions of it (Sec. 5), up to 6^3 = 216 nodes.
  glm::ivec2 delta_mesh{16, 32};
  // Normalized loads the model allows (paper Sec. 3).
  double load_factor_mesh = 0.3;
  double load_factor_torus = 0.6;
};

// load_factor_torus for Torus, load_factor_mesh for Mesh and Mesh3d (eq. 10 uses 0.3 in 3D).
double load_factor(Topology t, const MachineParams& params);
// Whether a 2D shape fits in params.delta_mesh in either orientation (Mesh3d never does).
bool fits_machine(const MeshShape& shape, const MachineParams& params);

// k = n^(1/a): the edge length of an a-dimensional network of n nodes (paper Sec. 3).
double edge_length(double n, int dimension);

// Eq. 1: b_mesh = c n / k, bisection bandwidth of a mesh, per direction.
double bisection_bandwidth_mesh(double n, double k, double c_bytes_per_s);
// Eq. 2: b_torus = 2 c n / k.
double bisection_bandwidth_torus(double n, double k, double c_bytes_per_s);
// Eq. 3: q_mesh = 4 c / k, the per-node injection bandwidth that saturates a mesh's bisection
// under uniformly random destinations (half of each side's traffic crosses it).
double saturating_injection_mesh(double k, double c_bytes_per_s);
// Eq. 4: q_torus = 8 c / k.
double saturating_injection_torus(double k, double c_bytes_per_s);
// load_factor * n * q for the topology: the aggregate throughput the model allows, bytes/s.
// Torus: 0.6 n 8c/k = 4 times Mesh's 0.3 n 4c/k.
double model_throughput(Topology t, double n, double k, double c_bytes_per_s,
                        const MachineParams& params);

// Image partition with static data (Sec. 4.1.1).
// Eq. 5: m = d - r d / n, for a volume of d_bytes replicated r times (1 <= r <= n); 0 at r = n.
double image_partition_bytes(double d_bytes, double r, double n);
// Eq. 6: t = m / (0.3 n q_mesh) = m / (1.2 n^(1/2) c), 2D mesh.
double image_partition_time_2d_s(double m_bytes, double n, double c_bytes_per_s);
// Eq. 7: t = m / (1.2 n^(2/3) c), 3D mesh.
double image_partition_time_3d_s(double m_bytes, double n, double c_bytes_per_s);

// Object partition with block data (Sec. 4.3.2); p_bytes = image pixels * bytes per pixel.
// Eq. 8: m = p n^(1/3) (1 - 1/n).
double object_partition_bytes(double p_bytes, double n);
// Eq. 9: t = m / (0.3 n q_mesh) = p (1 - 1/n) / (1.2 n^(1/6) c), 2D mesh.
double object_partition_time_2d_s(double p_bytes, double n, double c_bytes_per_s);
// Eq. 10: t = p (1 - 1/n) / (1.2 n^(1/3) c), 3D mesh.
double object_partition_time_3d_s(double p_bytes, double n, double c_bytes_per_s);
// Not in the paper: the time each node's own channel needs for its share of eq. 8's m when the
// traffic is spread evenly, m / n over the node channel: p (1 - 1/n) n^(-2/3) / node_bytes_per_s.
// It falls as n^(-2/3), faster than eqs. 9-10, and bounds them from below at small n.
double object_partition_node_channel_time_s(double p_bytes, double n, double node_bytes_per_s);

// Eqs. 11-13: the screen grown with the data, p^(1/2) = 2 d^(1/3) pixels for d samples, so
// p = 4 d^(2/3) pixels.
// Eq. 11: m = 4 d^(2/3) n^(1/3) pixels, times bytes_per_pixel. As printed, eq. 11 drops eq. 8's
// (1 - 1/n) while eqs. 12-13 keep it; both are reproduced as printed.
double object_partition_scaled_bytes(double d_samples, double bytes_per_pixel, double n);
// Eq. 12: t = 4 d^(2/3) (1 - 1/n) / (1.2 n^(1/6) c), 2D mesh.
double object_partition_scaled_time_2d_s(double d_samples, double bytes_per_pixel, double n,
                                         double c_bytes_per_s);
// Eq. 13: t = 4 d^(2/3) (1 - 1/n) / (1.2 n^(1/3) c), 3D mesh.
double object_partition_scaled_time_3d_s(double d_samples, double bytes_per_pixel, double n,
                                         double c_bytes_per_s);

// (a) The paper's model applied to the size actually moved on the actual shape:
//   t = m / (load_factor * n * q) with q = 4c/k (8c/k on a torus),
// taking k = node_count / (bisection channels per direction of a mesh of that shape), so that
// n / k is the real bisection width (e.g. 15 for a 15x15 mesh, 5 for 5 rows x 6 cols); for an
// n = k^a shape this is exactly the denominator of eqs. 6, 7, 9 and 10. It simplifies to
//   t = m / (4 * load_factor * c * bisection_width(shape)).
// 0 when m is 0; a shape of one node must have m == 0 (checked).
double formula_time_s(const MeshShape& shape, std::uint64_t m_bytes, const MachineParams& params);

// The time the busiest node channel needs for its bytes: busiest_node_channel_bytes over the
// node channel's bandwidth (injection and ejection are separate channels, each at that rate).
double node_channel_time_s(const TrafficStats& stats, const MachineParams& params);

// The per-message software cost and the header's latency, the largest over ranks of
//   messages_sent * message_overhead_s + messages_received * receive_overhead_s
//     + longest route sent * hop_latency_s:
// a node's processor runs its sends and receives one after another (a gather's n - 1 receives
// at the root are n - 1 charges, not one).
double software_time_s(const TrafficStats& stats, const MachineParams& params);

// (b) From the routed traffic:
//   t = max(busiest_link_bytes / c, node_channel_time_s) + software_time_s.
// The busiest channel between routers and the busiest node channel must each carry their bytes
// one after another whatever the schedule, and under wormhole routing a message holds every
// channel of its path at once, so the slower of the two bounds the transfer; distance costs
// only the header's per-hop latency, since the body follows pipelined. Blocking of partially
// routed worms behind one another and source queueing are not modelled, so this is close to a
// lower bound; adding the software term rather than taking a max assumes a node's software
// cost does not overlap the transfers.
double routed_time_s(const TrafficStats& stats, const MachineParams& params);

struct RedistributionPrediction {
  // max(formula_time_s(shape, traffic.total_bytes, params), node_s): the paper's model with the
  // measured m, where no node can inject or take in faster than its own channel.
  double formula_s = 0.0;
  double routed_s = 0.0;    // routed_time_s(traffic, params) = max(link_s, node_s) + overhead_s
  double link_s = 0.0;      // busiest_link_bytes / c
  double node_s = 0.0;      // node_channel_time_s(traffic, params)
  double overhead_s = 0.0;  // software_time_s(traffic, params)
  TrafficStats traffic;
};

// Both predictions for one frame: `bytes` is the n x n matrix of route_traffic.
RedistributionPrediction predict_redistribution(const MeshShape& shape,
                                                const std::vector<std::uint64_t>& bytes, int n,
                                                const MachineParams& params);

}  // namespace deltacast
