// Ordered compositing of the fragments a rank received for its regions. Pure: no communication.
#pragma once

#include <cstdint>
#include <vector>

#include "deltacast/image.h"
#include "deltacast/regions.h"
#include "deltacast/wire_format.h"

namespace deltacast {

// What a composite did: over() calls, one per pixel of every fragment (the same on any machine).
struct CompositeStats {
  std::uint64_t over_px = 0;
};

// One image per region of `my_regions` (same order), each covering grid.rect(region): the
// fragments of that region blended front to back with over(), in increasing
// visibility_rank[block] (the position of each block in the front-to-back order, see
// visibility.h). Pixels no fragment covers stay zero (transparent). Throws InternalError for a
// fragment of a region not in my_regions, outside its region's rect, of an unknown block, or a
// second fragment of the same (block, region). `stats` may be null. The fragments are consumed: a
// region's front fragment that covers the whole region becomes that region's image, blended in
// place (the same pixels as blending it over a transparent image).
std::vector<Image> composite(std::vector<Fragment> fragments, const std::vector<int>& my_regions,
                             const RegionGrid& grid, const std::vector<int>& visibility_rank,
                             CompositeStats* stats = nullptr);

}  // namespace deltacast
