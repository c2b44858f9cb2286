#include "deltacast/sample_range.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "deltacast/block_decomposition.h"

namespace deltacast {
namespace {

bool inside(const glm::vec3& u, const glm::vec3& lo, const glm::vec3& hi) {
  return u.x >= lo.x && u.y >= lo.y && u.z >= lo.z && u.x < hi.x && u.y < hi.y && u.z < hi.z;
}

// Brute force: scan every sample number the ray can have.
SampleRun scan(const SampleRay& ray, const glm::vec3& lo, const glm::vec3& hi, bool* contiguous) {
  SampleRun run{0, 0};
  bool found = false, ended = false;
  *contiguous = true;
  for (std::int64_t k = 0; k <= ray.k_max; ++k) {
    const bool in = inside(ray.position(k), lo, hi);
    if (in && ended) *contiguous = false;
    if (in && !found) {
      run.begin = k;
      found = true;
    }
    if (in) run.end = k + 1;
    if (!in && found) ended = true;
  }
  return found ? run : SampleRun{};
}

// Rays that stress the exact search: nearly parallel to block faces, starting on them.
std::vector<Ray> test_rays(const GridInfo& grid, std::mt19937& rng, int count) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f), sym(-1.0f, 1.0f);
  std::vector<Ray> rays;
  const glm::vec3 extent = glm::vec3(grid.dims) * grid.spacing;
  for (int i = 0; i < count; ++i) {
    Ray r;
    const int kind = i % 4;
    r.origin = grid.origin + extent * glm::vec3(unit(rng), unit(rng), unit(rng));
    if (kind == 1) r.origin = grid.origin + extent * glm::vec3(unit(rng) * 3 - 1, 2.0f, unit(rng));
    glm::vec3 d(sym(rng), sym(rng), sym(rng));
    if (kind >= 2) {
      // One component tiny or zero, and the origin on a lattice plane of that axis.
      const int axis = i % 3;
      d[axis] = kind == 2 ? 1e-7f * sym(rng) : 0.0f;
      const int plane = static_cast<int>(unit(rng) * static_cast<float>(grid.dims[axis]));
      r.origin[axis] = grid.origin[axis] + static_cast<float>(plane) * grid.spacing[axis];
    }
    if (glm::length(d) == 0.0f) d = glm::vec3(1.0f, 0.0f, 0.0f);
    r.dir = glm::normalize(d);
    rays.push_back(r);
  }
  return rays;
}

TEST(SampleRange, RunsMatchBruteForceAndTileTheRay) {
  std::mt19937 rng(7);
  const GridInfo grid{{40, 23, 17}, {0.1f, -0.2f, 0.3f}, {0.025f, 0.03f, 0.041f}};
  const glm::vec3 vol_lo(-0.5f), vol_hi = glm::vec3(grid.dims) - 0.5f;
  int rays_in_volume = 0, near_face_rays = 0;
  for (const glm::ivec3& counts : {glm::ivec3(7, 1, 1), glm::ivec3(3, 2, 2), glm::ivec3(5, 4, 3)}) {
    const BlockGrid blocks = make_block_grid(grid.dims, counts);
    for (const Ray& ray : test_rays(grid, rng, 400)) {
      SampleRay sr;
      if (!make_sample_ray(ray, grid, 0.5f * 0.025f, &sr)) continue;
      ++rays_in_volume;
      bool contiguous = true;
      const SampleRun whole = scan(sr, vol_lo, vol_hi, &contiguous);
      ASSERT_TRUE(contiguous);
      std::int64_t owned_total = 0;
      for (int b = 0; b < blocks.block_count(); ++b) {
        glm::vec3 lo, hi;
        owned_index_box(blocks.owned(b), &lo, &hi);
        const SampleRun expected = scan(sr, lo, hi, &contiguous);
        ASSERT_TRUE(contiguous);
        const SampleRun got = owned_samples(sr, lo, hi);
        // Restricted to a range: the intersection, however the range meets the run.
        std::uniform_int_distribution<std::int64_t> pick(-3, sr.k_max + 3);
        for (int trial = 0; trial < 6; ++trial) {
          std::int64_t from = pick(rng), to = pick(rng);
          if (trial == 0 && !expected.empty()) from = expected.begin + 1, to = expected.end - 2;
          const SampleRun part = owned_samples(sr, lo, hi, from, to);
          const std::int64_t first = std::max({expected.begin, from, std::int64_t{0}});
          const std::int64_t last = std::min({expected.end, to + 1, sr.k_max + 1});
          if (last <= first) {
            EXPECT_TRUE(part.empty()) << from << " " << to;
          } else {
            EXPECT_EQ(part.begin, first) << from << " " << to;
            EXPECT_EQ(part.end, last) << from << " " << to;
          }
        }
        ASSERT_EQ(got.empty(), expected.empty());
        if (!got.empty()) {
          EXPECT_EQ(got.begin, expected.begin);
          EXPECT_EQ(got.end, expected.end);
          owned_total += got.end - got.begin;
          if (std::abs(ray.dir.x) < 1e-6f) ++near_face_rays;
        }
      }
      EXPECT_EQ(owned_total, whole.end - whole.begin);
    }
  }
  EXPECT_GT(rays_in_volume, 600);
  EXPECT_GT(near_face_rays, 20);
}

