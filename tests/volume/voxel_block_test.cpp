#include "deltacast/voxel_block.h"

#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace deltacast {
namespace {

// f(u) = a + b u.x + c u.y + d u.z in continuous index space: trilinear interpolation of it is
// exact.
struct Linear {
  float a = 0.25f, b = 0.5f, c = -0.75f, d = 1.25f;
  float operator()(const glm::vec3& u) const { return a + b * u.x + c * u.y + d * u.z; }
};

std::vector<float> fill(const Box3i& box, auto&& f) {
  std::vector<float> v;
  v.reserve(static_cast<std::size_t>(box.count()));
  for (int z = box.lo.z; z < box.hi.z; ++z)
    for (int y = box.lo.y; y < box.hi.y; ++y)
      for (int x = box.lo.x; x < box.hi.x; ++x) v.push_back(f(glm::ivec3(x, y, z)));
  return v;
}

GridInfo anisotropic_grid(const glm::ivec3& dims) {
  return {dims, glm::vec3(0.5f, -1.0f, 2.0f), glm::vec3(0.5f, 0.25f, 2.0f)};
}

VoxelBlock linear_block(const GridInfo& grid, const Linear& f) {
  const Box3i whole{glm::ivec3(0), grid.dims};
  return VoxelBlock(grid, whole, fill(whole, [&](const glm::ivec3& i) { return f(glm::vec3(i)); }));
}

TEST(VoxelBlock, TrilinearSamplingOfALinearFieldIsExactInside) {
  const GridInfo grid = anisotropic_grid({6, 5, 4});
  const Linear f;
  const VoxelBlock block = linear_block(grid, f);
  std::mt19937 rng(7);
  const glm::vec3 hi = glm::vec3(grid.dims - 1);
  std::uniform_real_distribution<float> ux(0.0f, hi.x), uy(0.0f, hi.y), uz(0.0f, hi.z);
  for (int n = 0; n < 2000; ++n) {
    const glm::vec3 u(ux(rng), uy(rng), uz(rng));
    EXPECT_NEAR(block.sample_index(u), f(u), 1e-5f);
    const glm::vec3 world = grid.origin + (u + 0.5f) * grid.spacing;
    EXPECT_NEAR(block.sample(world), f(u), 1e-5f);
  }
  // The corners of the voxel-centre range, including the upper faces.
  EXPECT_NEAR(block.sample_index(hi), f(hi), 1e-5f);
  EXPECT_NEAR(block.sample_index(glm::vec3(hi.x, 0.0f, hi.z)), f(glm::vec3(hi.x, 0.0f, hi.z)),
              1e-5f);
}

TEST(VoxelBlock, ClampsToTheEdgeVoxelsOutsideTheCentreRange) {
  const GridInfo grid = anisotropic_grid({6, 5, 4});
  const Linear f;
  const VoxelBlock block = linear_block(grid, f);
  const glm::vec3 hi = glm::vec3(grid.dims - 1);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> any(-3.0f, 9.0f);
  for (int n = 0; n < 2000; ++n) {
    const glm::vec3 u(any(rng), any(rng), any(rng));
    EXPECT_NEAR(block.sample_index(u), f(glm::clamp(u, glm::vec3(0.0f), hi)), 1e-5f);
  }
  // Half a voxel outside the first centre: the world box face.
  EXPECT_NEAR(block.sample(grid.origin), f(glm::vec3(0.0f)), 1e-5f);
  EXPECT_NEAR(block.sample(grid.world_box().hi), f(hi), 1e-5f);
}

TEST(VoxelBlock, SampleAtVoxelCentresReturnsTheVoxel) {
  const GridInfo grid = anisotropic_grid({5, 4, 3});
  const Box3i whole{glm::ivec3(0), grid.dims};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  const VoxelBlock block(grid, whole, fill(whole, [&](const glm::ivec3&) { return value(rng); }));
  for (int z = 0; z < grid.dims.z; ++z)
    for (int y = 0; y < grid.dims.y; ++y)
      for (int x = 0; x < grid.dims.x; ++x) {
        const glm::ivec3 i(x, y, z);
        EXPECT_FLOAT_EQ(block.sample_index(glm::vec3(i)), block.voxel(i));
        EXPECT_FLOAT_EQ(block.sample(grid.voxel_centre(i)), block.voxel(i));
      }
}

TEST(VoxelBlock, GradientOfALinearFieldIsExactInWorldUnits) {
  const GridInfo grid = anisotropic_grid({7, 6, 5});
  const Linear f;
  const VoxelBlock block = linear_block(grid, f);
  // u -> world stretches each axis by its spacing, so d f / d world = (b, c, d) / spacing.
  const glm::vec3 expected = glm::vec3(f.b, f.c, f.d) / grid.spacing;
  std::mt19937 rng(5);
  // Central differences one voxel apart stay off the clamped faces for u in [1, dims-2].
  const glm::vec3 hi = glm::vec3(grid.dims - 2);
  std::uniform_real_distribution<float> ux(1.0f, hi.x), uy(1.0f, hi.y), uz(1.0f, hi.z);
  for (int n = 0; n < 500; ++n) {
    const glm::vec3 g = block.gradient_index(glm::vec3(ux(rng), uy(rng), uz(rng)));
    EXPECT_NEAR(g.x, expected.x, 1e-4f);
    EXPECT_NEAR(g.y, expected.y, 1e-4f);
    EXPECT_NEAR(g.z, expected.z, 1e-4f);
  }
}

TEST(VoxelBlock, SingleVoxelThickAxisSamplesTheOtherTwo) {
  const GridInfo grid{{4, 1, 3}, glm::vec3(0.0f), glm::vec3(1.0f)};
  Linear f;
  f.c = 0.0f;
  const VoxelBlock block = linear_block(grid, f);
  EXPECT_NEAR(block.sample_index({1.5f, 0.0f, 0.25f}), f(glm::vec3(1.5f, 0.0f, 0.25f)), 1e-5f);
  EXPECT_NEAR(block.sample_index({2.5f, 3.0f, 2.0f}), f(glm::vec3(2.5f, 0.0f, 2.0f)), 1e-5f);
}

TEST(VoxelBlock, SubBoxSamplesEqualTheWholeVolumeWithinReach) {
  const GridInfo grid = anisotropic_grid({12, 10, 9});
  const Box3i whole{glm::ivec3(0), grid.dims};
  // A value that no low-order polynomial reproduces, so interpolation mistakes show.
  const auto v = [](const glm::ivec3& i) {
    const std::uint32_t h =
        static_cast<std::uint32_t>(i.x * 73856093 ^ i.y * 19349663 ^ i.z * 83492791);
    return static_cast<float>(h % 1000u) / 1000.0f;
  };
  const VoxelBlock full(grid, whole, fill(whole, v));
  const std::vector<Box3i> boxes = {{{2, 3, 1}, {7, 8, 5}},
                                    {{0, 0, 0}, {4, 4, 4}},
                                    {{8, 5, 6}, {12, 10, 9}},
                                    {{5, 0, 2}, {7, 10, 9}}};
  std::mt19937 rng(13);
  for (const Box3i& box : boxes) {
    const VoxelBlock part(grid, box, fill(box, v));
    // Reachable: every cell corner read lies inside the box, so u < hi - 1 (at u = hi - 1 the cell
    // would start at hi - 1 and read voxel hi). Along an axis where the box touches the volume
    // face, clamping makes positions beyond the face reachable too.
    glm::vec3 lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = box.lo[a] == 0 ? -2.0f : static_cast<float>(box.lo[a]);
      hi[a] = box.hi[a] == grid.dims[a] ? static_cast<float>(grid.dims[a]) + 2.0f
                                        : static_cast<float>(box.hi[a] - 1) - 1e-3f;
    }
    for (int n = 0; n < 1000; ++n) {
      glm::vec3 u;
      for (int a = 0; a < 3; ++a) u[a] = std::uniform_real_distribution<float>(lo[a], hi[a])(rng);
      EXPECT_EQ(part.sample_index(u), full.sample_index(u));
    }
  }
}

TEST(VoxelBlock, GhostForReachAddsTheInterpolationCell) {
  EXPECT_EQ(VoxelBlock::ghost_for_reach(0.0f), 2);
  EXPECT_EQ(VoxelBlock::ghost_for_reach(1.0f), 3);
  EXPECT_EQ(VoxelBlock::ghost_for_reach(1.5f), 4);
}

}  // namespace
}  // namespace deltacast
