// Image partition under mpirun: every frame of an orbit equals the object-partition frame of the
// same scene, and the bricks moved equal a count made here from the need sets, without the cache
// code: with --cache 0 every needed brick but the home one each frame, with a cache of the whole
// volume each brick once, the first frame it is needed. One test per case, its verdict
// collected from every rank (mpi_test_main.h).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deltacast/brick_need.h"
#include "deltacast/camera.h"
#include "deltacast/collective.h"
#include "deltacast/frame_loop.h"
#include "deltacast/options.h"
#include "deltacast/regions.h"
#include "mpi_test_main.h"

namespace deltacast {
namespace {

Options options_of(std::vector<std::string> args) {
  std::vector<const char*> argv{"deltacast"};
  args.insert(args.end(), {"--image", "64x56", "--region", "8", "--art", "1", "--no-output"});
  for (const std::string& a : args) argv.push_back(a.c_str());
  Options o = parse_options(static_cast<int>(argv.size()), argv.data()).options;
  open_inputs(o);
  return o;
}

float max_difference(const Image& a, const Image& b) {
  if (!(a.rect() == b.rect())) return 1e30f;
  float m = 0.0f;
  for (std::size_t i = 0; i < a.pixels().size(); ++i) {
    const Rgba& p = a.pixels()[i];
    const Rgba& q = b.pixels()[i];
    m = std::max(
        {m, std::abs(p.r - q.r), std::abs(p.g - q.g), std::abs(p.b - q.b), std::abs(p.a - q.a)});
  }
  return m;
}

// `whole_cache`: the cache holds the whole volume (else --cache 0).
void check_scene(Communicator& comm, const std::string& name, const std::vector<std::string>& args,
                 bool whole_cache) {
  const int frames = 3;
  std::vector<std::string> object_args = args, image_args = args;
  object_args.insert(object_args.end(), {"--frames", std::to_string(frames)});
  image_args.insert(image_args.end(), {"--frames", std::to_string(frames), "--algorithm", "image",
                                       "--cache", whole_cache ? "1000000000" : "0"});
  const Options object_options = options_of(object_args);
  const Options image_options = options_of(image_args);
  validate_for_ranks(image_options, comm.size());
  FramePipeline object(comm, object_options, resolve_run(object_options, comm));
  FramePipeline image(comm, image_options, resolve_run(image_options, comm));

  const RankScene& scene = image.scene();
  const int ghost = ghost_voxels(image.render_settings());
  const std::vector<int> owner =
      assign_regions(image.regions(), comm.size(), image_options.assignment, image_options.seed);
  std::vector<Rect> tiles;
  for (const int region : regions_of(owner, comm.rank())) {
    tiles.push_back(image.regions().rect(region));
  }
  std::set<int> seen;
  for (int f = 0; f < frames; ++f) {
    const Camera camera(frame_camera(image_options, image.start_camera(), f));
    const FrameResult a = object.render(camera);
    const FrameResult b = image.render(camera);

    std::uint64_t expected = 0, fetched = 0;
    const std::vector<int> need = bricks_needed(camera, scene.grid, scene.blocks, tiles);
    for (const int brick : need) {
      if (brick == comm.rank() || (whole_cache && seen.count(brick) != 0)) continue;
      expected += static_cast<std::uint64_t>(scene.blocks.stored(brick, ghost).count()) * 4;
      ++fetched;
    }
    seen.insert(need.begin(), need.end());
    // What this rank received is the column of the traffic matrix that ends here.
    std::uint64_t received = 0;
    {
      std::vector<std::uint64_t> column(b.bytes_to.begin(), b.bytes_to.end());
      comm.allreduce(std::span<std::uint64_t>(column), ReduceOp::Sum);
      received = column.at(static_cast<std::size_t>(comm.rank()));
    }
    EXPECT_EQ(received, expected) << "frame " << f << ": bytes received against counted";
    EXPECT_EQ(b.record.bricks_fetched, fetched) << "frame " << f << ": bricks fetched";
    EXPECT_EQ(b.record.bricks_needed, need.size()) << "frame " << f << ": bricks needed";
    if (comm.rank() == kRoot) {
      const float diff = max_difference(a.frame, b.frame);
      float alpha = 0.0f;
      for (const Rgba& p : a.frame.pixels()) alpha = std::max(alpha, p.a);
      std::printf("[%s] %d ranks, frame %d: max abs difference %.3g, max alpha %.3f\n",
                  name.c_str(), comm.size(), f, static_cast<double>(diff),
                  static_cast<double>(alpha));
      EXPECT_LE(diff, 1e-5f) << "frame " << f << ": image partition against object partition";
      EXPECT_GT(alpha, 0.2f) << "frame " << f << ": the frame is nearly empty";
    }
  }
}

struct Case {
  std::string name;
  std::vector<std::string> args;
  bool whole_cache;
};
const std::vector<Case> kCases{
    {"iso random tiles, no cache", {"--volume", "gaussian:32", "--orbit", "4"}, false},
    {"dvr shaded contiguous tiles, whole cache",
     {"--volume", "gaussian:30x26x22", "--mode", "dvr", "--shade", "on", "--assign", "contiguous",
      "--orbit", "6"},
     true},
    {"iso interleaved tiles, orthographic, eye turning, whole cache",
     {"--volume", "gaussian:32", "--assign", "interleaved", "--ortho", "1.3", "--orbit", "25"},
     true},
    {"dvr eye inside the volume, no cache",
     {"--volume", "gaussian:32", "--mode", "dvr", "--eye", "0.45,0.52,0.57", "--look-at",
      "0.7,0.3,0.2", "--fovy", "80", "--orbit", "10"},
     false},
};

class ImagePartitionMpi : public ::testing::TestWithParam<std::size_t> {};

TEST_P(ImagePartitionMpi, FramesEqualObjectPartitionAndBricksTheirCount) {
  const Case& c = kCases[GetParam()];
  SCOPED_TRACE(c.name);
  check_scene(mpi_test::world(), c.name, c.args, c.whole_cache);
}

INSTANTIATE_TEST_SUITE_P(Cases, ImagePartitionMpi, ::testing::Range<std::size_t>(0, kCases.size()),
                         [](const ::testing::TestParamInfo<std::size_t>& param) {
                           std::string name = kCases[param.param].name;
                           for (char& ch : name) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace deltacast
