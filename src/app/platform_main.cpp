// deltacast-platform: the SimGrid platform on which smpirun runs deltacast as a simulated Delta
// (scripts/delta.sh), from the same options the program itself is given.
//
//   deltacast-platform -np N --network FILE --hostfile FILE [--whole-delta] [deltacast options]
//
// Writes the network (the run's mesh, torus or 3D mesh, with --link-mbps, --hop-latency-us and
// --node-channel-mbps) for the platform plugin smpirun loads (simgrid_network.h) and the hostfile
// (rank r on node r), then prints smpirun's --cfg options, one a line. The
// deltacast options are checked as the program checks them for N ranks, so a bad one is reported
// here, before smpirun starts. --whole-delta puts the run's 2D mesh in the lower-left corner of
// the Delta's whole compute mesh (MachineParams::delta_mesh) instead of a platform of its size;
// under dimension-order routing no route leaves the run's rectangle, so only the host count
// differs.
#include <charconv>
#include <cstring>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "deltacast/check.h"
#include "deltacast/image_io.h"
#include "deltacast/mesh.h"
#include "deltacast/options.h"
#include "deltacast/simgrid_platform.h"

namespace {

constexpr const char* kUsage =
    "usage: deltacast-platform -np N --network FILE --hostfile FILE [--whole-delta] "
    "[deltacast options]";

struct ToolArgs {
  int ranks = 0;
  std::string network, hostfile;
  bool whole_delta = false;
  std::vector<const char*> deltacast_argv{"deltacast"};
};

int parse_ranks(std::string_view text) {
  int n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || n < 1 ||
      n > deltacast::kMaxMeshNodes) {
    throw deltacast::UserError("-np " + std::string(text) + ": give a rank count from 1 to " +
                               std::to_string(deltacast::kMaxMeshNodes));
  }
  return n;
}

ToolArgs parse_tool_args(int argc, char** argv) {
  ToolArgs a;
  int i = 1;
  const auto value = [&](const char* option) -> std::string {
    if (i + 1 >= argc) throw deltacast::UserError(std::string(option) + " needs a value");
    return argv[++i];
  };
  for (; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-np") {
      a.ranks = parse_ranks(value("-np"));
    } else if (arg == "--network") {
      a.network = value("--network");
    } else if (arg == "--hostfile") {
      a.hostfile = value("--hostfile");
    } else if (arg == "--whole-delta") {
      a.whole_delta = true;
    } else {
      break;  // the deltacast options
    }
  }
  for (; i < argc; ++i) a.deltacast_argv.push_back(argv[i]);
  if (a.ranks == 0 || a.network.empty() || a.hostfile.empty()) {
    throw deltacast::UserError(std::string("-np, --network and --hostfile are required; ") +
                               kUsage);
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace deltacast;
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::cout << kUsage << "\n";
    return 0;
  }
  try {
    const ToolArgs args = parse_tool_args(argc, argv);
    ParseResult parsed =
        parse_options(static_cast<int>(args.deltacast_argv.size()), args.deltacast_argv.data());
    if (parsed.exit_now) throw UserError("give deltacast's run options, not --help or --version");
    Options& o = parsed.options;
    open_inputs(o);  // the volume's size, for the checks against the rank count
    validate_for_ranks(o, args.ranks);
    const MeshShape shape = parse_mesh_shape(o.mesh_text, args.ranks, o.topology);
    const SimgridTorus torus =
        args.whole_delta ? simgrid_delta_torus(shape, o.machine) : simgrid_torus(shape);
    prepare_output_path(args.network, "--network");
    prepare_output_path(args.hostfile, "--hostfile");
    write_text_file(args.network, simgrid_network_text(simgrid_network(torus, o.machine)));
    write_text_file(args.hostfile, simgrid_hostfile(torus, args.ranks));
    for (const std::string& cfg : simgrid_config(o.machine)) std::cout << cfg << "\n";
  } catch (const UserError& e) {
    std::cerr << "deltacast-platform: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
