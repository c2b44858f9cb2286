// Assembly of the final frame on one rank from the composited regions.
#pragma once

#include <vector>

#include "deltacast/communicator.h"
#include "deltacast/image.h"
#include "deltacast/regions.h"

namespace deltacast {

// Collective. Every rank passes its composited region images in the order of
// regions_of(owner, rank), each covering grid.rect(region) (what composite() returns). Returns the
// full screen image, rect {0, 0, width_px, height_px}, at `root` and an empty Image elsewhere. The
// root knows what every rank owns and checks it received exactly that (InternalError otherwise).
// The regions always travel as float32 (wire_format.h), whatever format redistribute() used:
// they are the final image.
Image gather(Communicator& comm, const RegionGrid& grid, const std::vector<int>& owner,
             const std::vector<Image>& my_region_images, int root = 0);

}  // namespace deltacast
