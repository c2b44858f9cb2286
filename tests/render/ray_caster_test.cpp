#include "deltacast/ray_caster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "deltacast/block_decomposition.h"
#include "deltacast/gaussian_field.h"

namespace deltacast {
namespace {

VoxelBlock whole_volume(const GaussianField& field, const GridInfo& grid) {
  const Box3i all{glm::ivec3(0), grid.dims};
  return VoxelBlock(grid, all, sample_field(field, grid, all));
}

VoxelBlock constant_volume(const GridInfo& grid, float value) {
  const Box3i all{glm::ivec3(0), grid.dims};
  return VoxelBlock(grid, all, std::vector<float>(static_cast<std::size_t>(all.count()), value));
}

// A view straight down -z onto the unit cube, one pixel per voxel column.
CameraSpec ortho_down_z(int px) {
  CameraSpec spec;
  spec.eye = {0.5f, 0.5f, 3.0f};
  spec.look_at = {0.5f, 0.5f, 0.5f};
  spec.orthographic = true;
  spec.ortho_height = 1.0f;
  spec.width_px = px;
  spec.height_px = px;
  return spec;
}

TEST(RayCaster, ConstantSlabCompositesToClosedForm) {
  const GridInfo grid = unit_cube_grid({16, 16, 40});
  const float density_opacity = 0.3f;  // per unit distance
  RenderSettings settings;
  settings.mode = RenderMode::Dvr;
  settings.art_threshold = 1.0f;
  settings.opacity_unit = 0.05f;
  settings.step_vox = 0.5f;
  settings.tf = TransferFunction(
      {{0.0f, {0.2f, 0.6f, 1.0f, density_opacity}}, {1.0f, {0.2f, 0.6f, 1.0f, density_opacity}}},
      "test");
  const VoxelBlock vol = constant_volume(grid, 0.5f);
  const Camera camera(ortho_down_z(16));
  RenderStats stats;
  const Image img = render_block(camera, vol, {glm::ivec3(0), grid.dims}, settings, &stats);
  // Extinction per unit length sigma with (1 - a) = exp(-sigma * unit); the ray crosses L = 1.
  const double sigma = -std::log(1.0 - static_cast<double>(density_opacity)) / 0.05;
  const double expected_alpha = 1.0 - std::exp(-sigma * 1.0);
  const Rgba p = img.at(8, 8);
  EXPECT_NEAR(p.a, expected_alpha, 1e-4);
  EXPECT_NEAR(p.r, 0.2 * expected_alpha, 1e-4);
  EXPECT_NEAR(p.b, 1.0 * expected_alpha, 1e-4);
  // Samples at spacing 0.5 voxel of the smallest spacing (1/40) over a length of 1: 80 per ray.
  EXPECT_EQ(stats.samples, stats.rays * 80);
}

TEST(RayCaster, AdaptiveTerminationStopsAtThreshold) {
  const GridInfo grid = unit_cube_grid({16, 16, 16});
  RenderSettings settings;
  settings.mode = RenderMode::Dvr;
  settings.tf = TransferFunction({{0.0f, {1, 1, 1, 0.5f}}, {1.0f, {1, 1, 1, 0.5f}}}, "test");
  const VoxelBlock vol = constant_volume(grid, 0.5f);
  const Camera camera(ortho_down_z(8));
  RenderStats exact_stats, art_stats;
  settings.art_threshold = 1.0f;
  const Image exact = render_block(camera, vol, {glm::ivec3(0), grid.dims}, settings, &exact_stats);
  settings.art_threshold = 0.9f;
  const Image art = render_block(camera, vol, {glm::ivec3(0), grid.dims}, settings, &art_stats);
  EXPECT_LT(art_stats.samples, exact_stats.samples / 2);
  for (std::size_t i = 0; i < exact.pixels().size(); ++i) {
    EXPECT_GE(art.pixels()[i].a, 0.9f);
    EXPECT_LE(exact.pixels()[i].a - art.pixels()[i].a, 1.0f - 0.9f + 1e-6f);
  }
}

TEST(RayCaster, IsosurfaceOfPointSourceAtAnalyticRadius) {
  const int n = 64;
  const GridInfo grid = unit_cube_grid({n, n, n});
  GaussianField field;
  const float sigma = 0.12f, amplitude = 1.0f, iso = 0.5f;
  field.points.push_back({glm::vec3(0.5f), amplitude, sigma});
  const VoxelBlock vol = whole_volume(field, grid);
  RenderSettings settings;
  settings.mode = RenderMode::Iso;
  settings.iso.value = iso;
  const float radius = sigma * std::sqrt(2.0f * std::log(amplitude / iso));
  const int px = 512;
  const Camera camera(ortho_down_z(px));
  const Image img = render_block(camera, vol, {glm::ivec3(0), grid.dims}, settings);
  // Silhouette along the centre row: the outermost pixels hit.
  int left = px, right = -1;
  for (int x = 0; x < px; ++x) {
    if (img.at(x, px / 2).a > 0.0f) {
      left = std::min(left, x);
      right = std::max(right, x);
    }
  }
  ASSERT_LE(left, right);
  const float pixel = 1.0f / static_cast<float>(px), voxel = 1.0f / static_cast<float>(n);
  const float measured = 0.5f * static_cast<float>(right - left + 1) * pixel;
  EXPECT_NEAR(measured, radius, 0.5f * voxel);
  // Depth: the centre ray meets the surface at distance (eye - centre) - radius; compare the
  // shading by checking that the centre pixel is hit and facing the eye (brightest diffuse term).
  EXPECT_EQ(img.at(px / 2, px / 2).a, 1.0f);
}

TEST(RayCaster, IsosurfaceHitDepthAtAnalyticRadius) {
  // A ray along +x through a point source: hit distance measured through a thin blocking block.
  const int n = 48;
  const GridInfo grid = unit_cube_grid({n, n, n});
  GaussianField field;
  field.points.push_back({glm::vec3(0.5f), 1.0f, 0.1f});
  const VoxelBlock vol = whole_volume(field, grid);
  RenderSettings settings;
  settings.iso.value = 0.5f;
  const float radius = 0.1f * std::sqrt(2.0f * std::log(2.0f));
  // The first crossing lies in the slab of owned samples within half a voxel of the analytic hit.
  CameraSpec spec = ortho_down_z(1);
  spec.ortho_height = 1e-3f;
  const Camera camera(spec);
  const float z_hit = 0.5f + radius;  // coming down -z from above
  const float voxel = 1.0f / static_cast<float>(n);
  const int k_lo = static_cast<int>(std::floor((z_hit - 0.5f * voxel) * static_cast<float>(n)));
  const int k_hi = static_cast<int>(std::ceil((z_hit + 0.5f * voxel) * static_cast<float>(n)));
  const Image inside = render_block(camera, vol, {{0, 0, k_lo}, {n, n, k_hi}}, settings);
  const Image behind = render_block(camera, vol, {{0, 0, 0}, {n, n, k_lo}}, settings);
  const Image front = render_block(camera, vol, {{0, 0, k_hi}, {n, n, n}}, settings);
  EXPECT_EQ(inside.at(0, 0).a, 1.0f);
  EXPECT_EQ(front.at(0, 0).a, 0.0f);
  // The slab behind holds the crossing where the ray leaves the surface again.
  EXPECT_EQ(behind.at(0, 0).a, 1.0f);
}

TEST(RayCaster, BlocksCompositeToWholeVolumeImage) {
  const GridInfo grid = unit_cube_grid({37, 29, 23});
  const GaussianField field = default_gaussian_field();
  RenderSettings settings;
  settings.art_threshold = 1.0f;
  for (RenderMode mode : {RenderMode::Dvr, RenderMode::Iso}) {
    settings.mode = mode;
    CameraSpec spec;
    spec.eye = {1.8f, 1.3f, 2.1f};
    spec.width_px = 48;
    spec.height_px = 40;
    const Camera camera(spec);
    const VoxelBlock all = whole_volume(field, grid);
    const Image reference = render_block(camera, all, {glm::ivec3(0), grid.dims}, settings);
    const BlockGrid blocks = make_block_grid(grid.dims, {3, 2, 2});
    // Eye outside in +x,+y,+z: the block with the largest indices is in front.
    std::vector<int> order(static_cast<std::size_t>(blocks.block_count()));
    for (int b = 0; b < blocks.block_count(); ++b) order[static_cast<std::size_t>(b)] = b;
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const glm::ivec3 ia = blocks.block_index(a), ib = blocks.block_index(b);
      return ia.x + ia.y + ia.z > ib.x + ib.y + ib.z;
    });
    Image composed(camera.screen());
    for (int b : order) {
      const Box3i owned = blocks.owned(b);
      const Box3i stored = blocks.stored(b, ghost_voxels(settings));
      const VoxelBlock part(grid, stored, sample_field(field, grid, stored));
      const Image local = render_block(camera, part, owned, settings);
      for (int y = local.rect().y0; y < local.rect().y1; ++y)
        for (int x = local.rect().x0; x < local.rect().x1; ++x)
          composed.at(x, y) = over(composed.at(x, y), local.at(x, y));
    }
    float max_err = 0.0f, max_alpha = 0.0f;
    for (int y = 0; y < spec.height_px; ++y) {
      for (int x = 0; x < spec.width_px; ++x) {
        const Rgba a = reference.at(x, y), b = composed.at(x, y);
        max_err = std::max({max_err, std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b),
                            std::abs(a.a - b.a)});
        max_alpha = std::max(max_alpha, a.a);
      }
    }
    EXPECT_LT(max_err, 1e-5f) << (mode == RenderMode::Dvr ? "dvr" : "iso");
    EXPECT_GT(max_alpha, 0.5f);
  }
}

}  // namespace
}  // namespace deltacast
