// Binary-swap compositing (Ma et al. 1994) of the ranks' local images, and the gather of the
// parts of the frame it leaves on every rank.
//
// The ranks take part in the order of their blocks' visibility positions (visibility.h), not in
// rank order: at every merge the two images are adjacent intervals of that order, so the front one
// is composited over the back one and the frame is the front-to-back over() of every block, as
// direct send composites it. With n ranks, m the largest power of two <= n and e = n - m, a fold
// round comes first: the ranks at positions 2i + 1 (i < e) send their whole local image to the
// rank at position 2i, the one just in front of them, which composites it behind its own; then m
// ranks swap in log2(m) rounds. In round k the ranks whose indices among the m differ in bit k
// pair up: both hold the same part of the screen (the whole screen at first), cut in two halves
// across its longer side; the front one keeps the first half, the back one the second, each sends
// the other the pixels of its content rectangle inside the half it gives up, and composites what
// it receives. Content rectangles (the bounding rectangle of what a rank holds, starting from its
// local image's rect) are known to every rank from one allgather of the local rects, so every
// receive has its exact size in advance and an empty part is not sent at all.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "deltacast/communicator.h"
#include "deltacast/image.h"
#include "deltacast/wire_format.h"

namespace deltacast {

enum class CompositeScheme {
  Direct,      // redistribution of interleaved regions to their owners, then composite (paper)
  BinarySwap,  // binary swap in visibility order, extra ranks folded in first
};

// "direct" | "binary-swap"; anything else throws UserError naming the value and the choices.
CompositeScheme parse_composite_scheme(std::string_view text);
std::string_view to_string(CompositeScheme scheme);

// What one rank moved in one round (the fold round, when there is one, is round 0). Bytes and
// messages are read from the communicator's counters; bytes_to has size() entries.
struct SwapRound {
  std::uint64_t bytes_sent = 0;
  std::uint64_t messages_sent = 0;
  std::uint64_t pixels_sent = 0;
  std::uint64_t pixels_received = 0;
  std::vector<std::uint64_t> bytes_to;
};

struct SwapStats {
  std::vector<SwapRound> rounds;  // swap_round_count(size()) entries, the same on every rank
  std::uint64_t over_px = 0;      // over() calls of this rank's merges
  // Sums over the rounds.
  std::uint64_t bytes_sent = 0, messages_sent = 0, pixels_sent = 0, pixels_received = 0;
  std::vector<std::uint64_t> bytes_to;
};

// Rounds of a binary swap over `ranks` ranks: log2 of the largest power of two <= ranks, plus one
// fold round when ranks is not a power of two.
int swap_round_count(int ranks);

// The part of `screen` that the rank at visibility position `position` holds after the swap (the
// same function every rank and the gather use). Ranks folded into their front neighbour hold an
// empty rect. Together the parts tile the screen.
Rect swap_part(const Rect& screen, int ranks, int position);

// This rank's part of the frame after the swap.
struct SwapResult {
  std::vector<int> positions;  // visibility position of every rank
  Image part;  // covers swap_part(screen, size(), positions[rank()]); transparent where empty
};

// Collective. `visibility_rank[b]` is the front-to-back position of block b (every rank passes the
// same table, one entry per rank's block). Pixels travel in `format` and the local image is
// rounded to it first, so the frame does not depend on which rank keeps which pixels. `stats`
// may be null.
SwapResult binary_swap(Communicator& comm, const LocalImage& mine, const Rect& screen,
                       const std::vector<int>& visibility_rank, WirePixelFormat format,
                       SwapStats* stats);

// Collective. Every rank passes its SwapResult; returns the frame (rect `screen`) at `root`, an
// empty Image elsewhere. Each part travels as one fragment in `format`; the root checks it
// received exactly the parts swap_part() gives (InternalError otherwise).
Image gather_swap_parts(Communicator& comm, const Rect& screen, const SwapResult& mine, int root,
                        WirePixelFormat format);

}  // namespace deltacast
