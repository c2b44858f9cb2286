#include "deltacast/visibility.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "deltacast/check.h"

namespace deltacast {
namespace {

int block_number(const glm::ivec3& counts, const glm::ivec3& index) {
  return (index.x * counts.y + index.y) * counts.z + index.z;
}

int manhattan(const glm::ivec3& a, const glm::ivec3& b) {
  return std::abs(a.x - b.x) + std::abs(a.y - b.y) + std::abs(a.z - b.z);
}

TEST(Visibility, KnownOrder2x2x2) {
  EXPECT_EQ(visibility_order({2, 2, 2}, {0, 0, 0}), (std::vector<int>{0, 1, 2, 4, 3, 5, 6, 7}));
  EXPECT_EQ(visibility_order({2, 2, 2}, {1, 1, 1}), (std::vector<int>{7, 3, 5, 6, 1, 2, 4, 0}));
  EXPECT_EQ(visibility_order({3, 1, 1}, {1, 0, 0}), (std::vector<int>{1, 0, 2}));
}

TEST(Visibility, ClampEyeBlock) {
  EXPECT_EQ(clamp_eye_block({-1, 3, 1}, {3, 3, 3}), glm::ivec3(0, 2, 1));
  EXPECT_EQ(clamp_eye_block({-1000, 1000, 0}, {2, 5, 1}), glm::ivec3(0, 4, 0));
}

TEST(Visibility, RankIsTheInversePermutation) {
  const auto order = visibility_order({3, 4, 2}, {2, 0, 1});
  const auto rank = visibility_rank(order);
  for (std::size_t i = 0; i < order.size(); ++i) {
    EXPECT_EQ(rank[static_cast<std::size_t>(order[i])], static_cast<int>(i));
  }
  EXPECT_THROW(visibility_rank({0, 0}), InternalError);
}

// The blocks of a bx*by*bz grid of unit cubes ([0, b) per axis) that the ray eye + t*dir, t >= 0,
// passes through, in order: between two consecutive plane crossings the ray stays in one cell.
std::vector<glm::ivec3> walk(const glm::ivec3& counts, const glm::dvec3& eye,
                             const glm::dvec3& dir) {
  std::vector<double> ts{0.0};
  for (int axis = 0; axis < 3; ++axis) {
    if (dir[axis] == 0) continue;
    for (int plane = 0; plane <= counts[axis]; ++plane) {
      const double t = (plane - eye[axis]) / dir[axis];
      if (t > 0) ts.push_back(t);
    }
  }
  std::sort(ts.begin(), ts.end());
  ts.push_back(ts.back() + 1.0);
  std::vector<glm::ivec3> cells;
  for (std::size_t i = 0; i + 1 < ts.size(); ++i) {
    if (ts[i + 1] - ts[i] < 1e-9 * (1.0 + ts[i])) continue;  // a corner: no cell in between
    const glm::dvec3 p = eye + dir * (0.5 * (ts[i] + ts[i + 1]));
    const glm::ivec3 c(glm::floor(p));
    if (glm::any(glm::lessThan(c, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(c, counts))) {
      continue;
    }
    if (cells.empty() || cells.back() != c) cells.push_back(c);
  }
  return cells;
}

struct Sweep {
  long rays_with_block_changes = 0;
  long violations = 0;
};

// For every grid with up to 216 blocks, random eyes (inside, just outside, far away like an
// orthographic camera) and rays aimed through the grid: along each ray the Manhattan distance from
// the clamped eye block, and the position in `order_of` the eye, must strictly increase at each
// block change.
template <class OrderOf>
Sweep sweep(OrderOf order_of, int rays_per_grid) {
  Sweep s;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int bx = 1; bx <= 216; ++bx) {
    for (int by = 1; bx * by <= 216; ++by) {
      for (int bz = 1; bx * by * bz <= 216; ++bz) {
        const glm::ivec3 counts(bx, by, bz);
        const glm::dvec3 size(counts);
        for (int ray = 0; ray < rays_per_grid; ++ray) {
          glm::dvec3 eye;
          const int kind = ray % 4;
          for (int axis = 0; axis < 3; ++axis) {
            const double u = unit(rng);
            if (kind == 0) eye[axis] = u * size[axis];                       // inside
            if (kind == 1) eye[axis] = -2.0 + u * (size[axis] + 4.0);        // around
            if (kind == 2) eye[axis] = (u - 0.5) * 2000.0 + size[axis] / 2;  // far away
            if (kind == 3) eye[axis] = -0.5 + u * (size[axis] + 1.0);        // near faces
          }
          glm::dvec3 target(unit(rng), unit(rng), unit(rng));
          target *= size;
          glm::dvec3 dir = target - eye;
          if (ray % 7 == 6) dir = glm::dvec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
          if (glm::length(dir) == 0) continue;

          const glm::ivec3 slab = glm::clamp(glm::ivec3(glm::floor(eye)), glm::ivec3(-1), counts);
          const glm::ivec3 eye_block = clamp_eye_block(slab, counts);
          const std::vector<int> rank = visibility_rank(order_of(counts, eye_block));
          const auto cells = walk(counts, eye, dir);
          if (cells.size() >= 2) ++s.rays_with_block_changes;
          for (std::size_t i = 1; i < cells.size(); ++i) {
            const int a = block_number(counts, cells[i - 1]);
            const int b = block_number(counts, cells[i]);
            if (manhattan(cells[i], eye_block) <= manhattan(cells[i - 1], eye_block) ||
                rank[static_cast<std::size_t>(b)] <= rank[static_cast<std::size_t>(a)]) {
              ++s.violations;
            }
          }
        }
      }
    }
  }
  return s;
}

TEST(Visibility, BruteForceRaysVisitBlocksInOrder) {
  const Sweep s = sweep(visibility_order, 24);
  EXPECT_EQ(s.violations, 0);
  EXPECT_GT(s.rays_with_block_changes, 20000);  // the sweep really crossed blocks
}

TEST(Visibility, BruteForceCatchesAWrongOrder) {
  // The sweep must be able to fail: the back-to-front order violates it.
  const auto reversed = [](const glm::ivec3& counts, const glm::ivec3& eye_block) {
    auto order = visibility_order(counts, eye_block);
    std::reverse(order.begin(), order.end());
    return order;
  };
  EXPECT_GT(sweep(reversed, 2).violations, 100);
}

TEST(Visibility, EyeSlabUsesTheRayCastersBlockFaces) {
  // 8 voxels along x in two blocks over the unit cube: voxel centres at (i + 0.5) / 8, the face
  // between the blocks at 0.5 and the volume's faces at 0 and 1.
  const GridInfo grid = unit_cube_grid(glm::ivec3(8, 4, 4));
  const BlockGrid blocks = make_block_grid(grid.dims, glm::ivec3(2, 1, 1));
  const auto slab_x = [&](float x) { return eye_slab(blocks, grid, glm::vec3(x, 0.5f, 0.5f)); };
  EXPECT_EQ(slab_x(-0.1f), glm::ivec3(-1, 0, 0));
  EXPECT_EQ(slab_x(0.0f), glm::ivec3(0, 0, 0));
  EXPECT_EQ(slab_x(0.49f), glm::ivec3(0, 0, 0));
  EXPECT_EQ(slab_x(0.5f), glm::ivec3(1, 0, 0));  // on the face: the block behind it
  EXPECT_EQ(slab_x(0.99f), glm::ivec3(1, 0, 0));
  EXPECT_EQ(slab_x(1.0f), glm::ivec3(2, 0, 0));  // past the last slab
  EXPECT_EQ(eye_slab(blocks, grid, glm::vec3(0.25f, 1.5f, -2.0f)), glm::ivec3(0, 1, -1));
}

}  // namespace
}  // namespace deltacast
