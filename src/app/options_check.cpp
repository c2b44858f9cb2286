// The checks of parse_options() after argv is parsed: camera, rendering, compositing, network
// and node model, each option converted to its Options field with one clear message when wrong.
#include <sys/stat.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <vector>

#include "deltacast/camera.h"
#include "deltacast/input_file.h"
#include "deltacast/node_model.h"
#include "deltacast/quote.h"
#include "deltacast/scene.h"
#include "deltacast/tf_presets.h"
#include "options_internal.h"
#include "text_parse.h"

namespace deltacast::detail {

namespace {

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

// --algorithm and --cache, and the options image partition has no use for.
void check_algorithm(const CLI::App& app, const std::string& cache, Options& o) {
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

}  // namespace

void check_options(const CLI::App& app, const OptionTexts& t, Options& o) {
  o.iso_given = app.count("--iso") > 0;
  if (!t.tf_range.empty()) {
    const auto parts = split(t.tf_range, ',');
    glm::vec2 r(0.0f);
    if (parts.size() != 2 || !parse_float(parts[0], &r.x) || !parse_float(parts[1], &r.y) ||
        !(r.y > r.x)) {
      throw UserError("--tf-range " + quote_input(t.tf_range) +
                      " is not LO,HI with LO < HI: give it as 0,1200");
    }
    const float span = r.y - r.x;
    if (!(span >= kMinTfSpan && span <= kMaxTfSpan)) {
      throw UserError("--tf-range " + quote_input(t.tf_range) + " spans " + str(span) +
                      ": give LO,HI with HI - LO from " + str(kMinTfSpan) + " to " +
                      str(kMaxTfSpan));
    }
    o.tf_range = r;
  }
  require(o.render.adaptive_tolerance >= 0.0f && std::isfinite(o.render.adaptive_tolerance),
          "--adaptive-tolerance", str(o.render.adaptive_tolerance), "give a tolerance >= 0");
  {
    const int l = o.render.adaptive_lattice_px;
    require(l >= 1 && l <= 64 && (l & (l - 1)) == 0, "--adaptive-lattice", std::to_string(l),
            "give a power of two in [1, 64]");
  }
  require(o.render.threads >= 1 && o.render.threads <= 256, "--threads",
          std::to_string(o.render.threads), "give 1 to 256 threads");
  if (!t.blocks.empty())
    o.blocks = parse_ivec3(t.blocks, "--blocks", ',', "BX,BY,BZ such as 2,2,2");
  parse_image_size(t.image, &o.camera);
  if (!t.eye.empty()) {
    o.camera.eye = parse_vec3(t.eye, "--eye");
    o.eye_given = true;
  }
  if (!t.look_at.empty()) {
    o.camera.look_at = parse_vec3(t.look_at, "--look-at");
    o.look_at_given = true;
  }
  o.camera.up = parse_vec3(t.up, "--up");
  if (app.count("--ortho") > 0) {
    require(t.ortho > 0.0f && std::isfinite(t.ortho), "--ortho", str(t.ortho),
            "give a positive view height in world units");
    o.camera.orthographic = true;
    o.camera.ortho_height = t.ortho;
  }
  // From 0.001 degrees: a narrower view puts the default eye past the camera's distance limit.
  require(o.camera.fovy_deg >= 0.001f && o.camera.fovy_deg < 180.0f, "--fovy",
          str(o.camera.fovy_deg), "give degrees from 0.001 to below 180");
  require(o.frames >= 1, "--frames", std::to_string(o.frames), "give at least 1 frame");
  require(std::isfinite(o.orbit_deg), "--orbit", str(o.orbit_deg), "give degrees per frame");

  require(std::isfinite(o.render.iso.value), "--iso", str(o.render.iso.value), "give a number");
  const glm::vec3 colour = parse_vec3(t.surface_colour, "--surface-colour");
  for (int c = 0; c < 3; ++c) {
    require(colour[c] >= 0.0f && colour[c] <= 1.0f, "--surface-colour", t.surface_colour,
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
  // A preset is built in; a file is read by open_inputs().
  if (find_tf_preset(o.tf_path) != nullptr) {
    o.render.tf = load_tf_preset(o.tf_path);
    o.tf_source = TfSource::Preset;
  } else if (!o.tf_path.empty()) {
    o.tf_source = TfSource::File;
  }
  o.opacity_unit_given = app.count("--opacity-unit") > 0;
  if (o.opacity_unit_given) {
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
  if (!parse_float(t.art, &art_value) || !(art_value > 0.0f && art_value <= 1.0f)) {
    throw UserError("--art " + t.art + " is out of range: give an opacity in (0, 1], 1 = off");
  }
  o.render.art_threshold = art_value;

  if (t.region != "auto") {
    if (!detail::parse_int(t.region, &o.region_px)) {
      throw UserError("--region " + t.region + " is not a number: give auto or a side in pixels");
    }
    require(o.region_px >= 1, "--region", t.region,
            "give auto or a region side of at least 1 pixel");
    require(o.region_px <= std::max(o.camera.width_px, o.camera.height_px), "--region", t.region,
            "a region may not be larger than the image (" + t.image + ")");
  }
  o.composite = naming_option("--composite", [&] { return parse_composite_choice(t.composite); });
  o.topology = parse_topology(t.topology);
  check_algorithm(app, t.cache, o);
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
  bandwidth(t.link_mbps, "--link-mbps");
  delay(t.hop_us, "--hop-latency-us", "a latency");
  delay(t.overhead_us, "--message-overhead-us", "an overhead");
  bandwidth(t.node_mbps, "--node-channel-mbps");
  delay(t.receive_us, "--receive-overhead-us", "an overhead");
  {
    // Digits only: strtoull would take -1 as 2^64-1 and saturate 2^64, CLI11 would round 1e23.
    const auto [end, ec] = std::from_chars(t.seed.data(), t.seed.data() + t.seed.size(), o.seed);
    if (t.seed.empty() || t.seed.front() < '0' || t.seed.front() > '9' || ec != std::errc() ||
        end != t.seed.data() + t.seed.size()) {
      throw UserError("--seed " + quote_input(t.seed) + " is not a whole number from 0 to 2^64-1");
    }
  }

  if (!o.camera_path_file.empty()) {
    for (const char* option : {"--eye", "--look-at", "--up", "--fovy", "--orbit", "--ortho"}) {
      if (app.count(option) > 0) {
        throw UserError(std::string(option) + " conflicts with --camera-path " +
                        o.camera_path_file + ": the path gives every frame's camera");
      }
    }
  }
  // A named node model is built in; a file is read by open_inputs().
  if (std::optional<NodeModel> preset = preset_node_model(t.node)) {
    o.node = *preset;
  } else {
    o.node_file = t.node;
  }
  check_outputs(o);
}

}  // namespace deltacast::detail
