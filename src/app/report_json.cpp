// The report file in JSON: the run's settings and every figure of every frame.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "deltacast/regions.h"
#include "deltacast/report.h"

namespace deltacast {

namespace {

nlohmann::json spread_json(const Spread& s) {
  return {{"min", s.min}, {"mean", s.mean}, {"max", s.max}};
}

// The run's settings: the volume, the image, the compositing and the modelled machine.
nlohmann::json run_json(const Options& o, int ranks, const MeshShape& mesh) {
  nlohmann::json j;
  j["volume"] = o.volume;
  j["dims"] = {o.dims.x, o.dims.y, o.dims.z};
  j["image"] = {o.camera.width_px, o.camera.height_px};
  j["mode"] = mode_name(o);
  const RegionGrid regions =
      make_region_grid(o.camera.width_px, o.camera.height_px, region_side_px(o, ranks));
  j["region_px"] = regions.region_px;
  j["region_auto"] = o.region_px == 0;
  j["regions"] = regions.count();
  j["regions_per_rank"] = static_cast<double>(regions.count()) / ranks;
  j["assignment"] = std::string(to_string(o.assignment));
  j["exchange"] = std::string(to_string(o.exchange));
  j["composite"] = to_string(resolved_composite(o.composite, ranks));
  j["sparse"] = o.sparse;
  j["algorithm"] = std::string(name_of(kAlgorithms, o.algorithm));
  j["cache_bytes"] = o.cache_bytes;
  j["mesh"] = to_string(mesh);
  j["machine"] = {{"link_bytes_per_s", o.machine.link_bytes_per_s},
                  {"hop_latency_s", o.machine.hop_latency_s},
                  {"message_overhead_s", o.machine.message_overhead_s},
                  {"node_channel_bytes_per_s", o.machine.node_channel_bytes_per_s},
                  {"receive_overhead_s", o.machine.receive_overhead_s}};
  j["node_model"] = o.node.name;
  if (!o.node.measured) {
    const NodeCosts& c = o.node.costs;
    j["node_costs"] = {{"frame_s", c.frame_s},
                       {"ray_s", c.ray_s},
                       {"sample_s", c.sample_s},
                       {"shading_s", c.shading_s},
                       {"interpolated_s", c.interpolated_s},
                       {"over_s", c.over_s},
                       {"pack_s", c.pack_s},
                       {"unpack_s", c.unpack_s}};
  }
  return j;
}

// Each rank's render and composite counts of a frame, one array per count.
nlohmann::json counts_by_rank_json(const FrameReport& f) {
  nlohmann::json by;
  for (const char* key : {"rays_cast", "samples", "shadings", "interpolated_px", "packed_px",
                          "unpacked_px", "over_px", "gather_packed_px"}) {
    by[key] = nlohmann::json::array();
  }
  for (const RenderCounts& c : f.render_counts_by_rank) {
    by["rays_cast"].push_back(c.rays_cast);
    by["samples"].push_back(c.samples);
    by["shadings"].push_back(c.shadings);
    by["interpolated_px"].push_back(c.interpolated_px);
    by["packed_px"].push_back(c.packed_px);
  }
  for (const CompositeCounts& c : f.composite_counts_by_rank) {
    by["unpacked_px"].push_back(c.unpacked_px);
    by["over_px"].push_back(c.over_px);
    by["gather_packed_px"].push_back(c.packed_px);
  }
  return by;
}

// The mesh model's prediction of one exchange.
nlohmann::json prediction_json(const RedistributionPrediction& p) {
  return nlohmann::json{{"formula_s", p.formula_s},
                        {"routed_s", p.routed_s},
                        {"link_s", p.link_s},
                        {"node_channel_s", p.node_s},
                        {"software_s", p.overhead_s},
                        {"busiest_link_bytes", p.traffic.busiest_link_bytes},
                        {"busiest_node_channel_bytes", p.traffic.busiest_node_channel_bytes},
                        {"bisection_bytes", p.traffic.bisection_bytes},
                        {"mean_hops_by_bytes", p.traffic.mean_hops_by_bytes},
                        {"max_hops", p.traffic.max_hops}};
}

// The network's predictions of a frame: the redistribution, the gather, each compositing round
// and, for image partition, the paper's equations.
void add_predictions_json(const FrameReport& f, nlohmann::json& fj) {
  fj["delta_redistribution"] = prediction_json(f.redistribution);
  fj["delta_gather"] = prediction_json(f.gather);
  fj["composite_rounds"] = nlohmann::json::array();
  for (const RedistributionPrediction& round : f.rounds) {
    nlohmann::json rj = prediction_json(round);
    rj["bytes"] = round.traffic.total_bytes;
    rj["messages"] = round.traffic.message_count;
    fj["composite_rounds"].push_back(rj);
  }
  if (f.image_partition) {
    fj["image_partition"] = {{"bricks_needed", f.bricks_needed},
                             {"bricks_fetched", f.bricks_fetched},
                             {"cache_held_bytes", f.cache_bytes},
                             {"volume_bytes", f.volume_bytes},
                             {"replication", f.replication},
                             {"eq5_bytes", f.eq5_bytes},
                             {"eq6_s", f.eq6_s},
                             {"eq7_s", f.eq7_s}};
  }
}

nlohmann::json frame_json(const FrameReport& f) {
  nlohmann::json fj;
  fj["frame"] = f.frame;
  fj["ranks"] = f.ranks;
  for (int p = 0; p < kPhaseCount; ++p) {
    fj["phases"][phase_name(static_cast<Phase>(p))] = {{"cpu_s", spread_json(f.cpu_s[p])},
                                                       {"wall_s", spread_json(f.wall_s[p])},
                                                       {"charged_s", spread_json(f.charged_s[p])}};
  }
  fj["frame_wall_s"] = f.frame_wall_s;
  fj["bytes_sent"] = f.bytes_sent;
  fj["messages_sent"] = f.messages_sent;
  fj["pixels_sent"] = f.pixels_sent;
  fj["active_px_sent"] = f.active_px_sent;
  fj["fragments_sent"] = f.fragments_sent;
  fj["bytes_kept_local"] = f.bytes_kept_local;
  fj["local_image_px"] = f.local_image_px;
  fj["rays"] = f.rays;
  fj["rays_cast"] = f.rays_cast;
  fj["samples"] = f.samples;
  fj["shadings"] = f.shadings;
  fj["interpolated_px"] = f.interpolated_px;
  fj["packed_px"] = f.packed_px;
  fj["unpacked_px"] = f.unpacked_px;
  fj["over_px"] = f.over_px;
  fj["gather_packed_px"] = f.gather_packed_px;
  fj["node_model"] = f.node_model;
  fj["counts_by_rank"] = counts_by_rank_json(f);
  fj["gather_bytes"] = f.gather_bytes;
  fj["peak_rss_bytes"] = spread_json(f.peak_rss_bytes);
  fj["peak_rss_bytes_by_rank"] = f.peak_rss_bytes_by_rank;
  fj["render_imbalance"] = f.render_imbalance();
  add_predictions_json(f, fj);
  fj["network_time_source"] = source_name(f.source);
  fj["emulated_s"] = f.emulated_s;
  fj["emulated_fps"] = f.emulated_fps();
  fj["wall_fps"] = f.wall_fps();
  return fj;
}

}  // namespace

std::string report_json(const Options& o, const std::vector<FrameReport>& frames,
                        const MeshShape& mesh) {
  nlohmann::json j = run_json(o, frames.empty() ? 1 : frames.front().ranks, mesh);
  j["frames"] = nlohmann::json::array();
  for (const FrameReport& f : frames) j["frames"].push_back(frame_json(f));
  return j.dump(2) + "\n";
}

}  // namespace deltacast
