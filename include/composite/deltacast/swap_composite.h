// Compositing in rounds of the ranks' local images: binary swap (Ma et al. 1994) and radix-k
// (Peterka et al. 2009), and the gather of the parts of the frame they leave on the ranks.
//
// The ranks take part in the order of their blocks' visibility positions (visibility.h), not in
// rank order: every group of a round joins adjacent intervals of that order and composites them
// front to back, so the frame is the front-to-back over() of every block, as direct send
// composites it (over() is associative, not commutative). In a round, the members of a group all
// hold the same part of the screen (the whole screen at first); it is cut into one piece per
// member across its longer side, the j-th member from the front keeps the j-th piece, sends every
// other member the pixels of its content rectangle inside that member's piece, and composites the
// pieces it receives with its own in visibility order. Content rectangles (the bounding rectangle
// of what a rank holds, starting from its local image's rect) are known to every rank from one
// allgather of the local rects, so every receive has its exact size (dense) or a bound on it
// (sparse) in advance and a piece outside every content rectangle is not sent at all.
//
// radix-k:K1,...,Kr (product n): round i groups the ranks whose positions differ only in the i-th
// digit of the mixed-radix number with digits K1, K2, ... (the first round neighbours, the next
// blocks of K1, ...). Without factors they are chosen as IceT does: 8 while 8 divides what is
// left, else the largest factor below 8, else the smallest above it.
// binary-swap: with m the largest power of two <= n and e = n - m, a fold round comes first: the
// rank at position 2i + 1 (i < e) sends its whole local image to the one at 2i, just in front of
// it; then the m others run radix-k with factors 2 (log2(m) rounds).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "deltacast/communicator.h"
#include "deltacast/image.h"
#include "deltacast/timers.h"
#include "deltacast/wire_format.h"

namespace deltacast {

enum class CompositeScheme {
  Direct,      // redistribution of interleaved regions to their owners, then composite (paper)
  BinarySwap,  // binary swap in visibility order, extra ranks folded in first
  RadixK,      // radix-k in visibility order
};

struct CompositeChoice {
  CompositeScheme scheme = CompositeScheme::Direct;
  std::vector<int> factors;  // radix-k's factors as given; empty = chosen for the rank count
};

// "direct" | "binary-swap" | "radix-k" | "radix-k:K1,K2,..." (each K an integer >= 2); anything
// else throws UserError naming the value and what is accepted.
CompositeChoice parse_composite_choice(std::string_view text);
std::string to_string(const CompositeChoice& choice);

// IceT's choice of factors for `ranks` (>= 1; none for 1 rank).
std::vector<int> radix_k_factors(int ranks);

// `choice` with radix-k's factors filled in for `ranks` when none were given.
CompositeChoice resolved_composite(const CompositeChoice& choice, int ranks);

// Throws UserError unless the choice can run on `ranks` ranks (radix-k's factors multiply to it).
void check_composite_choice(const CompositeChoice& choice, int ranks);

// Rounds of the scheme on `ranks` ranks (0 for direct).
int swap_round_count(const CompositeChoice& choice, int ranks);

// The part of `screen` the rank at visibility position `position` holds after the rounds (empty
// for a rank folded into another). Together the parts tile the screen.
Rect swap_part(const Rect& screen, const CompositeChoice& choice, int ranks, int position);

// What one rank moved in one round. Bytes and messages are read from the communicator's
// counters; bytes_to has size() entries.
struct SwapRound {
  std::uint64_t over_px = 0;  // over() calls of this round's merge
  PhaseTime merge;            // decoding the pieces received and compositing them (and after_merge)
  std::uint64_t bytes_sent = 0;
  std::uint64_t messages_sent = 0;
  std::uint64_t pixels_sent = 0;
  std::uint64_t active_px_sent = 0;  // of pixels_sent, those the sparse messages carry (dense: all)
  std::uint64_t pixels_received = 0;
  std::vector<std::uint64_t> bytes_to;
};

struct SwapStats {
  std::vector<SwapRound> rounds;  // swap_round_count() entries, the same on every rank
  std::uint64_t over_px = 0;      // over() calls: one per pixel of every piece merged
  PhaseTime merge;                // the rounds' merges, summed: the rest of their time is network
  // Sums over the rounds.
  std::uint64_t bytes_sent = 0, messages_sent = 0, pixels_sent = 0, active_px_sent = 0,
                pixels_received = 0;
  std::vector<std::uint64_t> bytes_to;
};

// This rank's part of the frame after the rounds.
struct SwapResult {
  std::vector<int> positions;  // visibility position of every rank
  Image part;  // covers swap_part(screen, ..., positions[rank()]); transparent where empty
};

// Collective; `choice` is binary swap or radix-k, checked for size(). `visibility_rank[b]` is the
// front-to-back position of block b (every rank passes the same table, one entry per rank's
// block). Pixels travel in `format` and the local image is rounded to it first, so the frame does
// not depend on which rank keeps which pixels. `stats` may be null.
// With `encoding` Sparse each piece carries only its active pixels (wire_format.h): the same
// messages between the same ranks, each received into room for its bound and read at the size
// that arrived (no extra message); the result is bit for bit the dense one.
// `after_merge`, when given, is called after each round in which this rank merged, with that
// round's counts and its merge's time so far (the frame loop injects the node's compute for the
// merge there under SMPI, between the rounds where it happens); its own time is the merge's too.
SwapResult swap_composite(Communicator& comm, const LocalImage& mine, const Rect& screen,
                          const std::vector<int>& visibility_rank, const CompositeChoice& choice,
                          WirePixelFormat format, SwapStats* stats,
                          FragmentEncoding encoding = FragmentEncoding::Dense,
                          const std::function<void(const SwapRound&)>& after_merge = {});

// Collective. Every rank passes its SwapResult; returns the frame (rect `screen`) at `root`, an
// empty Image elsewhere. Each part travels as one fragment in `format` and `encoding` (gather.h's
// gather_parts); the root checks it received exactly the parts swap_part() gives (InternalError
// otherwise).
Image gather_swap_parts(Communicator& comm, const Rect& screen, const CompositeChoice& choice,
                        const SwapResult& mine, int root, WirePixelFormat format,
                        FragmentEncoding encoding = FragmentEncoding::Dense);

}  // namespace deltacast
