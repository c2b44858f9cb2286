#include "deltacast/frame_stats.h"

#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "deltacast/image_partition.h"
#include "deltacast/report.h"

namespace deltacast {
namespace {

constexpr int kRender = static_cast<int>(Phase::Render);
constexpr int kRedistribute = static_cast<int>(Phase::Redistribute);
constexpr int kComposite = static_cast<int>(Phase::Composite);
constexpr int kGather = static_cast<int>(Phase::Gather);

std::vector<RankFrameRecord> three_ranks() {
  std::vector<RankFrameRecord> r(3);
  for (int i = 0; i < 3; ++i) {
    const double s = static_cast<double>(i + 1);
    r[static_cast<std::size_t>(i)].phase[kRender] = {0.010 * s, 0.020 * s};
    r[static_cast<std::size_t>(i)].phase[kRedistribute] = {0.001 * s, 0.003 * s};
    r[static_cast<std::size_t>(i)].phase[kComposite] = {0.002 * s, 0.002 * s};
    r[static_cast<std::size_t>(i)].phase[kGather] = {0.0005 * s, 0.004 * s};
    r[static_cast<std::size_t>(i)].frame_wall_s = 0.05 * s;
    r[static_cast<std::size_t>(i)].bytes_sent = 1000 * static_cast<std::uint64_t>(i + 1);
    r[static_cast<std::size_t>(i)].messages_sent = 2;
    r[static_cast<std::size_t>(i)].gather_bytes = i == 0 ? 0 : 500;
    // As --node host charges them: the thread CPU times.
    for (int p = 0; p < kPhaseCount; ++p) {
      r[static_cast<std::size_t>(i)].charged_s[p] =
          charged_compute_s(NodeModel{}, static_cast<Phase>(p), r[static_cast<std::size_t>(i)]);
    }
  }
  return r;
}

// Rank 0 sends 1000 bytes to rank 1, rank 1 2000 to rank 2, rank 2 3000 to rank 0.
std::vector<std::uint64_t> ring_traffic() {
  return {0, 1000, 0, 0, 0, 2000, 3000, 0, 0};
}

TEST(FrameStats, SpreadsTotalsAndEmulatedTime) {
  const MeshShape mesh = near_square_mesh(3, Topology::Mesh);
  const MachineParams machine;
  const FrameReport measured =
      reduce_frame(4, three_ranks(), ring_traffic(), mesh, machine, RedistributionSource::Measured);
  EXPECT_EQ(measured.frame, 4);
  EXPECT_EQ(measured.ranks, 3);
  EXPECT_DOUBLE_EQ(measured.cpu_s[kRender].min, 0.010);
  EXPECT_DOUBLE_EQ(measured.cpu_s[kRender].max, 0.030);
  EXPECT_NEAR(measured.cpu_s[kRender].mean, 0.020, 1e-12);
  EXPECT_DOUBLE_EQ(measured.wall_s[kGather].max, 0.012);
  EXPECT_DOUBLE_EQ(measured.frame_wall_s, 0.15);
  EXPECT_EQ(measured.bytes_sent, 6000u);
  EXPECT_EQ(measured.messages_sent, 6u);
  EXPECT_EQ(measured.gather_bytes, 1000u);
  EXPECT_EQ(measured.redistribution.traffic.total_bytes, 6000u);
  EXPECT_EQ(measured.gather.traffic.total_bytes, 1000u);
  // max render CPU + measured redistribution and gather walls + max composite CPU.
  EXPECT_NEAR(measured.emulated_s, 0.030 + 0.009 + 0.012 + 0.006, 1e-12);
  EXPECT_EQ(measured.source, RedistributionSource::Measured);

  const FrameReport routed =
      reduce_frame(4, three_ranks(), ring_traffic(), mesh, machine, RedistributionSource::Routed);
  EXPECT_NEAR(routed.emulated_s,
              0.030 + routed.redistribution.routed_s + routed.gather.routed_s + 0.006, 1e-12);
  EXPECT_GT(routed.redistribution.routed_s, 3000.0 / machine.link_bytes_per_s);
  EXPECT_EQ(routed.source, RedistributionSource::Routed);
  EXPECT_NEAR(routed.emulated_fps(), 1.0 / routed.emulated_s, 1e-9);

  // Under SMPI every phase's wall time is simulated, compute included.
  const FrameReport simulated = reduce_frame(4, three_ranks(), ring_traffic(), mesh, machine,
                                             RedistributionSource::Simulated);
  EXPECT_NEAR(simulated.emulated_s, 0.060 + 0.009 + 0.006 + 0.012, 1e-12);
  EXPECT_EQ(std::string(source_name(simulated.source)), "simulated");
  EXPECT_EQ(simulated.redistribution.routed_s, routed.redistribution.routed_s);
}

// A composite in rounds: each round is routed alone and the frame's times are their sums, while
// its traffic (bytes, busiest link) is the routed total's.
TEST(FrameStats, RoundsAreRoutedOneByOneAndTheirTimesAdd) {
  const MeshShape mesh = near_square_mesh(3, Topology::Mesh);
  const MachineParams machine;
  const std::vector<std::uint64_t> first{0, 1000, 0, 0, 0, 0, 0, 0, 0};
  const std::vector<std::uint64_t> second{0, 0, 0, 0, 0, 2000, 3000, 0, 0};
  const FrameReport f = reduce_frame(0, three_ranks(), ring_traffic(), mesh, machine,
                                     RedistributionSource::Routed, {first, second});
  ASSERT_EQ(f.rounds.size(), 2u);
  const RedistributionPrediction a = predict_redistribution(mesh, first, 3, machine);
  const RedistributionPrediction b = predict_redistribution(mesh, second, 3, machine);
  EXPECT_EQ(f.rounds[0].traffic.total_bytes, 1000u);
  EXPECT_EQ(f.rounds[1].traffic.message_count, 2u);
  EXPECT_DOUBLE_EQ(f.rounds[1].routed_s, b.routed_s);
  EXPECT_DOUBLE_EQ(f.redistribution.routed_s, a.routed_s + b.routed_s);
  EXPECT_DOUBLE_EQ(f.redistribution.formula_s, a.formula_s + b.formula_s);
  EXPECT_EQ(f.redistribution.traffic.total_bytes, 6000u);
  EXPECT_NEAR(f.emulated_s, 0.030 + a.routed_s + b.routed_s + f.gather.routed_s + 0.006, 1e-12);
  // Apart, the rounds take longer than the one exchange of their sum would.
  const FrameReport together =
      reduce_frame(0, three_ranks(), ring_traffic(), mesh, machine, RedistributionSource::Routed);
  EXPECT_TRUE(together.rounds.empty());
  EXPECT_GT(f.redistribution.routed_s, together.redistribution.routed_s);
}

TEST(FrameStats, HostChargesAreTheThreadCpuTimes) {
  for (const RankFrameRecord& r : three_ranks()) {
    for (int p = 0; p < kPhaseCount; ++p) EXPECT_EQ(r.charged_s[p], r.phase[p].cpu_s);
  }
}

TEST(FrameStats, ACostModelChargesTheCountsAndTheEmulatedTimeUsesThem) {
  NodeModel model;
  model.name = "test";
  model.measured = false;
  model.costs.ray_s = 1e-3;
  model.costs.sample_s = 1e-5;
  model.costs.shading_s = 1e-4;
  model.costs.interpolated_s = 1e-6;
  model.costs.over_s = 2e-6;
  model.costs.pack_s = 4e-6;
  model.costs.unpack_s = 8e-6;
  std::vector<RankFrameRecord> records = three_ranks();
  for (std::size_t i = 0; i < records.size(); ++i) {
    RankFrameRecord& r = records[i];
    const auto k = static_cast<std::uint64_t>(i + 1);
    r.rays_cast = 100 * k;
    r.rays = 90 * k;  // not priced: the set-up is paid per ray cast
    r.samples = 1000 * k;
    r.shadings = 10 * k;
    r.interpolated_px = 50 * k;
    r.packed_px = 200;
    r.unpacked_px = 300 * (4 - k);
    r.over_px = 400;
    r.gather_packed_px = 256;
    for (int p = 0; p < kPhaseCount; ++p) {
      r.charged_s[p] = charged_compute_s(model, static_cast<Phase>(p), r);
    }
    const double kd = static_cast<double>(k);
    EXPECT_NEAR(r.charged_s[kRender],
                100 * kd * 1e-3 + 1000 * kd * 1e-5 + 10 * kd * 1e-4 + 50 * kd * 1e-6 + 200 * 4e-6,
                1e-15);
    EXPECT_NEAR(r.charged_s[kComposite], 300 * (4 - kd) * 8e-6 + 400 * 2e-6 + 256 * 4e-6, 1e-15);
    EXPECT_EQ(r.charged_s[kRedistribute], 0.0);
    EXPECT_EQ(r.charged_s[kGather], 0.0);
  }
  const MeshShape mesh = near_square_mesh(3, Topology::Mesh);
  const FrameReport f =
      reduce_frame(0, records, ring_traffic(), mesh, MachineParams{}, RedistributionSource::Routed);
  // Rank 2 renders most, rank 0 unpacks most; the host CPU times are kept beside.
  EXPECT_DOUBLE_EQ(f.charged_s[kRender].max, records[2].charged_s[kRender]);
  EXPECT_DOUBLE_EQ(f.charged_s[kComposite].max, records[0].charged_s[kComposite]);
  EXPECT_DOUBLE_EQ(f.cpu_s[kRender].max, 0.030);
  EXPECT_NEAR(f.emulated_s,
              records[2].charged_s[kRender] + f.redistribution.routed_s + f.gather.routed_s +
                  records[0].charged_s[kComposite],
              1e-12);
  EXPECT_EQ(f.samples, 6000u);
  EXPECT_EQ(f.over_px, 1200u);
  ASSERT_EQ(f.render_counts_by_rank.size(), 3u);
  EXPECT_EQ(f.render_counts_by_rank[1].samples, 2000u);
  EXPECT_EQ(f.composite_counts_by_rank[2].unpacked_px, 300u);
}

// Image partition: the bricks summed over ranks, eqs. 5-7 in the JSON and the CSV's last columns.
TEST(Report, ImagePartitionBricksAndEqFive) {
  const MeshShape mesh = near_square_mesh(3, Topology::Mesh);
  std::vector<RankFrameRecord> records = three_ranks();
  for (std::size_t i = 0; i < records.size(); ++i) {
    records[i].bricks_needed = 3;
    records[i].bricks_fetched = i;
    records[i].cache_bytes = 100 * i;
  }
  std::vector<FrameReport> frames{reduce_frame(0, records, ring_traffic(), mesh, MachineParams{},
                                               RedistributionSource::Routed)};
  EXPECT_EQ(frames[0].bricks_needed, 9u);
  EXPECT_EQ(frames[0].bricks_fetched, 3u);
  EXPECT_EQ(frames[0].cache_bytes, 300u);
  EXPECT_FALSE(frames[0].image_partition);
  image_partition_model(frames[0], 3000.0, 500, 3, MachineParams{});
  Options options;
  options.algorithm = Algorithm::Image;
  const auto j = nlohmann::json::parse(report_json(options, frames, mesh));
  EXPECT_EQ(j["algorithm"], "image");
  EXPECT_EQ(j["frames"][0]["image_partition"]["bricks_fetched"], 3);
  EXPECT_DOUBLE_EQ(j["frames"][0]["image_partition"]["replication"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j["frames"][0]["image_partition"]["eq5_bytes"].get<double>(), 1500.0);
  const std::string csv = report_csv(frames);
  const std::string header = csv.substr(0, csv.find('\n'));
  const std::string row = csv.substr(csv.find('\n') + 1);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(row.begin(), row.end(), ','));
  EXPECT_NE(header.find(",eq5_bytes,"), std::string::npos);
  EXPECT_NE(row.find(",9,3,300,1500,"), std::string::npos) << row;
}

TEST(Report, JsonAndCsvCarryEveryFrame) {
  const MeshShape mesh = near_square_mesh(3, Topology::Mesh);
  std::vector<FrameReport> frames;
  for (int f = 0; f < 2; ++f) {
    frames.push_back(reduce_frame(f, three_ranks(), ring_traffic(), mesh, MachineParams{},
                                  RedistributionSource::Routed));
  }
  Options options;
  const auto j = nlohmann::json::parse(report_json(options, frames, mesh));
  ASSERT_EQ(j["frames"].size(), 2u);
  EXPECT_EQ(j["frames"][1]["frame"], 1);
  EXPECT_EQ(j["frames"][0]["bytes_sent"], 6000);
  EXPECT_DOUBLE_EQ(j["frames"][0]["phases"]["render"]["cpu_s"]["max"].get<double>(), 0.030);
  EXPECT_EQ(j["frames"][0]["network_time_source"], "routed");
  EXPECT_EQ(j["mesh"], to_string(mesh));

  const std::string csv = report_csv(frames);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);  // header + 2 frames
  const std::string header = csv.substr(0, csv.find('\n'));
  const std::size_t row_start = csv.find('\n') + 1;
  const std::string row = csv.substr(row_start, csv.find('\n', row_start) - row_start);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(row.begin(), row.end(), ','));
  EXPECT_NE(header.find("emulated_fps"), std::string::npos);
  EXPECT_EQ(j["node_model"], "host");
  EXPECT_FALSE(j.contains("node_costs"));
  EXPECT_DOUBLE_EQ(j["frames"][0]["phases"]["render"]["charged_s"]["max"].get<double>(), 0.030);
  EXPECT_NE(header.find("render_charged_max_s"), std::string::npos);
  EXPECT_NE(row.find(",host,"), std::string::npos);
  EXPECT_EQ(j["frames"][0]["counts_by_rank"]["samples"].size(), 3u);

  options.node = preset_node_model("i860").value();
  const auto ji = nlohmann::json::parse(report_json(options, frames, mesh));
  EXPECT_EQ(ji["node_model"], "i860");
  EXPECT_DOUBLE_EQ(ji["node_costs"]["sample_s"].get<double>(), i860_costs().sample_s);
}

}  // namespace
}  // namespace deltacast
