// Assembly of the final frame on one rank from the composited regions.
#pragma once

#include <cstddef>
#include <span>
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
// With `encoding` Sparse the regions travel in the sparse layout (wire_format.h) and the frame is
// bit for bit the dense one.
// The root's own regions do not travel: they are written into the frame rounded as the wire would
// round them (copy_wire_rounded), so the frame is the same whoever owns what.
Image gather(Communicator& comm, const RegionGrid& grid, const std::vector<int>& owner,
             const std::vector<Image>& my_region_images, int root = 0,
             WirePixelFormat format = WirePixelFormat::Float32,
             FragmentEncoding encoding = FragmentEncoding::Dense);

// Collective: every rank's `mine` to `root`, returned there concatenated in rank order (empty
// elsewhere). `sizes_at_root[r]` (read at the root only) is rank r's exact size, or with `at_most`
// a bound on it: dense parts go by gatherv, sparse ones (sizes only their senders know) by one
// point-to-point message from each other rank with a non-zero bound, received into room for the
// bound; the root's own part is not sent. The same messages either way.
std::vector<std::byte> gather_parts(Communicator& comm, std::span<const std::byte> mine,
                                    const std::vector<std::size_t>& sizes_at_root, int root,
                                    bool at_most);

}  // namespace deltacast
