#include "deltacast/frame_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <new>
#include <thread>

#include "deltacast/collective.h"
#include "deltacast/compositing.h"
#include "deltacast/exchange.h"
#include "deltacast/gather.h"
#include "deltacast/image_io.h"
#include "deltacast/output_paths.h"
#include "deltacast/peak_memory.h"
#include "deltacast/progress.h"
#include "deltacast/ray_caster.h"
#include "deltacast/regions.h"
#include "deltacast/report.h"
#include "deltacast/swap_composite.h"
#include "deltacast/visibility.h"
#include "deltacast/voxel_block.h"

namespace deltacast {

namespace {

Attributes frame_attributes(const Options& o, const CameraSpec& c, int frame, int ranks) {
  const auto vec = [](const glm::vec3& v) {
    return std::to_string(v.x) + "," + std::to_string(v.y) + "," + std::to_string(v.z);
  };
  return {{"deltacast:volume", o.volume},
          {"deltacast:mode", std::string(name_of(kRenderModes, o.render.mode))},
          {"deltacast:eye", vec(c.eye)},
          {"deltacast:look_at", vec(c.look_at)},
          {"deltacast:up", vec(c.up)},
          {"deltacast:projection", c.orthographic
                                       ? "orthographic height " + std::to_string(c.ortho_height)
                                       : "perspective fovy " + std::to_string(c.fovy_deg)},
          {"deltacast:step_vox", std::to_string(o.render.step_vox)},
          {"deltacast:art", std::to_string(o.render.art_threshold)},
          {"deltacast:iso", std::to_string(o.render.iso.value)},
          {"deltacast:ranks", std::to_string(ranks)},
          {"deltacast:frame", std::to_string(frame)}};
}

Attributes local_attributes(const Options& o, const CameraSpec& c, int frame, int rank, int ranks) {
  Attributes a = frame_attributes(o, c, frame, ranks);
  a.emplace_back("deltacast:rank", std::to_string(rank));
  return a;
}

RedistributionSource network_source(const Options& o, const Communicator& comm) {
  if (o.network_time == NetworkTime::Routed) return RedistributionSource::Routed;
  // Under SMPI the communicator's clock, which measures every phase, is the simulated Delta's.
  if (comm.clock_is_simulated()) return RedistributionSource::Simulated;
  if (o.network_time == NetworkTime::Measured) return RedistributionSource::Measured;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  return static_cast<unsigned>(comm.size()) <= cores ? RedistributionSource::Measured
                                                     : RedistributionSource::Routed;
}

// The renderer's counts of a frame (a block's or the tiles') into `rec`.
void record_render_counts(const RenderStats& stats, RankFrameRecord& rec) {
  rec.rays = stats.rays;
  rec.rays_cast = stats.rays_cast;
  rec.samples = stats.samples;
  rec.shadings = stats.shadings;
  rec.interpolated_px = stats.interpolated_px;
}

// Ends compute phase `phase` of `rec`, whose counts must be filled in: its CPU time (this thread's
// plus `extra_cpu_s` of workers) goes to rec.phase, and the node's time for it, the node model's
// charge (charged_compute_s: that CPU time with --node host), to rec.charged_s; the
// communicator's clock is told of the charge when `simulated` (under SMPI the simulated clock
// advances by it; elsewhere the clock has seen the real time pass). The wall part is read after.
void end_compute_phase(Communicator& comm, const PhaseClock& clock, double extra_cpu_s,
                       bool simulated, const NodeModel& node, Phase phase, RankFrameRecord& rec) {
  const auto p = static_cast<int>(phase);
  rec.phase[p] = clock.elapsed();
  rec.phase[p].cpu_s += extra_cpu_s;
  rec.charged_s[p] = charged_compute_s(node, phase, rec);
  if (simulated) comm.simulate_compute(rec.charged_s[p]);
  rec.phase[p].wall_s = clock.elapsed().wall_s;
}

}  // namespace

FramePipeline::FramePipeline(Communicator& comm, const Options& options, RunSetup setup)
    : comm_(comm),
      options_(options),
      setup_(std::move(setup)),
      regions_(make_region_grid(setup_.start.width_px, setup_.start.height_px,
                                region_side_px(options, comm.size()))),
      owner_(assign_regions(regions_, comm.size(), options.assignment, options.seed)),
      mine_(regions_of(owner_, comm.rank())),
      mesh_(parse_mesh_shape(options.mesh_text, comm.size(), options.topology)) {
  if (!options.redistribution_only) {
    const RankScene& scene = setup_.scene;
    renderer_.emplace(scene.voxels, scene.octree, scene.owned, setup_.render);
  }
  if (options.algorithm == Algorithm::Image) {
    const RankScene& scene = setup_.scene;
    image_ = std::make_unique<ImagePartition>(scene.grid, scene.blocks, ghost_voxels(setup_.render),
                                              comm.rank(), scene.voxels, *renderer_, setup_.render,
                                              regions_, mine_, options.cache_bytes);
  }
}

void FramePipeline::hold_for_network(const std::vector<std::vector<std::uint64_t>>& rounds,
                                     double start_wall_s) {
  double seconds = 0.0;
  for (const std::vector<std::uint64_t>& bytes_to : rounds) {
    const std::vector<std::uint64_t> traffic =
        gather_to_root(comm_, std::span<const std::uint64_t>(bytes_to), kRoot);
    if (comm_.rank() == kRoot) {
      seconds += predict_redistribution(mesh_, traffic, comm_.size(), options_.machine).routed_s;
    }
  }
  std::span<std::byte> wire(reinterpret_cast<std::byte*>(&seconds), sizeof seconds);
  comm_.broadcast(wire, kRoot);
  const double until = start_wall_s + seconds;
  const double now = comm_.now();
  if (until > now) std::this_thread::sleep_for(std::chrono::duration<double>(until - now));
}

std::vector<int> FramePipeline::visibility_ranks(const Camera& camera) const {
  const glm::ivec3 eye_block =
      clamp_eye_block(eye_slab(setup_.scene.blocks, setup_.scene.grid,
                               camera.ordering_eye(setup_.scene.grid.world_box())),
                      setup_.scene.blocks.counts);
  return visibility_rank(visibility_order(setup_.scene.blocks.counts, eye_block));
}

Image FramePipeline::timed_gather(RankFrameRecord& rec,
                                  const std::function<Image()>& gather_frame) {
  comm_.barrier();
  const std::uint64_t before = comm_.counters().bytes_sent;
  const PhaseClock clock(comm_);
  const double start = comm_.now();
  Image frame = gather_frame();
  rec.gather_bytes = comm_.counters().bytes_sent - before;
  if (options_.emulate_network) {
    std::vector<std::uint64_t> row(static_cast<std::size_t>(comm_.size()), 0);
    if (comm_.rank() != kRoot) row[kRoot] = rec.gather_bytes;
    hold_for_network({row}, start);
  }
  rec.phase[static_cast<int>(Phase::Gather)] = clock.elapsed();
  rec.charged_s[static_cast<int>(Phase::Gather)] =
      charged_compute_s(options_.node, Phase::Gather, rec);
  return frame;
}

void FramePipeline::composite_and_gather(const Camera& camera, std::vector<Fragment> fragments,
                                         FrameResult& result) {
  RankFrameRecord& rec = result.record;
  std::vector<Image> composited;
  {
    const PhaseClock clock(comm_);
    CompositeStats cs;
    composited = composite(std::move(fragments), mine_, regions_, visibility_ranks(camera), &cs);
    rec.over_px = cs.over_px;
    for (const Image& region : composited) {
      rec.gather_packed_px += static_cast<std::uint64_t>(region.rect().area());
    }
    end_compute_phase(comm_, clock, 0.0, true, options_.node, Phase::Composite, rec);
  }
  result.frame = timed_gather(rec, [&] {
    return gather(comm_, regions_, owner_, composited, kRoot, options_.wire_format, encoding());
  });
}

std::vector<Fragment> FramePipeline::fetch_and_render_tiles(const Camera& camera,
                                                            FrameResult& result) {
  RankFrameRecord& rec = result.record;
  comm_.barrier();
  {
    const PhaseClock clock(comm_);
    const double start = comm_.now();
    const BrickFetchStats fs = image_->fetch(comm_, camera);
    if (options_.emulate_network) hold_for_network({fs.bytes_to}, start);
    rec.phase[static_cast<int>(Phase::Redistribute)] = clock.elapsed();
    rec.bytes_sent = fs.bytes_sent;
    rec.messages_sent = fs.messages_sent;
    rec.bricks_needed = fs.bricks_needed;
    rec.bricks_fetched = fs.bricks_fetched;
    result.bytes_to = fs.bytes_to;
  }
  rec.charged_s[static_cast<int>(Phase::Redistribute)] =
      charged_compute_s(options_.node, Phase::Redistribute, rec);
  const PhaseClock clock(comm_);
  RenderStats stats;
  std::vector<Fragment> fragments = image_->render(camera, &stats);
  for (const Fragment& f : fragments) {
    rec.local_image_px += static_cast<std::uint64_t>(f.image.rect().area());
  }
  record_render_counts(stats, rec);
  end_compute_phase(comm_, clock, stats.worker_cpu_s, true, options_.node, Phase::Render, rec);
  return fragments;
}

LocalImage FramePipeline::render_local(const Camera& camera, RankFrameRecord& rec) {
  // Render (or, for the Sec. 5 test program, only the bounding rectangle).
  LocalImage local;
  local.block = comm_.rank();
  RenderStats render_stats;
  const PhaseClock clock(comm_);
  if (options_.redistribution_only) {
    local.image =
        Image(camera.bounding_rect(owned_world_box(setup_.scene.grid, setup_.scene.owned)));
  } else {
    local.image = renderer_->render(camera, &render_stats);
  }
  rec.local_image_px = static_cast<std::uint64_t>(local.image.rect().area());
  record_render_counts(render_stats, rec);
  // Direct send packs its fragments with the render (charged there); the swap schemes pack in
  // their rounds, charged with the merges (swap_and_gather).
  rec.packed_px = options_.composite.scheme == CompositeScheme::Direct
                      ? pixels_to_send(local.image.rect(), regions_, owner_, comm_.rank())
                      : 0;
  // The render threads' CPU time besides this thread's (--threads > 1). The Sec. 5 test program
  // times the redistribution alone: its bounding rectangle is not simulated as computation.
  end_compute_phase(comm_, clock, render_stats.worker_cpu_s, !options_.redistribution_only,
                    options_.node, Phase::Render, rec);
  return local;
}

std::vector<Fragment> FramePipeline::redistribute_direct(const LocalImage& local,
                                                         FrameResult& result) {
  RankFrameRecord& rec = result.record;
  // The barrier keeps the slowest renderer out of the exchange's time.
  comm_.barrier();
  ExchangeStats xs;
  std::vector<Fragment> fragments;
  {
    const PhaseClock clock(comm_);
    const double start = comm_.now();
    fragments = redistribute(comm_, local, regions_, owner_, options_.exchange, &xs,
                             options_.wire_format, encoding());
    if (options_.emulate_network) {
      std::vector<std::uint64_t> row = xs.bytes_to;
      row.resize(static_cast<std::size_t>(comm_.size()), 0);
      hold_for_network({row}, start);
    }
    rec.phase[static_cast<int>(Phase::Redistribute)] = clock.elapsed();
  }
  DELTACAST_CHECK_EQ(xs.pixels_sent, rec.packed_px);
  record_redistribution(options_.node, xs, xs.fragments_sent, rec);
  rec.bytes_kept_local = xs.bytes_kept_local;
  result.bytes_to = xs.bytes_to;
  result.bytes_to.resize(static_cast<std::size_t>(comm_.size()), 0);
  return fragments;
}

FrameResult FramePipeline::render(const Camera& camera) {
  FrameResult result;
  RankFrameRecord& rec = result.record;
  comm_.barrier();
  const PhaseClock frame_clock(comm_);
  if (image_) {
    composite_and_gather(camera, fetch_and_render_tiles(camera, result), result);
    rec.cache_bytes = image_->finish_frame();
    rec.frame_wall_s = frame_clock.elapsed().wall_s;
    rec.peak_rss_bytes = peak_rss_bytes();
    return result;
  }
  LocalImage local = render_local(camera, rec);
  if (options_.composite.scheme != CompositeScheme::Direct) {
    swap_and_gather(camera, local, result);
  } else {
    std::vector<Fragment> fragments = redistribute_direct(local, result);
    if (!options_.redistribution_only) composite_and_gather(camera, std::move(fragments), result);
  }
  rec.frame_wall_s = frame_clock.elapsed().wall_s;
  rec.peak_rss_bytes = peak_rss_bytes();
  if (!options_.dump_local_dir.empty()) result.local = std::move(local.image);
  return result;
}

namespace {

// --dump-local: this rank's local image of `frame` (none for a rank whose block is off screen);
// a failure on any rank is agreed on every rank.
void write_local_image(Communicator& comm, const Options& options, const Camera& camera, int frame,
                       const Image& local) {
  (void)agreed(comm, [&] {
    if (!local.rect().empty()) {
      write_exr_window(dump_local_path(options.dump_local_dir, frame, comm.rank()), local,
                       camera.width_px(), camera.height_px(), options.exr_type,
                       local_attributes(options, camera.spec(), frame, comm.rank(), comm.size()));
    }
    return 0;
  });
}

// The frame's measurements of every rank gathered to the root and reduced there (collective);
// empty elsewhere.
std::optional<FrameReport> report_at_root(Communicator& comm, const Options& options, int frame,
                                          const FrameResult& result, const MeshShape& mesh,
                                          RedistributionSource source) {
  const std::vector<RankFrameRecord> records =
      gather_to_root(comm, std::span<const RankFrameRecord>(&result.record, 1), kRoot);
  const std::vector<std::uint64_t> traffic =
      gather_to_root(comm, std::span<const std::uint64_t>(result.bytes_to), kRoot);
  std::vector<std::vector<std::uint64_t>> rounds;
  for (const std::vector<std::uint64_t>& round_row : result.round_bytes_to) {
    rounds.push_back(gather_to_root(comm, std::span<const std::uint64_t>(round_row), kRoot));
  }
  if (comm.rank() != kRoot) return std::nullopt;
  FrameReport report = reduce_frame(frame, records, traffic, mesh, options.machine, source, rounds);
  report.node_model = options.node.name;
  return report;
}

// The root's EXR of `frame` and, with --png, its preview.
void write_frame(const Options& options, const Camera& camera, int frame, int ranks,
                 const Image& image) {
  write_exr(frame_path(options.output, frame, options.frames), image, options.exr_type,
            frame_attributes(options, camera.spec(), frame, ranks));
  if (!options.png.empty()) write_png(frame_path(options.png, frame, options.frames), image);
}

}  // namespace

std::vector<FrameReport> run_frames(Communicator& comm, const Options& options, std::ostream& out) {
  const int rank = comm.rank();
  const int ranks = comm.size();
  const bool root = rank == kRoot;
  FramePipeline pipeline(comm, options, resolve_run(options, comm));
  const MeshShape& mesh = pipeline.mesh();
  const RedistributionSource source = network_source(options, comm);

  const bool dump = !options.dump_local_dir.empty();
  if (dump) {
    (void)agreed(comm, [&] {
      prepare_output_path(dump_local_path(options.dump_local_dir, 0, rank), "--dump-local");
      return 0;
    });
  }
  const bool progress = root && !options.quiet && &out == &std::cout &&
                        stdout_is_terminal(comm.launcher_relays_output());
  // Erases the progress line before the table goes on below it.
  const auto clear_progress = [&] {
    if (progress) out << "\r\033[K";
  };
  const double start_wall_s = wall_seconds();

  std::vector<FrameReport> reports;
  if (root && !options.quiet) {
    print_run_header(out, options, pipeline.scene().blocks, mesh, source, ranks);
    if (!options.redistribution_only) {
      print_data_line(out, options, pipeline.data_range(), pipeline.render_settings());
    }
  }
  if (progress) out << progress_line(0, options.frames, 0.0) << std::flush;
  for (int frame = 0; frame < options.frames; ++frame) {
    const Camera camera(frame_camera(options, pipeline.start_camera(), frame));
    const FrameResult result = pipeline.render(camera);
    if (dump) write_local_image(comm, options, camera, frame, result.local);
    const std::optional<FrameReport> report =
        report_at_root(comm, options, frame, result, mesh, source);

    if (root) {
      reports.push_back(*report);
      if (options.algorithm == Algorithm::Image) {
        const glm::dvec3 dims(pipeline.scene().grid.dims);
        image_partition_model(reports.back(), dims.x * dims.y * dims.z * sizeof(float),
                              options.cache_bytes, ranks, options.machine);
      }
      clear_progress();
      if (!options.quiet) print_frame_row(out, reports.back(), frame == 0);
    }
    // The root writes; a failure (a full disk) is agreed so that every rank leaves together.
    if (!options.redistribution_only && !options.no_output) {
      agreed_run(comm, [&] {
        if (root) write_frame(options, camera, frame, ranks, result.frame);
      });
    }
    if (progress) {
      out << progress_line(frame + 1, options.frames, wall_seconds() - start_wall_s) << std::flush;
    }
  }
  clear_progress();
  if (root && !options.quiet) print_summary(out, reports, source);
  if (!options.report_path.empty()) {
    agreed_run(comm, [&] {
      if (root) write_report(options, reports, mesh);
    });
  }
  if (root && !options.quiet) {
    if (const std::string line = outputs_written(options); !line.empty()) out << line << "\n";
  }
  return reports;
}

}  // namespace deltacast
