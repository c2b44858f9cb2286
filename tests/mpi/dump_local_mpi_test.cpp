// --dump-local under mpirun: every rank's local image file has the rank's bounding rectangle as
// its data window inside the full display window, reads back as what the rank rendered, and the
// local images composited front to back in block visibility order give the frame.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deltacast/camera.h"
#include "deltacast/collective.h"
#include "deltacast/frame_loop.h"
#include "deltacast/image_io.h"
#include "deltacast/options.h"
#include "deltacast/visibility.h"
#include "mpi_test_main.h"

namespace deltacast {
namespace {

namespace fs = std::filesystem;

Options options_of(const std::vector<std::string>& args) {
  std::vector<const char*> argv{"deltacast"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  Options o = parse_options(static_cast<int>(argv.size()), argv.data()).options;
  open_inputs(o);
  return o;
}

std::string attribute(const Attributes& attributes, const std::string& key) {
  for (const auto& [k, v] : attributes) {
    if (k == key) return v;
  }
  return {};
}

struct DumpRun {
  const char* name;
  std::vector<std::string> args;
};

std::vector<std::string> with(std::vector<std::string> extra) {
  std::vector<std::string> a{"--volume", "gaussian:32", "--image", "64x56",
                             "--region", "8",           "--art",   "1"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

const std::vector<DumpRun>& runs() {
  static const std::vector<DumpRun> all{
      {"iso_default_view", with({})},
      {"dvr_two_orbit_frames", with({"--mode", "dvr", "--frames", "2", "--orbit", "40"})},
      {"iso_zoom_to_block_path",
       with({"--camera-path", DELTACAST_SOURCE_DIR "/data/paths/zoom_to_block.path", "--frames",
             "3"})},
  };
  return all;
}

class DumpLocal : public ::testing::TestWithParam<std::size_t> {
 protected:
  // The folder is named for rank 0's process too, so that two runs of the suite on one machine
  // (several checkouts) do not remove each other's images.
  static void SetUpTestSuite() {
    Communicator& comm = mpi_test::world();
    int root_pid = comm.rank() == kRoot ? static_cast<int>(getpid()) : 0;
    comm.broadcast(std::as_writable_bytes(std::span<int>(&root_pid, 1)), kRoot);
    dir_ = (fs::temp_directory_path() / ("deltacast_dump_local_mpi." + std::to_string(comm.size()) +
                                         "." + std::to_string(root_pid)))
               .string();
    if (comm.rank() == kRoot) {
      fs::remove_all(dir_);
      fs::create_directories(dir_);
    }
    comm.barrier();
  }
  static void TearDownTestSuite() {
    mpi_test::world().barrier();
    if (mpi_test::world().rank() == kRoot) fs::remove_all(dir_);
  }
  static std::string dir_;
};

std::string DumpLocal::dir_;

TEST_P(DumpLocal, LocalImagesAreTheRanksRectanglesAndComposeTheFrame) {
  Communicator& comm = mpi_test::world();
  const DumpRun& run = runs()[GetParam()];
  const std::string dir = dir_ + "/" + std::to_string(GetParam());
  const int rank = comm.rank();
  const bool root = rank == kRoot;
  const std::string frame_file = dir + "/frame.exr";
  std::vector<std::string> all = run.args;
  all.insert(all.end(), {"--dump-local", dir + "/local", "--output", frame_file, "--exr-type",
                         "float", "--quiet"});
  const Options options = options_of(all);
  validate_for_ranks(options, comm.size());
  std::ostringstream out;
  (void)run_frames(comm, options, out);
  comm.barrier();

  // The rectangles the pipeline uses, from the same camera and block.
  FramePipeline pipeline(comm, options, resolve_run(options, comm));
  const int frames = options.frames;
  for (int frame = 0; frame < frames; ++frame) {
    const Camera camera(frame_camera(options, pipeline.start_camera(), frame));
    const Rect rect =
        camera.bounding_rect(owned_world_box(pipeline.scene().grid, pipeline.scene().owned));
    const std::string mine = dump_local_path(options.dump_local_dir, frame, rank);
    EXPECT_EQ(rect.empty(), !fs::exists(mine)) << "frame " << frame << ": " << mine;
    if (!rect.empty() && fs::exists(mine)) {
      Attributes attributes;
      const Image local = read_exr(mine, &attributes);
      EXPECT_TRUE(local.rect() == rect)
          << "frame " << frame << ": data window " << local.rect().x0 << "," << local.rect().y0
          << "-" << local.rect().x1 << "," << local.rect().y1 << ", want " << rect.x0 << ","
          << rect.y0 << "-" << rect.x1 << "," << rect.y1;
      EXPECT_EQ(attribute(attributes, "deltacast:rank"), std::to_string(rank));
    }
  }
  comm.barrier();

  if (root) {
    for (int frame = 0; frame < frames; ++frame) {
      const Camera camera(frame_camera(options, pipeline.start_camera(), frame));
      const Image reference = read_exr(frame_path(frame_file, frame, frames));
      const glm::ivec3 eye_block =
          clamp_eye_block(eye_slab(pipeline.scene().blocks, pipeline.scene().grid,
                                   camera.ordering_eye(pipeline.scene().grid.world_box())),
                          pipeline.scene().blocks.counts);
      Image sum(camera.screen());
      for (int block : visibility_order(pipeline.scene().blocks.counts, eye_block)) {
        const std::string file = dump_local_path(options.dump_local_dir, frame, block);
        if (!fs::exists(file)) continue;
        const Image local = read_exr(file);
        for (int y = local.rect().y0; y < local.rect().y1; ++y) {
          for (int x = local.rect().x0; x < local.rect().x1; ++x) {
            sum.at(x, y) = over(sum.at(x, y), local.at(x, y));
          }
        }
      }
      float worst = 0.0f, alpha = 0.0f;
      for (int y = 0; y < camera.height_px(); ++y) {
        for (int x = 0; x < camera.width_px(); ++x) {
          const Rgba p = sum.at(x, y), q = reference.at(x, y);
          worst = std::max({worst, std::abs(p.r - q.r), std::abs(p.g - q.g), std::abs(p.b - q.b),
                            std::abs(p.a - q.a)});
          alpha = std::max(alpha, q.a);
        }
      }
      EXPECT_LE(worst, 1e-5f) << run.name << " frame " << frame
                              << ": the local images over each other differ from the frame";
      EXPECT_GT(alpha, 0.2f) << run.name << " frame " << frame << ": the frame is empty";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Runs, DumpLocal, ::testing::Range<std::size_t>(0, 3),
                         [](const ::testing::TestParamInfo<std::size_t>& param) {
                           return std::string(runs()[param.param].name);
                         });

}  // namespace
}  // namespace deltacast
