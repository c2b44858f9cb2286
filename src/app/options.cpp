#include "deltacast/options.h"

#include <CLI/CLI.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "deltacast/block_decomposition.h"
#include "deltacast/camera.h"
#include "deltacast/check.h"
#include "deltacast/gaussian_field.h"
#include "deltacast/input_file.h"
#include "deltacast/node_model.h"
#include "deltacast/quote.h"
#include "deltacast/scene.h"
#include "deltacast/tf_presets.h"
#include "deltacast/version.h"
#include "deltacast/volume_source.h"
#include "deltacast/volume_spec.h"
#include "text_parse.h"

namespace deltacast {

namespace {

// --node: a named model, or a JSON file of costs (node_model.h).
NodeModel parse_node_option(const std::string& text) {
  if (std::optional<NodeModel> preset = preset_node_model(text)) return *preset;
  const std::string accepted = "give host, i860 or a JSON file of seconds per operation";
  std::string why;
  const int fd = open_regular_file(text, &why);
  if (fd < 0) {
    throw UserError("--node " + quote_input(text) + " is not host, i860 or a readable file (" +
                    why + "); " + accepted);
  }
  ::close(fd);
  NodeModel m;
  m.name = text;
  m.measured = false;
  m.costs = parse_node_costs(read_regular_file(text, "--node"), text);
  return m;
}

using detail::counted;
using detail::parse_float;
using detail::parse_int;
using detail::split;

glm::vec3 parse_vec3(const std::string& text, const std::string& option) {
  glm::vec3 v(0.0f);
  if (detail::parse_float3(text, &v)) return v;
  throw UserError(option + " " + text + " is not three numbers: give X,Y,Z such as 0.5,0.5,3");
}

glm::ivec3 parse_ivec3(const std::string& text, const std::string& option, char sep,
                       const std::string& example) {
  const auto parts = split(text, sep);
  glm::ivec3 v(0);
  if (parts.size() == 3 && parse_int(parts[0], &v.x) && parse_int(parts[1], &v.y) &&
      parse_int(parts[2], &v.z)) {
    return v;
  }
  throw UserError(option + " " + text + " is not three whole numbers: give them as " + example);
}

void parse_image_size(const std::string& text, CameraSpec* camera) {
  const auto parts = split(text, 'x');
  int w = 0, h = 0;
  if (parts.size() != 2 || !parse_int(parts[0], &w) || !parse_int(parts[1], &h)) {
    throw UserError("--image " + text + " is not WIDTHxHEIGHT: give it as 256x256");
  }
  if (w < 1 || h < 1 || w > 32768 || h > 32768) {
    throw UserError("--image " + text + " is out of range: width and height must be 1 to 32768");
  }
  camera->width_px = w;
  camera->height_px = h;
}

void require(bool ok, const std::string& option, const std::string& value,
             const std::string& accepted) {
  if (!ok) throw UserError(option + " " + value + " is out of range: " + accepted);
}

// --algorithm and --cache, and the options image partition has no use for.
void check_algorithm(const CLI::App& app, const std::string& algorithm, const std::string& cache,
                     Options& o) {
  o.algorithm = parse_enum(kAlgorithms, algorithm, "--algorithm");
  const std::optional<std::uint64_t> bytes = detail::parse_whole<std::uint64_t>(cache);
  if (!bytes || cache.empty() || cache.front() < '0' || cache.front() > '9') {
    throw UserError("--cache " + quote_input(cache) +
                    " is not a whole number of bytes from 0 to 2^64-1");
  }
  o.cache_bytes = *bytes;
  if (o.algorithm == Algorithm::Object) {
    if (app.count("--cache") > 0) {
      o.warnings.push_back("--cache has no effect with --algorithm object (it applies to image)");
    }
    return;
  }
  const auto refuse = [](const std::string& what, const std::string& why) {
    throw UserError(what + " cannot be used with --algorithm image: " + why);
  };
  if (o.composite.scheme != CompositeScheme::Direct) {
    refuse("--composite " + app.get_option("--composite")->as<std::string>(),
           "its tiles are rendered whole, nothing is composited across ranks (give --composite "
           "direct or --algorithm object)");
  }
  if (o.redistribution_only) {
    refuse("--redistribution-only",
           "the Sec. 5 test program redistributes pixels (give "
           "--algorithm object)");
  }
  if (o.render.adaptive) {
    refuse("--adaptive on",
           "adaptive sampling subdivides a block's whole image, not a tile's "
           "(give --adaptive off)");
  }
  if (!o.dump_local_dir.empty()) {
    refuse("--dump-local", "a rank has no local image of its block (give --algorithm object)");
  }
  if (app.count("--exchange") > 0) {
    o.warnings.push_back(
        "--exchange has no effect with --algorithm image (bricks travel in one point-to-point "
        "exchange)");
  }
}

std::string str(float v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string str(const glm::vec3& v) {
  std::ostringstream s;
  s << v.x << "," << v.y << "," << v.z;
  return s.str();
}

// Runs a parser from another library whose UserError may not name the option the user typed, and
// makes its message start with that option.
template <class F>
auto naming_option(const std::string& option, F&& parse) {
  try {
    return parse();
  } catch (const UserError& e) {
    const std::string what = e.what();
    if (what.rfind(option, 0) == 0) throw;
    throw UserError(option + ": " + what);
  }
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

// --dump-local is created by the frame loop, after every other check has passed, so that a run
// refused here leaves nothing behind; this makes sure that creating it will work.
void check_dump_folder(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p(dir);
  if (fs::exists(p, ec) && !fs::is_directory(p, ec)) {
    throw UserError("--dump-local " + dir + " is not a folder: give a folder name");
  }
  // The deepest part of the path that exists must be a folder this process may write into.
  fs::path existing = p;
  while (!existing.empty() && !fs::exists(existing, ec)) existing = existing.parent_path();
  if (existing.empty()) existing = ".";
  if (!fs::is_directory(existing, ec)) {
    throw UserError("--dump-local " + dir + ": cannot create the folder, " + existing.string() +
                    " is not a folder");
  }
  if (::access(existing.c_str(), W_OK) != 0) {
    throw UserError("--dump-local " + dir + ": the folder " + existing.string() +
                    " is not writable");
  }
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

  std::string eye, look_at, up = "0,1,0", blocks, image = "256x256", mode = "iso";
  std::string assign = "random", exchange = "p2p", topology = "mesh", exr_type = "half";
  std::string surface_colour = "0.95,0.80,0.55";
  float ortho = 0.0f;
  std::string art = "0.98";

  app.add_option("--volume", o.volume,
                 "gaussian | gaussian:SIZE | gaussian:XxYxZ (the paper's analytic test data, "
                 "SIZE^3 or X*Y*Z voxels over the unit cube) | FILE.nrrd | FILE.nhdr | FILE.raw "
                 "(with --dims and --type)")
      ->capture_default_str();
  std::string raw_dims, raw_type, raw_endian, raw_spacing, raw_skip, tf_range;
  app.add_option("--dims", raw_dims, "raw files: voxels X,Y,Z");
  app.add_option("--type", raw_type, "raw files: " + enum_choices(kScalarTypes, " | ", " | "));
  app.add_option("--endian", raw_endian, "raw files: little | big (default little)");
  app.add_option("--spacing", raw_spacing, "raw files: voxel spacing SX,SY,SZ or S (default 1)");
  app.add_option("--header-skip", raw_skip, "raw files: bytes to skip before the data (default 0)");
  app.add_option("--sources", o.sources_path,
                 "JSON file of Gaussian point and line sources replacing the built-in set");
  app.add_option("--blocks", blocks, "BX,BY,BZ blocks, product = ranks (default: near-cubic)");
  app.add_option("--image", image, "image size WxH in pixels")->capture_default_str();
  app.add_option("--eye", eye, "camera position X,Y,Z (default: an oblique view of the volume)");
  app.add_option("--look-at", look_at, "point at the image centre X,Y,Z (default: volume centre)");
  app.add_option("--up", up, "up vector X,Y,Z")->capture_default_str();
  app.add_option("--fovy", o.camera.fovy_deg, "vertical field of view in degrees (perspective)")
      ->capture_default_str();
  app.add_option("--ortho", ortho,
                 "orthographic camera with this view height in world units instead");
  app.add_option("--frames", o.frames, "number of frames")->capture_default_str();
  app.add_option("--orbit", o.orbit_deg,
                 "degrees the camera orbits the look-at point (about --up) per frame")
      ->capture_default_str();
  app.add_option("--camera-path", o.camera_path_file,
                 "keyframe file ('time eye look-at up fovy' per line, see README) interpolated "
                 "over --frames; instead of --eye/--look-at/--up/--fovy/--orbit/--ortho");
  app.add_option("--mode", mode, "iso (isosurface) | dvr (direct volume rendering)")
      ->capture_default_str();
  app.add_option("--iso", o.render.iso.value,
                 "isovalue (iso mode); for file volumes the default is the middle of the data's "
                 "range")
      ->capture_default_str();
  app.add_option("--surface-colour", surface_colour, "isosurface colour R,G,B in [0,1]")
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
  app.add_option("--tf-range", tf_range,
                 "LO,HI: stretch the transfer function's values onto this data range (default for "
                 "file volumes: the data's own range)");
  app.add_option("--opacity-unit", o.render.opacity_unit,
                 "world distance the transfer function's opacity refers to (default: largest "
                 "volume extent / 128)");
  app.add_option("--step", o.render.step_vox, "sample step along rays in voxels")
      ->capture_default_str();
  app.add_option("--art", art,
                 "adaptive ray termination: stop a ray at this opacity; 1 = off (exact)")
      ->type_name("FLOAT")
      ->capture_default_str();
  std::string octree = "on", adaptive = "off";
  std::string shade = "off";
  app.add_option("--shade", shade,
                 "dvr: light each sample by a headlight, its normal from the data's gradient "
                 "(Blinn-Phong with --ambient, --diffuse, --specular, --shininess): on | off")
      ->capture_default_str();
  app.add_option("--octree", octree, "min/max octree empty-space skipping: on | off (exact)")
      ->capture_default_str();
  app.add_option("--adaptive", adaptive,
                 "adaptive image-space sampling (Shu & Liu triangles): on | off (approximate)")
      ->capture_default_str();
  app.add_option("--adaptive-tolerance", o.render.adaptive_tolerance,
                 "largest corner colour difference a triangle may have without subdividing")
      ->capture_default_str();
  app.add_option("--adaptive-lattice", o.render.adaptive_lattice_px,
                 "coarse triangle lattice spacing in pixels, a power of two in [1, 64]")
      ->capture_default_str();
  app.add_option("--threads", o.render.threads,
                 "render threads per rank (under mpirun also give --bind-to none)")
      ->capture_default_str();
  std::string region = "auto";
  app.add_option("--region", region,
                 "side of the square compositing regions in pixels, or auto (at least 4 regions "
                 "per rank, at most 16 px)")
      ->capture_default_str();
  app.add_option("--assign", assign,
                 "region assignment: random (the paper's random interleaving) | interleaved "
                 "(round robin) | contiguous")
      ->capture_default_str();
  std::string seed = std::to_string(o.seed);
  app.add_option("--seed", seed, "seed of the random region assignment (0 to 2^64-1)")
      ->capture_default_str();
  app.add_option("--exchange", exchange,
                 "redistribution transport: alltoallv | p2p (non-blocking point-to-point)")
      ->capture_default_str();
  std::string composite = "direct";
  app.add_option("--composite", composite,
                 "compositing scheme: direct (send each region's fragments to its owner, the "
                 "paper's) | binary-swap (log2 rounds in visibility order; with a rank count that "
                 "is not a power of two the extra ranks first fold their image into the rank just "
                 "in front of them) | radix-k[:K1,K2,...] (rounds of groups of K ranks, factors "
                 "multiplying to the rank count; without them chosen as IceT does, 8 where it can)")
      ->capture_default_str();
  std::string sparse = "off";
  app.add_option(
         "--sparse", sparse,
         "active-pixel encoding of the fragments, swap messages and gather: on (only the pixels "
         "that are not empty on the wire, with the runs of empty and active ones, as "
         "IceT's) | off (every pixel of each rectangle)")
      ->capture_default_str();
  std::string wire = "float32";
  app.add_option("--wire", wire,
                 "pixel format of the redistribution and the gather: float32 (16 B/px, lossless) | "
                 "half (8 B/px) | unorm8 (4 B/px)")
      ->capture_default_str();
  std::string algorithm = "object";
  app.add_option("--algorithm", algorithm,
                 "object (render the rank's block, redistribute and composite pixels) | image "
                 "(render whole rays for the rank's screen tiles, fetching the bricks they meet)")
      ->capture_default_str();
  std::string cache = "0";
  app.add_option("--cache", cache,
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
  app.add_option("--topology", topology, enum_choices(kTopologies, " | ", " | "))
      ->capture_default_str();
  double link_mbps = o.machine.link_bytes_per_s / 1e6;
  double hop_us = o.machine.hop_latency_s * 1e6;
  double overhead_us = o.machine.message_overhead_s * 1e6;
  double node_mbps = o.machine.node_channel_bytes_per_s / 1e6;
  double receive_us = o.machine.receive_overhead_s * 1e6;
  app.add_option("--link-mbps", link_mbps, "link bandwidth c of the modelled network in MB/s")
      ->capture_default_str();
  app.add_option("--node-channel-mbps", node_mbps,
                 "bandwidth of each node's own channel to its router in MB/s (each direction: "
                 "what a node can send, and take in, per second)")
      ->capture_default_str();
  app.add_option("--hop-latency-us", hop_us, "per-hop routing latency in microseconds")
      ->capture_default_str();
  app.add_option("--message-overhead-us", overhead_us,
                 "software cost of one message at the sender, per send, in microseconds")
      ->capture_default_str();
  app.add_option("--receive-overhead-us", receive_us,
                 "software cost of one message at the receiver, per receive, in microseconds")
      ->capture_default_str();
  std::string network_time = "auto";
  app.add_option("--network-time", network_time,
                 "network phases of the emulated frame time: measured (wall clock; needs a core "
                 "per rank) | routed (the mesh model's prediction) | auto (measured when there "
                 "are at least as many cores as ranks); under SMPI (scripts/delta.sh) auto and "
                 "measured are the simulated clock's")
      ->capture_default_str();
  std::string node = "host";
  app.add_option("--node", node,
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
  app.add_option("--exr-type", exr_type,
                 "EXR pixel type: " + enum_choices(kExrPixelTypes, " | ", " | "))
      ->capture_default_str();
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
  o.machine.link_bytes_per_s = link_mbps * 1e6;
  o.machine.hop_latency_s = hop_us * 1e-6;
  o.machine.message_overhead_s = overhead_us * 1e-6;
  o.machine.node_channel_bytes_per_s = node_mbps * 1e6;
  o.machine.receive_overhead_s = receive_us * 1e-6;

  const bool raw_given = !raw_dims.empty() || !raw_type.empty() || !raw_endian.empty() ||
                         !raw_spacing.empty() || !raw_skip.empty();
  if (raw_given) {
    RawSpec raw;
    if (!raw_dims.empty()) raw.dims = parse_raw_dims(raw_dims);
    if (!raw_type.empty()) raw.type = parse_raw_type(raw_type);
    if (!raw_endian.empty()) raw.byte_order = parse_raw_endian(raw_endian);
    if (!raw_spacing.empty()) raw.spacing = parse_raw_spacing(raw_spacing);
    if (!raw_skip.empty()) raw.header_skip_bytes = parse_raw_header_skip(raw_skip);
    o.raw = raw;
  }
  if (!o.sources_path.empty() && names_gaussian_volume(o.volume)) {
    (void)naming_option("--sources", [&] { return load_gaussian_sources(o.sources_path); });
  }
  {
    // Opening reads only the header (and checks the file's size), so every rank can afford it.
    const auto source = open_volume(o.volume, o.raw ? &*o.raw : nullptr, o.sources_path);
    o.grid = source->grid();
    o.dims = o.grid.dims;
    o.volume_description = describe(source->description(), o.grid);
    o.volume_data_path = source->description().path;
  }
  o.iso_given = app.count("--iso") > 0;
  if (!tf_range.empty()) {
    const auto parts = split(tf_range, ',');
    glm::vec2 r(0.0f);
    if (parts.size() != 2 || !parse_float(parts[0], &r.x) || !parse_float(parts[1], &r.y) ||
        !(r.y > r.x)) {
      throw UserError("--tf-range " + quote_input(tf_range) +
                      " is not LO,HI with LO < HI: give it as 0,1200");
    }
    const float span = r.y - r.x;
    if (!(span >= kMinTfSpan && span <= kMaxTfSpan)) {
      throw UserError("--tf-range " + quote_input(tf_range) + " spans " + str(span) +
                      ": give LO,HI with HI - LO from " + str(kMinTfSpan) + " to " +
                      str(kMaxTfSpan));
    }
    o.tf_range = r;
  }
  const auto on_off = [](const std::string& text, const char* option) {
    return parse_enum(kOnOff, text, option);
  };
  o.render.octree = on_off(octree, "--octree");
  o.render.adaptive = on_off(adaptive, "--adaptive");
  o.render.shade = on_off(shade, "--shade");
  o.sparse = on_off(sparse, "--sparse");
  require(o.render.adaptive_tolerance >= 0.0f && std::isfinite(o.render.adaptive_tolerance),
          "--adaptive-tolerance", str(o.render.adaptive_tolerance), "give a tolerance >= 0");
  {
    const int l = o.render.adaptive_lattice_px;
    require(l >= 1 && l <= 64 && (l & (l - 1)) == 0, "--adaptive-lattice", std::to_string(l),
            "give a power of two in [1, 64]");
  }
  require(o.render.threads >= 1 && o.render.threads <= 256, "--threads",
          std::to_string(o.render.threads), "give 1 to 256 threads");
  o.wire_format = parse_enum(kWirePixelFormats, wire, "--wire");
  if (!blocks.empty()) o.blocks = parse_ivec3(blocks, "--blocks", ',', "BX,BY,BZ such as 2,2,2");
  parse_image_size(image, &o.camera);
  if (!eye.empty()) {
    o.camera.eye = parse_vec3(eye, "--eye");
    o.eye_given = true;
  }
  if (!look_at.empty()) {
    o.camera.look_at = parse_vec3(look_at, "--look-at");
    o.look_at_given = true;
  }
  o.camera.up = parse_vec3(up, "--up");
  if (app.count("--ortho") > 0) {
    require(ortho > 0.0f && std::isfinite(ortho), "--ortho", str(ortho),
            "give a positive view height in world units");
    o.camera.orthographic = true;
    o.camera.ortho_height = ortho;
  }
  // From 0.001 degrees: a narrower view puts the default eye past the camera's distance limit.
  require(o.camera.fovy_deg >= 0.001f && o.camera.fovy_deg < 180.0f, "--fovy",
          str(o.camera.fovy_deg), "give degrees from 0.001 to below 180");
  require(o.frames >= 1, "--frames", std::to_string(o.frames), "give at least 1 frame");
  require(std::isfinite(o.orbit_deg), "--orbit", str(o.orbit_deg), "give degrees per frame");

  o.render.mode = parse_enum(kRenderModes, mode, "--mode");
  require(std::isfinite(o.render.iso.value), "--iso", str(o.render.iso.value), "give a number");
  const glm::vec3 colour = parse_vec3(surface_colour, "--surface-colour");
  for (int c = 0; c < 3; ++c) {
    require(colour[c] >= 0.0f && colour[c] <= 1.0f, "--surface-colour", surface_colour,
            "each channel must be in [0, 1]");
  }
  o.render.iso.colour = colour;
  require(o.render.iso.opacity > 0.0f && o.render.iso.opacity <= 1.0f, "--surface-opacity",
          str(o.render.iso.opacity), "give an opacity in (0, 1]");
  for (const auto& [name, v] : {std::pair<const char*, float>{"--ambient", o.render.iso.ambient},
                                {"--diffuse", o.render.iso.diffuse},
                                {"--specular", o.render.iso.specular}}) {
    require(v >= 0.0f && v <= 1.0f, name, str(v), "give a weight in [0, 1]");
  }
  require(o.render.iso.shininess >= 1.0f && o.render.iso.shininess <= 10000.0f, "--shininess",
          str(o.render.iso.shininess), "give an exponent in [1, 10000]");
  if (find_tf_preset(o.tf_path) != nullptr) {
    o.render.tf = load_tf_preset(o.tf_path);
    o.tf_source = TfSource::Preset;
  } else if (!o.tf_path.empty()) {
    struct stat st {};
    if (::stat(o.tf_path.c_str(), &st) != 0) {
      throw UserError("--tf " + o.tf_path + " is neither a preset nor a file: give one of " +
                      tf_preset_names() + " or a transfer function file");
    }
    if (!S_ISREG(st.st_mode)) {
      throw UserError("--tf " + o.tf_path + " is " + file_kind_name(st.st_mode) +
                      ", not a regular file: give one of " + tf_preset_names() +
                      " or a transfer function file");
    }
    o.render.tf = naming_option("--tf", [&] { return load_transfer_function(o.tf_path); });
    o.tf_source = TfSource::File;
  }
  if (app.count("--opacity-unit") > 0) {
    require(o.render.opacity_unit > 0.0f && std::isfinite(o.render.opacity_unit), "--opacity-unit",
            str(o.render.opacity_unit), "give a positive world distance");
  } else if (o.render.tf.unit_distance) {
    o.render.opacity_unit = *o.render.tf.unit_distance;
  }
  if (!o.redistribution_only) {
    // Options of the other mode are accepted (a script may switch modes) but said to be unused.
    const bool iso = o.render.mode == RenderMode::Iso;
    // The lighting weights serve iso and shaded dvr.
    const std::vector<const char*> dvr_only{"--tf", "--tf-range", "--opacity-unit", "--shade"};
    const std::vector<const char*> iso_only{"--iso", "--surface-colour", "--surface-opacity"};
    const std::vector<const char*> lighting{"--ambient", "--diffuse", "--specular", "--shininess"};
    std::string unused, unlit;
    int count = 0;
    const auto note = [&](const char* name) {
      if (app.count(name) == 0) return false;
      unused += (count++ == 0 ? "" : ", ") + std::string(name);
      return true;
    };
    for (const char* name : iso ? dvr_only : iso_only) note(name);
    if (!iso && !o.render.shade) {
      for (const char* name : lighting) {
        if (note(name)) unlit += (unlit.empty() ? "" : ", ") + std::string(name);
      }
    }
    if (count > 0) {
      o.warnings.push_back(unused + (count == 1 ? " has no effect in " : " have no effect in ") +
                           (iso ? "iso mode (" : "dvr mode (") +
                           (count == 1 ? "it applies" : "they apply") +
                           (iso ? " to --mode dvr" : " to --mode iso") +
                           (unlit.empty() ? "" : "; " + unlit + " also to --shade on") + ")");
    }
  }
  require(o.render.step_vox >= 0.01f && o.render.step_vox <= 8.0f, "--step", str(o.render.step_vox),
          "give a step in [0.01, 8] voxels");
  float art_value = 0.0f;
  if (!parse_float(art, &art_value) || !(art_value > 0.0f && art_value <= 1.0f)) {
    throw UserError("--art " + art + " is out of range: give an opacity in (0, 1], 1 = off");
  }
  o.render.art_threshold = art_value;

  if (region != "auto") {
    if (!detail::parse_int(region, &o.region_px)) {
      throw UserError("--region " + region + " is not a number: give auto or a side in pixels");
    }
    require(o.region_px >= 1, "--region", region, "give auto or a region side of at least 1 pixel");
    require(o.region_px <= std::max(o.camera.width_px, o.camera.height_px), "--region", region,
            "a region may not be larger than the image (" + image + ")");
  }
  o.assignment = parse_enum(kAssignments, assign, "--assign");
  o.exchange = parse_enum(kExchangeMethods, exchange, "--exchange");
  o.composite = naming_option("--composite", [&] { return parse_composite_choice(composite); });
  o.topology = parse_topology(topology);
  check_algorithm(app, algorithm, cache, o);
  // Bounded so that the modelled times stay finite and --emulate-network's hold is a real wait
  // (a latency of 1e300 us would overflow the sleep and skip it): 1 kB/s to 1 PB/s, up to 1 s.
  const auto bandwidth = [&](double mbps, const char* option) {
    require(mbps >= 1e-3 && mbps <= 1e9, option, str(mbps),
            "give a bandwidth from 0.001 to 1e9 MB/s");
  };
  const auto delay = [&](double us, const char* option, const char* what) {
    require(us >= 0.0 && us <= 1e6, option, str(us),
            std::string("give ") + what + " from 0 to 1e6 microseconds");
  };
  bandwidth(link_mbps, "--link-mbps");
  delay(hop_us, "--hop-latency-us", "a latency");
  delay(overhead_us, "--message-overhead-us", "an overhead");
  bandwidth(node_mbps, "--node-channel-mbps");
  delay(receive_us, "--receive-overhead-us", "an overhead");
  {
    // Digits only: strtoull would take -1 as 2^64-1 and saturate 2^64, CLI11 would round 1e23.
    const auto [end, ec] = std::from_chars(seed.data(), seed.data() + seed.size(), o.seed);
    if (seed.empty() || seed.front() < '0' || seed.front() > '9' || ec != std::errc() ||
        end != seed.data() + seed.size()) {
      throw UserError("--seed " + quote_input(seed) + " is not a whole number from 0 to 2^64-1");
    }
  }

  if (!o.camera_path_file.empty()) {
    for (const char* option : {"--eye", "--look-at", "--up", "--fovy", "--orbit", "--ortho"}) {
      if (app.count(option) > 0) {
        throw UserError(std::string(option) + " conflicts with --camera-path " +
                        o.camera_path_file + ": the path gives every frame's camera");
      }
    }
    o.camera_path =
        naming_option("--camera-path", [&] { return load_camera_path(o.camera_path_file); });
    for (int f = 0; f < o.frames; ++f) {
      const CameraSpec c = camera_path_frame(*o.camera_path, f, o.frames, o.camera);
      try {
        (void)Camera(c);
      } catch (const UserError& e) {
        throw UserError("--camera-path " + o.camera_path_file + ": frame " + std::to_string(f) +
                        " has no valid camera (eye " + str(c.eye) + ", look-at " + str(c.look_at) +
                        ", up " + str(c.up) + "): " + e.what());
      }
    }
  }
  if (!o.dump_local_dir.empty()) check_dump_folder(o.dump_local_dir);

  // The camera and the sources file are checked here, on every rank alike, so that no rank meets
  // them first in the middle of a frame, where it could only abort the job.
  {
    const CameraSpec camera = resolve_camera(o, o.grid);
    try {
      (void)Camera(camera);
    } catch (const UserError& e) {
      throw UserError(std::string(e.what()) + " (eye " + str(camera.eye) + ", look-at " +
                      str(camera.look_at) + ", up " + str(camera.up) + ")");
    }
  }

  o.network_time = parse_enum(kNetworkTimes, network_time, "--network-time");
  o.node = parse_node_option(node);
  o.exr_type = parse_enum(kExrPixelTypes, exr_type, "--exr-type");
  if (o.output.empty() && !o.no_output) {
    throw UserError("--output is empty: give an EXR file name, or --no-output");
  }
  const auto has_extension = [](const std::string& path, const char* extension) {
    return std::filesystem::path(path).extension() == extension;
  };
  if (!o.no_output && !has_extension(o.output, ".exr")) {
    throw UserError("--output " + o.output + " does not end in .exr: give an EXR file name");
  }
  if (!o.png.empty() && !has_extension(o.png, ".png")) {
    throw UserError("--png " + o.png + " does not end in .png: give a PNG file name");
  }
  if (!o.no_output) (void)frame_path(o.output, 0, o.frames);  // checks the pattern
  if (!o.png.empty()) {
    try {
      (void)frame_path(o.png, 0, o.frames);
    } catch (const UserError&) {
      throw UserError("--png " + o.png +
                      " has a bad frame pattern: use one %d or %04d for the frame number");
    }
  }
  if (!o.report_path.empty()) {
    const auto ends_with = [&](const std::string& s) {
      return o.report_path.size() >= s.size() &&
             o.report_path.compare(o.report_path.size() - s.size(), s.size(), s) == 0;
    };
    if (ends_with(".json")) {
      o.report_format = ReportFormat::Json;
    } else if (ends_with(".csv")) {
      o.report_format = ReportFormat::Csv;
    } else {
      throw UserError("--report " + o.report_path +
                      " has an unknown format: name a .json or "
                      ".csv file");
    }
  }
  return result;
}

int region_side_px(const Options& o, int ranks) {
  return o.region_px > 0 ? o.region_px
                         : auto_region_px(o.camera.width_px, o.camera.height_px, ranks);
}

void validate_for_simulated_clock(const Options& o) {
  if (o.render.threads > 1) {
    throw UserError("--threads " + std::to_string(o.render.threads) +
                    ": under SMPI each simulated node renders on one thread; give --threads 1");
  }
  if (o.emulate_network) {
    throw UserError(
        "--emulate-network holds exchanges on the host's clock; under SMPI the network is "
        "simulated already: leave it out");
  }
}

void validate_for_ranks(const Options& o, int ranks) {
  check_composite_choice(o.composite, ranks);
  if (o.blocks) {
    const glm::ivec3 b = *o.blocks;
    std::ostringstream s;
    s << "--blocks " << b.x << "," << b.y << "," << b.z;
    const std::string accepted =
        ": give three positive counts whose product is " + std::to_string(ranks);
    if (b.x < 1 || b.y < 1 || b.z < 1) {
      throw UserError(s.str() + " has a count below 1" + accepted);
    }
    // Each count is at most the ranks in a valid split, so checking them first keeps the product
    // from overflowing.
    const bool too_many = b.x > ranks || b.y > ranks || b.z > ranks;
    const long long product = too_many ? 0 : static_cast<long long>(b.x) * b.y * b.z;
    if (too_many || product != ranks) {
      s << " makes " << (too_many ? "more than " : "")
        << counted(too_many ? ranks : product, "block") << " but there "
        << (ranks == 1 ? "is " : "are ") << counted(ranks, "rank") << accepted;
      throw UserError(s.str());
    }
  }
  const std::int64_t voxels = std::int64_t{o.dims.x} * o.dims.y * o.dims.z;
  if (ranks > voxels) {
    std::ostringstream s;
    s << counted(ranks, "rank") << " are more than the " << counted(voxels, "voxel")
      << " of --volume " << o.volume << ": run at most one rank per voxel";
    throw UserError(s.str());
  }
  if (o.blocks) {
    (void)make_block_grid(o.dims, *o.blocks);
  } else {
    const glm::ivec3 b = default_block_counts(o.dims, ranks);
    try {
      (void)make_block_grid(o.dims, b);
    } catch (const UserError&) {
      std::ostringstream s;
      s << counted(ranks, "rank") << " split --volume " << o.volume << " into " << b.x << "," << b.y
        << "," << b.z << " blocks, more than its voxels along an axis: give --blocks with at most "
        << o.dims.x << "," << o.dims.y << "," << o.dims.z << " blocks along x,y,z";
      throw UserError(s.str());
    }
  }
  (void)parse_mesh_shape(o.mesh_text, ranks, o.topology);
}

std::string dump_local_path(const std::string& dir, int frame, int rank) {
  char name[64];
  std::snprintf(name, sizeof name, "frame.%04d.rank.%04d.exr", frame, rank);
  return (std::filesystem::path(dir) / name).string();
}

std::string frame_path(const std::string& pattern, int frame, int frames) {
  const auto percent = pattern.find('%');
  if (percent == std::string::npos) {
    if (frames == 1) return pattern;
    const auto slash = pattern.find_last_of('/');
    auto dot = pattern.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) {
      dot = pattern.size();
    }
    char number[16];
    std::snprintf(number, sizeof number, ".%04d", frame);
    return pattern.substr(0, dot) + number + pattern.substr(dot);
  }
  // Exactly one %d or %0Nd, nothing else with a percent sign.
  std::size_t end = percent + 1;
  int width = 0;
  if (end < pattern.size() && pattern[end] == '0') {
    ++end;
    while (end < pattern.size() && pattern[end] >= '0' && pattern[end] <= '9') {
      // Anything past 10 stays 10 (refused below), so a long run of digits cannot overflow.
      width = std::min(width * 10 + (pattern[end] - '0'), 10);
      ++end;
    }
  }
  if (end >= pattern.size() || pattern[end] != 'd' || width > 9 ||
      pattern.find('%', end) != std::string::npos) {
    throw UserError("--output " + pattern +
                    " has a bad frame pattern: use one %d or %04d for the frame number");
  }
  char number[16];
  std::snprintf(number, sizeof number, "%0*d", width, frame);
  return pattern.substr(0, percent) + number + pattern.substr(end + 1);
}

}  // namespace deltacast
