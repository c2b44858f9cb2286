#include "deltacast/report.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "deltacast/image_io.h"
#include "text_parse.h"

namespace deltacast {

namespace {

constexpr int kRender = static_cast<int>(Phase::Render);
constexpr int kRedistribute = static_cast<int>(Phase::Redistribute);
constexpr int kComposite = static_cast<int>(Phase::Composite);
constexpr int kGather = static_cast<int>(Phase::Gather);
constexpr double kMiB = 1024.0 * 1024.0;

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

const char* mode_name(const Options& o) {
  if (o.redistribution_only) return "redistribution only (paper Sec. 5)";
  return name_of(kRenderModes, o.render.mode).data();
}

const char* network_source_description(RedistributionSource source) {
  switch (source) {
    case RedistributionSource::Measured:
      return "measured wall clock";
    case RedistributionSource::Routed:
      return "routed mesh prediction";
    case RedistributionSource::Simulated:
      return "simulated (SimGrid SMPI; every phase in simulated time)";
  }
  return "?";
}

nlohmann::json spread_json(const Spread& s) {
  return {{"min", s.min}, {"mean", s.mean}, {"max", s.max}};
}

}  // namespace

void print_run_header(std::ostream& out, const Options& o, const BlockGrid& blocks,
                      const MeshShape& mesh, RedistributionSource source, int ranks) {
  out << "deltacast: " << detail::counted(ranks, "rank") << ", blocks " << blocks.counts.x << "x"
      << blocks.counts.y << "x" << blocks.counts.z << " of " << o.volume << " (" << o.dims.x << "x"
      << o.dims.y << "x" << o.dims.z << "), image " << o.camera.width_px << "x"
      << o.camera.height_px << ", mode " << mode_name(o) << "\n";
  if (o.algorithm == Algorithm::Image) {
    out << "  image partition: tiles " << region_side_px(o, ranks) << " px"
        << (o.region_px > 0 ? "" : " (auto)") << ", " << to_string(o.assignment)
        << " assignment, bricks = blocks, cache " << o.cache_bytes << " bytes per rank";
  } else if (o.composite.scheme == CompositeScheme::Direct) {
    out << "  direct compositing: regions " << region_side_px(o, ranks) << " px"
        << (o.region_px > 0 ? "" : " (auto)") << ", " << to_string(o.assignment) << " assignment, "
        << to_string(o.exchange) << " exchange";
  } else {
    out << "  " << to_string(resolved_composite(o.composite, ranks))
        << " compositing: " << swap_round_count(o.composite, ranks) << " round(s)";
  }
  if (o.sparse) out << ", sparse fragments (active pixels only)";
  out << "; virtual " << to_string(mesh) << ", c = " << o.machine.link_bytes_per_s / 1e6
      << " MB/s; emulated network time: " << network_source_description(source) << "; compute: "
      << (o.node.measured ? std::string("host thread CPU") : "node model " + o.node.name) << "\n";
}

void print_data_line(std::ostream& out, const Options& o, const ValueRange& data_range,
                     const RenderSettings& render) {
  out << "  data: " << o.volume_description;
  if (!data_range.empty()) {
    out << ", values " << data_range.min << " to " << data_range.max;
  }
  if (render.mode == RenderMode::Iso) {
    out << "; iso " << render.iso.value << "\n";
  } else {
    out << "; transfer function " << (o.tf_path.empty() ? "built-in" : o.tf_path) << " over "
        << render.tf.points().front().value << " to " << render.tf.points().back().value << "\n";
  }
}

void print_frame_row(std::ostream& out, const FrameReport& f, bool with_header) {
  if (with_header) {
    out << "frame  render  redist  compos  gather |  MB sent   msgs  busiest KB | Delta: eq-ms "
           "routed-ms | emul fps  wall fps\n";
    // With a node model the render and composite columns are its charges, not this host's CPU.
    if (f.node_model == "host") {
      out << "       cpu ms wall ms  cpu ms wall ms |                            |                 "
             "         |\n";
    } else {
      out << "      node ms wall ms node ms wall ms |                            |                 "
             "         |   (node model "
          << f.node_model << ")\n";
    }
  }
  char line[256];
  std::snprintf(line, sizeof line,
                "%5d %7.2f %7.2f %7.2f %7.2f | %8.3f %6llu %11.1f | %11.3f %9.3f | %8.2f %9.2f\n",
                f.frame, 1e3 * f.charged_s[kRender].max, 1e3 * f.wall_s[kRedistribute].max,
                1e3 * f.charged_s[kComposite].max, 1e3 * f.wall_s[kGather].max,
                static_cast<double>(f.bytes_sent) / 1e6,
                static_cast<unsigned long long>(f.messages_sent),
                static_cast<double>(f.redistribution.traffic.busiest_link_bytes) / 1e3,
                1e3 * f.redistribution.formula_s, 1e3 * f.redistribution.routed_s, f.emulated_fps(),
                f.wall_fps());
  out << line;
  // Image partition: the bricks under the frame's row (its MB sent), beside eqs. 5-7.
  if (f.image_partition) {
    std::snprintf(line, sizeof line,
                  "      bricks %5llu fetched of %5llu needed, caches hold %9.3f MB | eq. 5 m "
                  "%8.3f MB (r %.2f), eq. 6 %9.3f ms, eq. 7 %9.3f ms\n",
                  static_cast<unsigned long long>(f.bricks_fetched),
                  static_cast<unsigned long long>(f.bricks_needed),
                  static_cast<double>(f.cache_bytes) / 1e6, f.eq5_bytes / 1e6, f.replication,
                  1e3 * f.eq6_s, 1e3 * f.eq7_s);
    out << line;
  }
  // A multi-round composite: each round under the frame's row, the row's figures their sums.
  for (std::size_t k = 0; k < f.rounds.size(); ++k) {
    const RedistributionPrediction& p = f.rounds[k];
    std::snprintf(
        line, sizeof line,
        "      round %-2zu                        | %8.3f %6llu %11.1f | %11.3f %9.3f |\n", k,
        static_cast<double>(p.traffic.total_bytes) / 1e6,
        static_cast<unsigned long long>(p.traffic.message_count),
        static_cast<double>(p.traffic.busiest_link_bytes) / 1e3, 1e3 * p.formula_s,
        1e3 * p.routed_s);
    out << line;
  }
}

void print_summary(std::ostream& out, const std::vector<FrameReport>& frames,
                   RedistributionSource source) {
  if (frames.empty()) return;
  double emulated = 0.0, wall = 0.0, bytes = 0.0, formula = 0.0, routed = 0.0, redist = 0.0;
  for (const FrameReport& f : frames) {
    emulated += f.emulated_s;
    wall += f.frame_wall_s;
    bytes += static_cast<double>(f.bytes_sent);
    formula += f.redistribution.formula_s;
    routed += f.redistribution.routed_s;
    redist += f.wall_s[kRedistribute].max;
  }
  double imbalance = 0.0, worst_imbalance = 0.0;
  for (const FrameReport& f : frames) {
    imbalance += f.render_imbalance();
    worst_imbalance = std::max(worst_imbalance, f.render_imbalance());
  }
  // A process's peak only grows, so the last frame's figures are the run's.
  const Spread& rss = frames.back().peak_rss_bytes;
  const double n = static_cast<double>(frames.size());
  out << "summary over " << frames.size() << " frame(s): emulated " << fmt("%.2f", n / emulated)
      << " fps (" << source_name(source) << " network), wall " << fmt("%.2f", n / wall)
      << " fps; redistribution " << fmt("%.3f", bytes / n / 1e6) << " MB/frame, "
      << (source == RedistributionSource::Simulated ? "simulated " : "measured ")
      << fmt("%.3f", 1e3 * redist / n) << " ms, Delta eq. " << fmt("%.3f", 1e3 * formula / n)
      << " ms, Delta routed " << fmt("%.3f", 1e3 * routed / n) << " ms\n";
  if (frames.front().node_model != "host") {
    double render = 0.0, composite = 0.0, render_cpu = 0.0, composite_cpu = 0.0;
    for (const FrameReport& f : frames) {
      render += f.charged_s[kRender].max;
      composite += f.charged_s[kComposite].max;
      render_cpu += f.cpu_s[kRender].max;
      composite_cpu += f.cpu_s[kComposite].max;
    }
    out << "  compute priced by node model " << frames.front().node_model << ": render "
        << fmt("%.2f", 1e3 * render / n) << " ms, composite " << fmt("%.2f", 1e3 * composite / n)
        << " ms (slowest rank, mean per frame); this host's thread CPU "
        << fmt("%.2f", 1e3 * render_cpu / n) << " ms, " << fmt("%.2f", 1e3 * composite_cpu / n)
        << " ms\n";
  }
  out << "  render imbalance (max/mean render "
      << (frames.front().node_model == "host" ? "cpu" : "charge") << ") "
      << fmt("%.2f", imbalance / n) << " mean, " << fmt("%.2f", worst_imbalance)
      << " worst frame; peak RSS per rank min/mean/max " << fmt("%.1f", rss.min / kMiB) << "/"
      << fmt("%.1f", rss.mean / kMiB) << "/" << fmt("%.1f", rss.max / kMiB) << " MiB\n";
}

namespace {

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
  j["algorithm"] = o.algorithm == Algorithm::Image ? "image" : "object";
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

std::string report_csv(const std::vector<FrameReport>& frames) {
  std::ostringstream s;
  s << "frame,ranks";
  for (int p = 0; p < kPhaseCount; ++p) {
    const char* name = phase_name(static_cast<Phase>(p));
    for (const char* clock : {"cpu", "wall"}) {
      for (const char* stat : {"min", "mean", "max"})
        s << "," << name << "_" << clock << "_" << stat << "_s";
    }
  }
  s << ",frame_wall_s,bytes_sent,messages_sent,pixels_sent,fragments_sent,bytes_kept_local,"
       "local_image_px,rays,rays_cast,samples,gather_bytes,busiest_link_bytes,bisection_bytes,"
       "delta_formula_s,delta_routed_s,delta_gather_routed_s,network_time_source,emulated_s,"
       "emulated_fps,wall_fps,peak_rss_min_bytes,peak_rss_mean_bytes,peak_rss_max_bytes,"
       "render_imbalance,node_model,render_charged_min_s,render_charged_mean_s,"
       "render_charged_max_s,composite_charged_min_s,composite_charged_mean_s,"
       "composite_charged_max_s,shadings,interpolated_px,packed_px,unpacked_px,over_px,"
       "gather_packed_px,round_bytes,round_messages,round_busiest_link_bytes,round_formula_s,"
       "round_routed_s,bricks_needed,bricks_fetched,cache_held_bytes,eq5_bytes,eq6_s,eq7_s\n";
  s.precision(9);
  for (const FrameReport& f : frames) {
    s << f.frame << "," << f.ranks;
    for (int p = 0; p < kPhaseCount; ++p) {
      for (const Spread* sp : {&f.cpu_s[p], &f.wall_s[p]}) {
        s << "," << sp->min << "," << sp->mean << "," << sp->max;
      }
    }
    s << "," << f.frame_wall_s << "," << f.bytes_sent << "," << f.messages_sent << ","
      << f.pixels_sent << "," << f.fragments_sent << "," << f.bytes_kept_local << ","
      << f.local_image_px << "," << f.rays << "," << f.rays_cast << "," << f.samples << ","
      << f.gather_bytes << "," << f.redistribution.traffic.busiest_link_bytes << ","
      << f.redistribution.traffic.bisection_bytes << "," << f.redistribution.formula_s << ","
      << f.redistribution.routed_s << "," << f.gather.routed_s << "," << source_name(f.source)
      << "," << f.emulated_s << "," << f.emulated_fps() << "," << f.wall_fps() << ","
      << f.peak_rss_bytes.min << "," << f.peak_rss_bytes.mean << "," << f.peak_rss_bytes.max << ","
      << f.render_imbalance() << "," << f.node_model;
    for (const Spread* sp : {&f.charged_s[kRender], &f.charged_s[kComposite]}) {
      s << "," << sp->min << "," << sp->mean << "," << sp->max;
    }
    s << "," << f.shadings << "," << f.interpolated_px << "," << f.packed_px << "," << f.unpacked_px
      << "," << f.over_px << "," << f.gather_packed_px;
    // Per composite round (empty for direct), ';' between rounds.
    const auto rounds = [&](const auto& value) {
      s << ",";
      for (std::size_t k = 0; k < f.rounds.size(); ++k) s << (k ? ";" : "") << value(f.rounds[k]);
    };
    rounds([](const RedistributionPrediction& p) { return p.traffic.total_bytes; });
    rounds([](const RedistributionPrediction& p) { return p.traffic.message_count; });
    rounds([](const RedistributionPrediction& p) { return p.traffic.busiest_link_bytes; });
    rounds([](const RedistributionPrediction& p) { return p.formula_s; });
    rounds([](const RedistributionPrediction& p) { return p.routed_s; });
    // Image partition's bricks and eqs. 5-7 (empty for object partition).
    if (f.image_partition) {
      s << "," << f.bricks_needed << "," << f.bricks_fetched << "," << f.cache_bytes << ","
        << f.eq5_bytes << "," << f.eq6_s << "," << f.eq7_s;
    } else {
      s << ",,,,,,";
    }
    s << "\n";
  }
  return s.str();
}

void write_report(const Options& options, const std::vector<FrameReport>& frames,
                  const MeshShape& mesh) {
  write_text_file(options.report_path, options.report_format == ReportFormat::Json
                                           ? report_json(options, frames, mesh)
                                           : report_csv(frames));
}

}  // namespace deltacast
