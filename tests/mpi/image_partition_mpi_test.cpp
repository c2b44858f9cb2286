// Image partition under mpirun: every frame of an orbit equals the object-partition frame of the
// same scene, and the bricks moved equal a count made here from the need sets, without the cache
// code: with --cache 0 every needed brick but the home one each frame, with a cache of the whole
// volume each brick once, the first frame it is needed. Verdicts are reduced over ranks.
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "deltacast/brick_need.h"
#include "deltacast/camera.h"
#include "deltacast/frame_loop.h"
#include "deltacast/mpi_communicator.h"
#include "deltacast/options.h"
#include "deltacast/regions.h"

namespace {

using namespace deltacast;

Options options_of(std::vector<std::string> args) {
  std::vector<const char*> argv{"deltacast"};
  args.insert(args.end(), {"--image", "64x56", "--region", "8", "--art", "1", "--no-output"});
  for (const std::string& a : args) argv.push_back(a.c_str());
  return parse_options(static_cast<int>(argv.size()), argv.data()).options;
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
int run_scene(Communicator& comm, const std::string& name, const std::vector<std::string>& args,
              bool whole_cache) {
  int failures = 0;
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
    if (received != expected || b.record.bricks_fetched != fetched ||
        b.record.bricks_needed != need.size()) {
      std::fprintf(stderr,
                   "[%s] frame %d rank %d: received %llu bytes in %llu bricks of %llu needed, "
                   "counted %llu bytes in %llu of %zu\n",
                   name.c_str(), f, comm.rank(), static_cast<unsigned long long>(received),
                   static_cast<unsigned long long>(b.record.bricks_fetched),
                   static_cast<unsigned long long>(b.record.bricks_needed),
                   static_cast<unsigned long long>(expected),
                   static_cast<unsigned long long>(fetched), need.size());
      ++failures;
    }
    if (comm.rank() == kRoot) {
      const float diff = max_difference(a.frame, b.frame);
      float alpha = 0.0f;
      for (const Rgba& p : a.frame.pixels()) alpha = std::max(alpha, p.a);
      const bool ok = diff <= 1e-5f && alpha > 0.2f;
      std::printf("[%s] %d ranks, frame %d: max abs difference %.3g, max alpha %.3f: %s\n",
                  name.c_str(), comm.size(), f, static_cast<double>(diff),
                  static_cast<double>(alpha), ok ? "ok" : "FAILED");
      if (!ok) ++failures;
    }
  }
  return failures;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int failures = 0;
  {
    auto comm = make_mpi_communicator();
    struct Case {
      std::string name;
      std::vector<std::string> args;
      bool whole_cache;
    };
    const std::vector<Case> cases{
        {"iso random tiles, no cache", {"--volume", "gaussian:32", "--orbit", "4"}, false},
        {"dvr shaded contiguous tiles, whole cache",
         {"--volume", "gaussian:30x26x22", "--mode", "dvr", "--shade", "on", "--assign",
          "contiguous", "--orbit", "6"},
         true},
        {"iso interleaved tiles, orthographic, eye turning, whole cache",
         {"--volume", "gaussian:32", "--assign", "interleaved", "--ortho", "1.3", "--orbit", "25"},
         true},
        {"dvr eye inside the volume, no cache",
         {"--volume", "gaussian:32", "--mode", "dvr", "--eye", "0.45,0.52,0.57", "--look-at",
          "0.7,0.3,0.2", "--fovy", "80", "--orbit", "10"},
         false},
    };
    for (const Case& c : cases) {
      try {
        failures += run_scene(*comm, c.name, c.args, c.whole_cache);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "[%s] rank %d: %s\n", c.name.c_str(), comm->rank(), e.what());
        ++failures;
      }
    }
    failures =
        static_cast<int>(comm->allreduce(static_cast<std::uint64_t>(failures), ReduceOp::Sum));
    if (comm->rank() == kRoot) {
      std::printf("%s: %d failure(s) over all ranks\n", failures ? "FAILED" : "passed", failures);
    }
  }
  MPI_Finalize();
  return failures == 0 ? 0 : 1;
}
