// Shaded dvr: the headlight's Blinn-Phong terms are what shading.h says, on volumes whose gradient
// is known, and shading changes colour only.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "block_caster.h"
#include "deltacast/gaussian_field.h"
#include "deltacast/min_max_octree.h"
#include "deltacast/ray_caster.h"
#include "shading.h"

namespace deltacast {
namespace {

constexpr glm::vec3 kColour{0.8f, 0.5f, 0.3f};

// One colour, opaque only for values in [0.6, 0.8]: rgb / alpha of any composite is the lit colour
// whatever the opacities, as long as every sample is lit alike.
TransferFunction window_tf() {
  return TransferFunction({{0.0f, {kColour, 0.0f}},
                           {0.6f, {kColour, 0.0f}},
                           {0.7f, {kColour, 0.5f}},
                           {0.8f, {kColour, 0.0f}},
                           {2.0f, {kColour, 0.0f}}},
                          "window");
}

// f = a . world position + b at the voxel centres: trilinear interpolation and central differences
// reproduce it, so the gradient is a (where no clamping at the faces enters).
VoxelBlock ramp(const GridInfo& grid, const glm::vec3& a, float b) {
  std::vector<float> v;
  for (int z = 0; z < grid.dims.z; ++z) {
    for (int y = 0; y < grid.dims.y; ++y) {
      for (int x = 0; x < grid.dims.x; ++x) {
        v.push_back(glm::dot(a, grid.world_of_index(glm::ivec3(x, y, z)) + 0.5f * grid.spacing) +
                    b);
      }
    }
  }
  return VoxelBlock(grid, {glm::ivec3(0), grid.dims}, std::move(v));
}

// A narrow orthographic view down -z through the middle: light direction +z.
CameraSpec down_z() {
  CameraSpec spec;
  spec.eye = {0.5f, 0.5f, 3.0f};
  spec.look_at = {0.5f, 0.5f, 0.5f};
  spec.orthographic = true;
  spec.ortho_height = 0.2f;
  spec.width_px = 6;
  spec.height_px = 6;
  return spec;
}

RenderSettings shaded() {
  RenderSettings s;
  s.mode = RenderMode::Dvr;
  s.shade = true;
  s.art_threshold = 1.0f;
  s.tf = window_tf();
  s.iso.ambient = 0.15f;
  s.iso.diffuse = 0.6f;
  s.iso.specular = 0.3f;
  s.iso.shininess = 4.0f;
  return s;
}

// Every pixel's colour over its alpha, where it has some.
void expect_lit(const Image& img, const glm::vec3& expected, const char* what) {
  int hit = 0;
  for (const Rgba& p : img.pixels()) {
    ASSERT_TRUE(std::isfinite(p.r) && std::isfinite(p.g) && std::isfinite(p.b)) << what;
    if (!(p.a > 0.01f)) continue;
    ++hit;
    EXPECT_NEAR(p.r / p.a, expected.r, 1e-4f) << what;
    EXPECT_NEAR(p.g / p.a, expected.g, 1e-4f) << what;
    EXPECT_NEAR(p.b / p.a, expected.b, 1e-4f) << what;
  }
  EXPECT_GE(2 * hit, static_cast<int>(img.pixels().size())) << what;
}

// The gradient is the trilinear interpolation of the cell corners' central differences (indices
// clamped to the volume), by the interpolation's own operations whichever path computes it; inside
// the volume that is the central difference of the interpolated field one voxel either side.
TEST(ShadedDvr, GradientIsTheInterpolatedCornerDifferences) {
  const GridInfo grid = unit_cube_grid({13, 11, 9});
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock v(grid, all, sample_field(default_gaussian_field(), grid, all));
  const detail::CellSampler sampler(v);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  int inside = 0;
  for (int n = 0; n < 4000; ++n) {
    const glm::vec3 u = glm::vec3(unit(rng), unit(rng), unit(rng)) * glm::vec3(grid.dims - 1);
    const detail::CellSampler::Cell c = sampler.locate(u.x, u.y, u.z);
    const glm::vec3 g = sampler.central_differences(c);
    const auto at = [&](int x, int y, int z) {
      return v.voxel(glm::clamp(glm::ivec3(x, y, z), glm::ivec3(0), grid.dims - 1));
    };
    const auto lerp = [&](const float* d) {
      const float c00 = d[0] + c.fx * (d[1] - d[0]), c10 = d[2] + c.fx * (d[3] - d[2]);
      const float c01 = d[4] + c.fx * (d[5] - d[4]), c11 = d[6] + c.fx * (d[7] - d[6]);
      const float c0 = c00 + c.fy * (c10 - c00), c1 = c01 + c.fy * (c11 - c01);
      return c0 + c.fz * (c1 - c0);
    };
    float dx[8], dy[8], dz[8];
    for (int i = 0; i < 8; ++i) {
      const int x = c.x + (i & 1), y = c.y + ((i >> 1) & 1), z = c.z + (i >> 2);
      dx[i] = at(x + 1, y, z) - at(x - 1, y, z);
      dy[i] = at(x, y + 1, z) - at(x, y - 1, z);
      dz[i] = at(x, y, z + 1) - at(x, y, z - 1);
    }
    ASSERT_EQ(g, glm::vec3(lerp(dx), lerp(dy), lerp(dz))) << u.x << "," << u.y << "," << u.z;
    if (glm::all(glm::greaterThanEqual(glm::ivec3(c.x, c.y, c.z), glm::ivec3(1))) &&
        glm::all(glm::lessThanEqual(glm::ivec3(c.x, c.y, c.z) + 3, grid.dims))) {
      ++inside;
      const glm::vec3 field(
          v.sample_index(u + glm::vec3(1, 0, 0)) - v.sample_index(u - glm::vec3(1, 0, 0)),
          v.sample_index(u + glm::vec3(0, 1, 0)) - v.sample_index(u - glm::vec3(0, 1, 0)),
          v.sample_index(u + glm::vec3(0, 0, 1)) - v.sample_index(u - glm::vec3(0, 0, 1)));
      EXPECT_LT(glm::length(g - field), 1e-5f) << u.x << "," << u.y << "," << u.z;
    }
  }
  EXPECT_GT(inside, 1000);
}

TEST(ShadedDvr, PlanarRampGetsTheDiffuseAndSpecularTermsOfItsGradient) {
  const GridInfo grid = unit_cube_grid({32, 32, 32});
  const RenderSettings s = shaded();
  const Camera camera(down_z());
  // The light is along +z: |n.l| is the gradient's z over its length, whichever way it points.
  // The ramps meet the window [0.6, 0.8] inside the volume, away from the faces.
  struct Ramp {
    glm::vec3 a;
    float b, d;
  };
  for (const Ramp& r : {Ramp{{0.6f, 0.0f, 0.8f}, 0.0f, 0.8f}, Ramp{{0.0f, 0.0f, 1.0f}, 0.0f, 1.0f},
                        Ramp{{0.0f, -0.6f, -0.8f}, 1.4f, 0.8f}}) {
    const VoxelBlock v = ramp(grid, r.a, r.b);
    const float d = r.d;
    const glm::vec3 expected = kColour * (s.iso.ambient + s.iso.diffuse * d) +
                               glm::vec3(s.iso.specular * std::pow(d, s.iso.shininess));
    RenderStats stats;
    const Image img = render_block(camera, v, {glm::ivec3(0), grid.dims}, s, &stats);
    expect_lit(img, expected, "ramp");
    EXPECT_GT(stats.shadings, 0u);
    EXPECT_LT(stats.shadings, stats.samples);  // the transparent samples are not lit
  }
  // A ramp across the view: the gradient is perpendicular to the light, no diffuse, no highlight.
  // Along the ray the value is constant, so it lies in the window everywhere: f = 0.7 at x = 0.5.
  const VoxelBlock across = ramp(grid, {1.4f, 0.0f, 0.0f}, 0.0f);
  const Image img = render_block(camera, across, {glm::ivec3(0), grid.dims}, s);
  expect_lit(img, kColour * s.iso.ambient, "across");
}

TEST(ShadedDvr, ZeroGradientGetsAmbientAndDiffuseWithoutNaN) {
  const GridInfo grid = unit_cube_grid({16, 16, 16});
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock flat(grid, all, std::vector<float>(static_cast<std::size_t>(all.count()), 0.7f));
  const RenderSettings s = shaded();
  const Image img = render_block(Camera(down_z()), flat, all, s);
  expect_lit(img, kColour * (s.iso.ambient + s.iso.diffuse), "flat");
  const detail::LightTerms t = detail::dvr_light_terms(glm::vec3(0.0f), {0, 0, -1}, s.iso, 0.0f);
  EXPECT_EQ(t.colour, s.iso.ambient + s.iso.diffuse);
  EXPECT_EQ(t.specular, 0.0f);
}

TEST(ShadedDvr, LitColourIsClampedToAlpha) {
  detail::LightTerms t;
  t.colour = 1.2f;
  t.specular = 0.5f;
  const glm::vec4 lit = detail::light_premultiplied({0.2f, 0.05f, 0.0f, 0.25f}, t);
  EXPECT_FLOAT_EQ(lit.r, 0.25f);                  // 0.24 + 0.125, clamped to alpha
  EXPECT_FLOAT_EQ(lit.g, 0.05f * 1.2f + 0.125f);  // within alpha
  EXPECT_FLOAT_EQ(lit.b, 0.125f);
  EXPECT_EQ(lit.a, 0.25f);
}

// Shading changes colour, never opacity: the alpha channel is bit for bit the unshaded one (so
// the octree's skips and adaptive termination stay exact), and the colour does change.
TEST(ShadedDvr, AlphaIsTheUnshadedAlpha) {
  const GridInfo grid = unit_cube_grid({40, 36, 32});
  const Box3i all{glm::ivec3(0), grid.dims};
  const VoxelBlock whole(grid, all, sample_field(default_gaussian_field(), grid, all));
  const MinMaxOctree octree(whole);
  CameraSpec spec;
  spec.eye = {1.9f, 1.4f, 2.2f};
  spec.width_px = 48;
  spec.height_px = 40;
  const Camera camera(spec);
  RenderSettings s;
  s.mode = RenderMode::Dvr;
  for (float art : {1.0f, 0.9f}) {
    s.art_threshold = art;
    s.shade = false;
    RenderStats off_stats, on_stats;
    const Image off = render_block(camera, whole, octree, all, s, &off_stats);
    s.shade = true;
    const Image on = render_block(camera, whole, octree, all, s, &on_stats);
    int changed = 0;
    for (std::size_t i = 0; i < off.pixels().size(); ++i) {
      const Rgba p = off.pixels()[i], q = on.pixels()[i];
      ASSERT_EQ(std::memcmp(&p.a, &q.a, sizeof(float)), 0) << "pixel " << i;
      if (p.r != q.r) ++changed;
    }
    EXPECT_GT(changed, 100);
    EXPECT_EQ(on_stats.samples, off_stats.samples);
    EXPECT_EQ(off_stats.shadings, 0u);
    EXPECT_GT(on_stats.shadings, 0u);
  }
}

}  // namespace
}  // namespace deltacast
