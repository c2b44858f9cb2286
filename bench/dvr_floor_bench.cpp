// The dvr sample loop against its floor (Google Benchmark): ns per sample taken for the caster's
// sixteen-, eight- and four-lane kernels (and sixteen lanes two rays at a time) on a block that
// stays in the core's cache, beside packet kernels (rays across lanes, dvr_floor.h) that do the
// same operations per sample and so give the same colours bit for bit (each benchmark's `differ`
// counter: rays whose RGBA is not the caster's).
//
//   dvr_floor_bench [benchmark flags]
//
// The block is 32^3 voxels (128 KiB) of a 192^3 grid's spacing, filled with a smooth field whose
// values all have some opacity under issue 18's transfer function (so no brick is skipped), and
// 64^2 rays of a perspective view through it, sampled every half voxel as a 192^3 volume would be.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "block_caster.h"
#include "deltacast/camera.h"
#include "deltacast/min_max_octree.h"
#include "deltacast/ray_caster.h"
#include "deltacast/transfer_function.h"
#include "dvr_floor.h"

namespace deltacast::bench {
namespace {

constexpr int kSide = 32, kPixels = 64;

struct Floor {
  GridInfo grid;
  Box3i all;
  VoxelBlock voxels;
  MinMaxOctree octree;
  RenderSettings settings;
  std::unique_ptr<detail::BlockCaster> widest, wide, narrow, shaded_wide, shaded_narrow;
  StepTable table;
  std::vector<Ray> rays;  // those with samples in the block
  FloorRays soa;
  FloorBlock block;
  std::vector<float> caster_rgba;  // the eight-lane caster's colour per ray
  std::vector<float> shaded_rgba;  // the same, shaded, four lanes
};

const Floor& floor_scene() {
  static const std::unique_ptr<Floor> f = [] {
    auto s = std::make_unique<Floor>();
    s->grid = {glm::ivec3(kSide), glm::vec3(0.0f), glm::vec3(1.0f / 192.0f)};
    s->all = {glm::ivec3(0), s->grid.dims};
    std::vector<float> values(static_cast<std::size_t>(kSide) * kSide * kSide);
    for (int z = 0, i = 0; z < kSide; ++z) {
      for (int y = 0; y < kSide; ++y) {
        for (int x = 0; x < kSide; ++x, ++i) {
          values[static_cast<std::size_t>(i)] =
              0.6f + 0.35f * std::sin(0.4f * static_cast<float>(x)) *
                         std::cos(0.3f * static_cast<float>(y)) *
                         std::sin(0.25f * static_cast<float>(z) + 1.0f);
        }
      }
    }
    s->voxels = VoxelBlock(s->grid, s->all, std::move(values));
    s->octree = MinMaxOctree(s->voxels);
    s->settings.mode = RenderMode::Dvr;
    s->settings.tf = parse_transfer_function(
        "unit 0.1\n0.0 0.23 0.30 0.75 0.0\n0.2 0.23 0.30 0.75 0.0\n0.6 0.87 0.87 0.87 0.5\n"
        "1.0 0.71 0.02 0.15 1.0\n",
        "issue 18's transfer function");
    s->settings.opacity_unit = 0.1f;
    s->widest = std::make_unique<detail::BlockCaster>(s->voxels, &s->octree, s->all, s->settings);
    s->wide = std::make_unique<detail::BlockCaster>(s->voxels, &s->octree, s->all, s->settings);
    s->wide->use_widest_lanes(false);
    s->narrow = std::make_unique<detail::BlockCaster>(s->voxels, &s->octree, s->all, s->settings);
    s->narrow->use_wide_lanes(false);
    RenderSettings shaded = s->settings;
    shaded.shade = true;
    s->shaded_wide = std::make_unique<detail::BlockCaster>(s->voxels, &s->octree, s->all, shaded);
    s->shaded_narrow = std::make_unique<detail::BlockCaster>(s->voxels, &s->octree, s->all, shaded);
    s->shaded_narrow->use_wide_lanes(false);
    const float dt = step_world(s->grid, s->settings);
    s->table = StepTable(s->settings.tf, dt, opacity_unit_world(s->grid, s->settings));
    const glm::vec3 centre = 0.5f * (s->grid.world_box().lo + s->grid.world_box().hi);
    CameraSpec spec;
    spec.look_at = centre;
    spec.up = {0.0f, 0.0f, 1.0f};
    spec.eye = centre + 0.3f * glm::normalize(glm::vec3(1.0f, 0.8f, 0.6f));
    spec.width_px = spec.height_px = kPixels;
    const Camera camera(spec);
    glm::vec3 lo, hi;
    owned_index_box(s->all, &lo, &hi);
    for (int py = 0; py < kPixels; ++py) {
      for (int px = 0; px < kPixels; ++px) {
        const Ray ray = camera.ray(px, py);
        detail::RaySetup r;
        if (!detail::setup_ray(ray, s->grid, dt, &r)) continue;
        const SampleRun run = owned_samples(r, lo, hi, 0, r.k_max);
        if (run.empty()) continue;
        s->rays.push_back(ray);
        FloorRays& q = s->soa;
        q.ox.push_back(r.origin4[0]);
        q.oy.push_back(r.origin4[1]);
        q.oz.push_back(r.origin4[2]);
        q.dx.push_back(r.dir4[0]);
        q.dy.push_back(r.dir4[1]);
        q.dz.push_back(r.dir4[2]);
        q.t0.push_back(r.t0);
        q.k_lo.push_back(static_cast<std::int32_t>(run.begin));
        q.k_hi.push_back(static_cast<std::int32_t>(run.end - 1));
      }
    }
    FloorRays& q = s->soa;
    q.count = static_cast<int>(q.ox.size());
    while (q.ox.size() % 16 != 0) {
      for (auto* v : {&q.ox, &q.oy, &q.oz, &q.dx, &q.dy, &q.dz, &q.t0}) v->push_back(v->back());
      q.k_lo.push_back(q.k_lo.back());
      q.k_hi.push_back(q.k_hi.back());
    }
    FloorBlock& b = s->block;
    b.base = s->voxels.values().data();
    b.size_x = b.size_y = kSide;
    b.hi_x = b.hi_y = b.hi_z = static_cast<float>(kSide - 1);
    b.cap_x = b.cap_y = b.cap_z = static_cast<float>(kSide - 2);
    b.entries = s->table.data();
    b.index_lo = s->table.index_lo();
    b.index_scale = s->table.index_scale();
    b.index_last = s->table.index_last();
    b.dt = dt;
    b.art = s->settings.art_threshold;
    RenderStats stats;
    for (const Ray& ray : s->rays) {
      const Rgba c = s->wide->cast(ray, stats);
      s->caster_rgba.insert(s->caster_rgba.end(), {c.r, c.g, c.b, c.a});
      const Rgba lit = s->shaded_narrow->cast(ray, stats);
      s->shaded_rgba.insert(s->shaded_rgba.end(), {lit.r, lit.g, lit.b, lit.a});
    }
    return s;
  }();
  return *f;
}

void report(benchmark::State& state, std::uint64_t samples, double differ) {
  state.counters["ns/sample"] = benchmark::Counter(
      static_cast<double>(samples), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["samples/ray"] = static_cast<double>(samples) /
                                  static_cast<double>(state.iterations()) /
                                  static_cast<double>(floor_scene().rays.size());
  state.counters["differ"] = differ;
}

// The rays whose colour is not the reference's (by default the eight-lane caster's), bit for bit.
double differing(const std::vector<float>& rgba, const std::vector<float>* reference = nullptr) {
  const Floor& s = floor_scene();
  const std::vector<float>& ref = reference ? *reference : s.caster_rgba;
  int n = 0;
  for (std::size_t i = 0; i < s.rays.size(); ++i) {
    n += std::memcmp(&rgba[4 * i], &ref[4 * i], 4 * sizeof(float)) != 0;
  }
  return n;
}

void caster(benchmark::State& state, const detail::BlockCaster& c,
            const std::vector<float>* reference = nullptr) {
  const Floor& s = floor_scene();
  RenderStats stats;
  std::vector<float> rgba(4 * s.rays.size());
  for (auto _ : state) {
    for (std::size_t i = 0; i < s.rays.size(); ++i) {
      const Rgba v = c.cast(s.rays[i], stats);
      std::memcpy(&rgba[4 * i], &v, sizeof v);
    }
    benchmark::DoNotOptimize(rgba.data());
  }
  report(state, stats.samples, differing(rgba, reference));
}

// The caster's kernels, each ray through cast() (its set-up and run included).
void BM_CasterLanes16(benchmark::State& state) {
  if (!detail::BlockCaster::widest_available()) {
    state.SkipWithError("no AVX-512 F here");
    return;
  }
  caster(state, *floor_scene().widest);
}
BENCHMARK(BM_CasterLanes16);

// Rays cast two at a time (BlockCaster::cast_pair), as the renderer casts a row.
void pairs(benchmark::State& state, const detail::BlockCaster& c,
           const std::vector<float>* reference = nullptr) {
  const Floor& s = floor_scene();
  RenderStats stats;
  std::vector<float> rgba(4 * s.rays.size() + 4);
  const glm::vec2 all(-std::numeric_limits<float>::infinity(),
                      std::numeric_limits<float>::infinity());
  for (auto _ : state) {
    for (std::size_t i = 0; i + 1 < s.rays.size(); i += 2) {
      Rgba a, b;
      c.cast_pair(s.rays[i], all, s.rays[i + 1], all, stats, &a, &b);
      std::memcpy(&rgba[4 * i], &a, sizeof a);
      std::memcpy(&rgba[4 * i + 4], &b, sizeof b);
    }
    if (s.rays.size() % 2 != 0) {
      const Rgba v = c.cast(s.rays.back(), stats);
      std::memcpy(&rgba[4 * (s.rays.size() - 1)], &v, sizeof v);
    }
    benchmark::DoNotOptimize(rgba.data());
  }
  report(state, stats.samples, differing(rgba, reference));
}

// The sixteen-lane caster's rays in pairs.
void BM_CasterPairs16(benchmark::State& state) {
  if (!detail::BlockCaster::widest_available()) {
    state.SkipWithError("no AVX-512 F here");
    return;
  }
  pairs(state, *floor_scene().widest);
}
BENCHMARK(BM_CasterPairs16);

void BM_CasterLanes8(benchmark::State& state) {
  if (!detail::BlockCaster::wide_available()) {
    state.SkipWithError("no AVX2 here");
    return;
  }
  caster(state, *floor_scene().wide);
}
BENCHMARK(BM_CasterLanes8);

void BM_CasterLanes4(benchmark::State& state) {
  caster(state, *floor_scene().narrow);
}
BENCHMARK(BM_CasterLanes4);

// Shaded dvr (every sample here has some opacity, so every one is lit), against the four-lane
// shaded caster's colours.
void BM_CasterShadedLanes8(benchmark::State& state) {
  if (!detail::BlockCaster::wide_available()) {
    state.SkipWithError("no AVX2 here");
    return;
  }
  caster(state, *floor_scene().shaded_wide, &floor_scene().shaded_rgba);
}
BENCHMARK(BM_CasterShadedLanes8);

// The same, the rays in pairs (the eight-lane walks side by side).
void BM_CasterShadedPairs8(benchmark::State& state) {
  if (!detail::BlockCaster::wide_available()) {
    state.SkipWithError("no AVX2 here");
    return;
  }
  pairs(state, *floor_scene().shaded_wide, &floor_scene().shaded_rgba);
}
BENCHMARK(BM_CasterShadedPairs8);

void BM_CasterShadedLanes4(benchmark::State& state) {
  caster(state, *floor_scene().shaded_narrow, &floor_scene().shaded_rgba);
}
BENCHMARK(BM_CasterShadedLanes4);

template <std::uint64_t (*Kernel)(const FloorBlock&, const FloorRays&, float*)>
void packets(benchmark::State& state, bool available) {
  if (!available) {
    state.SkipWithError("this processor lacks the kernel's instruction set");
    return;
  }
  const Floor& s = floor_scene();
  std::vector<float> rgba(4 * s.soa.ox.size());
  std::uint64_t samples = 0;
  for (auto _ : state) {
    samples += Kernel(s.block, s.soa, rgba.data());
    benchmark::DoNotOptimize(rgba.data());
  }
  report(state, samples, differing(rgba));
}

// Rays across lanes: eight a packet (AVX2), sixteen (AVX-512).
void BM_Packets8(benchmark::State& state) {
  packets<floor_packets8>(state, __builtin_cpu_supports("avx2"));
}
BENCHMARK(BM_Packets8);

void BM_Packets16(benchmark::State& state) {
  packets<floor_packets16>(state,
                           __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq"));
}
BENCHMARK(BM_Packets16);

}  // namespace
}  // namespace deltacast::bench

BENCHMARK_MAIN();
