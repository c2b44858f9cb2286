// The rendering options of parse_options() (options_bind.cpp has the others), bound to their
// typed fields and checked as the command line is read: the isosurface and its lighting, the
// transfer function, sampling, skipping and threads.
#include <CLI/CLI.hpp>

#include <cmath>
#include <string>

#include "deltacast/quote.h"
#include "deltacast/tf_presets.h"
#include "options_internal.h"
#include "text_parse.h"

namespace deltacast::detail {

namespace {

// A Blinn-Phong weight in [0, 1].
CLI::Option* add_weight_option(CLI::App& app, const std::string& name, float& field,
                               const std::string& help) {
  return add_checked_option(
      app, name, field, [](float v) { return v >= 0.0f && v <= 1.0f; }, "give a weight in [0, 1]",
      help);
}

// The isosurface and its lighting.
void add_iso_options(CLI::App& app, Options& o) {
  IsoSettings& iso = o.render.iso;
  add_checked_store<float>(
      app, "--iso", [](float v) { return std::isfinite(v); }, "give a number",
      [&o](float v) {
        o.render.iso.value = v;
        o.iso_given = true;
      },
      "isovalue (iso mode); for file volumes the default is the middle of the data's range")
      ->default_str(str(iso.value));
  app.add_option_function<std::string>(
         "--surface-colour",
         [&iso](const std::string& text) {
           const glm::vec3 colour = parse_vec3(text, "--surface-colour");
           for (int c = 0; c < 3; ++c) {
             require(colour[c] >= 0.0f && colour[c] <= 1.0f, "--surface-colour", text,
                     "each channel must be in [0, 1]");
           }
           iso.colour = colour;
         },
         "isosurface colour R,G,B in [0,1]")
      ->default_str("0.95,0.80,0.55");
  add_checked_option(
      app, "--surface-opacity", iso.opacity, [](float v) { return v > 0.0f && v <= 1.0f; },
      "give an opacity in (0, 1]",
      "isosurface opacity in (0,1]; below 1 the surfaces behind show through");
  add_weight_option(app, "--ambient", iso.ambient, "Blinn-Phong ambient weight");
  add_weight_option(app, "--diffuse", iso.diffuse, "Blinn-Phong diffuse weight");
  add_weight_option(app, "--specular", iso.specular, "Blinn-Phong specular weight");
  add_checked_option(
      app, "--shininess", iso.shininess, [](float v) { return v >= 1.0f && v <= 10000.0f; },
      "give an exponent in [1, 10000]", "Blinn-Phong specular exponent");
}

// The transfer function: a preset is built in, a file is read by open_inputs().
void add_tf_options(CLI::App& app, Options& o) {
  app.add_option_function<std::string>(
      "--tf",
      [&o](const std::string& text) {
        o.tf_path = text;
        if (find_tf_preset(text) != nullptr) {
          o.render.tf = load_tf_preset(text);
          o.tf_source = TfSource::Preset;
        } else if (!text.empty()) {
          o.tf_source = TfSource::File;
        }
      },
      "transfer function for dvr mode: a preset (" + tf_preset_names() +
          ") or a file (lines 'value r g b opacity'; see README)");
  app.add_option_function<std::string>(
      "--tf-range",
      [&o](const std::string& text) {
        const auto parts = split(text, ',');
        glm::vec2 r(0.0f);
        if (parts.size() != 2 || !parse_float(parts[0], &r.x) || !parse_float(parts[1], &r.y) ||
            !(r.y > r.x)) {
          throw UserError("--tf-range " + quote_input(text) +
                          " is not LO,HI with LO < HI: give it as 0,1200");
        }
        const float span = r.y - r.x;
        if (!(span >= kMinTfSpan && span <= kMaxTfSpan)) {
          throw UserError("--tf-range " + quote_input(text) + " spans " + str(span) +
                          ": give LO,HI with HI - LO from " + str(kMinTfSpan) + " to " +
                          str(kMaxTfSpan));
        }
        o.tf_range = r;
      },
      "LO,HI: stretch the transfer function's values onto this data range (default for "
      "file volumes: the data's own range)");
  add_checked_store<float>(
      app, "--opacity-unit", [](float v) { return v > 0.0f && std::isfinite(v); },
      "give a positive world distance",
      [&o](float v) {
        o.render.opacity_unit = v;
        o.opacity_unit_given = true;
      },
      "world distance the transfer function's opacity refers to (default: largest "
      "volume extent / 128)");
}

// Sampling, skipping and threads.
void add_sampling_options(CLI::App& app, Options& o) {
  RenderSettings& r = o.render;
  add_checked_option(
      app, "--step", r.step_vox, [](float v) { return v >= 0.01f && v <= 8.0f; },
      "give a step in [0.01, 8] voxels", "sample step along rays in voxels");
  app.add_option_function<std::string>(
         "--art",
         [&r](const std::string& text) {
           float v = 0.0f;
           if (!parse_float(text, &v) || !(v > 0.0f && v <= 1.0f)) {
             throw UserError("--art " + escape_input(text) +
                             " is out of range: give an opacity in (0, 1], 1 = off");
           }
           r.art_threshold = v;
         },
         "adaptive ray termination: stop a ray at this opacity; 1 = off (exact)")
      ->type_name("FLOAT")
      ->default_str(str(r.art_threshold));
  add_enum_option(app, "--shade", r.shade, kOnOff,
                  "dvr: light each sample by a headlight, its normal from the data's gradient "
                  "(Blinn-Phong with --ambient, --diffuse, --specular, --shininess): on | off");
  add_enum_option(app, "--octree", r.octree, kOnOff,
                  "min/max octree empty-space skipping: on | off (exact)");
  add_enum_option(app, "--adaptive", r.adaptive, kOnOff,
                  "adaptive image-space sampling (Shu & Liu triangles): on | off (approximate)");
  add_checked_option(
      app, "--adaptive-tolerance", r.adaptive_tolerance,
      [](float v) { return v >= 0.0f && std::isfinite(v); }, "give a tolerance >= 0",
      "largest corner colour difference a triangle may have without subdividing");
  add_checked_option(
      app, "--adaptive-lattice", r.adaptive_lattice_px,
      [](int l) { return l >= 1 && l <= 64 && (l & (l - 1)) == 0; },
      "give a power of two in [1, 64]",
      "coarse triangle lattice spacing in pixels, a power of two in [1, 64]");
  add_checked_option(
      app, "--threads", r.threads, [](int v) { return v >= 1 && v <= 256; },
      "give 1 to 256 threads", "render threads per rank (under mpirun also give --bind-to none)");
}

}  // namespace

void add_render_options(CLI::App& app, Options& o) {
  add_enum_option(app, "--mode", o.render.mode, kRenderModes,
                  "iso (isosurface) | dvr (direct volume rendering)");
  add_iso_options(app, o);
  add_tf_options(app, o);
  add_sampling_options(app, o);
}

}  // namespace deltacast::detail
