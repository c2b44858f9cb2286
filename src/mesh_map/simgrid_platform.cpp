#include "deltacast/simgrid_platform.h"

#include <cstdint>
#include <cstdio>
#include <sstream>

#include "deltacast/check.h"

namespace deltacast {

namespace {

// Enough digits that SimGrid reads back the double that was written.
std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

SimgridTorus simgrid_torus(const MeshShape& shape) {
  SimgridTorus t;
  t.shape_dims = shape.dims;
  if (shape.topology == Topology::Torus) {
    t.dims = shape.dims;
    return t;
  }
  // A dimension of length 1 needs no doubling: no route moves along it.
  for (int a = 0; a < 3; ++a) t.dims[a] = shape.dims[a] == 1 ? 1 : 2 * shape.dims[a];
  return t;
}

SimgridTorus simgrid_delta_torus(const MeshShape& shape, const MachineParams& params) {
  const int rows = params.delta_mesh.x, cols = params.delta_mesh.y;
  if (shape.topology != Topology::Mesh || shape.dims.y > rows || shape.dims.x > cols) {
    throw UserError("--whole-delta: the run's " + to_string(shape) + " is not a part of the " +
                    "Delta's " + std::to_string(rows) + "x" + std::to_string(cols) +
                    " mesh; give a 2D mesh of at most " + std::to_string(rows) + " rows and " +
                    std::to_string(cols) + " columns");
  }
  SimgridTorus t = simgrid_torus(MeshShape{Topology::Mesh, glm::ivec3(cols, rows, 1)});
  t.shape_dims = shape.dims;
  return t;
}

int simgrid_host(const SimgridTorus& torus, int node) {
  const glm::ivec3 d = torus.shape_dims;
  DELTACAST_CHECK(node >= 0 && node < d.x * d.y * d.z);
  const int x = node % d.x, y = (node / d.x) % d.y, z = node / (d.x * d.y);
  DELTACAST_CHECK(x < torus.dims.x && y < torus.dims.y && z < torus.dims.z);
  return (z * torus.dims.y + y) * torus.dims.x + x;
}

std::string simgrid_host_name(int host) {
  return "node-" + std::to_string(host);
}

SimgridNetwork simgrid_network(const SimgridTorus& torus, const MachineParams& params) {
  DELTACAST_CHECK_LT(0.0, params.link_bytes_per_s);
  DELTACAST_CHECK_LT(0.0, params.node_channel_bytes_per_s);
  DELTACAST_CHECK_GE(params.hop_latency_s, 0.0);
  return {torus, params.link_bytes_per_s, params.hop_latency_s, params.node_channel_bytes_per_s};
}

std::string simgrid_network_text(const SimgridNetwork& n) {
  const SimgridTorus& t = n.torus;
  std::ostringstream s;
  s << "# deltacast's simulated Delta: a " << t.shape_dims.y << " x " << t.shape_dims.x << " x "
    << t.shape_dims.z << " network in the lower corner of a torus (scripts/delta.sh)\n"
    << "torus " << t.dims.x << " " << t.dims.y << " " << t.dims.z << "\n"
    << "shape " << t.shape_dims.x << " " << t.shape_dims.y << " " << t.shape_dims.z << "\n"
    << "link_bytes_per_s " << number(n.link_bytes_per_s) << "\n"
    << "hop_latency_s " << number(n.hop_latency_s) << "\n"
    << "node_channel_bytes_per_s " << number(n.node_channel_bytes_per_s) << "\n";
  return s.str();
}

SimgridNetwork parse_simgrid_network(const std::string& text) {
  SimgridNetwork n;
  std::istringstream in(text);
  std::string line;
  int seen = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string key;
    fields >> key;
    bool ok = true;
    if (key == "torus" || key == "shape") {
      glm::ivec3& d = key == "torus" ? n.torus.dims : n.torus.shape_dims;
      ok = static_cast<bool>(fields >> d.x >> d.y >> d.z) && d.x > 0 && d.y > 0 && d.z > 0 &&
           std::int64_t{d.x} * d.y * d.z <= kMaxMeshNodes * std::int64_t{8};
    } else if (key == "link_bytes_per_s") {
      ok = static_cast<bool>(fields >> n.link_bytes_per_s) && n.link_bytes_per_s > 0.0;
    } else if (key == "hop_latency_s") {
      ok = static_cast<bool>(fields >> n.hop_latency_s) && n.hop_latency_s >= 0.0;
    } else if (key == "node_channel_bytes_per_s") {
      ok = static_cast<bool>(fields >> n.node_channel_bytes_per_s) &&
           n.node_channel_bytes_per_s > 0.0;
    } else {
      ok = false;
    }
    std::string rest;
    if (!ok || fields >> rest) {
      throw UserError("simulated Delta network file: bad line \"" + line +
                      "\" (write it with deltacast-platform)");
    }
    ++seen;
  }
  const glm::ivec3 t = n.torus.dims, s = n.torus.shape_dims;
  if (seen != 5 || s.x > t.x || s.y > t.y || s.z > t.z) {
    throw UserError(
        "simulated Delta network file: it needs torus, shape (inside the torus), "
        "link_bytes_per_s, hop_latency_s and node_channel_bytes_per_s once each (write it with "
        "deltacast-platform)");
  }
  return n;
}

std::string simgrid_hostfile(const SimgridTorus& torus, int ranks) {
  std::string s;
  for (int r = 0; r < ranks; ++r) s += simgrid_host_name(simgrid_host(torus, r)) + "\n";
  return s;
}

std::vector<std::string> simgrid_config(const MachineParams& params) {
  // SimGrid reads these as times with units: a fixed cost, nothing per byte, for any size.
  const auto cost = [](double s) {
    char us[40];
    std::snprintf(us, sizeof us, "%.9g", 1e6 * s);  // to the picosecond
    return "0:" + std::string(us) + "us:0";
  };
  return {
      "network/model:CM02", "network/crosstraffic:0", "smpi/os:" + cost(params.message_overhead_s),
      "smpi/ois:" + cost(params.message_overhead_s), "smpi/or:" + cost(params.receive_overhead_s),
      // SMPI charges smpi/or only for messages it buffers (sent detached): every message but the
      // exchange's synchronous sends is, and those charge the receive overhead themselves.
      "smpi/send-is-detached-thresh:2147483647",
      // Recomputes every flow's share at each event: exact, and faster than the lazy default here,
      // where one mesh couples every flow to every other.
      "network/optim:Full", "smpi/coll-selector:ompi", "smpi/simulate-computation:no",
      "smpi/wtime:0"};
}

}  // namespace deltacast