TEST(SampleRange, RayAlongAFaceStaysInOneBlock) {
  // A ray running exactly in the plane between two blocks belongs to the upper one (half-open).
  const GridInfo grid = unit_cube_grid({20, 20, 20});
  const BlockGrid blocks = make_block_grid(grid.dims, {2, 1, 1});
  Ray ray{{0.5f, 0.5f, -1.0f}, {0.0f, 0.0f, 1.0f}};
  SampleRay sr;
  ASSERT_TRUE(make_sample_ray(ray, grid, 0.025f, &sr));
  glm::vec3 lo, hi;
  owned_index_box(blocks.owned(0), &lo, &hi);
  EXPECT_TRUE(owned_samples(sr, lo, hi).empty());
  owned_index_box(blocks.owned(1), &lo, &hi);
  const SampleRun run = owned_samples(sr, lo, hi);
  EXPECT_EQ(run.begin, 0);
  EXPECT_EQ(run.end, 40);  // 1 / 0.025 samples along z
}

// The overload with 1 / spacing given sets up the same ray, and 1 / u_dir with it.
TEST(SampleRange, GivenReciprocalsGiveTheSameRay) {
  GridInfo grid = unit_cube_grid({20, 12, 7});
  grid.spacing = {0.05f, 0.083f, 0.14f};
  const glm::vec3 inv_spacing = 1.0f / grid.spacing;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int set_up = 0;
  for (int i = 0; i < 400; ++i) {
    // Towards a point inside the volume, mostly; from a point in a face's plane, every fourth.
    const glm::vec3 target(0.5f + 0.4f * u(rng), 0.5f + 0.4f * u(rng), 0.5f + 0.4f * u(rng));
    glm::vec3 from = target + 1.5f * glm::vec3(u(rng), u(rng), u(rng));
    if (i % 4 == 1) from[i % 3] = target[i % 3];
    if (glm::length(target - from) < 1e-3f) continue;
    const Ray ray{from, glm::normalize(target - from)};
    SampleRay a, b;
    glm::vec3 inv(0.0f);
    const bool has_a = make_sample_ray(ray, grid, 0.01f, &a);
    ASSERT_EQ(make_sample_ray(ray, grid, inv_spacing, 0.01f, &b, &inv), has_a);
    if (!has_a) continue;
    ++set_up;
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(a.u_origin[c], b.u_origin[c]);
      EXPECT_EQ(a.u_dir[c], b.u_dir[c]);
      EXPECT_EQ(inv[c], 1.0f / b.u_dir[c]);
    }
    EXPECT_EQ(a.t0, b.t0);
    EXPECT_EQ(a.k_max, b.k_max);
  }
  EXPECT_GT(set_up, 50);
}

TEST(SampleRange, MissingRayHasNoSamples) {
  const GridInfo grid = unit_cube_grid({8, 8, 8});
  SampleRay sr;
  EXPECT_FALSE(make_sample_ray({{2.0f, 2.0f, 2.0f}, {1.0f, 0.0f, 0.0f}}, grid, 0.1f, &sr));
  EXPECT_FALSE(make_sample_ray({{0.5f, 0.5f, 2.0f}, {0.0f, 0.0f, 1.0f}}, grid, 0.1f, &sr));
}

}  // namespace
}  // namespace deltacast
