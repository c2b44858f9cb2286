// parse_options(): the CLI11 app, --help and the parse of argv (the options bound to their typed
// fields by options_bind.cpp); then the checks of options_check.cpp and options_output.cpp.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "deltacast/options.h"
#include "deltacast/tf_presets.h"
#include "deltacast/version.h"
#include "deltacast/volume_spec.h"
#include "options_internal.h"

namespace deltacast {

namespace {

// --help lists the options by section (in the order of each section's first option), then
// the examples.
void arrange_help(CLI::App& app) {
  const std::vector<std::pair<const char*, std::vector<const char*>>> sections{
      {"Data",
       {"--volume", "--dims", "--type", "--endian", "--spacing", "--header-skip", "--sources"}},
      {"Camera",
       {"--image", "--eye", "--look-at", "--up", "--fovy", "--ortho", "--frames", "--orbit",
        "--camera-path"}},
      {"Rendering",
       {"--mode", "--iso", "--surface-colour", "--surface-opacity", "--ambient", "--diffuse",
        "--specular", "--shininess", "--shade", "--tf", "--tf-range", "--opacity-unit", "--step",
        "--art", "--octree", "--adaptive", "--adaptive-tolerance", "--adaptive-lattice",
        "--threads"}},
      {"Compositing",
       {"--blocks", "--composite", "--sparse", "--region", "--assign", "--seed", "--exchange",
        "--wire", "--redistribution-only", "--algorithm", "--cache"}},
      {"Network and timing",
       {"--mesh", "--topology", "--link-mbps", "--node-channel-mbps", "--hop-latency-us",
        "--message-overhead-us", "--receive-overhead-us", "--network-time", "--emulate-network",
        "--node"}},
      {"Output",
       {"--output", "--no-output", "--png", "--exr-type", "--report", "--dump-local", "--overwrite",
        "--quiet"}},
      {"General", {"--help", "--version"}}};
  for (const auto& [section, names] : sections) {
    for (const char* name : names) app.get_option(name)->group(section);
  }
  app.footer(
      "Examples:\n"
      "  the built-in volume orbited in 36 frames on 8 ranks, with a report:\n"
      "    mpirun -np 8 deltacast --frames 36 --orbit 10 --output out/frame.%04d.exr \\\n"
      "        --png out/frame.%04d.png --report out/run.json\n"
      "  a CT scan's bone by direct volume rendering on 4 ranks:\n"
      "    mpirun -np 4 deltacast --volume scan.nrrd --mode dvr --tf ct-bone \\\n"
      "        --tf-range -1024,3071 --output out/bone.exr --png out/bone.png\n"
      "  the paper's Sec. 5 test program on 8 ranks, a 512x512 image, a 2x2x2 3D mesh:\n"
      "    mpirun -np 8 deltacast --redistribution-only --image 512x512 --topology mesh3d \\\n"
      "        --mesh 2x2x2 --report out/redistribution.csv\n"
      "From the source tree, scripts/run.sh -np N [options] runs the built program under mpirun\n"
      "with what Open MPI needs as root and with more ranks than cores.");
}

// Edits (insertions, deletions, substitutions, swaps of neighbours) that turn a into b.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min(
          {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

// "--frams: did you mean --frames?" for the first word that is not an option, when one option
// is within a third of its length in edits; "" when none is that close.
std::string closest_option_hint(const CLI::App& app, const std::vector<std::string>& extras) {
  for (const std::string& extra : extras) {
    if (extra.rfind("--", 0) != 0) continue;
    const std::string typed = extra.substr(0, extra.find('='));
    std::string best;
    std::size_t best_distance = std::max<std::size_t>(1, (typed.size() - 2) / 3) + 1;
    for (const CLI::Option* option : app.get_options()) {
      for (const std::string& name : option->get_lnames()) {
        const std::size_t distance = edit_distance(typed, "--" + name);
        if (distance < best_distance) {
          best_distance = distance;
          best = "--" + name;
        }
      }
    }
    if (!best.empty()) return typed + " is not an option: did you mean " + best + "?";
    return typed + " is not an option";
  }
  return "";
}

}  // namespace

ParseResult parse_options(int argc, const char* const* argv) {
  ParseResult result;
  Options& o = result.options;
  CLI::App app{
      "deltacast: object-partition volume ray casting on a virtual Touchstone-Delta-style\n"
      "multicomputer. Run it as: mpirun -np N deltacast [options]\n"
      "Outputs that exist are refused unless --overwrite is given; at the end rank 0 says\n"
      "what it wrote."};
  app.get_formatter()->column_width(34);
  detail::add_options(app, o);
  arrange_help(app);

  if (std::optional<std::string> message = cli::parse_command_line(
          app, argc, argv, "deltacast",
          [](const CLI::App& parsed) { return closest_option_hint(parsed, parsed.remaining()); })) {
    result.exit_now = true;
    result.message = std::move(*message);
    return result;
  }
  detail::check_options(app, o);
  return result;
}

}  // namespace deltacast
