// Redistribution of the local images to the owners of the screen regions (paper Sec. 4.3.2, 5).
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "deltacast/communicator.h"
#include "deltacast/enum_names.h"
#include "deltacast/image.h"
#include "deltacast/regions.h"
#include "deltacast/wire_format.h"

namespace deltacast {

enum class ExchangeMethod {
  Alltoallv,     // one MPI_Alltoallv carrying every rank's fragments for every owner
  PointToPoint,  // one non-blocking message per (sender, owner) pair that shares a fragment
};

inline constexpr EnumTable<ExchangeMethod, 2> kExchangeMethods{
    "exchange method",
    {{{ExchangeMethod::Alltoallv, "alltoallv"}, {ExchangeMethod::PointToPoint, "p2p"}}}};

// Pixels of `rect` (a rank's local image) in regions other ranks own: what redistribute() packs
// for the wire (ExchangeStats::pixels_sent). Pure, so a rank knows it before the exchange.
std::uint64_t pixels_to_send(const Rect& rect, const RegionGrid& grid,
                             const std::vector<int>& owner, int me);

// "alltoallv" | "p2p"; anything else throws UserError naming the value.
ExchangeMethod parse_exchange_method(std::string_view text);
std::string_view to_string(ExchangeMethod method);

// What one rank's redistribution moved. Only the fragments count here, not the small allgather of
// rectangles that precedes them; bytes are wire bytes in the exchange's pixel format (32-byte
// header + wire_pixel_bytes(format) per pixel, wire_format.h; sparse: the runs and active pixels).
struct ExchangeStats {
  std::uint64_t bytes_sent = 0;        // to other ranks, read from the communicator's counters
  std::uint64_t messages_sent = 0;     // to other ranks, ditto
  std::uint64_t bytes_kept_local = 0;  // wire size of the fragments for this rank's own regions
  std::uint64_t pixels_sent = 0;       // pixels in the fragments sent to other ranks (packed)
  std::uint64_t active_px_sent = 0;    // of those, the ones a sparse fragment carries (dense: all)
  std::uint64_t pixels_received = 0;   // pixels in the fragments from other ranks (unpacked)
  std::uint64_t fragments_sent = 0;
  std::vector<std::uint64_t> bytes_to;  // bytes to each destination rank (size() entries; own = 0)
};

// Collective. Every rank passes its local image (rect already clipped to the screen or not: only
// the part inside the screen is sent), the same grid and the same owner table (size grid.count(),
// values in [0, size())). Each rank sends each owner the non-empty intersections of its rect with
// that owner's regions and keeps those for its own regions; an allgather of the rectangles first
// tells every receiver exactly which (block, region, rect) fragments to expect, and a received set
// that differs throws InternalError. Returns this rank's fragments sorted by (region, block);
// both methods return identical fragments. `stats` may be null.
//
// Pixels travel in `format` (every rank must pass the same one) and come back as float32 holding
// exactly wire_rounded(pixel, format). The fragments a rank keeps for its own regions are rounded
// the same way, so the composited frame does not depend on which rank owns which region.
//
// With `encoding` Sparse (every rank passes the same) each fragment carries only its active
// pixels (wire_format.h); the fragments and the frame are bit for bit the dense ones. The same
// messages go to the same ranks; only their sizes change, which receivers do not know: p2p posts
// each receive with room for the dense-plus-runs bound and reads the size that arrived (no extra
// message), alltoallv first exchanges the parts' sizes (one 8-byte message to every other rank,
// counted in bytes_sent and messages_sent). bytes_kept_local stays the dense size.
std::vector<Fragment> redistribute(Communicator& comm, const LocalImage& mine,
                                   const RegionGrid& grid, const std::vector<int>& owner,
                                   ExchangeMethod method, ExchangeStats* stats,
                                   WirePixelFormat format = WirePixelFormat::Float32,
                                   FragmentEncoding encoding = FragmentEncoding::Dense);

}  // namespace deltacast
