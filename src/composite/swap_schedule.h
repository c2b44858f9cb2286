// The schedule of swap compositing (private to deltacast::composite): the rounds, their groups
// and the part of the screen each position holds after each round.
#pragma once

#include <vector>

#include "deltacast/image.h"
#include "deltacast/swap_composite.h"

namespace deltacast::detail {

// The smallest rect holding both (either may be empty).
Rect hull(const Rect& a, const Rect& b);

// r, or the one empty Rect{} if r is empty.
Rect canonical(const Rect& r);

// One group of a round: positions front to back. A fold group gives its first member the whole
// part and the others nothing.
struct SwapGroup {
  std::vector<int> members;
  bool fold = false;
};
using SwapSchedule = std::vector<std::vector<SwapGroup>>;  // rounds of groups

// The pieces of a group's part, one per member.
std::vector<Rect> pieces(const Rect& d, const SwapGroup& g);

// The rounds of `choice` (binary swap or radix-k) over n positions.
SwapSchedule swap_schedule(const CompositeChoice& choice, int n);

// Every position's part after every round of `rounds`.
std::vector<Rect> final_parts(const Rect& screen, const SwapSchedule& rounds, int n);

}  // namespace deltacast::detail
