#include "deltacast/brick_need.h"

#include <algorithm>

#include "deltacast/ray_caster.h"

namespace deltacast {

std::vector<int> bricks_by_rect(const Camera& camera, const GridInfo& grid, const BlockGrid& blocks,
                                std::span<const Rect> tiles) {
  std::vector<int> out;
  for (int b = 0; b < blocks.block_count(); ++b) {
    const Rect rect = camera.bounding_rect(owned_world_box(grid, blocks.owned(b)));
    const bool meets = std::any_of(tiles.begin(), tiles.end(), [&](const Rect& tile) {
      return !intersect(rect, tile).empty();
    });
    if (meets) out.push_back(b);
  }
  return out;
}

std::vector<int> bricks_needed(const Camera& camera, const GridInfo& grid, const BlockGrid& blocks,
                               std::span<const Rect> tiles) {
  std::vector<int> out;
  const glm::vec3 slack = 1e-3f * grid.spacing;
  for (int b = 0; b < blocks.block_count(); ++b) {
    const Box3f box = owned_world_box(grid, blocks.owned(b));
    const glm::vec3 lo = box.lo - slack, hi = box.hi + slack;
    const Rect rect = camera.bounding_rect(box);
    bool meets = false;
    for (const Rect& tile : tiles) {
      const Rect r = intersect(rect, tile);
      for (int y = r.y0; y < r.y1 && !meets; ++y) {
        for (int x = r.x0; x < r.x1 && !meets; ++x) {
          const Ray ray = camera.ray(x, y);
          const Interval i = intersect_box(ray.origin, ray.dir, lo, hi);
          meets = !i.empty() && i.t1 >= 0.0f;
        }
      }
      if (meets) break;
    }
    if (meets) out.push_back(b);
  }
  return out;
}

}  // namespace deltacast
