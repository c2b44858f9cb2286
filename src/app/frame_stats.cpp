#include "deltacast/frame_stats.h"

#include <algorithm>

#include "deltacast/check.h"

namespace deltacast {

const char* phase_name(Phase phase) {
  switch (phase) {
    case Phase::Render:
      return "render";
    case Phase::Redistribute:
      return "redistribute";
    case Phase::Composite:
      return "composite";
    case Phase::Gather:
      return "gather";
  }
  return "?";
}

const char* source_name(RedistributionSource source) {
  switch (source) {
    case RedistributionSource::Measured:
      return "measured";
    case RedistributionSource::Routed:
      return "routed";
    case RedistributionSource::Simulated:
      return "simulated";
  }
  return "?";
}

RenderCounts render_counts(const RankFrameRecord& r) {
  RenderCounts c;
  c.rays_cast = r.rays_cast;
  c.samples = r.samples;
  c.shadings = r.shadings;
  c.interpolated_px = r.interpolated_px;
  c.packed_px = r.packed_px;
  return c;
}

CompositeCounts composite_counts(const RankFrameRecord& r) {
  CompositeCounts c;
  c.unpacked_px = r.unpacked_px;
  c.over_px = r.over_px;
  c.packed_px = r.gather_packed_px;
  return c;
}

double charged_compute_s(const NodeModel& model, Phase phase, const RankFrameRecord& record) {
  if (model.measured) return record.phase[static_cast<int>(phase)].cpu_s;
  switch (phase) {
    case Phase::Render:
      return charge_render(model.costs, render_counts(record));
    case Phase::Composite:
      return charge_composite(model.costs, composite_counts(record));
    case Phase::Redistribute:
    case Phase::Gather:
      break;
  }
  return 0.0;
}

namespace {

template <class F>
Spread spread(const std::vector<RankFrameRecord>& records, F value) {
  Spread s{value(records.front()), 0.0, value(records.front())};
  for (const RankFrameRecord& r : records) {
    const double v = value(r);
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
    s.mean += v;
  }
  s.mean /= static_cast<double>(records.size());
  return s;
}

}  // namespace

FrameReport reduce_frame(int frame, const std::vector<RankFrameRecord>& records,
                         const std::vector<std::uint64_t>& traffic, const MeshShape& mesh,
                         const MachineParams& machine, RedistributionSource source,
                         const std::vector<std::vector<std::uint64_t>>& round_traffic) {
  DELTACAST_CHECK(!records.empty());
  const auto n = records.size();
  DELTACAST_CHECK_EQ(traffic.size(), n * n);
  FrameReport f;
  f.frame = frame;
  f.ranks = static_cast<int>(n);
  for (int p = 0; p < kPhaseCount; ++p) {
    f.cpu_s[p] = spread(records, [p](const RankFrameRecord& r) { return r.phase[p].cpu_s; });
    f.wall_s[p] = spread(records, [p](const RankFrameRecord& r) { return r.phase[p].wall_s; });
    f.charged_s[p] = spread(records, [p](const RankFrameRecord& r) { return r.charged_s[p]; });
  }
  f.peak_rss_bytes = spread(
      records, [](const RankFrameRecord& r) { return static_cast<double>(r.peak_rss_bytes); });
  std::vector<std::uint64_t> gather_traffic(n * n, 0);
  for (std::size_t r = 0; r < n; ++r) {
    const RankFrameRecord& rec = records[r];
    f.frame_wall_s = std::max(f.frame_wall_s, rec.frame_wall_s);
    f.bytes_sent += rec.bytes_sent;
    f.messages_sent += rec.messages_sent;
    f.pixels_sent += rec.pixels_sent;
    f.active_px_sent += rec.active_px_sent;
    f.fragments_sent += rec.fragments_sent;
    f.bytes_kept_local += rec.bytes_kept_local;
    f.local_image_px += rec.local_image_px;
    f.rays += rec.rays;
    f.rays_cast += rec.rays_cast;
    f.samples += rec.samples;
    f.shadings += rec.shadings;
    f.interpolated_px += rec.interpolated_px;
    f.packed_px += rec.packed_px;
    f.unpacked_px += rec.unpacked_px;
    f.over_px += rec.over_px;
    f.gather_packed_px += rec.gather_packed_px;
    f.gather_bytes += rec.gather_bytes;
    f.bricks_needed += rec.bricks_needed;
    f.bricks_fetched += rec.bricks_fetched;
    f.cache_bytes += rec.cache_bytes;
    f.peak_rss_bytes_by_rank.push_back(rec.peak_rss_bytes);
    f.render_counts_by_rank.push_back(render_counts(rec));
    f.composite_counts_by_rank.push_back(composite_counts(rec));
    if (r != 0) gather_traffic[r * n] = rec.gather_bytes;
  }
  const int ranks = static_cast<int>(n);
  f.redistribution = predict_redistribution(mesh, traffic, ranks, machine);
  if (!round_traffic.empty()) {
    RedistributionPrediction& sum = f.redistribution;
    sum.formula_s = sum.routed_s = sum.link_s = sum.node_s = sum.overhead_s = 0.0;
    for (const std::vector<std::uint64_t>& round : round_traffic) {
      DELTACAST_CHECK_EQ(round.size(), n * n);
      f.rounds.push_back(predict_redistribution(mesh, round, ranks, machine));
      const RedistributionPrediction& p = f.rounds.back();
      sum.formula_s += p.formula_s;
      sum.routed_s += p.routed_s;
      sum.link_s += p.link_s;
      sum.node_s += p.node_s;
      sum.overhead_s += p.overhead_s;
    }
  }
  f.gather = predict_redistribution(mesh, gather_traffic, ranks, machine);
  f.source = source;
  const auto render = static_cast<int>(Phase::Render);
  const auto redistribute = static_cast<int>(Phase::Redistribute);
  const auto composite = static_cast<int>(Phase::Composite);
  const auto gather = static_cast<int>(Phase::Gather);
  const double network = source == RedistributionSource::Routed
                             ? f.redistribution.routed_s + f.gather.routed_s
                             : f.wall_s[redistribute].max + f.wall_s[gather].max;
  const bool simulated = source == RedistributionSource::Simulated;
  f.emulated_s = (simulated ? f.wall_s[render].max : f.charged_s[render].max) + network +
                 (simulated ? f.wall_s[composite].max : f.charged_s[composite].max);
  return f;
}

}  // namespace deltacast
