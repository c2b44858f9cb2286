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
  std::vector<std::byte> bytes;
  if (!mine.part.empty()) {
    append_fragment(bytes, kCompositedBlock, me, mine.part, mine.part.rect(), format, encoding);
  }
  std::vector<std::size_t> counts;
  if (comm.rank() == root) {
    for (int position : mine.positions) {
      const Rect& part = parts[static_cast<std::size_t>(position)];
      counts.push_back(part.empty() ? 0 : fragment_max_bytes(part, format, encoding));
    }
  }
  const std::vector<std::byte> all =
      gather_parts(comm, bytes, counts, root, encoding == FragmentEncoding::Sparse);
  if (comm.rank() != root) return Image{};

  Image frame(screen);
  std::int64_t covered = 0;
  for (const Fragment& f : decode_fragments(all, format)) {
    const Rect expected =
        f.region >= 0 && f.region < n ? parts[static_cast<std::size_t>(f.region)] : Rect{};
    if (f.block != kCompositedBlock || expected.empty() || !(f.image.rect() == expected)) {
      throw InternalError("gather: a composited part arrived that no rank holds (position " +
                          std::to_string(f.region) + ")");
    }
    const Rect& r = f.image.rect();
    covered += r.area();
    for (int y = r.y0; y < r.y1; ++y) {
      for (int x = r.x0; x < r.x1; ++x) frame.at(x, y) = f.image.at(x, y);
    }
  }
  DELTACAST_CHECK_EQ(covered, screen.area());
  return frame;
}

}  // namespace deltacast
