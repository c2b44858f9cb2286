// Assembly of the final frame on one rank from the composited regions.
#pragma once

#include <vector>

#include "deltacast/communicator.h"
#include "deltacast/image.h"
#include "deltacast/regions.h"
#include "deltacast/wire_format.h"

namespace deltacast {

// Collective. Every rank passes its composited region images in the order of
// regions_of(owner, rank), each covering grid.rect(region) (what composite() returns). Returns the
// full screen image, rect {0, 0, width_px, height_px}, at `root` and an empty Image elsewhere. The
// root knows what every rank owns and checks it received exactly that (InternalError otherwise).
// The regions travel in `format` (wire_format.h): float32 keeps the final image lossless; half or
// unorm8 move 2 or 4 times fewer bytes (as a frame buffer of that depth would take them) and the
// frame then holds the values rounded to that format.
Image gather(Communicator& comm, const RegionGrid& grid, const std::vector<int>& owner,
             const std::vector<Image>& my_region_images, int root = 0,
             WirePixelFormat format = WirePixelFormat::Float32);

}  // namespace deltacast
