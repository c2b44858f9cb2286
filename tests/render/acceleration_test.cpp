// The accelerations of the block ray caster: octree skipping and threads are exact (bit-identical
// images), adaptive image-space sampling is close and never loses a thin feature.
#include <gtest/gtest.h>

#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <thread>

#include "deltacast/block_decomposition.h"
#include "deltacast/gaussian_field.h"
#include "deltacast/min_max_octree.h"
#include "deltacast/ray_caster.h"
#include "deltacast/sample_range.h"

#include "block_caster.h"
#include "contribution_mask.h"

namespace deltacast {
namespace {

bool bit_identical(const Image& a, const Image& b) {
  return a.rect() == b.rect() && a.pixels().size() == b.pixels().size() &&
         std::memcmp(a.pixels().data(), b.pixels().data(), a.pixels().size() * sizeof(Rgba)) == 0;
}

struct View {
  std::string name;
  CameraSpec spec;
};

std::vector<View> views(const GridInfo& grid, int w, int h) {
  const Box3f box = grid.world_box();
  const glm::vec3 centre = 0.5f * (box.lo + box.hi);
  const float radius = 0.5f * glm::length(box.hi - box.lo);
  std::vector<View> out;
  CameraSpec s;
  s.width_px = w;
  s.height_px = h;
  s.look_at = centre;
  s.eye = centre + 1.02f * radius / std::sin(glm::radians(15.0f)) *
                       glm::normalize(glm::vec3(0.55f, 0.45f, 1.0f));
  out.push_back({"default", s});
  s.eye = centre + glm::vec3(-1.1f, -0.9f, -1.3f);
  out.push_back({"below", s});
  s.eye = centre + glm::vec3(0.05f, -0.03f, 0.02f) * box.hi;  // inside the volume
  s.look_at = centre + glm::vec3(0.4f, -0.2f, 0.3f);
  s.fovy_deg = 70.0f;
  out.push_back({"inside", s});
  CameraSpec o;
  o.width_px = w;
  o.height_px = h;
  o.orthographic = true;
  o.ortho_height = 1.2f * (box.hi.y - box.lo.y);
  o.look_at = centre;
  o.eye = centre + glm::vec3(0.0f, 0.0f, 3.0f);  // axis-aligned rays: two direction components 0
  out.push_back({"ortho-z", o});
  o.eye = centre + glm::vec3(2.0f, -1.0f, 0.7f);
  o.up = {0.0f, 0.0f, 1.0f};
  out.push_back({"ortho-oblique", o});
  return out;
}

float max_value(const VoxelBlock& v) {
  return *std::max_element(v.values().begin(), v.values().end());
}

TransferFunction banded_tf() {
  // Opaque only in a narrow band, transparent elsewhere: most bricks skip, edges are sharp.
  return TransferFunction({{0.0f, {0.2f, 0.4f, 1.0f, 0.0f}},
                           {0.30f, {0.2f, 0.4f, 1.0f, 0.0f}},
                           {0.34f, {1.0f, 0.6f, 0.2f, 0.8f}},
                           {0.38f, {0.2f, 0.4f, 1.0f, 0.0f}},
                           {2.0f, {0.2f, 0.4f, 1.0f, 0.0f}}},
                          "banded");
}

struct Case {
  std::string name;
  RenderSettings settings;
};

std::vector<Case> cases(float data_max) {
  std::vector<Case> out;
  for (float art : {1.0f, 0.98f}) {
    for (float step : {0.5f, 1.7f}) {
      const std::string suffix = " art " + std::to_string(art) + " step " + std::to_string(step);
      RenderSettings s;
      s.art_threshold = art;
      s.step_vox = step;
      s.mode = RenderMode::Iso;
      for (float iso : {0.5f, 0.05f, 0.0f, data_max * 0.999f, data_max - 1e-6f, data_max}) {
        s.iso.value = iso;
        s.iso.opacity = 0.6f;  // rays go on through several surfaces
        out.push_back({"iso " + std::to_string(iso) + suffix, s});
      }
      s.mode = RenderMode::Dvr;
      s.tf = default_transfer_function();
      out.push_back({"dvr default" + suffix, s});
      s.tf = banded_tf();
      out.push_back({"dvr banded" + suffix, s});
      s.shade = true;
      out.push_back({"dvr banded shaded" + suffix, s});
      s.tf = default_transfer_function();
      out.push_back({"dvr default shaded" + suffix, s});
      s.shade = false;
    }
  }
  return out;
}

TEST(Octree, OnAndOffGiveBitIdenticalImages) {
  const GridInfo grid = unit_cube_grid({45, 38, 33});
  const GaussianField field = default_gaussian_field();
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock whole(grid, all, sample_field(field, grid, all));
  const MinMaxOctree octree(whole);
  const float data_max = max_value(whole);
  std::uint64_t samples_on = 0, samples_off = 0;
  for (const View& view : views(grid, 40, 32)) {
    const Camera camera(view.spec);
    for (Case c : cases(data_max)) {
      c.settings.octree = false;
      RenderStats off_stats, on_stats;
      const Image off = render_block(camera, whole, octree, all, c.settings, &off_stats);
      c.settings.octree = true;
      const Image on = render_block(camera, whole, octree, all, c.settings, &on_stats);
      EXPECT_TRUE(bit_identical(on, off)) << view.name << ", " << c.name;
      EXPECT_LE(on_stats.samples, off_stats.samples) << view.name << ", " << c.name;
      samples_on += on_stats.samples;
      samples_off += off_stats.samples;
    }
  }
  // Skipping must really happen on this mostly empty field.
  EXPECT_LT(samples_on, samples_off / 2);
}

TEST(Octree, OnAndOffGiveBitIdenticalBlocks) {
  // Blocks with ghosts: the octree covers the stored box, the caster takes the owned samples.
  const GridInfo grid = unit_cube_grid({37, 29, 23});
  const GaussianField field = default_gaussian_field();
  const BlockGrid blocks = make_block_grid(grid.dims, {3, 2, 2});
  for (const View& view : views(grid, 36, 30)) {
    const Camera camera(view.spec);
    for (Case c : cases(1.0f)) {
      for (int b = 0; b < blocks.block_count(); ++b) {
        const Box3i owned = blocks.owned(b);
        const Box3i stored = blocks.stored(b, ghost_voxels(c.settings));
        const VoxelBlock part(grid, stored, sample_field(field, grid, stored));
        const MinMaxOctree octree(part);
        c.settings.octree = false;
        const Image off = render_block(camera, part, octree, owned, c.settings);
        c.settings.octree = true;
        const Image on = render_block(camera, part, octree, owned, c.settings);
        ASSERT_TRUE(bit_identical(on, off)) << view.name << ", " << c.name << ", block " << b;
      }
    }
  }
}

TEST(Threads, OneAndThreeThreadsGiveBitIdenticalImages) {
  const GridInfo grid = unit_cube_grid({40, 36, 32});
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock whole(grid, all, sample_field(default_gaussian_field(), grid, all));
  const MinMaxOctree octree(whole);
  for (const View& view : views(grid, 57, 43)) {
    const Camera camera(view.spec);
    for (int m = 0; m < 3; ++m) {
      const RenderMode mode = m == 0 ? RenderMode::Iso : RenderMode::Dvr;
      for (bool adaptive : {false, true}) {
        RenderSettings s;
        s.mode = mode;
        s.shade = m == 2;
        s.adaptive = adaptive;
        RenderStats one_stats, three_stats;
        s.threads = 1;
        const Image one = render_block(camera, whole, octree, all, s, &one_stats);
        s.threads = 3;
        const Image three = render_block(camera, whole, octree, all, s, &three_stats);
        EXPECT_TRUE(bit_identical(one, three)) << view.name << " adaptive " << adaptive;
        // The node model's counts (node_model.h) do not depend on the thread count either.
        EXPECT_EQ(one_stats.samples, three_stats.samples);
        EXPECT_EQ(one_stats.rays_cast, three_stats.rays_cast);
        EXPECT_EQ(one_stats.rays, three_stats.rays);
        EXPECT_EQ(one_stats.shadings, three_stats.shadings);
        EXPECT_EQ(one_stats.interpolated_px, three_stats.interpolated_px);
        EXPECT_EQ(one_stats.pixels, three_stats.pixels);
        // Opaque surfaces end their rays: at most one shading per ray; unshaded dvr shades
        // nothing, shaded dvr the samples that add colour (not those of empty space).
        if (mode == RenderMode::Iso) {
          EXPECT_GT(one_stats.shadings, 0u) << view.name;
          EXPECT_LE(one_stats.shadings, one_stats.rays) << view.name;
        } else if (s.shade) {
          EXPECT_GT(one_stats.shadings, one_stats.rays) << view.name;
          EXPECT_LT(one_stats.shadings, one_stats.samples) << view.name;
        } else {
          EXPECT_EQ(one_stats.shadings, 0u) << view.name;
        }
        if (adaptive) {
          EXPECT_GT(one_stats.interpolated_px, 0u) << view.name;
          EXPECT_LT(one_stats.interpolated_px, one_stats.pixels) << view.name;
        } else {
          EXPECT_EQ(one_stats.interpolated_px, 0u) << view.name;
        }
      }
    }
  }
}

TEST(BlockRenderer, ReusedAcrossFramesEqualsARendererPerFrame) {
  const GridInfo grid = unit_cube_grid({40, 36, 32});
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock whole(grid, all, sample_field(default_gaussian_field(), grid, all));
  const MinMaxOctree octree(whole);
  for (RenderMode mode : {RenderMode::Iso, RenderMode::Dvr}) {
    for (int threads : {1, 3}) {
      RenderSettings s;
      s.mode = mode;
      s.threads = threads;
      // Its threads serve every frame (views and then clipped tiles).
      const BlockRenderer renderer(whole, octree, all, s);
      RenderSettings one = s;
      one.threads = 1;
      for (const View& view : views(grid, 41, 37)) {
        const Camera camera(view.spec);
        RenderStats reused_stats, fresh_stats;
        const Image reused = renderer.render(camera, &reused_stats);
        const Image fresh = render_block(camera, whole, octree, all, one, &fresh_stats);
        EXPECT_TRUE(bit_identical(reused, fresh)) << view.name << ", " << threads << " threads";
        EXPECT_EQ(reused_stats.samples, fresh_stats.samples) << view.name;
        EXPECT_EQ(reused_stats.rays_cast, fresh_stats.rays_cast) << view.name;
        // Only threads beside the calling one have CPU time counted here.
        EXPECT_EQ(fresh_stats.worker_cpu_s, 0.0) << view.name;
        if (threads == 1) {
          EXPECT_EQ(reused_stats.worker_cpu_s, 0.0) << view.name;
        } else {
          EXPECT_GT(reused_stats.worker_cpu_s, 0.0) << view.name;
        }
        const Rect tile = intersect(reused.rect(), Rect{0, 0, 20, 17});
        const Image clipped = renderer.render(camera, tile);
        ASSERT_EQ(clipped.rect(), tile);
        for (int y = tile.y0; y < tile.y1; ++y) {
          for (int x = tile.x0; x < tile.x1; ++x) {
            ASSERT_EQ(std::memcmp(&clipped.at(x, y), &fresh.at(x, y), sizeof(Rgba)), 0)
                << view.name << " " << x << "," << y;
          }
        }
      }
    }
  }
}

// The threads of this process (Linux lists them in /proc/self/task).
std::set<long> process_threads() {
  std::set<long> ids;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task")) {
    ids.insert(std::stol(e.path().filename().string()));
  }
  return ids;
}

// Whether thread `id` of this process has SIGINT and SIGTERM blocked (its status's SigBlk).
bool blocks_terminating_signals(long id) {
  std::ifstream status("/proc/self/task/" + std::to_string(id) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("SigBlk:", 0) != 0) continue;
    const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
    const auto bit = [](int sig) { return 1ull << (sig - 1); };
    return (mask & bit(SIGINT)) != 0 && (mask & bit(SIGTERM)) != 0;
  }
  return false;
}

