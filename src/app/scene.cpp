#include "deltacast/scene.h"

#include <cmath>
#include <new>
#include <span>
#include <sstream>
#include <string>
#include <utility>

#include "deltacast/check.h"
#include "deltacast/collective.h"
#include "deltacast/gaussian_field.h"
#include "deltacast/volume_spec.h"

namespace deltacast {

CameraSpec resolve_camera(const Options& options, const GridInfo& grid) {
  CameraSpec c = options.camera;
  const Box3f box = grid.world_box();
  const glm::vec3 centre = 0.5f * (box.lo + box.hi);
  const float radius = 0.5f * glm::length(box.hi - box.lo);
  if (!options.look_at_given) c.look_at = centre;
  if (!options.eye_given) {
    const glm::vec3 dir = glm::normalize(glm::vec3(0.55f, 0.45f, 1.0f));
    const float half =
        c.orthographic ? 0.5f * c.ortho_height : std::sin(0.5f * glm::radians(c.fovy_deg));
    // The sources of the analytic volumes keep clear of the faces: frame the box a little tighter
    // than its bounding sphere.
    const float distance = c.orthographic ? 3.0f * radius : 0.8f * radius / half;
    c.eye = c.look_at + distance * dir;
  }
  return c;
}

CameraSpec frame_camera(const Options& options, const CameraSpec& start, int frame) {
  if (options.camera_path) {
    return camera_path_frame(*options.camera_path, frame, options.frames, start);
  }
  return orbit(start, frame, options.orbit_deg);
}

RankScene build_scene(const Options& options, int rank, int ranks) {
  RankScene s;
  s.grid = options.grid;
  s.blocks = make_block_grid(s.grid.dims,
                             options.blocks.value_or(default_block_counts(s.grid.dims, ranks)));
  s.owned = s.blocks.owned(rank);
  if (!options.redistribution_only) {
    // The volume open_inputs() opened: its header is read once per run.
    DELTACAST_CHECK(options.volume_source != nullptr);
    const Box3i stored = s.blocks.stored(rank, ghost_voxels(options.render));
    s.voxels = VoxelBlock(s.grid, stored, options.volume_source->read_box(stored));
    s.values = value_range(s.voxels.values());
    s.octree = MinMaxOctree(s.voxels);
  }
  return s;
}

RenderSettings fit_render_settings(const Options& options, const ValueRange& data_range) {
  RenderSettings r = options.render;
  const bool analytic = names_gaussian_volume(options.volume);
  if (!options.iso_given && !analytic && !data_range.empty()) {
    r.iso.value = 0.5f * (data_range.min + data_range.max);
  }
  std::optional<glm::vec2> range = options.tf_range;
  if (!range && !analytic && options.tf_source != TfSource::File && !data_range.empty() &&
      data_range.max > data_range.min) {
    range = glm::vec2(data_range.min, data_range.max);
  }
  if (range && r.mode == RenderMode::Dvr) {
    // Only dvr reads the transfer function. Map the control points' own [first, last] onto
    // [lo, hi], in double so that a range as wide
    // as the floats gives finite values (which the transfer function then checks).
    std::vector<TfPoint> points = r.tf.points();
    const double a = points.front().value, b = points.back().value;
    const double lo = range->x, hi = range->y;
    const double scale = b > a ? (hi - lo) / (b - a) : 0.0;
    for (TfPoint& p : points)
      p.value = static_cast<float>(lo + (static_cast<double>(p.value) - a) * scale);
    const auto unit = r.tf.unit_distance;
    std::ostringstream what;
    if (options.tf_range) {
      what << "--tf-range " << range->x << "," << range->y;
    } else {
      what << "the value range " << range->x << ".." << range->y << " of --volume "
           << options.volume << " (onto which the transfer function is stretched; give --tf-range)";
    }
    r.tf = TransferFunction(std::move(points), what.str());
    r.tf.unit_distance = unit;
  }
  return r;
}

namespace {

// The rank's scene, or a UserError that says which rank ran out of memory building it.
RankScene build_scene_or_say(const Options& options, int rank, int ranks) {
  try {
    return build_scene(options, rank, ranks);
  } catch (const std::bad_alloc&) {
    throw UserError("out of memory on rank " + std::to_string(rank) +
                    " while preparing its block: give more ranks, a smaller volume or a smaller "
                    "--image");
  }
}

// The value range of every rank's voxels (collective); empty when no rank read any.
ValueRange all_ranks_range(Communicator& comm, const ValueRange& mine) {
  double range[2] = {mine.empty() ? 1e300 : static_cast<double>(mine.min),
                     mine.empty() ? 1e300 : -static_cast<double>(mine.max)};
  comm.allreduce(std::span<double>(range, 2), ReduceOp::Min);
  ValueRange all;
  if (range[0] <= -range[1]) {
    all.include(static_cast<float>(range[0]));
    all.include(static_cast<float>(-range[1]));
  }
  return all;
}

}  // namespace

RunSetup resolve_run(const Options& options, Communicator& comm) {
  RunSetup setup;
  setup.scene = agreed(comm, [&] { return build_scene_or_say(options, comm.rank(), comm.size()); });
  setup.start = resolve_camera(options, setup.scene.grid);
  if (!options.redistribution_only) setup.data_range = all_ranks_range(comm, setup.scene.values);
  try {
    setup.render = fit_render_settings(options, setup.data_range);
  } catch (const UserError& e) {
    // The data range is the same on every rank after the allreduce, so every rank is here.
    throw AgreedUserError(e.what());
  }
  return setup;
}

}  // namespace deltacast
