// Micro-benchmarks of the renderer's hot loops (Google Benchmark), and with --table a table of
// frame times for the built-in Gaussian field at several sizes, iso, dvr and shaded dvr, each
// acceleration off and on, 1 and 2 threads.
//
//   render_bench [benchmark flags]                          the micro-benchmarks
//   render_bench --table [--sizes 64,128,192,256] [--frames N] [--image PX] [--threads 1,2]
//                        [--mode iso|dvr|dvr-shaded]
//                        [--accel none|art|octree|octree+art|oct+art+adaptive]
//
// Frame time is the wall time of BlockRenderer::render for the whole volume as one block (one
// rank), with the octree built beforehand (its build time is printed once per size) and the
// renderer set up once per row (setup_ms: step table and node flags), as the program does for
// a run: the best of N
// frames, and their mean; cpu_ms is the best frame's process CPU time (all threads), the measure
// to compare on a loaded machine. Samples per second counts samples taken (volume reads of owned
// positions) per second of that best frame; shadings counts the samples lit (dvr-shaded: dvr with
// --shade on) or the crossings shaded (iso). The image column is a digest of the frame's pixels,
// for checking that a change to the caster leaves images bit-identical.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "block_caster.h"
#include "deltacast/gaussian_field.h"
#include "deltacast/image.h"
#include "deltacast/min_max_octree.h"
#include "deltacast/ray_caster.h"
#include "workers.h"

namespace deltacast {
namespace {

struct Scene {
  GridInfo grid;
  Box3i all;
  VoxelBlock voxels;
  MinMaxOctree octree;
  double octree_build_ms = 0.0;
};

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// CPU time of the whole process (all threads), ms: unlike wall time it leaves out the time other
// processes hold the cores, so it still says something on a loaded machine.
double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

const Scene& scene(int n) {
  static std::map<int, std::unique_ptr<Scene>> cache;  // benchmark fixtures only
  auto& slot = cache[n];
  if (!slot) {
    slot = std::make_unique<Scene>();
    slot->grid = unit_cube_grid({n, n, n});
    slot->all = {glm::ivec3(0), slot->grid.dims};
    slot->voxels = VoxelBlock(slot->grid, slot->all,
                              sample_field(default_gaussian_field(), slot->grid, slot->all));
    const auto start = std::chrono::steady_clock::now();
    slot->octree = MinMaxOctree(slot->voxels);
    slot->octree_build_ms = ms_since(start);
  }
  return *slot;
}

// The app's default view: look at the centre from 1.02 bounding-sphere radii / sin(fovy/2).
CameraSpec default_view(const GridInfo& grid, int px) {
  const Box3f box = grid.world_box();
  CameraSpec c;
  c.look_at = 0.5f * (box.lo + box.hi);
  const float radius = 0.5f * glm::length(box.hi - box.lo);
  c.fovy_deg = 30.0f;
  c.eye = c.look_at + 1.02f * radius / std::sin(0.5f * glm::radians(c.fovy_deg)) *
                          glm::normalize(glm::vec3(0.55f, 0.45f, 1.0f));
  c.width_px = px;
  c.height_px = px;
  return c;
}

// --- micro-benchmarks ---------------------------------------------------------------------

std::vector<glm::vec3> random_positions(const GridInfo& grid, std::size_t count) {
  std::mt19937 rng(1);
  std::vector<glm::vec3> u(count);
  for (glm::vec3& p : u) {
    for (int a = 0; a < 3; ++a) {
      p[a] = std::uniform_real_distribution<float>(0.0f, static_cast<float>(grid.dims[a] - 1))(rng);
    }
  }
  return u;
}

void BM_SampleVoxelBlock(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  const std::vector<glm::vec3> u = random_positions(s.grid, 4096);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.voxels.sample_index(u[i++ & 4095]));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_SampleVoxelBlock)->Arg(128);

void BM_SampleCellSampler(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  const detail::CellSampler sampler(s.voxels);
  const std::vector<glm::vec3> u = random_positions(s.grid, 4096);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sampler.sample(u[i++ & 4095]));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_SampleCellSampler)->Arg(128);

