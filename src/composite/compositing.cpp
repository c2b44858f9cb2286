#include "deltacast/compositing.h"

#include <algorithm>
#include <string>
#include <utility>

namespace deltacast {

std::vector<Image> composite(std::vector<Fragment> fragments, const std::vector<int>& my_regions,
                             const RegionGrid& grid, const std::vector<int>& visibility_rank,
                             CompositeStats* stats) {
  // slot[region] = index into my_regions, -1 for regions owned elsewhere.
  std::vector<int> slot(static_cast<std::size_t>(grid.count()), -1);
  for (std::size_t i = 0; i < my_regions.size(); ++i) {
    const int region = my_regions[i];
    DELTACAST_CHECK_EQ(slot[static_cast<std::size_t>(region)], -1);
    slot[static_cast<std::size_t>(region)] = static_cast<int>(i);
  }

  std::vector<Image> images;
  images.reserve(my_regions.size());
  std::uint64_t over_px = 0;
  // Per region, the fragments in front-to-back order.
  std::vector<std::vector<Fragment*>> per_region(my_regions.size());
  for (Fragment& f : fragments) {
    DELTACAST_CHECK(f.region >= 0 && f.region < grid.count());
    const int s = slot[static_cast<std::size_t>(f.region)];
    if (s < 0) {
      throw InternalError("composite: fragment of region " + std::to_string(f.region) +
                          " which this rank does not own");
    }
    DELTACAST_CHECK(f.block >= 0 && static_cast<std::size_t>(f.block) < visibility_rank.size());
    DELTACAST_CHECK(intersect(f.image.rect(), grid.rect(f.region)) == f.image.rect());
    per_region[static_cast<std::size_t>(s)].push_back(&f);
  }

  for (std::size_t s = 0; s < per_region.size(); ++s) {
    auto& list = per_region[s];
    const auto depth = [&](const Fragment* f) {
      return visibility_rank[static_cast<std::size_t>(f->block)];
    };
    std::sort(list.begin(), list.end(),
              [&](const Fragment* a, const Fragment* b) { return depth(a) < depth(b); });
    for (std::size_t i = 1; i < list.size(); ++i) {
      if (depth(list[i - 1]) == depth(list[i])) {
        throw InternalError(
            "composite: two fragments of region " + std::to_string(list[i]->region) +
            " at visibility position " + std::to_string(depth(list[i])) + " (blocks " +
            std::to_string(list[i - 1]->block) + ", " + std::to_string(list[i]->block) + ")");
      }
    }
    // Front to back: what is accumulated so far lies in front of the next fragment. A front
    // fragment covering the region is blended over the transparent image where it lies.
    const Rect region = grid.rect(my_regions[s]);
    std::size_t next = 0;
    if (!list.empty() && list[0]->image.rect() == region) {
      images.push_back(std::move(list[0]->image));
      for (Rgba& p : images.back().pixels()) p = over(Rgba{}, p);
      over_px += static_cast<std::uint64_t>(region.area());
      next = 1;
    } else {
      images.emplace_back(region);
    }
    Image& out = images.back();
    for (; next < list.size(); ++next) {
      const Fragment* f = list[next];
      const Rect& r = f->image.rect();
      over_px += static_cast<std::uint64_t>(r.area());
      for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) out.at(x, y) = over(out.at(x, y), f->image.at(x, y));
      }
    }
  }
  if (stats != nullptr) stats->over_px = over_px;
  return images;
}

}  // namespace deltacast
