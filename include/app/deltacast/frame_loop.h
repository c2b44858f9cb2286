// The frame loop of one rank: the pipeline of DESIGN.md "Pipeline of one frame".
//
// Collective: every rank calls run_frames() with the same options. Rank `kRoot` assembles each
// frame, writes the images and the report and prints the per-frame table to `out`.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <vector>

#include <glm/glm.hpp>

#include "deltacast/collective.h"
#include "deltacast/communicator.h"
#include "deltacast/frame_stats.h"
#include "deltacast/grid.h"
#include "deltacast/image_partition.h"
#include "deltacast/mesh.h"
#include "deltacast/options.h"
#include "deltacast/ray_caster.h"
#include "deltacast/regions.h"
#include "deltacast/scene.h"
#include "deltacast/wire_format.h"

namespace deltacast {

struct FrameResult {
  Image frame;  // the whole screen at the root, empty elsewhere (and in redistribution-only runs)
  RankFrameRecord record;
  std::vector<std::uint64_t> bytes_to;  // redistribution bytes to each rank
  // --composite binary-swap or radix-k: each round's bytes to each rank (bytes_to is their sum);
  // empty for direct, whose redistribution is one round.
  std::vector<std::vector<std::uint64_t>> round_bytes_to;
  Image local;  // this rank's local image, kept only with --dump-local
};

// One rank's share of the pipeline, set up once for a run.
class FramePipeline {
 public:
  // `setup` is resolve_run(options, comm).
  FramePipeline(Communicator& comm, const Options& options, RunSetup setup);

  const RankScene& scene() const { return setup_.scene; }
  const CameraSpec& start_camera() const { return setup_.start; }
  const RegionGrid& regions() const { return regions_; }
  const MeshShape& mesh() const { return mesh_; }
  const RenderSettings& render_settings() const { return setup_.render; }
  const ValueRange& data_range() const { return setup_.data_range; }

  // Collective: render, redistribute, composite and gather one frame.
  FrameResult render(const Camera& camera);

 private:
  Communicator& comm_;
  const Options& options_;
  RunSetup setup_;
  std::optional<BlockRenderer> renderer_;  // built once, unless --redistribution-only
  RegionGrid regions_;
  std::vector<int> owner_;
  std::vector<int> mine_;
  MeshShape mesh_;
  std::unique_ptr<ImagePartition> image_;  // --algorithm image

  // With --emulate-network: waits until `seconds` after `start_wall_s` (wall clock), where
  // `seconds` is the sum over `rounds` of the routed prediction for each round's bytes_to of every
  // rank (collective; every rank passes the same number of rounds).
  void hold_for_network(const std::vector<std::vector<std::uint64_t>>& rounds, double start_wall_s);
  // --composite binary-swap or radix-k: the rounds (their time less their merges' is the
  // redistribution phase; the merges' time and counts are the composite phase's) and the gather
  // of the parts.
  void swap_and_gather(const Camera& camera, const LocalImage& local, FrameResult& result);
  // --algorithm image: the bricks fetched (timed as the redistribution), the tiles rendered.
  std::vector<Fragment> fetch_and_render_tiles(const Camera& camera, FrameResult& result);
  // Direct compositing of this rank's regions from `fragments` and the gather of the frame.
  void composite_and_gather(const Camera& camera, std::vector<Fragment> fragments,
                            FrameResult& result);
  // The phases of direct send: the render (with the packing it charges) and the redistribution
  // of the fragments.
  LocalImage render_local(const Camera& camera, RankFrameRecord& rec);
  std::vector<Fragment> redistribute_direct(const LocalImage& local, FrameResult& result);
  std::vector<int> visibility_ranks(const Camera& camera) const;
  FragmentEncoding encoding() const {
    return options_.sparse ? FragmentEncoding::Sparse : FragmentEncoding::Dense;
  }
  // The gather phase around `gather_frame` (collective): its bytes, time and, with
  // --emulate-network, the hold for the routed time of its bytes to the root.
  Image timed_gather(RankFrameRecord& rec, const std::function<Image()>& gather_frame);
};

// Renders every frame; returns the reports at the root (empty elsewhere). With --dump-local every
// rank first creates the folder and then writes its local image of each frame (a rank whose
// block is off screen has an empty image and writes no file); failures are agreed on all ranks
// (AgreedUserError). When `out` is std::cout, stdout is a terminal and --quiet is not given, rank
// 0 keeps a progress line below the table, rewritten in place.
std::vector<FrameReport> run_frames(Communicator& comm, const Options& options, std::ostream& out);

}  // namespace deltacast