// A renderer's threads start with the terminating signals blocked even when the thread making it
// takes them (only the program's main thread is to handle them), live as long as the renderer,
// and are gone when it is.
TEST(BlockRenderer, ThreadsBlockTerminatingSignalsAndEndWithTheRenderer) {
  const GridInfo grid = unit_cube_grid({24, 20, 18});
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock whole(grid, all, sample_field(default_gaussian_field(), grid, all));
  const MinMaxOctree octree(whole);
  sigset_t terminating, previous;
  sigemptyset(&terminating);
  sigaddset(&terminating, SIGINT);
  sigaddset(&terminating, SIGTERM);
  ASSERT_EQ(pthread_sigmask(SIG_UNBLOCK, &terminating, &previous), 0);
  const std::set<long> before = process_threads();
  std::set<long> started;
  {
    RenderSettings s;
    s.mode = RenderMode::Dvr;
    s.threads = 4;
    const BlockRenderer renderer(whole, octree, all, s);
    const Camera camera(views(grid, 30, 30).front().spec);
    for (int frame = 0; frame < 3; ++frame) (void)renderer.render(camera);
    for (long id : process_threads()) {
      if (before.count(id) == 0) started.insert(id);
    }
    EXPECT_EQ(started.size(), 3u);
    for (long id : started) EXPECT_TRUE(blocks_terminating_signals(id)) << "thread " << id;
  }
  ASSERT_EQ(pthread_sigmask(SIG_SETMASK, &previous, nullptr), 0);
  // A joined thread's entry leaves the list a moment after it has ended.
  const auto left = [&] {
    const std::set<long> now = process_threads();
    return std::count_if(started.begin(), started.end(), [&](long id) { return now.count(id); });
  };
  for (int i = 0; i < 1000 && left() > 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(left(), 0);
}

// What lets the caster start and end a ray at its pixel's depths: every sample of the ray whose
// computed position lies in a brick that may contribute has its t within them (before the two
// samples of margin the caster adds), and its pixel is marked.
TEST(ContributionMask, DepthsHoldEverySampleThatMayContribute) {
  const GridInfo grid = unit_cube_grid({45, 38, 33});
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock whole(grid, all, sample_field(default_gaussian_field(), grid, all));
  const MinMaxOctree octree(whole);
  const detail::CellSampler sampler(whole);
  const glm::vec3 lo(-0.5f), hi = glm::vec3(grid.dims) - 0.5f;
  std::int64_t checked = 0;
  for (RenderMode mode : {RenderMode::Iso, RenderMode::Dvr}) {
    RenderSettings s;
    s.mode = mode;
    const detail::BlockCaster caster(whole, &octree, all, s);
    const float dt = step_world(grid, s);
    for (const View& view : views(grid, 48, 40)) {
      const Camera camera(view.spec);
      const Rect rect = camera.bounding_rect(owned_world_box(grid, all));
      const detail::ContributionMask mask(camera, caster, rect);
      for (int y = rect.y0; y < rect.y1; ++y) {
        for (int x = rect.x0; x < rect.x1; ++x) {
          SampleRay ray;
          if (!make_sample_ray(camera.ray(x, y), grid, dt, &ray)) continue;
          for (std::int64_t k = 0; k <= ray.k_max; ++k) {
            const glm::vec3 u = ray.position(k);
            if (glm::any(glm::lessThan(u, lo)) || glm::any(glm::greaterThanEqual(u, hi))) continue;
            const detail::CellSampler::Cell c = sampler.locate(u.x, u.y, u.z);
            const glm::ivec3 brick = glm::ivec3(c.x, c.y, c.z) >> MinMaxOctree::kBrickShift;
            if (caster.skippable()[octree.node_offset(0, brick)] != 0) continue;
            ++checked;
            ASSERT_TRUE(mask.marked(x, y)) << view.name << " pixel " << x << "," << y;
            const float t = ray.t0 + static_cast<float>(k) * ray.dt;
            const glm::vec2 d = mask.depths(x, y);
            ASSERT_TRUE(t >= d.x && t <= d.y)
                << view.name << " pixel " << x << "," << y << " sample " << k << " t " << t
                << " outside [" << d.x << ", " << d.y << "]";
          }
        }
      }
    }
  }
  EXPECT_GT(checked, 10000);
}

// Built by several threads (subtrees taken in turn, rows interleaved), the mask marks the same
// pixels with the same depths as one thread does: each pixel's depths are a min and a max. Every
// marked pixel lies within its row's columns.
TEST(ContributionMask, EveryThreadCountGivesTheSameMask) {
  const GridInfo grid = unit_cube_grid({45, 38, 33});
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock whole(grid, all, sample_field(default_gaussian_field(), grid, all));
  const MinMaxOctree octree(whole);
  std::int64_t marked = 0;
  // Each pool serves every mode and view in turn, as a renderer's serves its frames.
  detail::WorkerPool two(2), three(3), seven(7);
  for (RenderMode mode : {RenderMode::Iso, RenderMode::Dvr}) {
    RenderSettings s;
    s.mode = mode;
    const detail::BlockCaster caster(whole, &octree, all, s);
    for (const View& view : views(grid, 48, 40)) {
      const Camera camera(view.spec);
      const Rect rect = camera.bounding_rect(owned_world_box(grid, all));
      const detail::ContributionMask one(camera, caster, rect);
      for (detail::WorkerPool* pool : {&two, &three, &seven}) {
        const int threads = pool->threads();
        RenderStats stats;
        const detail::ContributionMask many(camera, caster, rect, pool, &stats);
        EXPECT_EQ(many.count(), one.count()) << view.name << ", " << threads << " threads";
        for (int y = rect.y0; y < rect.y1; ++y) {
          for (int x = rect.x0; x < rect.x1; ++x) {
            ASSERT_EQ(many.marked(x, y), one.marked(x, y)) << view.name << " " << x << "," << y;
            if (!one.marked(x, y)) continue;
            // The renderer casts only within the row's columns.
            ASSERT_TRUE(x >= one.columns(y).x && x < one.columns(y).y) << view.name << " " << x;
            ASSERT_TRUE(x >= many.columns(y).x && x < many.columns(y).y) << view.name << " " << x;
            ASSERT_EQ(many.depths(x, y), one.depths(x, y)) << view.name << " " << x << "," << y;
          }
        }
      }
      marked += one.count();
    }
  }
  EXPECT_GT(marked, 1000);
}

// The mask slab-tests only the pixels of a node's ray_rect: every other pixel of the node's
// rectangle has a ray that misses the grown box in that test, for nodes of every level, seen
// from far, from inside the volume and close up (a voxel tens of pixels wide). The caster's
// node boxes are the octree's.
TEST(ContributionMask, RaysOutsideTheRayRectMissTheGrownBox) {
  const GridInfo grid = unit_cube_grid({45, 38, 33});
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock whole(grid, all, sample_field(default_gaussian_field(), grid, all));
  const MinMaxOctree octree(whole);
  const detail::BlockCaster caster(whole, &octree, all, RenderSettings{});
  const glm::vec3 grow = 0.01f * glm::abs(grid.spacing);
  std::vector<View> all_views = views(grid, 48, 40);
  View close = all_views[0];
  close.name = "close";
  close.spec.eye = glm::vec3(0.43f, 0.52f, 1.25f);
  close.spec.look_at = glm::vec3(0.45f, 0.5f, 0.5f);
  close.spec.fovy_deg = 3.0f;
  all_views.push_back(close);
  std::int64_t outside = 0, hits = 0;
  for (const View& view : all_views) {
    if (view.spec.orthographic) continue;
    const Camera camera(view.spec);
    const glm::vec3 eye = view.spec.eye;
    for (int level = 0; level < octree.levels(); ++level) {
      const glm::ivec3 n = octree.node_counts(level);
      for (int z = 0; z < n.z; ++z) {
        for (int y = 0; y < n.y; ++y) {
          for (int x = 0; x < n.x; ++x) {
            const Box3f box = octree.node_world_box(grid, level, {x, y, z});
            const Box3f cast_box = caster.node_box(level, {x, y, z});
            ASSERT_TRUE(cast_box.lo == box.lo && cast_box.hi == box.hi) << level;
            const Box3f grown{box.lo - grow, box.hi + grow};
            Camera::CornerExtent corners;
            const Rect rect = camera.bounding_rect(box, &corners);
            ASSERT_EQ(camera.bounding_rect(box), rect);
            const Rect rays = detail::ContributionMask::ray_rect(camera, corners, grow, rect);
            EXPECT_EQ(intersect(rays, rect), rays);
            for (int py = rect.y0; py < rect.y1; ++py) {
              for (int px = rect.x0; px < rect.x1; ++px) {
                // The mark's slab test, from the pixel's heading.
                const glm::vec3 h = camera.heading(px, py);
                const glm::vec3 lo = grown.lo - eye, hi = grown.hi - eye;
                float s0 = -std::numeric_limits<float>::infinity(), s1 = -s0;
                for (int a = 0; a < 3; ++a) {
                  const float inv = h[a] != 0.0f ? 1.0f / h[a] : std::copysign(1e30f, h[a]);
                  s0 = std::max(s0, std::min(lo[a] * inv, hi[a] * inv));
                  s1 = std::min(s1, std::max(lo[a] * inv, hi[a] * inv));
                }
                const bool hit = s0 <= s1 && s1 >= 0.0f;
                if (rays.contains(px, py)) {
                  hits += hit ? 1 : 0;
                  continue;
                }
                ++outside;
                ASSERT_FALSE(hit) << view.name << " level " << level << " node " << x << "," << y
                                  << "," << z << " pixel " << px << "," << py;
              }
            }
          }
        }
      }
    }
  }
  EXPECT_GT(outside, 10000);
  EXPECT_GT(hits, 10000);
}

// The sixteen-lane (AVX-512, unshaded), eight-lane (AVX2) and four-lane (SSE2) dvr loops take the
// same samples and give the same bits, for the whole volume and for blocks with ghosts.
TEST(WideLanes, EightAndFourLanesGiveBitIdenticalRays) {
  if (!detail::BlockCaster::wide_available()) GTEST_SKIP() << "no AVX2 on this processor";
  const GridInfo grid = unit_cube_grid({37, 29, 23});
  const GaussianField field = default_gaussian_field();
  const BlockGrid blocks = make_block_grid(grid.dims, {2, 2, 1});
  std::uint64_t rays = 0, widest_rays = 0;
  for (const View& view : views(grid, 44, 36)) {
    const Camera camera(view.spec);
    for (Case c : cases(1.0f)) {
      if (c.settings.mode != RenderMode::Dvr) continue;
      for (int b = -1; b < blocks.block_count(); ++b) {
        const Box3i owned = b < 0 ? Box3i{glm::ivec3(0), grid.dims} : blocks.owned(b);
        const Box3i stored = b < 0 ? owned : blocks.stored(b, ghost_voxels(c.settings));
        const VoxelBlock part(grid, stored, sample_field(field, grid, stored));
        const MinMaxOctree octree(part);
        detail::BlockCaster caster(part, &octree, owned, c.settings);
        ASSERT_TRUE(caster.wide_lanes());
        for (int y = 0; y < camera.height_px(); ++y) {
          for (int x = 0; x < camera.width_px(); ++x) {
            RenderStats wide_stats, narrow_stats, widest_stats;
            caster.use_wide_lanes(true);
            caster.use_widest_lanes(false);
            const Rgba wide = caster.cast(camera.ray(x, y), wide_stats);
            caster.use_wide_lanes(false);
            const Rgba narrow = caster.cast(camera.ray(x, y), narrow_stats);
            ASSERT_EQ(std::memcmp(&wide, &narrow, sizeof(Rgba)), 0)
                << view.name << ", " << c.name << ", block " << b << ", pixel " << x << "," << y;
            ASSERT_EQ(wide_stats.samples, narrow_stats.samples);
            ASSERT_EQ(wide_stats.shadings, narrow_stats.shadings);
            rays += wide_stats.rays;
            if (!detail::BlockCaster::widest_available()) continue;
            caster.use_wide_lanes(true);
            caster.use_widest_lanes(true);
            const Rgba widest = caster.cast(camera.ray(x, y), widest_stats);
            ASSERT_EQ(std::memcmp(&widest, &narrow, sizeof(Rgba)), 0)
                << "16 lanes, " << view.name << ", " << c.name << ", block " << b << ", pixel " << x
                << "," << y;
            ASSERT_EQ(widest_stats.samples, narrow_stats.samples);
            widest_rays += widest_stats.rays;
          }
        }
      }
    }
  }
  EXPECT_GT(rays, 10000u);
  if (detail::BlockCaster::widest_available()) {
    EXPECT_GT(widest_rays, 10000u);
  }
}

// Two rays cast together (cast_pair: the sixteen- or eight-lane kernel's walks side by side,
// where they apply) give each ray's colour and samples as cast alone: neighbours, rays far apart,
// rays that miss, with and without depths, every dvr case, for the whole volume and for blocks with
// ghosts.
TEST(WideLanes, RaysCastInPairsGiveTheirOwnBits) {
  const GridInfo grid = unit_cube_grid({37, 29, 23});
  const GaussianField field = default_gaussian_field();
  const BlockGrid blocks = make_block_grid(grid.dims, {2, 2, 1});
  std::uint64_t rays = 0;
  for (const View& view : views(grid, 30, 26)) {
    const Camera camera(view.spec);
    const int w = camera.width_px(), h = camera.height_px();
    for (Case c : cases(1.0f)) {
      if (c.settings.mode != RenderMode::Dvr) continue;
      for (int b = -1; b < blocks.block_count(); ++b) {
        const Box3i owned = b < 0 ? Box3i{glm::ivec3(0), grid.dims} : blocks.owned(b);
        const Box3i stored = b < 0 ? owned : blocks.stored(b, ghost_voxels(c.settings));
        const VoxelBlock part(grid, stored, sample_field(field, grid, stored));
        const MinMaxOctree octree(part);
        detail::BlockCaster caster(part, &octree, owned, c.settings);
        // Sixteen lanes where the processor has them, then eight.
        for (const bool widest : {true, false}) {
          caster.use_widest_lanes(widest);
          for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
              const int px = (x + 1) % w, py = x % 3 == 0 ? h - 1 - y : y;  // a neighbour or not
              const glm::vec2 depths = x % 4 == 1
                                           ? glm::vec2(1.0f, 2.5f)
                                           : glm::vec2(-std::numeric_limits<float>::infinity(),
                                                       std::numeric_limits<float>::infinity());
              RenderStats alone, paired;
              const Rgba a = caster.cast(camera.ray(x, y), alone, depths);
              const Rgba p = caster.cast(camera.ray(px, py), alone);
              Rgba pa, pp;
              caster.cast_pair(camera.ray(x, y), depths, camera.ray(px, py),
                               glm::vec2(-std::numeric_limits<float>::infinity(),
                                         std::numeric_limits<float>::infinity()),
                               paired, &pa, &pp);
              ASSERT_EQ(std::memcmp(&a, &pa, sizeof(Rgba)), 0)
                  << view.name << ", " << c.name << ", block " << b << ", pixel " << x << "," << y;
              ASSERT_EQ(std::memcmp(&p, &pp, sizeof(Rgba)), 0)
                  << view.name << ", " << c.name << ", block " << b << ", pixel " << px << ","
                  << py;
              ASSERT_EQ(alone.samples, paired.samples);
              ASSERT_EQ(alone.shadings, paired.shadings);
              ASSERT_EQ(alone.rays, paired.rays);
              rays += paired.rays;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(rays, 10000u);
}

TEST(RenderSettings, RefusesBadThreadCountAndLattice) {
  const GridInfo grid = unit_cube_grid({8, 8, 8});
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock whole(grid, all, std::vector<float>(512, 0.0f));
  const Camera camera(CameraSpec{});
  RenderSettings s;
  s.threads = 0;
  EXPECT_THROW(render_block(camera, whole, all, s), UserError);
  s.threads = 1;
  s.adaptive = true;
  s.adaptive_lattice_px = 6;
  EXPECT_THROW(render_block(camera, whole, all, s), UserError);
}

}  // namespace
}  // namespace deltacast

namespace deltacast {
namespace {

double psnr_db(const Image& a, const Image& b) {
  double se = 0.0;
  for (std::size_t i = 0; i < a.pixels().size(); ++i) {
    const Rgba p = a.pixels()[i], q = b.pixels()[i];
    for (float d : {p.r - q.r, p.g - q.g, p.b - q.b, p.a - q.a}) se += double{d} * double{d};
  }
  const double mse = se / (4.0 * static_cast<double>(a.pixels().size()));
  return mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : 1e9;
}

CameraSpec default_view(const GridInfo& grid, int px) {
  return views(grid, px, px)[0].spec;
}

TEST(Adaptive, SmoothViewKeepsPsnrWithFewerRays) {
  const GridInfo grid = unit_cube_grid({96, 96, 96});
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock whole(grid, all, sample_field(default_gaussian_field(), grid, all));
  const MinMaxOctree octree(whole);
  const Camera camera(default_view(grid, 256));
  RenderSettings s;
  s.mode = RenderMode::Dvr;
  RenderStats full_stats, adaptive_stats;
  const Image full = render_block(camera, whole, octree, all, s, &full_stats);
  s.adaptive = true;
  const Image adaptive = render_block(camera, whole, octree, all, s, &adaptive_stats);
  // Full sampling skips only the pixels the octree shows to be empty.
  EXPECT_LE(full_stats.rays_cast, full_stats.pixels);
  EXPECT_GT(full_stats.rays_cast, full_stats.pixels / 4);
  EXPECT_EQ(adaptive_stats.pixels, full_stats.pixels);
  const double psnr = psnr_db(full, adaptive);
  // Against casting every pixel; the octree's screen mask alone already saves much of this here.
  const double ray_fraction =
      static_cast<double>(adaptive_stats.rays_cast) / static_cast<double>(full_stats.pixels);
  EXPECT_GE(psnr, 40.0);
  EXPECT_LT(ray_fraction, 0.6);
  std::printf(
      "dvr 96^3 256^2: PSNR %.1f dB with %.1f%% of the pixels cast (full sampling with the "
      "octree mask: %.1f%%)\n",
      psnr, 100.0 * ray_fraction,
      100.0 * static_cast<double>(full_stats.rays_cast) / static_cast<double>(full_stats.pixels));
}

// A thin line and a small blob in empty space, far narrower on screen than the coarse lattice:
// every pixel full sampling shows must stay non-empty.
TEST(Adaptive, ThinFeaturesAreNeverMissed) {
  const GridInfo grid = unit_cube_grid({80, 72, 64});
  GaussianField field;
  field.lines.push_back({{0.1f, 0.2f, 0.5f}, {0.9f, 0.75f, 0.45f}, 1.0f, 0.008f});
  field.points.push_back({{0.3f, 0.7f, 0.6f}, 1.0f, 0.01f});
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock whole(grid, all, sample_field(field, grid, all));
  const MinMaxOctree octree(whole);
  for (const View& view : views(grid, 160, 128)) {
    const Camera camera(view.spec);
    for (RenderMode mode : {RenderMode::Iso, RenderMode::Dvr}) {
      RenderSettings s;
      s.mode = mode;
      s.iso.value = 0.5f;
      const Image full = render_block(camera, whole, octree, all, s);
      s.adaptive = true;
      s.adaptive_lattice_px = 16;
      s.adaptive_tolerance = 0.1f;
      RenderStats stats;
      const Image adaptive = render_block(camera, whole, octree, all, s, &stats);
      int shown = 0, lost = 0;
      for (std::size_t i = 0; i < full.pixels().size(); ++i) {
        if (full.pixels()[i].a > 0.0f) {
          ++shown;
          if (!(adaptive.pixels()[i].a > 0.0f)) ++lost;
        }
      }
      EXPECT_EQ(lost, 0) << view.name << (mode == RenderMode::Iso ? " iso" : " dvr");
      if (view.name == "default") {
        EXPECT_GT(shown, 20);  // the scene does show the features
        EXPECT_LT(stats.rays_cast, stats.pixels / 2);
      }
    }
  }
}

}  // namespace
}  // namespace deltacast
