#include <string>

#include "deltacast/gather.h"
#include "deltacast/swap_composite.h"
#include "swap_schedule.h"

namespace deltacast {

Image gather_swap_parts(Communicator& comm, const Rect& screen, const CompositeChoice& choice,
                        const SwapResult& mine, int root, WirePixelFormat format,
                        FragmentEncoding encoding) {
  const int n = comm.size();
  DELTACAST_CHECK_EQ(mine.positions.size(), static_cast<std::size_t>(n));
  const std::vector<Rect> parts = detail::final_parts(screen, detail::swap_schedule(choice, n), n);
  const int me = mine.positions[static_cast<std::size_t>(comm.rank())];
  DELTACAST_CHECK(mine.part.rect() == parts[static_cast<std::size_t>(me)]);
  const bool is_root = comm.rank() == root;
  // The root's own part goes into the frame as it would arrive, without a wire round trip.
  std::vector<std::byte> bytes;
  if (!is_root && !mine.part.empty()) {
    append_fragment(bytes, kCompositedBlock, me, mine.part, mine.part.rect(), format, encoding);
  }
  std::vector<std::size_t> counts;
  if (is_root) {
    for (int rank = 0; rank < n; ++rank) {
      const Rect& part =
          parts[static_cast<std::size_t>(mine.positions[static_cast<std::size_t>(rank)])];
      counts.push_back(part.empty() || rank == root ? 0
                                                    : fragment_max_bytes(part, format, encoding));
    }
  }
  const std::vector<std::byte> all =
      gather_parts(comm, bytes, counts, root, encoding == FragmentEncoding::Sparse);
  if (!is_root) return Image{};

  Image frame(screen);
  copy_wire_rounded(mine.part, mine.part.rect(), format, frame);
  std::int64_t covered = mine.part.rect().area();
  for (const Fragment& f : decode_fragments(all, format)) {
    const Rect expected =
        f.region >= 0 && f.region < n ? parts[static_cast<std::size_t>(f.region)] : Rect{};
    if (f.block != kCompositedBlock || f.region == me || expected.empty() ||
        !(f.image.rect() == expected)) {
      throw InternalError("gather: a composited part arrived that no rank holds (position " +
                          std::to_string(f.region) + ")");
    }
    covered += f.image.rect().area();
    // Decoded, so already in the wire's values: a copy.
    copy_wire_rounded(f.image, f.image.rect(), WirePixelFormat::Float32, frame);
  }
  DELTACAST_CHECK_EQ(covered, screen.area());
  return frame;
}

}  // namespace deltacast
