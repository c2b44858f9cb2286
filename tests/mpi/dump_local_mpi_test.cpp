// --dump-local under mpirun: every rank's local image file has the rank's bounding rectangle as
// its data window inside the full display window, reads back as what the rank rendered, and the
// local images composited front to back in block visibility order give the frame. Verdicts are
// reduced over ranks.
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "deltacast/camera.h"
#include "deltacast/frame_loop.h"
#include "deltacast/image_io.h"
#include "deltacast/mpi_communicator.h"
#include "deltacast/options.h"
#include "deltacast/visibility.h"

namespace {

using namespace deltacast;
namespace fs = std::filesystem;

Options options_of(const std::vector<std::string>& args) {
  std::vector<const char*> argv{"deltacast"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  return parse_options(static_cast<int>(argv.size()), argv.data()).options;
}

std::string attribute(const Attributes& attributes, const std::string& key) {
  for (const auto& [k, v] : attributes) {
    if (k == key) return v;
  }
  return {};
}

// Checks one run; returns this rank's failures.
int check_run(Communicator& comm, const std::string& name, const std::vector<std::string>& args,
              const std::string& dir) {
  int failures = 0;
  const int rank = comm.rank();
  const bool root = rank == kRoot;
  const std::string frame_file = dir + "/frame.exr";
  std::vector<std::string> all = args;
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
    if (rect.empty() != !fs::exists(mine)) {
      std::fprintf(stderr, "[%s] rank %d frame %d: rect empty %d but file exists %d\n",
                   name.c_str(), rank, frame, rect.empty() ? 1 : 0, fs::exists(mine) ? 1 : 0);
      ++failures;
    }
    if (!rect.empty() && fs::exists(mine)) {
      Attributes attributes;
      const Image local = read_exr(mine, &attributes);
      if (!(local.rect() == rect) ||
          attribute(attributes, "deltacast:rank") != std::to_string(rank)) {
        std::fprintf(stderr, "[%s] rank %d frame %d: data window %d,%d-%d,%d, want %d,%d-%d,%d\n",
                     name.c_str(), rank, frame, local.rect().x0, local.rect().y0, local.rect().x1,
                     local.rect().y1, rect.x0, rect.y0, rect.x1, rect.y1);
        ++failures;
      }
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
      const bool ok = worst <= 1e-5f && alpha > 0.2f;
      std::printf(
          "[%s] %d ranks, frame %d: local images over the frame differ by %.3g, max "
          "alpha %.3f: %s\n",
          name.c_str(), comm.size(), frame, static_cast<double>(worst), static_cast<double>(alpha),
          ok ? "ok" : "FAILED");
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
    // The folder is named for rank 0's process too, so that two runs of the suite on one machine
    // (several checkouts) do not remove each other's images.
    int root_pid = comm->rank() == kRoot ? static_cast<int>(getpid()) : 0;
    MPI_Bcast(&root_pid, 1, MPI_INT, kRoot, MPI_COMM_WORLD);
    const std::string dir =
        (fs::temp_directory_path() / ("deltacast_dump_local_mpi." + std::to_string(comm->size()) +
                                      "." + std::to_string(root_pid)))
            .string();
    if (comm->rank() == kRoot) {
      fs::remove_all(dir);
      fs::create_directories(dir);
    }
    comm->barrier();
    const std::vector<std::string> base{"--volume", "gaussian:32", "--image", "64x56",
                                        "--region", "8",           "--art",   "1"};
    const auto with = [&](std::vector<std::string> extra) {
      std::vector<std::string> a = base;
      a.insert(a.end(), extra.begin(), extra.end());
      return a;
    };
    struct Run {
      std::string name;
      std::vector<std::string> args;
    };
    const std::vector<Run> runs{
        {"iso, default view", with({})},
        {"dvr, two orbit frames", with({"--mode", "dvr", "--frames", "2", "--orbit", "40"})},
        {"iso, zoom_to_block path",
         with({"--camera-path", DELTACAST_SOURCE_DIR "/data/paths/zoom_to_block.path", "--frames",
               "3"})},
    };
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const std::string run_dir = dir + "/" + std::to_string(i);
      try {
        failures += check_run(*comm, runs[i].name, runs[i].args, run_dir);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "[%s] rank %d: %s\n", runs[i].name.c_str(), comm->rank(), e.what());
        ++failures;
      }
    }
    failures =
        static_cast<int>(comm->allreduce(static_cast<std::uint64_t>(failures), ReduceOp::Sum));
    comm->barrier();
    if (comm->rank() == kRoot) {
      fs::remove_all(dir);
      std::printf("%s: %d failure(s) over all ranks\n", failures ? "FAILED" : "passed", failures);
    }
  }
  MPI_Finalize();
  return failures == 0 ? 0 : 1;
}
