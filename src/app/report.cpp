#include "deltacast/report.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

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

}  // namespace

const char* mode_name(const Options& o) {
  if (o.redistribution_only) return "redistribution only (paper Sec. 5)";
  return name_of(kRenderModes, o.render.mode).data();
}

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
