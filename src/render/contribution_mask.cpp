#include "contribution_mask.h"

#include <algorithm>
#include <functional>
#include <limits>

namespace deltacast::detail {

namespace {
// A node whose rectangle is already this small is marked whole rather than split further (still
// conservative, and cheaper than projecting its children).
constexpr std::int64_t kMarkWholeAreaPx = 16;
}  // namespace

ContributionMask::ContributionMask(const Camera& camera, const BlockCaster& caster,
                                   const Rect& rect)
    : rect_(rect),
      w_(rect.width()),
      near_(static_cast<std::size_t>(rect.area()), std::numeric_limits<float>::infinity()),
      far_(static_cast<std::size_t>(rect.area()), -std::numeric_limits<float>::infinity()),
      sums_(static_cast<std::size_t>(w_ + 1) * static_cast<std::size_t>(rect.height() + 1), 0) {
  const RenderSettings& settings = caster.settings();
  if (settings.mode == RenderMode::Iso && settings.step_vox > 1.0f) {
    std::fill(near_.begin(), near_.end(), -std::numeric_limits<float>::infinity());
    std::fill(far_.begin(), far_.end(), std::numeric_limits<float>::infinity());
  } else {
    const MinMaxOctree& octree = *caster.octree();
    const GridInfo& grid = caster.grid();
    const std::vector<std::uint8_t>& skip = caster.skippable();
    const std::vector<std::uint8_t>& whole = caster.whole();
    // Descend from the root only into nodes that may contribute.
    const std::function<void(int, glm::ivec3)> visit = [&](int level, glm::ivec3 node) {
      const std::size_t offset = octree.node_offset(level, node);
      if (skip[offset] != 0) return;
      const Box3f box = octree.node_world_box(grid, level, node);
      glm::vec2 d;
      const Rect r = intersect(camera.bounding_rect(box, &d), rect);
      if (r.empty()) return;
      // Its children would mark about the same pixels when they all may contribute.
      if (level == 0 || r.area() <= kMarkWholeAreaPx || whole[offset] != 0) {
        for (int y = r.y0; y < r.y1; ++y) {
          float* near = near_.data() + index(r.x0, y);
          float* far = far_.data() + index(r.x0, y);
          for (int x = 0; x < r.width(); ++x) {
            near[x] = std::min(near[x], d.x);
            far[x] = std::max(far[x], d.y);
          }
        }
        return;
      }
      const glm::ivec3 n = octree.node_counts(level - 1);
      for (int dz = 0; dz < 2; ++dz) {
        for (int dy = 0; dy < 2; ++dy) {
          for (int dx = 0; dx < 2; ++dx) {
            const glm::ivec3 c = 2 * node + glm::ivec3(dx, dy, dz);
            if (glm::all(glm::lessThan(c, n))) visit(level - 1, c);
          }
        }
      }
    };
    visit(octree.levels() - 1, glm::ivec3(0));
  }
  const int h = rect.height();
  for (int y = 0; y < h; ++y) {
    int row = 0;
    for (int x = 0; x < w_; ++x) {
      const std::size_t i =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x);
      row += near_[i] <= far_[i] ? 1 : 0;
      sums_[sum_index(x + 1, y + 1)] = sums_[sum_index(x + 1, y)] + row;
    }
  }
}

bool ContributionMask::any(int x0, int y0, int x1, int y1) const {
  x0 = std::max(x0, rect_.x0) - rect_.x0;
  y0 = std::max(y0, rect_.y0) - rect_.y0;
  x1 = std::min(x1, rect_.x1) - rect_.x0;
  y1 = std::min(y1, rect_.y1) - rect_.y0;
  if (x1 <= x0 || y1 <= y0) return false;
  return sums_[sum_index(x1, y1)] - sums_[sum_index(x0, y1)] - sums_[sum_index(x1, y0)] +
             sums_[sum_index(x0, y0)] >
         0;
}

std::int64_t ContributionMask::count() const {
  return sums_.empty() ? 0 : sums_.back();
}

}  // namespace deltacast::detail
