#include "deltacast/frame_stats.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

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
  const FrameReport measured = reduce_frame(4, three_ranks(), ring_traffic(), mesh, machine, true);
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

  const FrameReport routed = reduce_frame(4, three_ranks(), ring_traffic(), mesh, machine, false);
  EXPECT_NEAR(routed.emulated_s,
              0.030 + routed.redistribution.routed_s + routed.gather.routed_s + 0.006, 1e-12);
  EXPECT_GT(routed.redistribution.routed_s, 3000.0 / machine.link_bytes_per_s);
  EXPECT_EQ(routed.source, RedistributionSource::Routed);
  EXPECT_NEAR(routed.emulated_fps(), 1.0 / routed.emulated_s, 1e-9);
}

TEST(Report, JsonAndCsvCarryEveryFrame) {
  const MeshShape mesh = near_square_mesh(3, Topology::Mesh);
  std::vector<FrameReport> frames;
  for (int f = 0; f < 2; ++f) {
    frames.push_back(reduce_frame(f, three_ranks(), ring_traffic(), mesh, MachineParams{}, false));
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
}

}  // namespace
}  // namespace deltacast
