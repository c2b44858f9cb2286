#include "deltacast/brick_need.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "deltacast/gaussian_field.h"
#include "deltacast/ray_caster.h"

namespace deltacast {
namespace {

// The blocks in which a fine walk along each pixel's ray (a twentieth of a voxel per step, from
// the eye or the volume's entry to its exit) finds a position of their owned box: the brute-force
// answer, classified voxel by voxel as the renderer's sample positions are (continuous index
// space, owned voxels' cells from begin - 0.5 to end - 0.5).
std::set<int> walked_bricks(const Camera& camera, const GridInfo& grid, const BlockGrid& blocks,
                            const std::vector<Rect>& tiles) {
  std::set<int> found;
  const Box3f volume = grid.world_box();
  const float step = 0.05f * std::min({grid.spacing.x, grid.spacing.y, grid.spacing.z});
  for (const Rect& tile : tiles) {
    for (int y = tile.y0; y < tile.y1; ++y) {
      for (int x = tile.x0; x < tile.x1; ++x) {
        const Ray ray = camera.ray(x, y);
        const Interval i = intersect_box(ray.origin, ray.dir, volume.lo, volume.hi);
        if (i.empty() || i.t1 < 0.0f) continue;
        for (float t = std::max(0.0f, i.t0); t <= i.t1; t += step) {
          const glm::vec3 u = (ray.origin + t * ray.dir - grid.origin) / grid.spacing - 0.5f;
          const glm::ivec3 v(glm::floor(u + 0.5f));
          if (glm::any(glm::lessThan(v, glm::ivec3(0))) ||
              glm::any(glm::greaterThanEqual(v, grid.dims))) {
            continue;
          }
          found.insert(blocks.block_number(blocks.block_of_voxel(v)));
        }
      }
    }
  }
  return found;
}

std::vector<Rect> tiles_of(int side, int width, int height, int every, int first) {
  std::vector<Rect> tiles;
  int n = 0;
  for (int y = 0; y < height; y += side) {
    for (int x = 0; x < width; x += side, ++n) {
      if (n % every == first) {
        tiles.push_back({x, y, std::min(x + side, width), std::min(y + side, height)});
      }
    }
  }
  return tiles;
}

TEST(BrickNeed, MatchesBruteForceRayWalk) {
  const GridInfo grid = unit_cube_grid({24, 20, 16});
  const BlockGrid blocks = make_block_grid(grid.dims, {3, 2, 2});
  int strict = 0;  // cases where the rectangles alone would fetch more than the rays need
  for (bool ortho : {false, true}) {
    for (const glm::vec3 eye : {glm::vec3(1.8f, 1.3f, 2.1f), glm::vec3(0.5f, 0.4f, 2.6f),
                                glm::vec3(0.6f, 0.5f, 0.45f), glm::vec3(-1.2f, 0.2f, 0.7f)}) {
      CameraSpec spec;
      spec.eye = eye;
      spec.orthographic = ortho;
      spec.ortho_height = 1.4f;
      spec.width_px = 40;
      spec.height_px = 32;
      const Camera camera(spec);
      for (int every : {1, 5, 17}) {
        for (int first = 0; first < std::min(every, 3); ++first) {
          const std::vector<Rect> tiles = tiles_of(8, 40, 32, every, first);
          const std::vector<int> need = bricks_needed(camera, grid, blocks, tiles);
          const std::vector<int> rect = bricks_by_rect(camera, grid, blocks, tiles);
          const std::set<int> walked = walked_bricks(camera, grid, blocks, tiles);
          EXPECT_EQ(std::set<int>(need.begin(), need.end()), walked)
              << "ortho " << ortho << " eye " << eye.x << "," << eye.y << "," << eye.z
              << " tiles every " << every << " from " << first;
          EXPECT_TRUE(std::is_sorted(need.begin(), need.end()));
          EXPECT_TRUE(std::includes(rect.begin(), rect.end(), need.begin(), need.end()));
          if (rect.size() > need.size()) ++strict;
        }
      }
    }
  }
  EXPECT_GT(strict, 0);
}

// Every block whose render gives a pixel of the tiles any colour is in the set.
TEST(BrickNeed, HoldsEveryBlockTheRendererDrawsInTheTiles) {
  const GridInfo grid = unit_cube_grid({20, 18, 16});
  const BlockGrid blocks = make_block_grid(grid.dims, {2, 2, 2});
  const GaussianField field = default_gaussian_field();
  RenderSettings settings;
  settings.mode = RenderMode::Dvr;
  CameraSpec spec;
  spec.eye = {1.7f, 1.2f, 2.0f};
  spec.width_px = 32;
  spec.height_px = 32;
  const Camera camera(spec);
  for (int first = 0; first < 3; ++first) {
    const std::vector<Rect> tiles = tiles_of(4, 32, 32, 3, first);
    const std::vector<int> need = bricks_needed(camera, grid, blocks, tiles);
    for (int b = 0; b < blocks.block_count(); ++b) {
      const Box3i stored = blocks.stored(b, ghost_voxels(settings));
      const VoxelBlock part(grid, stored, sample_field(field, grid, stored));
      const Image image = render_block(camera, part, blocks.owned(b), settings);
      bool drawn = false;
      for (const Rect& tile : tiles) {
        const Rect r = intersect(tile, image.rect());
        for (int y = r.y0; y < r.y1; ++y)
          for (int x = r.x0; x < r.x1; ++x) drawn = drawn || image.at(x, y).a > 0.0f;
      }
      if (drawn) {
        EXPECT_TRUE(std::binary_search(need.begin(), need.end(), b)) << "block " << b;
      }
    }
  }
}

// A render clipped to a tile has the unclipped render's pixels there, bit for bit (the octree's
// screen mask is built for the clipped rectangle, with other nodes marked).
TEST(BrickNeed, ClippedRenderHasTheUnclippedPixels) {
  const GridInfo grid = unit_cube_grid({20, 18, 16});
  const BlockGrid blocks = make_block_grid(grid.dims, {2, 2, 1});
  const GaussianField field = default_gaussian_field();
  for (RenderMode mode : {RenderMode::Dvr, RenderMode::Iso}) {
    RenderSettings settings;
    settings.mode = mode;
    settings.shade = mode == RenderMode::Dvr;
    CameraSpec spec;
    spec.eye = {1.7f, 1.2f, 2.0f};
    spec.width_px = 48;
    spec.height_px = 40;
    const Camera camera(spec);
    std::uint64_t lit = 0;
    for (int b = 0; b < blocks.block_count(); ++b) {
      const Box3i stored = blocks.stored(b, ghost_voxels(settings));
      const VoxelBlock part(grid, stored, sample_field(field, grid, stored));
      const MinMaxOctree octree(part);
      const BlockRenderer renderer(part, octree, blocks.owned(b), settings);
      const Image whole = renderer.render(camera);
      for (const Rect& tile : tiles_of(5, 48, 40, 1, 0)) {
        const Image clipped = renderer.render(camera, tile);
        ASSERT_EQ(clipped.rect(), intersect(whole.rect(), tile));
        for (int y = clipped.rect().y0; y < clipped.rect().y1; ++y) {
          for (int x = clipped.rect().x0; x < clipped.rect().x1; ++x) {
            ASSERT_EQ(clipped.at(x, y), whole.at(x, y)) << "block " << b << " at " << x << "," << y;
            if (clipped.at(x, y).a > 0.0f) ++lit;
          }
        }
      }
    }
    EXPECT_GT(lit, 100u);
  }
}

}  // namespace
}  // namespace deltacast