// One ray through the centre of the default view, whole volume as one block.
void BM_OneRay(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  RenderSettings settings;
  settings.mode = state.range(1) ? RenderMode::Dvr : RenderMode::Iso;
  settings.octree = state.range(2) != 0;
  settings.art_threshold = 1.0f;  // go all the way through
  const Camera camera(default_view(s.grid, 256));
  const detail::BlockCaster caster(s.voxels, &s.octree, s.all, settings);
  const Ray ray = camera.ray(128, 128);
  RenderStats stats;
  for (auto _ : state) benchmark::DoNotOptimize(caster.cast(ray, stats));
  state.counters["samples/ray"] =
      static_cast<double>(stats.samples) / static_cast<double>(state.iterations());
  state.counters["samples/s"] =
      benchmark::Counter(static_cast<double>(stats.samples), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OneRay)->ArgsProduct({{192}, {0, 1}, {0, 1}})->ArgNames({"n", "dvr", "octree"});

// One block's whole local image (one rank, the whole volume), default view, 256^2.
void BM_Block(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  RenderSettings settings;
  settings.mode = state.range(1) ? RenderMode::Dvr : RenderMode::Iso;
  settings.octree = state.range(2) != 0;
  const Camera camera(default_view(s.grid, 256));
  RenderStats stats;
  for (auto _ : state) {
    benchmark::DoNotOptimize(render_block(camera, s.voxels, s.octree, s.all, settings, &stats));
  }
  state.counters["samples/s"] =
      benchmark::Counter(static_cast<double>(stats.samples), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Block)
    ->ArgsProduct({{128, 192}, {0, 1}, {0, 1}})
    ->ArgNames({"n", "dvr", "octree"})
    ->Unit(benchmark::kMillisecond);

// Compositing: one 256^2 fragment over another with over().
void BM_Over(benchmark::State& state) {
  const int px = static_cast<int>(state.range(0));
  Image front(Rect{0, 0, px, px}), back(Rect{0, 0, px, px});
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (std::size_t i = 0; i < front.pixels().size(); ++i) {
    const float a = unit(rng), b = unit(rng);
    front.pixels()[i] = {0.5f * a, 0.2f * a, 0.1f * a, a};
    back.pixels()[i] = {0.3f * b, 0.6f * b, 0.2f * b, b};
  }
  for (auto _ : state) {
    for (std::size_t i = 0; i < back.pixels().size(); ++i) {
      back.pixels()[i] = over(front.pixels()[i], back.pixels()[i]);
    }
    benchmark::DoNotOptimize(back.pixels().data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * px * px);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * px * px * 2 *
                          static_cast<std::int64_t>(sizeof(Rgba)));
}
BENCHMARK(BM_Over)->Arg(256);

// A parallel step's own cost, its work nothing: two threads of a renderer's pool woken and
// waited for (workers.h), against a thread started and joined for the step.
void BM_PoolStep(benchmark::State& state) {
  detail::WorkerPool pool(2);
  RenderStats stats;
  for (auto _ : state)
    pool.run(
        2, [](RenderStats& s) { benchmark::DoNotOptimize(&s); }, stats);
}
BENCHMARK(BM_PoolStep)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_ThreadPerStep(benchmark::State& state) {
  RenderStats stats;
  for (auto _ : state) {
    std::thread t([&stats] { benchmark::DoNotOptimize(&stats); });
    benchmark::DoNotOptimize(&stats);
    t.join();
  }
}
BENCHMARK(BM_ThreadPerStep)->Unit(benchmark::kMicrosecond)->UseRealTime();

// --- the table ----------------------------------------------------------------------------

struct Accel {
  const char* name;
  bool octree, art, adaptive;
};

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::stoi(item));
  return out;
}

// FNV-1a over the pixel bytes: equal digests across builds mean bit-identical images.
std::uint32_t image_digest(const Image& image) {
  std::uint32_t h = 2166136261u;
  const auto* bytes = reinterpret_cast<const unsigned char*>(image.pixels().data());
  for (std::size_t i = 0; i < image.pixels().size() * sizeof(Rgba); ++i) {
    h = (h ^ bytes[i]) * 16777619u;
  }
  return h;
}

