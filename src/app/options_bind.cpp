// The options of parse_options() declared on the CLI11 app and bound to their typed fields: each
// value is converted (by CLI11, or by text_fields.h's parser for lists and words) and checked as
// the command line is read, with one clear line when it is wrong. The order of declaration is
// --help's order within each section. The rendering options are in options_bind_render.cpp.
#include <CLI/CLI.hpp>

#include <cmath>
#include <string>

#include "deltacast/node_model.h"
#include "deltacast/quote.h"
#include "deltacast/version.h"
#include "options_internal.h"
#include "text_parse.h"

namespace deltacast::detail {

glm::vec3 parse_vec3(const std::string& text, const std::string& option) {
  glm::vec3 v(0.0f);
  if (parse_float3(text, &v)) return v;
  throw UserError(option + " " + escape_input(text) +
                  " is not three finite numbers: give X,Y,Z such as 0.5,0.5,3, each at most "
                  "3.4e38 in magnitude");
}

namespace {

// What --camera-path gives every frame instead.
constexpr const char* kCameraPathExcludes[] = {"--eye",  "--look-at", "--up",
                                               "--fovy", "--orbit",   "--ortho"};

glm::ivec3 parse_ivec3(const std::string& text, const std::string& option,
                       const std::string& example) {
  const auto parts = split(text, ',');
  glm::ivec3 v(0);
  if (parts.size() == 3 && parse_int(parts[0], &v.x) && parse_int(parts[1], &v.y) &&
      parse_int(parts[2], &v.z)) {
    return v;
  }
  throw UserError(option + " " + escape_input(text) + " is not three whole numbers: give them as " +
                  example);
}

void parse_image_size(const std::string& text, CameraSpec* camera) {
  const auto parts = split(text, 'x');
  int w = 0, h = 0;
  if (parts.size() != 2 || !parse_int(parts[0], &w) || !parse_int(parts[1], &h)) {
    throw UserError("--image " + escape_input(text) + " is not WIDTHxHEIGHT: give it as 256x256");
  }
  if (w < 1 || h < 1 || w > 32768 || h > 32768) {
    throw UserError("--image " + escape_input(text) +
                    " is out of range: width and height must be 1 to 32768");
  }
  camera->width_px = w;
  camera->height_px = h;
}

// A whole number from 0 to 2^64-1 in digits only: strtoull would take -1 as 2^64-1 and saturate
// 2^64, CLI11 would round 1e23.
std::optional<std::uint64_t> parse_digits(const std::string& text) {
  if (text.empty() || text.front() < '0' || text.front() > '9') return std::nullopt;
  return parse_whole<std::uint64_t>(text);
}

// The raw file's layout, made when the first of its options is given.
RawSpec& raw_of(Options& o) {
  if (!o.raw) o.raw.emplace();
  return *o.raw;
}

// A vector X,Y,Z bound to `field`, with `*given` set when it is on the command line.
CLI::Option* add_vec3_option(CLI::App& app, const std::string& name, glm::vec3& field, bool* given,
                             const std::string& help) {
  return app.add_option_function<std::string>(
      name,
      [&field, given, name](const std::string& text) {
        field = parse_vec3(text, name);
        if (given != nullptr) *given = true;
      },
      help);
}

// A modelled bandwidth in MB/s kept in bytes/s, bounded so that the modelled times stay finite:
// 1 kB/s to 1 PB/s.
CLI::Option* add_bandwidth_option(CLI::App& app, const std::string& name, double& bytes_per_s,
                                  const std::string& help) {
  return add_checked_store<double>(
             app, name, [](double mbps) { return mbps >= 1e-3 && mbps <= 1e9; },
             "give a bandwidth from 0.001 to 1e9 MB/s",
             [&bytes_per_s](double mbps) { bytes_per_s = mbps * 1e6; }, help)
      ->default_str(str(bytes_per_s / 1e6));
}

// A modelled delay in microseconds kept in seconds, up to 1 s so that --emulate-network's hold
// is a real wait (a latency of 1e300 us would overflow the sleep and skip it).
CLI::Option* add_delay_option(CLI::App& app, const std::string& name, double& seconds,
                              const std::string& what, const std::string& help) {
  return add_checked_store<double>(
             app, name, [](double us) { return us >= 0.0 && us <= 1e6; },
             "give " + what + " from 0 to 1e6 microseconds",
             [&seconds](double us) { seconds = us * 1e-6; }, help)
      ->default_str(str(seconds * 1e6));
}

// Data (and --blocks, declared here so that --help lists Compositing before Camera).
void add_data_options(CLI::App& app, Options& o) {
  app.add_option("--volume", o.volume,
                 "gaussian | gaussian:SIZE | gaussian:XxYxZ (the paper's analytic test data, "
                 "SIZE^3 or X*Y*Z voxels over the unit cube) | FILE.nrrd | FILE.nhdr | FILE.raw "
                 "(with --dims and --type)")
      ->capture_default_str();
  app.add_option_function<std::string>(
      "--dims", [&o](const std::string& text) { raw_of(o).dims = parse_raw_dims(text); },
      "raw files: voxels X,Y,Z");
  app.add_option_function<std::string>(
      "--type", [&o](const std::string& text) { raw_of(o).type = parse_raw_type(text); },
      "raw files: " + enum_choices(kScalarTypes, " | ", " | "));
  app.add_option_function<std::string>(
      "--endian", [&o](const std::string& text) { raw_of(o).byte_order = parse_raw_endian(text); },
      "raw files: little | big (default little)");
  app.add_option_function<std::string>(
      "--spacing", [&o](const std::string& text) { raw_of(o).spacing = parse_raw_spacing(text); },
      "raw files: voxel spacing SX,SY,SZ or S (default 1)");
  app.add_option_function<std::string>(
      "--header-skip",
      [&o](const std::string& text) { raw_of(o).header_skip_bytes = parse_raw_header_skip(text); },
      "raw files: bytes to skip before the data (default 0)");
  app.add_option("--sources", o.sources_path,
                 "JSON file of Gaussian point and line sources replacing the built-in set");
  app.add_option_function<std::string>(
      "--blocks",
      [&o](const std::string& text) {
        o.blocks = parse_ivec3(text, "--blocks", "BX,BY,BZ such as 2,2,2");
      },
      "BX,BY,BZ blocks, product = ranks (default: near-cubic)");
}

void add_camera_options(CLI::App& app, Options& o) {
  CameraSpec& c = o.camera;
  app.add_option_function<std::string>(
         "--image", [&c](const std::string& text) { parse_image_size(text, &c); },
         "image size WxH in pixels")
      ->default_str(std::to_string(c.width_px) + "x" + std::to_string(c.height_px));
  add_vec3_option(app, "--eye", c.eye, &o.eye_given,
                  "camera position X,Y,Z (default: an oblique view of the volume)");
  add_vec3_option(app, "--look-at", c.look_at, &o.look_at_given,
                  "point at the image centre X,Y,Z (default: volume centre)");
  add_vec3_option(app, "--up", c.up, nullptr, "up vector X,Y,Z")->default_str(str(c.up));
  // From 0.001 degrees: a narrower view puts the default eye past the camera's distance limit.
  add_checked_option(
      app, "--fovy", c.fovy_deg, [](float v) { return v >= 0.001f && v < 180.0f; },
      "give degrees from 0.001 to below 180", "vertical field of view in degrees (perspective)");
  add_checked_store<float>(
      app, "--ortho", [](float v) { return v > 0.0f && std::isfinite(v); },
      "give a positive view height in world units",
      [&c](float v) {
        c.orthographic = true;
        c.ortho_height = v;
      },
      "orthographic camera with this view height in world units instead");
  add_checked_option(
      app, "--frames", o.frames, [](int v) { return v >= 1; }, "give at least 1 frame",
      "number of frames");
  add_checked_option(
      app, "--orbit", o.orbit_deg, [](float v) { return std::isfinite(v); },
      "give degrees per frame",
      "degrees the camera orbits the look-at point (about --up) per frame");
  // Declared after the camera options it excludes, so that their counts are known here.
  app.add_option_function<std::string>(
      "--camera-path",
      [&app, &o](const std::string& file) {
        for (const char* option : kCameraPathExcludes) {
          if (app.count(option) > 0) {
            throw UserError(std::string(option) + " conflicts with --camera-path " + file +
                            ": the path gives every frame's camera");
          }
        }
        o.camera_path_file = file;
      },
      "keyframe file ('time eye look-at up fovy' per line, see README) interpolated "
      "over --frames; instead of --eye/--look-at/--up/--fovy/--orbit/--ortho");
}

// Compositing (and --emulate-network, declared here for --help's order).
void add_composite_options(CLI::App& app, Options& o) {
  app.add_option_function<std::string>(
         "--region",
         [&o](const std::string& text) {
           if (text == "auto") {
             o.region_px = 0;
             return;
           }
           if (!parse_int(text, &o.region_px)) {
             throw UserError("--region " + escape_input(text) +
                             " is not a number: give auto or a side in pixels");
           }
           require(o.region_px >= 1, "--region", text,
                   "give auto or a region side of at least 1 pixel");
         },
         "side of the square compositing regions in pixels, or auto (at least 4 regions "
         "per rank, at most 16 px)")
      ->default_str("auto");
  add_enum_option(app, "--assign", o.assignment, kAssignments,
                  "region assignment: random (the paper's random interleaving) | interleaved "
                  "(round robin) | contiguous");
  app.add_option_function<std::string>(
         "--seed",
         [&o](const std::string& text) {
           const std::optional<std::uint64_t> seed = parse_digits(text);
           if (!seed) {
             throw UserError("--seed " + quote_input(text) +
                             " is not a whole number from 0 to 2^64-1");
           }
           o.seed = *seed;
         },
         "seed of the random region assignment (0 to 2^64-1)")
      ->default_str(str(o.seed));
  add_enum_option(app, "--exchange", o.exchange, kExchangeMethods,
                  "redistribution transport: alltoallv | p2p (non-blocking point-to-point)");
  app.add_option_function<std::string>(
         "--composite",
         [&o](const std::string& text) {
           o.composite = naming_option("--composite", [&] { return parse_composite_choice(text); });
         },
         "compositing scheme: direct (send each region's fragments to its owner, the "
         "paper's) | binary-swap (log2 rounds in visibility order; with a rank count that "
         "is not a power of two the extra ranks first fold their image into the rank just "
         "in front of them) | radix-k[:K1,K2,...] (rounds of groups of K ranks, factors "
         "multiplying to the rank count; without them chosen as IceT does, 8 where it can)")
      ->default_str(to_string(o.composite));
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
  app.add_option_function<std::string>(
         "--cache",
         [&o](const std::string& text) {
           const std::optional<std::uint64_t> bytes = parse_digits(text);
           if (!bytes) {
             throw UserError("--cache " + quote_input(text) +
                             " is not a whole number of bytes from 0 to 2^64-1");
           }
           o.cache_bytes = *bytes;
         },
         "with --algorithm image: bytes of fetched bricks each rank keeps across frames, "
         "least recently used evicted first (0 = none)")
      ->default_str(str(o.cache_bytes));
  app.add_flag("--emulate-network", o.emulate_network,
               "hold each exchange until the routed mesh model's time for its bytes has passed");
  app.add_flag("--redistribution-only", o.redistribution_only,
               "the paper's Sec. 5 test program: exchange the bounding rectangles' pixels "
               "without rendering or compositing");
}

void add_network_options(CLI::App& app, Options& o) {
  MachineParams& m = o.machine;
  app.add_option("--mesh", o.mesh_text,
                 "virtual mesh: auto (smallest near-square) | RxC | AxBxC (mesh3d)")
      ->capture_default_str();
  add_enum_option(app, "--topology", o.topology, kTopologies,
                  enum_choices(kTopologies, " | ", " | "));
  add_bandwidth_option(app, "--link-mbps", m.link_bytes_per_s,
                       "link bandwidth c of the modelled network in MB/s");
  add_bandwidth_option(app, "--node-channel-mbps", m.node_channel_bytes_per_s,
                       "bandwidth of each node's own channel to its router in MB/s (each "
                       "direction: what a node can send, and take in, per second)");
  add_delay_option(app, "--hop-latency-us", m.hop_latency_s, "a latency",
                   "per-hop routing latency in microseconds");
  add_delay_option(app, "--message-overhead-us", m.message_overhead_s, "an overhead",
                   "software cost of one message at the sender, per send, in microseconds");
  add_delay_option(app, "--receive-overhead-us", m.receive_overhead_s, "an overhead",
                   "software cost of one message at the receiver, per receive, in microseconds");
  add_enum_option(app, "--network-time", o.network_time, kNetworkTimes,
                  "network phases of the emulated frame time: measured (wall clock; needs a core "
                  "per rank) | routed (the mesh model's prediction) | auto (measured when there "
                  "are at least as many cores as ranks); under SMPI (scripts/delta.sh) auto and "
                  "measured are the simulated clock's");
  // A named model is built in; a file is read by open_inputs().
  app.add_option_function<std::string>(
         "--node",
         [&o](const std::string& text) {
           if (std::optional<NodeModel> preset = preset_node_model(text)) {
             o.node = *preset;
             o.node_file.reset();
           } else {
             o.node_file = text;
           }
         },
         "what prices each rank's render and composite compute: host (this machine's "
         "thread CPU time) | i860 (the Delta's 40 MHz node, from the renderer's counts) "
         "| FILE (a JSON object of seconds: frame_s per frame, and per operation ray_s, "
         "sample_s, shading_s, interpolated_s, over_s, pack_s, unpack_s)")
      ->default_str(o.node.name);
}

void add_output_options(CLI::App& app, Options& o) {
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
}

}  // namespace

void add_options(CLI::App& app, Options& o) {
  add_data_options(app, o);
  add_camera_options(app, o);
  add_render_options(app, o);
  add_composite_options(app, o);
  add_network_options(app, o);
  add_output_options(app, o);
}

}  // namespace deltacast::detail
