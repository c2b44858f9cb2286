// The checks of parse_options() after argv is parsed and each option bound to its field: the
// options against each other, and the warnings for options that have no effect.
#include <algorithm>
#include <string>
#include <vector>

#include "options_internal.h"

namespace deltacast::detail {

namespace {

// --algorithm against the options image partition has no use for.
void check_algorithm(const CLI::App& app, Options& o) {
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

// Options of the other render mode are accepted (a script may switch modes) but said to be unused.
void warn_of_the_other_mode(const CLI::App& app, Options& o) {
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

}  // namespace

void check_options(const CLI::App& app, Options& o) {
  if (o.region_px > 0) {
    const std::string image =
        std::to_string(o.camera.width_px) + "x" + std::to_string(o.camera.height_px);
    require(o.region_px <= std::max(o.camera.width_px, o.camera.height_px), "--region",
            std::to_string(o.region_px),
            "a region may not be larger than the image (" + image + ")");
  }
  // A preset's opacity unit, unless --opacity-unit is given (a --tf file's: open_inputs).
  if (!o.opacity_unit_given && o.tf_source != TfSource::File && o.render.tf.unit_distance) {
    o.render.opacity_unit = *o.render.tf.unit_distance;
  }
  if (!o.redistribution_only) warn_of_the_other_mode(app, o);
  check_algorithm(app, o);
  check_outputs(o);
}

}  // namespace deltacast::detail
