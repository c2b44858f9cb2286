#include "deltacast/sim_options.h"

#include <cmath>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "deltacast/block_decomposition.h"
#include "deltacast/check.h"
#include "deltacast/cli_options.h"
#include "deltacast/sim_image_partition.h"
#include "deltacast/sim_object_partition.h"
#include "deltacast/text_fields.h"

namespace deltacast {

namespace {

constexpr std::size_t kMaxAngles = 100000;

// A finite number, by text_fields.h's rules.
bool parse_double(std::string_view text, double* value) {
  const std::optional<double> v = detail::parse_number(text);
  if (!v || !std::isfinite(*v)) return false;
  *value = *v;
  return true;
}

[[noreturn]] void bad_angles(std::string_view text, const std::string& why) {
  throw UserError("--angles " + std::string(text) + " " + why +
                  ": give START:STOP:STEP in degrees (such as 0:90:5) or a list such as 0,15,30");
}

}  // namespace

std::vector<double> parse_angle_list(std::string_view text) {
  std::vector<double> angles;
  if (text.find(':') != std::string_view::npos) {
    const std::vector<std::string_view> parts = detail::split(text, ':');
    double start = 0.0, stop = 0.0, step = 0.0;
    if (parts.size() != 3 || !parse_double(parts[0], &start) || !parse_double(parts[1], &stop) ||
        !parse_double(parts[2], &step)) {
      bad_angles(text, "is not a range");
    }
    if (!(step > 0.0)) bad_angles(text, "has a step that is not positive");
    if (stop < start) bad_angles(text, "stops before it starts");
    // Index arithmetic, not repeated addition, so 0:10:0.1 ends exactly on 10.
    const double steps = std::floor((stop - start) / step + 1e-9);
    if (steps + 1.0 > static_cast<double>(kMaxAngles)) bad_angles(text, "has too many angles");
    for (long k = 0; k <= static_cast<long>(steps); ++k) {
      angles.push_back(start + static_cast<double>(k) * step);
    }
    return angles;
  }
  for (const std::string_view part : detail::split(text, ',')) {
    double a = 0.0;
    if (!parse_double(part, &a)) bad_angles(text, "is not a list of angles");
    angles.push_back(a);
  }
  if (angles.size() > kMaxAngles) bad_angles(text, "has too many angles");
  return angles;
}

namespace {

// The options both experiments take, bound to their typed fields.
void add_common_options(CLI::App& sub, SimOptions& o, const std::string& default_angles) {
  sub.add_option_function<std::string>(
         "--subsets", [&o](const std::string& text) { o.shape = parse_subset_shape(text); },
         enum_choices(kSubsetShapes, " | ", " | "))
      ->default_str(subset_shape_name(o.shape));
  cli::add_checked_option(
      sub, "--n", o.n, [](int n) { return n >= 1; }, "give 1 or more subsets",
      "number of subsets (nodes)");
  sub.add_option_function<std::string>(
         "--rotation", [&o](const std::string& text) { o.rotation = parse_rotation_kind(text); },
         "1d | 2d | 3d (the paper's rotations) | x | y | z (one axis)")
      ->default_str(rotation_kind_name(o.rotation));
  sub.add_option_function<std::string>(
         "--angles", [&o](const std::string& text) { o.angles_deg = parse_angle_list(text); },
         "START:STOP:STEP or A,B,C in degrees")
      ->default_str(default_angles);
  cli::add_checked_option(
      sub, "--data", o.data_voxels, [](int d) { return d >= 1 && d <= 1024; },
      "give 1 to 1024 voxels", "edge of the cubic data set in voxels");
}

}  // namespace

SimParseResult parse_sim_options(int argc, const char* const* argv) {
  SimParseResult result;
  SimOptions& o = result.options;
  CLI::App app{
      "deltacast-sim: serial simulations of the paper's redistribution experiments.\n"
      "  object: object partition, subsets each ray meets (Figs. 10-12)\n"
      "  image:  image partition with dynamic data, points crossing subset boundaries (Figs. 7-9)\n"
      "Prints a CSV table, one row per angle; every figure is a count, no clock is involved."};
  app.require_subcommand(1, 1);
  const std::string default_angles = "0:90:5";
  o.angles_deg = parse_angle_list(default_angles);
  CLI::App* object = app.add_subcommand("object", "object partition (Figs. 10-12)");
  CLI::App* image = app.add_subcommand("image", "image partition with dynamic data (Figs. 7-9)");
  for (CLI::App* sub : {object, image}) add_common_options(*sub, o, default_angles);
  cli::add_checked_option(
      *object, "--screen", o.screen_px, [](int p) { return p >= 1 && p <= 4096; },
      "give 1 to 4096 pixels", "edge of the square screen in pixels");
  cli::add_enum_option(
      *object, "--view", o.view, kSimViews,
      "face (the paper's: zero rotation fills the screen with the front face, so a "
      "rotated cube is clipped) | whole (view height the cube's diagonal: never clipped)");

  if (std::optional<std::string> message =
          cli::parse_command_line(app, argc, argv, "deltacast-sim")) {
    result.exit_now = true;
    result.message = std::move(*message);
    return result;
  }
  o.experiment =
      object->parsed() ? SimExperiment::kObjectPartition : SimExperiment::kImagePartition;
  // Refuse an impossible decomposition here, once, rather than at the first angle.
  const glm::ivec3 counts = subset_counts(o.shape, o.n);
  if (counts.x > o.data_voxels || counts.y > o.data_voxels || counts.z > o.data_voxels) {
    std::ostringstream s;
    s << "--n " << o.n << " " << subset_shape_name(o.shape) << "s need " << counts.x << "x"
      << counts.y << "x" << counts.z << " subsets, more than --data " << o.data_voxels
      << " voxels along an axis: give fewer subsets or more data";
    throw UserError(s.str());
  }
  return result;
}

void run_sim(const SimOptions& o, std::ostream& out) {
  const glm::ivec3 counts = subset_counts(o.shape, o.n);
  std::ostringstream counts_text;
  counts_text << counts.x << "x" << counts.y << "x" << counts.z;
  const std::string prefix = std::string(subset_shape_name(o.shape)) + "," + std::to_string(o.n) +
                             "," + counts_text.str() + "," + rotation_kind_name(o.rotation) + ",";
  if (o.experiment == SimExperiment::kObjectPartition) {
    out << "angle_deg,subsets,n,counts,rotation,covered_px,aggregate_px,per_node_px,max_node_px\n";
    for (const double angle : o.angles_deg) {
      ObjectPartitionSpec spec;
      spec.data_voxels = o.data_voxels;
      spec.screen_px = o.screen_px;
      spec.view = o.view;
      spec.counts = counts;
      spec.rotation = object_partition_rotation(o.rotation, angle);
      const ObjectPartitionCount c = count_object_partition(spec);
      out << angle << "," << prefix << c.covered_px << "," << c.aggregate_px << ","
          << c.per_node_px() << "," << c.max_node_px << "\n";
    }
    return;
  }
  out << "angle_deg,subsets,n,counts,rotation,points,moved,beyond_adjacent,per_node,"
         "max_node_moved\n";
  for (const double angle : o.angles_deg) {
    ImagePartitionSpec spec;
    spec.data_voxels = o.data_voxels;
    spec.counts = counts;
    spec.rotation = image_partition_rotation(o.rotation, angle);
    const ImagePartitionCount c = count_image_partition(spec);
    out << angle << "," << prefix << c.points << "," << c.moved << "," << c.beyond_adjacent << ","
        << c.per_node() << "," << c.max_node_moved << "\n";
  }
}

}  // namespace deltacast
