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
#include "deltacast/node_model.h"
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
  std::uint64_t active_px_sent = 0;  // of pixels_sent, those sparse fragments carry (dense: all)
  std::uint64_t fragments_sent = 0;
  std::uint64_t bytes_kept_local = 0;
  std::uint64_t local_image_px = 0;  // area of the bounding rectangle
  std::uint64_t rays = 0;            // rays with samples to visit in the rank's block
  std::uint64_t rays_cast = 0;       // rays traced (fewer than the pixels with adaptive sampling)
  std::uint64_t samples = 0;
  std::uint64_t shadings = 0;          // shadings (iso crossings, shaded dvr samples)
  std::uint64_t interpolated_px = 0;   // pixels adaptive sampling interpolated
  std::uint64_t packed_px = 0;         // local-image pixels packed for the redistribution
  std::uint64_t unpacked_px = 0;       // fragment pixels received in the redistribution
  std::uint64_t over_px = 0;           // over() calls of the composite
  std::uint64_t gather_packed_px = 0;  // composited pixels packed for the gather
  std::uint64_t gather_bytes = 0;      // sent to the root by the gather
  std::uint64_t peak_rss_bytes = 0;    // the rank's process peak resident set size so far
  // --algorithm image: bricks the rank's tiles need (its own included), bricks it fetched, and
  // bytes of fetched bricks its cache holds after the frame.
  std::uint64_t bricks_needed = 0;
  std::uint64_t bricks_fetched = 0;
  std::uint64_t cache_bytes = 0;
  // Compute seconds charged to each phase by the node model (charged_compute_s): the thread CPU
  // time with --node host, else the phase's counts priced (render and composite; the network
  // phases' packing is counted in those two, so they are charged 0).
  double charged_s[kPhaseCount] = {};
};

// The counts of a record that price its render and composite phases.
RenderCounts render_counts(const RankFrameRecord& record);
CompositeCounts composite_counts(const RankFrameRecord& record);

// The compute seconds `model` charges for `phase` of `record` (whose counts and, for a measured
// model, that phase's cpu_s must be filled in): cpu_s for host; charge_render or charge_composite
// of the counts for a cost model (0 for the network phases). The frame loop stores it in
// record.charged_s, and a simulated run injects exactly this as the phase's computation.
double charged_compute_s(const NodeModel& model, Phase phase, const RankFrameRecord& record);

// A redistribution's counts (direct send's ExchangeStats, the swap rounds' SwapStats) into
// `record`, with the fragments or pieces it sent, and the node model's charge for the phase
// (record.packed_px must be filled in).
template <class Stats>
void record_redistribution(const NodeModel& model, const Stats& stats, std::uint64_t fragments_sent,
                           RankFrameRecord& record) {
  record.bytes_sent = stats.bytes_sent;
  record.messages_sent = stats.messages_sent;
  record.pixels_sent = stats.pixels_sent;
  record.active_px_sent = stats.active_px_sent;
  record.fragments_sent = fragments_sent;
  record.unpacked_px = stats.pixels_received;
  record.charged_s[static_cast<int>(Phase::Redistribute)] =
      charged_compute_s(model, Phase::Redistribute, record);
}

struct Spread {
  double min = 0.0, mean = 0.0, max = 0.0;
};

// Where the network time of the emulated frame comes from: this machine's wall clock, the routed
// mesh model, or SimGrid's simulated Delta (the communicator's clock under SMPI, where every phase
// is timed in simulated time).
enum class RedistributionSource { Measured, Routed, Simulated };
const char* source_name(RedistributionSource source);

struct FrameReport {
  int frame = 0;
  int ranks = 1;
  Spread cpu_s[kPhaseCount];
  Spread wall_s[kPhaseCount];
  double frame_wall_s = 0.0;  // max over ranks
  std::uint64_t bytes_sent = 0, messages_sent = 0, pixels_sent = 0, active_px_sent = 0,
                fragments_sent = 0;
  std::uint64_t bytes_kept_local = 0, local_image_px = 0, rays = 0, rays_cast = 0, samples = 0;
  std::uint64_t shadings = 0, interpolated_px = 0, packed_px = 0, unpacked_px = 0, over_px = 0,
                gather_packed_px = 0;
  std::uint64_t gather_bytes = 0;
  // The node model's charges per phase over ranks, and the model's name (NodeModel::name, set by
  // the frame loop; "host" when the charges are the thread CPU times).
  Spread charged_s[kPhaseCount];
  std::string node_model = "host";
  // Each rank's counts (index = rank), so a calibration can price them with other costs.
  std::vector<RenderCounts> render_counts_by_rank;
  std::vector<CompositeCounts> composite_counts_by_rank;
  Spread peak_rss_bytes;                              // over ranks
  std::vector<std::uint64_t> peak_rss_bytes_by_rank;  // index = rank
  // The virtual Delta.
  RedistributionPrediction redistribution;
  RedistributionPrediction gather;
  // The composite's rounds, each routed on its own (--composite binary-swap; empty for direct,
  // whose redistribution is one exchange). With rounds, `redistribution` routes the frame's total
  // (its traffic and busiest link are the frame's) but its times are the sums over the rounds,
  // which run one after another.
  std::vector<RedistributionPrediction> rounds;
  RedistributionSource source = RedistributionSource::Routed;
  // --algorithm image: the bricks over ranks (needed, fetched, and the fetched bytes held in the
  // caches after the frame), and the paper's eqs. 5-7 for the run's d, r and n, which
  // image_partition_model() fills in (image_partition.h).
  bool image_partition = false;
  std::uint64_t bricks_needed = 0, bricks_fetched = 0, cache_bytes = 0;
  double volume_bytes = 0.0;  // d: every voxel as float32, as bricks travel
  double replication = 1.0;   // r = min(n, 1 + n * cache / d): each node's block plus its cache
  double eq5_bytes = 0.0;     // m = d - r d / n
  double eq6_s = 0.0;         // m / (1.2 n^(1/2) c), 2D mesh
  double eq7_s = 0.0;         // m / (1.2 n^(2/3) c), 3D mesh
  double emulated_s = 0.0;
  double emulated_fps() const { return emulated_s > 0.0 ? 1.0 / emulated_s : 0.0; }
  double wall_fps() const { return frame_wall_s > 0.0 ? 1.0 / frame_wall_s : 0.0; }
  // Load imbalance of the render phase: max over mean render charge (the CPU time with --node
  // host; 1 = balanced, N = one of N ranks does all the work; 0 when no rank rendered).
  double render_imbalance() const {
    const Spread& r = charged_s[static_cast<int>(Phase::Render)];
    return r.mean > 0.0 ? r.max / r.mean : 0.0;
  }
};

// records: one per rank. traffic: ranks*ranks bytes of the redistribution (row = sender).
// gather_bytes_to_root: per rank, bytes it sent to rank 0 in the gather.
// source: Measured takes the network phases' wall times (a core per rank), Routed the routed-link
// prediction; the emulated time is then max charged render + network + max charged composite
// (RankFrameRecord::charged_s). Simulated takes every phase's wall time, all simulated (the
// charges were injected as computation): the emulated frame is the sum over phases of the
// slowest rank's simulated time.
// round_traffic: one ranks*ranks matrix per round of a multi-round composite (traffic is their
// sum), or none.
FrameReport reduce_frame(int frame, const std::vector<RankFrameRecord>& records,
                         const std::vector<std::uint64_t>& traffic, const MeshShape& mesh,
                         const MachineParams& machine, RedistributionSource source,
                         const std::vector<std::vector<std::uint64_t>>& round_traffic = {});

}  // namespace deltacast
