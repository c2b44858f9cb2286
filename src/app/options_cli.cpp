// parse_options(): the CLI11 app, --help and the parse of argv; then the checks of
// options_volume.cpp, options_check.cpp and options_output.cpp.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <vector>

#include "deltacast/options.h"
#include "deltacast/tf_presets.h"
#include "deltacast/version.h"
#include "deltacast/volume_spec.h"
#include "options_internal.h"

namespace deltacast {

namespace detail {

namespace {

// Binds an option to its enum field through the enum's table (enum_names.h): the name given is
// parsed without regard to case as the command line is read, an unknown one refused with the
// table's message, and --help shows the field's default by name.
template <class E, std::size_t N>
CLI::Option* add_enum_option(CLI::App& app, const std::string& name, E& field,
                             const EnumTable<E, N>& table, const std::string& help) {
  CLI::Option* option = app.add_option_function<std::string>(
      name,
      [&field, &table, name](const std::string& text) { field = parse_enum(table, text, name); },
      help);
  option->default_str(std::string(name_of(table, field)));
  return option;
}

}  // namespace

void add_options(CLI::App& app, Options& o, OptionTexts& t) {
  app.add_option("--volume", o.volume,
                 "gaussian | gaussian:SIZE | gaussian:XxYxZ (the paper's analytic test data, "
                 "SIZE^3 or X*Y*Z voxels over the unit cube) | FILE.nrrd | FILE.nhdr | FILE.raw "
                 "(with --dims and --type)")
      ->capture_default_str();
  app.add_option("--dims", t.raw_dims, "raw files: voxels X,Y,Z");
  app.add_option("--type", t.raw_type, "raw files: " + enum_choices(kScalarTypes, " | ", " | "));
  app.add_option("--endian", t.raw_endian, "raw files: little | big (default little)");
  app.add_option("--spacing", t.raw_spacing, "raw files: voxel spacing SX,SY,SZ or S (default 1)");
  app.add_option("--header-skip", t.raw_skip,
                 "raw files: bytes to skip before the data (default 0)");
  app.add_option("--sources", o.sources_path,
                 "JSON file of Gaussian point and line sources replacing the built-in set");
  app.add_option("--blocks", t.blocks, "BX,BY,BZ blocks, product = ranks (default: near-cubic)");
  app.add_option("--image", t.image, "image size WxH in pixels")->capture_default_str();
  app.add_option("--eye", t.eye, "camera position X,Y,Z (default: an oblique view of the volume)");
  app.add_option("--look-at", t.look_at,
                 "point at the image centre X,Y,Z (default: volume centre)");
  app.add_option("--up", t.up, "up vector X,Y,Z")->capture_default_str();
  app.add_option("--fovy", o.camera.fovy_deg, "vertical field of view in degrees (perspective)")
      ->capture_default_str();
  app.add_option("--ortho", t.ortho,
                 "orthographic camera with this view height in world units instead");
  app.add_option("--frames", o.frames, "number of frames")->capture_default_str();
  app.add_option("--orbit", o.orbit_deg,
                 "degrees the camera orbits the look-at point (about --up) per frame")
      ->capture_default_str();
  app.add_option("--camera-path", o.camera_path_file,
                 "keyframe file ('time eye look-at up fovy' per line, see README) interpolated "
                 "over --frames; instead of --eye/--look-at/--up/--fovy/--orbit/--ortho");
  add_enum_option(app, "--mode", o.render.mode, kRenderModes,
                  "iso (isosurface) | dvr (direct volume rendering)");
  app.add_option("--iso", o.render.iso.value,
                 "isovalue (iso mode); for file volumes the default is the middle of the data's "
                 "range")
      ->capture_default_str();
  app.add_option("--surface-colour", t.surface_colour, "isosurface colour R,G,B in [0,1]")
      ->capture_default_str();
  app.add_option("--surface-opacity", o.render.iso.opacity,
                 "isosurface opacity in (0,1]; below 1 the surfaces behind show through")
      ->capture_default_str();
  app.add_option("--ambient", o.render.iso.ambient, "Blinn-Phong ambient weight")
      ->capture_default_str();
  app.add_option("--diffuse", o.render.iso.diffuse, "Blinn-Phong diffuse weight")
      ->capture_default_str();
  app.add_option("--specular", o.render.iso.specular, "Blinn-Phong specular weight")
      ->capture_default_str();
  app.add_option("--shininess", o.render.iso.shininess, "Blinn-Phong specular exponent")
      ->capture_default_str();
  app.add_option("--tf", o.tf_path,
                 "transfer function for dvr mode: a preset (" + tf_preset_names() +
                     ") or a file (lines 'value r g b opacity'; see README)");
  app.add_option("--tf-range", t.tf_range,
                 "LO,HI: stretch the transfer function's values onto this data range (default for "
                 "file volumes: the data's own range)");
  app.add_option("--opacity-unit", o.render.opacity_unit,
                 "world distance the transfer function's opacity refers to (default: largest "
                 "volume extent / 128)");
  app.add_option("--step", o.render.step_vox, "sample step along rays in voxels")
      ->capture_default_str();
  app.add_option("--art", t.art,
                 "adaptive ray termination: stop a ray at this opacity; 1 = off (exact)")
      ->type_name("FLOAT")
      ->capture_default_str();
  add_enum_option(app, "--shade", o.render.shade, kOnOff,
                  "dvr: light each sample by a headlight, its normal from the data's gradient "
                  "(Blinn-Phong with --ambient, --diffuse, --specular, --shininess): on | off");
  add_enum_option(app, "--octree", o.render.octree, kOnOff,
                  "min/max octree empty-space skipping: on | off (exact)");
  add_enum_option(app, "--adaptive", o.render.adaptive, kOnOff,
                  "adaptive image-space sampling (Shu & Liu triangles): on | off (approximate)");
  app.add_option("--adaptive-tolerance", o.render.adaptive_tolerance,
                 "largest corner colour difference a triangle may have without subdividing")
      ->capture_default_str();
  app.add_option("--adaptive-lattice", o.render.adaptive_lattice_px,
                 "coarse triangle lattice spacing in pixels, a power of two in [1, 64]")
      ->capture_default_str();
  app.add_option("--threads", o.render.threads,
                 "render threads per rank (under mpirun also give --bind-to none)")
      ->capture_default_str();
  app.add_option("--region", t.region,
                 "side of the square compositing regions in pixels, or auto (at least 4 regions "
                 "per rank, at most 16 px)")
      ->capture_default_str();
  add_enum_option(app, "--assign", o.assignment, kAssignments,
                  "region assignment: random (the paper's random interleaving) | interleaved "
                  "(round robin) | contiguous");
  t.seed = std::to_string(o.seed);
  app.add_option("--seed", t.seed, "seed of the random region assignment (0 to 2^64-1)")
      ->capture_default_str();
  add_enum_option(app, "--exchange", o.exchange, kExchangeMethods,
                  "redistribution transport: alltoallv | p2p (non-blocking point-to-point)");
  app.add_option("--composite", t.composite,
                 "compositing scheme: direct (send each region's fragments to its owner, the "
                 "paper's) | binary-swap (log2 rounds in visibility order; with a rank count that "
                 "is not a power of two the extra ranks first fold their image into the rank just "
                 "in front of them) | radix-k[:K1,K2,...] (rounds of groups of K ranks, factors "
                 "multiplying to the rank count; without them chosen as IceT does, 8 where it can)")
      ->capture_default_str();
  add_enum_option(
      app, "--sparse", o.sparse, kOnOff,
      "active-pixel encoding of the fragments, swap messages and gather: on (only the pixels "
      "that are not empty on the wire, with the runs of empty and active ones, as "
      "IceT's) | off (every pixel of each rectangle)");
  add_enum_option(
      app, "--wire", o.wire_format, kWirePixelFormats,
      "pixel format of the redistribution and the gather: float32 (16 B/px, lossless) | "
      "half (8 B/px) | unorm8 (4 B/px)");
  add_enum_option(app, "--algorithm", o.algorithm, kAlgorithms,
                  "object (render the rank's block, redistribute and composite pixels) | image "
                  "(render whole rays for the rank's screen tiles, fetching the bricks they meet)");
  app.add_option("--cache", t.cache,
                 "with --algorithm image: bytes of fetched bricks each rank keeps across frames, "
                 "least recently used evicted first (0 = none)")
      ->capture_default_str();
  app.add_flag("--emulate-network", o.emulate_network,
               "hold each exchange until the routed mesh model's time for its bytes has passed");
  app.add_flag("--redistribution-only", o.redistribution_only,
               "the paper's Sec. 5 test program: exchange the bounding rectangles' pixels "
               "without rendering or compositing");
  app.add_option("--mesh", o.mesh_text,
                 "virtual mesh: auto (smallest near-square) | RxC | AxBxC (mesh3d)")
      ->capture_default_str();
  app.add_option("--topology", t.topology, enum_choices(kTopologies, " | ", " | "))
      ->capture_default_str();
  t.link_mbps = o.machine.link_bytes_per_s / 1e6;
  t.hop_us = o.machine.hop_latency_s * 1e6;
  t.overhead_us = o.machine.message_overhead_s * 1e6;
  t.node_mbps = o.machine.node_channel_bytes_per_s / 1e6;
  t.receive_us = o.machine.receive_overhead_s * 1e6;
  app.add_option("--link-mbps", t.link_mbps, "link bandwidth c of the modelled network in MB/s")
      ->capture_default_str();
  app.add_option("--node-channel-mbps", t.node_mbps,
                 "bandwidth of each node's own channel to its router in MB/s (each direction: "
                 "what a node can send, and take in, per second)")
      ->capture_default_str();
  app.add_option("--hop-latency-us", t.hop_us, "per-hop routing latency in microseconds")
      ->capture_default_str();
  app.add_option("--message-overhead-us", t.overhead_us,
                 "software cost of one message at the sender, per send, in microseconds")
      ->capture_default_str();
  app.add_option("--receive-overhead-us", t.receive_us,
                 "software cost of one message at the receiver, per receive, in microseconds")
      ->capture_default_str();
  add_enum_option(app, "--network-time", o.network_time, kNetworkTimes,
                  "network phases of the emulated frame time: measured (wall clock; needs a core "
                  "per rank) | routed (the mesh model's prediction) | auto (measured when there "
                  "are at least as many cores as ranks); under SMPI (scripts/delta.sh) auto and "
                  "measured are the simulated clock's");
  app.add_option("--node", t.node,
                 "what prices each rank's render and composite compute: host (this machine's "
                 "thread CPU time) | i860 (the Delta's 40 MHz node, from the renderer's counts) "
                 "| FILE (a JSON object of seconds: frame_s per frame, and per operation ray_s, "
                 "sample_s, shading_s, interpolated_s, over_s, pack_s, unpack_s)")
      ->capture_default_str();
  app.add_option("--output", o.output,
                 "EXR file; with several frames a %d or %04d pattern, or NAME.NNNN.exr is used")
      ->capture_default_str();
  app.add_flag("--no-output", o.no_output, "write no EXR (for timing runs)");
  app.add_option("--png", o.png, "also write a PNG preview (sRGB, over black)");
  add_enum_option(app, "--exr-type", o.exr_type, kExrPixelTypes,
                  "EXR pixel type: " + enum_choices(kExrPixelTypes, " | ", " | "));
  app.add_option("--report", o.report_path, "per-frame report file: NAME.json or NAME.csv");
  app.add_option("--dump-local", o.dump_local_dir,
                 "folder for every rank's local image of every frame, as EXRs whose data window "
                 "is the rank's bounding rectangle (frame.NNNN.rank.RRRR.exr)");
  app.add_flag("--overwrite", o.overwrite,
               "replace output files that exist (images, report, local images); without it an "
               "existing one ends the run before any work");
  app.add_flag("--quiet", o.quiet,
               "print nothing but errors (no table, no progress line, no list of files written)");
  app.set_version_flag("--version", std::string("deltacast ") + DELTACAST_VERSION,
                       "print the version and exit");

  // --help lists the options by section (in the order of each section's first option), then
  // the examples.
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

}  // namespace detail

namespace {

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
  detail::OptionTexts t;
  detail::add_options(app, o, t);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    result.exit_now = true;
    result.message = app.help();
    return result;
  } catch (const CLI::CallForVersion& e) {
    result.exit_now = true;
    result.message = e.what();
    return result;
  } catch (const CLI::ExtrasError& e) {
    const std::string hint = closest_option_hint(app, app.remaining());
    throw UserError((hint.empty() ? std::string(e.what()) : hint) + " (see deltacast --help)");
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    throw UserError(what + " (see deltacast --help)");
  }
  o.machine.link_bytes_per_s = t.link_mbps * 1e6;
  o.machine.hop_latency_s = t.hop_us * 1e-6;
  o.machine.message_overhead_s = t.overhead_us * 1e-6;
  o.machine.node_channel_bytes_per_s = t.node_mbps * 1e6;
  o.machine.receive_overhead_s = t.receive_us * 1e-6;

  detail::parse_raw_options(t, o);
  detail::check_options(app, t, o);
  return result;
}

}  // namespace deltacast
