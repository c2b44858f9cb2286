// Per-frame measurements: what each rank records, and their reduction at rank 0.
//
// Pure: the frame loop gathers one RankFrameRecord per rank and the traffic rows to rank 0, and
// reduce_frame() turns them into a FrameReport (min/mean/max over ranks, totals, the virtual
// Delta's predictions and the emulated frame time).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "deltacast/mesh.h"
#include "deltacast/network_model.h"
#include "deltacast/timers.h"

namespace deltacast {

enum class Phase { Render, Redistribute, Composite, Gather };
inline constexpr int kPhaseCount = 4;
const char* phase_name(Phase phase);

// Fixed layout: sent between ranks as raw bytes (all ranks run the same binary).
struct RankFrameRecord {
  PhaseTime phase[kPhaseCount];
  double frame_wall_s = 0.0;
  std::uint64_t bytes_sent = 0;     // redistribution, to other ranks
  std::uint64_t messages_sent = 0;  // redistribution, to other ranks
  std::uint64_t pixels_sent = 0;
  std::uint64_t fragments_sent = 0;
  std::uint64_t bytes_kept_local = 0;
  std::uint64_t local_image_px = 0;  // area of the bounding rectangle
  std::uint64_t rays = 0;            // rays with samples to visit in the rank's block
  std::uint64_t rays_cast = 0;       // rays traced (fewer than the pixels with adaptive sampling)
  std::uint64_t samples = 0;
  std::uint64_t gather_bytes = 0;    // sent to the root by the gather
  std::uint64_t peak_rss_bytes = 0;  // the rank's process peak resident set size so far
};

struct Spread {
  double min = 0.0, mean = 0.0, max = 0.0;
};

// Where the redistribution time of the emulated frame comes from.
enum class RedistributionSource { Measured, Routed };
const char* source_name(RedistributionSource source);

struct FrameReport {
  int frame = 0;
  int ranks = 1;
  Spread cpu_s[kPhaseCount];
  Spread wall_s[kPhaseCount];
  double frame_wall_s = 0.0;  // max over ranks
  std::uint64_t bytes_sent = 0, messages_sent = 0, pixels_sent = 0, fragments_sent = 0;
  std::uint64_t bytes_kept_local = 0, local_image_px = 0, rays = 0, rays_cast = 0, samples = 0;
  std::uint64_t gather_bytes = 0;
  Spread peak_rss_bytes;                              // over ranks
  std::vector<std::uint64_t> peak_rss_bytes_by_rank;  // index = rank
  // The virtual Delta.
  RedistributionPrediction redistribution;
  RedistributionPrediction gather;
  RedistributionSource source = RedistributionSource::Routed;
  double emulated_s = 0.0;
  double emulated_fps() const { return emulated_s > 0.0 ? 1.0 / emulated_s : 0.0; }
  double wall_fps() const { return frame_wall_s > 0.0 ? 1.0 / frame_wall_s : 0.0; }
  // Load imbalance of the render phase: max over mean render CPU time (1 = balanced, N = one of
  // N ranks does all the work; 0 when no rank rendered).
  double render_imbalance() const {
    const Spread& r = cpu_s[static_cast<int>(Phase::Render)];
    return r.mean > 0.0 ? r.max / r.mean : 0.0;
  }
};

// records: one per rank. traffic: ranks*ranks bytes of the redistribution (row = sender).
// gather_bytes_to_root: per rank, bytes it sent to rank 0 in the gather.
// measured: use measured wall times for the network phases (a core per rank), else the
// routed-link prediction.
FrameReport reduce_frame(int frame, const std::vector<RankFrameRecord>& records,
                         const std::vector<std::uint64_t>& traffic, const MeshShape& mesh,
                         const MachineParams& machine, bool measured);

}  // namespace deltacast
