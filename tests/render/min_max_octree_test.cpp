#include "deltacast/min_max_octree.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "block_caster.h"
#include "deltacast/gaussian_field.h"
#include "deltacast/transfer_function.h"

namespace deltacast {
namespace {

VoxelBlock field_block(const GridInfo& grid, const Box3i& box) {
  return VoxelBlock(grid, box, sample_field(default_gaussian_field(), grid, box));
}

TEST(MinMaxOctree, LevelsShrinkToOneNode) {
  const GridInfo grid = unit_cube_grid({37, 29, 9});
  const MinMaxOctree octree(field_block(grid, {glm::ivec3(0), grid.dims}));
  // 36 x 28 x 8 cells -> bricks of 4^3 cells 9 x 7 x 2 -> 5 x 4 x 1 -> 3 x 2 x 1 -> 2 x 1 x 1
  // -> 1 x 1 x 1.
  static_assert(MinMaxOctree::kBrickCells == 4, "the counts below are for 4^3-cell bricks");
  ASSERT_EQ(octree.levels(), 5);
  EXPECT_EQ(octree.node_counts(0), glm::ivec3(9, 7, 2));
  EXPECT_EQ(octree.node_counts(1), glm::ivec3(5, 4, 1));
  EXPECT_EQ(octree.node_counts(2), glm::ivec3(3, 2, 1));
  EXPECT_EQ(octree.node_counts(4), glm::ivec3(1));
  EXPECT_EQ(octree.node_total(), std::size_t{126 + 20 + 6 + 2 + 1});
}

TEST(MinMaxOctree, ConstantVolumeHasPointRanges) {
  const GridInfo grid = unit_cube_grid({20, 20, 1});
  const Box3i all{glm::ivec3(0), grid.dims};
  const MinMaxOctree octree(
      VoxelBlock(grid, all, std::vector<float>(static_cast<std::size_t>(all.count()), 0.25f)));
  for (const ValueRange& r : octree.ranges()) {
    EXPECT_EQ(r.min, 0.25f);
    EXPECT_EQ(r.max, 0.25f);
  }
}

// Four samples at once (CellSampler::locate4, read4) give each lane exactly the cell and value of
// one sample at a time (locate_lanes, read_lanes, VoxelBlock::sample_index), in a block at the
// grid's origin, where positions off the grid are clamped, and in one inside the grid.
TEST(CellSampler, FourAtOnceEqualsOneAtATime) {
  const GridInfo grid = unit_cube_grid({41, 35, 30});
  for (const Box3i& box : {Box3i{glm::ivec3(0), grid.dims}, Box3i{{7, 3, 11}, {30, 35, 26}}}) {
    const VoxelBlock voxels = field_block(grid, box);
    const detail::CellSampler sampler(voxels);
    ASSERT_TRUE(sampler.quads());
    const bool whole = box.lo == glm::ivec3(0) && box.hi == grid.dims;
    const glm::vec3 lo = whole ? glm::vec3(-3.0f) : glm::vec3(box.lo);
    const glm::vec3 hi = whole ? glm::vec3(grid.dims) + 2.0f : glm::vec3(box.hi - 1);
    std::mt19937 rng(11);
    for (int i = 0; i < 5000; ++i) {
      alignas(16) float u[3][4];
      for (int j = 0; j < 4; ++j) {
        for (int a = 0; a < 3; ++a) {
          u[a][j] = std::uniform_real_distribution<float>(lo[a], hi[a])(rng);
        }
      }
      if (i % 7 == 0) u[0][1] = std::floor(u[0][1]);  // cell corners exactly
      const detail::CellSampler::Cells4 c =
          sampler.locate4(_mm_load_ps(u[0]), _mm_load_ps(u[1]), _mm_load_ps(u[2]));
      alignas(16) int cx[4], cy[4], cz[4];
      alignas(16) float v[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(cx), c.x);
      _mm_store_si128(reinterpret_cast<__m128i*>(cy), c.y);
      _mm_store_si128(reinterpret_cast<__m128i*>(cz), c.z);
      _mm_store_ps(v, sampler.read4(c));
      for (int j = 0; j < 4; ++j) {
        __m128i cell;
        __m128 frac;
        sampler.locate_lanes(_mm_setr_ps(u[0][j], u[1][j], u[2][j], 0.0f), &cell, &frac);
        alignas(16) int c1[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(c1), cell);
        ASSERT_EQ(glm::ivec3(cx[j], cy[j], cz[j]), glm::ivec3(c1[0], c1[1], c1[2]));
        ASSERT_EQ(v[j], _mm_cvtss_f32(sampler.read_lanes(cell, frac)));
        ASSERT_EQ(v[j], voxels.sample_index({u[0][j], u[1][j], u[2][j]}));
      }
    }
  }
}

// The iso shading's gradient, six reads four at a time, is VoxelBlock::gradient_index bit for bit:
// in the whole volume (clamped at its faces, including positions on them and at voxel centres)
// and in a block whose ghosts hold every read.
TEST(CellSampler, GradientLanesEqualGradientIndex) {
  const GridInfo grid = unit_cube_grid({41, 35, 30});
  for (const Box3i& box : {Box3i{glm::ivec3(0), grid.dims}, Box3i{{7, 3, 11}, {30, 35, 26}}}) {
    const VoxelBlock voxels = field_block(grid, box);
    const detail::CellSampler sampler(voxels);
    ASSERT_TRUE(sampler.quads());
    const glm::vec3 half_inv_spacing = 0.5f * (1.0f / grid.spacing);
    std::mt19937 rng(18);
    // Where the reads at +-1 voxel, each of a cell and the next, stay inside the block (a block
    // face that is the volume's clamps there).
    glm::vec3 lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = box.lo[a] == 0 ? -0.5f : static_cast<float>(box.lo[a]) + 1.0f;
      hi[a] = box.hi[a] == grid.dims[a] ? static_cast<float>(box.hi[a]) - 0.5f
                                        : static_cast<float>(box.hi[a]) - 3.0f;
    }
    std::uniform_int_distribution<int> kind(0, 3);
    for (int i = 0; i < 20000; ++i) {
      glm::vec3 u;
      for (int a = 0; a < 3; ++a) {
        u[a] = std::uniform_real_distribution<float>(lo[a], hi[a])(rng);
        if (kind(rng) == 0) u[a] = std::round(u[a]);  // on a voxel centre (or a face)
      }
      const glm::vec3 g = detail::gradient_lanes(sampler, u, half_inv_spacing);
      const glm::vec3 expected = voxels.gradient_index(u);
      for (int a = 0; a < 3; ++a) {
        ASSERT_EQ(std::signbit(g[a]), std::signbit(expected[a])) << i << " axis " << a;
        ASSERT_EQ(g[a], expected[a]) << i << " axis " << a;
      }
    }
  }
}

// Every interpolated value at a position within reach of the block lies in the range of the node
// that holds its cell, at every level: what makes skipping exact.
TEST(MinMaxOctree, RangesBoundEveryInterpolatedValue) {
  const GridInfo grid = unit_cube_grid({41, 35, 30});
  for (const Box3i& box : {Box3i{glm::ivec3(0), grid.dims}, Box3i{{7, 3, 11}, {30, 35, 26}}}) {
    const VoxelBlock voxels = field_block(grid, box);
    const MinMaxOctree octree(voxels);
    const detail::CellSampler sampler(voxels);
    std::mt19937 rng(7);
    const glm::vec3 lo = glm::vec3(box.lo) - (box.lo == glm::ivec3(0) ? 0.5f : 0.0f);
    const glm::vec3 hi = glm::vec3(box.hi - 1) + (box.hi == grid.dims ? 0.5f : 0.0f);
    for (int i = 0; i < 20000; ++i) {
      glm::vec3 u;
      for (int a = 0; a < 3; ++a) {
        u[a] = std::uniform_real_distribution<float>(lo[a], std::nextafter(hi[a], lo[a]))(rng);
      }
      glm::vec3 f;
      const glm::ivec3 cell = sampler.cell(u, &f);
      const float v = sampler.at(cell, f);
      EXPECT_EQ(v, voxels.sample_index(u));  // the fast path reads exactly what VoxelBlock does
      {
        __m128i lane_cell;
        __m128 lane_frac;
        sampler.locate_lanes(_mm_setr_ps(u.x, u.y, u.z, 0.0f), &lane_cell, &lane_frac);
        alignas(16) int c4[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(c4), lane_cell);
        ASSERT_EQ(glm::ivec3(c4[0], c4[1], c4[2]), cell);
        ASSERT_TRUE(sampler.pairs());
        EXPECT_EQ(_mm_cvtss_f32(sampler.read_lanes(lane_cell, lane_frac)), v);
      }
      for (int level = 0; level < octree.levels(); ++level) {
        const glm::ivec3 node = (cell - box.lo) >> (MinMaxOctree::kBrickShift + level);
        ASSERT_TRUE(glm::all(glm::lessThan(node, octree.node_counts(level))));
        const ValueRange r = octree.range(level, node);
        ASSERT_LE(r.min, v);
        ASSERT_GE(r.max, v);
        // The node's world box holds the position.
        const Box3f w = octree.node_world_box(grid, level, node);
        const glm::vec3 p = grid.origin + (u + 0.5f) * grid.spacing;
        ASSERT_TRUE(glm::all(glm::lessThanEqual(w.lo, p)) && glm::all(glm::lessThanEqual(p, w.hi)));
      }
    }
  }
}

// Whether table.lookup is exactly zero at every value of values[a..b].
bool lookups_zero(const StepTable& table, const std::vector<float>& values, std::size_t a,
                  std::size_t b) {
  for (std::size_t i = a; i <= b; ++i) {
    if (table.lookup(values[i]) != glm::vec4(0.0f)) return false;
  }
  return true;
}

TEST(StepTable, TransparentOverMeansLookupIsExactlyZero) {
  // Opacity zero up to 0.3, then a ramp, zero again from 0.7.
  const TransferFunction tf({{0.0f, {0.5f, 0.5f, 0.5f, 0.0f}},
                             {0.3f, {0.5f, 0.5f, 0.5f, 0.0f}},
                             {0.5f, {1.0f, 0.5f, 0.0f, 0.6f}},
                             {0.7f, {0.5f, 0.5f, 0.5f, 0.0f}},
                             {1.0f, {0.5f, 0.5f, 0.5f, 0.0f}}},
                            "test");
  const StepTable table(tf, 0.01f, 0.02f, 64);
  EXPECT_TRUE(table.transparent_over(-5.0f, 0.25f));
  EXPECT_FALSE(table.transparent_over(0.25f, 0.5f));
  EXPECT_TRUE(table.transparent_over(0.75f, 3.0f));
  EXPECT_FALSE(table.transparent_over(0.2f, 0.8f));
  EXPECT_FALSE(table.transparent_over(0.5f, 0.4f));  // empty range
  // Sweep: every claim of transparency holds at every value in the range, and every range that
  // is not transparent has a value with a non-zero lookup.
  std::vector<float> values;
  for (int i = -20; i <= 1020; ++i) values.push_back(static_cast<float>(i) / 1000.0f);
  for (std::size_t a = 0; a < values.size(); a += 7) {
    for (std::size_t b = a; b < values.size(); b += 5) {
      const bool zero = lookups_zero(table, values, a, b);
      if (table.transparent_over(values[a], values[b])) {
        ASSERT_TRUE(zero) << values[a] << " .. " << values[b];
      }
      if (!zero) {
        ASSERT_FALSE(table.transparent_over(values[a], values[b]));
      }
    }
  }
  // Interpolation reaches past the transfer function's transparent range: with 64 entries, the
  // entries at 18/63 (opacity 0) and 19/63 (> 0.3, opacity > 0) blend for values in between, so
  // the table, not the function, must decide.
  const float between = 0.295f;
  EXPECT_TRUE(tf.transparent_over(0.0f, between));
  EXPECT_NE(table.lookup(between).a, 0.0f);
  EXPECT_FALSE(table.transparent_over(0.0f, between));
}

TEST(StepTable, ValuesClampedBelowAKneeFirstTableAreTransparent) {
  // The function's first point is its knee: opacity 0 at 0.2, rising to 1 at 1.0. The table
  // starts at 0.2, so every value below it reads entry 0 alone (weight 0 on entry 1, which is not
  // zero): those ranges add nothing and must be skippable, or no empty space is ever skipped.
  const TransferFunction tf({{0.2f, {0.23f, 0.30f, 0.75f, 0.0f}},
                             {0.6f, {0.87f, 0.87f, 0.87f, 0.5f}},
                             {1.0f, {0.71f, 0.02f, 0.15f, 1.0f}}},
                            "test");
  const StepTable table(tf, 0.0026f, 0.1f, 64);
  EXPECT_NE(table.lookup(0.2f + 0.5f * 0.8f / 63.0f).a, 0.0f);
  EXPECT_TRUE(table.transparent_over(-3.0f, 0.1f));
  EXPECT_TRUE(table.transparent_over(0.0f, 0.2f));
  EXPECT_FALSE(table.transparent_over(0.0f, 0.21f));
  EXPECT_FALSE(table.transparent_over(0.5f, 2.0f));
  std::vector<float> values;
  for (int i = -50; i <= 1100; ++i) values.push_back(static_cast<float>(i) / 1000.0f);
  for (std::size_t a = 0; a < values.size(); a += 7) {
    for (std::size_t b = a; b < values.size(); b += 5) {
      EXPECT_EQ(table.transparent_over(values[a], values[b]), lookups_zero(table, values, a, b))
          << values[a] << " .. " << values[b];
    }
  }
}

}  // namespace
}  // namespace deltacast