int run_table(int argc, char** argv) {
  std::vector<int> sizes{64, 128, 192, 256}, thread_counts{1, 2};
  std::string only_mode, only_accel;  // empty: all
  int frames = 5, px = 256;
  float step = 0.5f;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--sizes" && has_value) {
      sizes = parse_list(argv[++i]);
    } else if (a == "--threads" && has_value) {
      thread_counts = parse_list(argv[++i]);
    } else if (a == "--frames" && has_value) {
      frames = std::max(1, std::stoi(argv[++i]));
    } else if (a == "--image" && has_value) {
      px = std::stoi(argv[++i]);
    } else if (a == "--step" && has_value) {
      step = std::stof(argv[++i]);
    } else if (a == "--mode" && has_value) {
      only_mode = argv[++i];
    } else if (a == "--accel" && has_value) {
      only_accel = argv[++i];
    } else {
      std::fprintf(
          stderr,
          "render_bench --table: unknown or incomplete option '%s'; accepted: --sizes "
          "A,B,.. --threads A,B,.. --frames N --image PX --step VOXELS --mode iso|dvr|dvr-shaded "
          "--accel "
          "NAME\n",
          a.c_str());
      return 2;
    }
  }
  const Accel accels[] = {{"none", false, false, false},
                          {"art", false, true, false},
                          {"octree", true, false, false},
                          {"octree+art", true, true, false},
                          {"oct+art+adaptive", true, true, true}};
  std::printf(
      "# default view, perspective fovy 30, %dx%d, step %.2f voxel; best and mean of %d frames\n",
      px, px, static_cast<double>(step), frames);
  std::printf("%5s %10s %-17s %3s %9s %9s %9s %12s %10s %9s %8s %10s %8s %8s\n", "size", "mode",
              "accel", "thr", "best_ms", "mean_ms", "cpu_ms", "samples", "Msamp/s", "ns/samp",
              "rays%", "shadings", "image", "setup_ms");
  for (int n : sizes) {
    const Scene& s = scene(n);
    std::printf("# %d^3: octree built in %.1f ms (%d levels)\n", n, s.octree_build_ms,
                s.octree.levels());
    const Camera camera(default_view(s.grid, px));
    for (const char* mode_name : {"iso", "dvr", "dvr-shaded"}) {
      const RenderMode mode =
          std::strcmp(mode_name, "iso") == 0 ? RenderMode::Iso : RenderMode::Dvr;
      if (!only_mode.empty() && only_mode != mode_name) continue;
      for (const Accel& acc : accels) {
        if (!only_accel.empty() && only_accel != acc.name) continue;
        for (int threads : thread_counts) {
          RenderSettings settings;
          settings.mode = mode;
          settings.shade = std::strcmp(mode_name, "dvr-shaded") == 0;
          settings.step_vox = step;
          settings.octree = acc.octree;
          settings.art_threshold = acc.art ? 0.98f : 1.0f;
          settings.adaptive = acc.adaptive;
          settings.threads = threads;
          double best = 1e300, total = 0.0, best_cpu = 1e300;
          RenderStats stats;
          std::uint32_t digest = 0;
          const auto setup_start = std::chrono::steady_clock::now();
          const BlockRenderer renderer(s.voxels, s.octree, s.all, settings);
          const double setup_ms = ms_since(setup_start);
          for (int f = 0; f < frames; ++f) {
            stats = {};
            const double cpu_start = process_cpu_ms();
            const auto start = std::chrono::steady_clock::now();
            const Image image = renderer.render(camera, &stats);
            const double ms = ms_since(start);
            best_cpu = std::min(best_cpu, process_cpu_ms() - cpu_start);
            benchmark::DoNotOptimize(image.pixels().data());
            digest = image_digest(image);
            best = std::min(best, ms);
            total += ms;
          }
          const double samples = static_cast<double>(stats.samples);
          std::printf(
              "%5d %10s %-17s %3d %9.2f %9.2f %9.2f %12.0f %10.1f %9.2f %8.1f %10llu %08x %8.2f\n",
              n, mode_name, acc.name, threads, best, total / frames, best_cpu, samples,
              samples / (best * 1e3), best * 1e6 * threads / std::max(samples, 1.0),
              100.0 * static_cast<double>(stats.rays_cast) /
                  static_cast<double>(std::max<std::uint64_t>(stats.pixels, 1)),
              static_cast<unsigned long long>(stats.shadings), digest, setup_ms);
          std::fflush(stdout);
        }
      }
    }
  }
  return 0;
}

}  // namespace
}  // namespace deltacast

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--table") == 0) return deltacast::run_table(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
