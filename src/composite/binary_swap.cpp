#include "deltacast/binary_swap.h"

#include <cstring>
#include <string>
#include <utility>

namespace deltacast {
namespace {

int largest_power_of_two(int n) {
  int m = 1;
  while (m <= n / 2) m *= 2;
  return m;
}

int log2_of(int m) {
  int k = 0;
  while ((1 << k) < m) ++k;
  return k;
}

// The smallest rect holding both (either may be empty).
Rect bounding(const Rect& a, const Rect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return Rect{std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
              std::max(a.y1, b.y1)};
}

// The two halves of a part, cut across its longer side (x when it is square): front keeps first.
std::pair<Rect, Rect> halves(const Rect& d) {
  if (d.width() >= d.height()) {
    const int x = d.x0 + d.width() / 2;
    return {Rect{d.x0, d.y0, x, d.y1}, Rect{x, d.y0, d.x1, d.y1}};
  }
  const int y = d.y0 + d.height() / 2;
  return {Rect{d.x0, d.y0, d.x1, y}, Rect{d.x0, y, d.x1, d.y1}};
}

// Clipped halves: an empty half is Rect{} so that intersections with it are empty too.
Rect clip(const Rect& r) {
  return r.empty() ? Rect{} : r;
}

// Ranks taking part in the swap rounds, in visibility order: index q of the m is position 2q for
// the e folded pairs' front ranks, q + e after them.
int position_of_index(int q, int extra) {
  return q < extra ? 2 * q : q + extra;
}

// One rank's part in one round, at the position level.
struct Step {
  int partner = -1;   // visibility position, -1 when this rank has no partner this round
  bool front = true;  // this rank's image lies in front of the partner's
  Rect send;          // pixels of this rank's content sent to the partner (may be empty)
  Rect receive;       // pixels of the partner's content received (may be empty)
  Rect keep;          // this rank's own content that stays (may be empty)
};

// Every round's steps for the rank at `me`, from every position's starting content rect, and the
// content rect it ends with.
std::vector<Step> plan_rounds(const Rect& screen, std::vector<Rect> content, int me,
                              Rect* final_content) {
  const int n = static_cast<int>(content.size());
  const int m = largest_power_of_two(n);
  const int extra = n - m;
  std::vector<Step> steps;
  if (extra > 0) {
    Step s;
    if (me < 2 * extra) {
      const int partner = me % 2 == 0 ? me + 1 : me - 1;
      s.partner = partner;
      s.front = me % 2 == 0;
      if (s.front) {
        s.keep = content[static_cast<std::size_t>(me)];
        s.receive = content[static_cast<std::size_t>(partner)];
      } else {
        s.send = content[static_cast<std::size_t>(me)];
      }
    } else {
      s.keep = content[static_cast<std::size_t>(me)];
    }
    steps.push_back(s);
    for (int i = 0; i < extra; ++i) {
      auto& front = content[static_cast<std::size_t>(2 * i)];
      auto& back = content[static_cast<std::size_t>(2 * i + 1)];
      front = bounding(front, back);
      back = Rect{};
    }
  }
  std::vector<Rect> part(static_cast<std::size_t>(m), screen);
  int my_index = -1;
  for (int q = 0; q < m; ++q) {
    if (position_of_index(q, extra) == me) my_index = q;
  }
  for (int k = 0; k < log2_of(m); ++k) {
    std::vector<Rect> next(static_cast<std::size_t>(m));
    Step s;
    for (int q = 0; q < m; ++q) {
      const int mate = q ^ (1 << k);
      const bool front = (q & (1 << k)) == 0;
      const auto [first, second] = halves(part[static_cast<std::size_t>(q)]);
      const Rect kept = clip(front ? first : second), given = clip(front ? second : first);
      const Rect mine = content[static_cast<std::size_t>(position_of_index(q, extra))];
      const Rect theirs = content[static_cast<std::size_t>(position_of_index(mate, extra))];
      if (q == my_index) {
        s.partner = position_of_index(mate, extra);
        s.front = front;
        s.keep = intersect(mine, kept);
        s.send = intersect(mine, given);
        s.receive = intersect(theirs, kept);
      }
      next[static_cast<std::size_t>(q)] = bounding(intersect(mine, kept), intersect(theirs, kept));
      part[static_cast<std::size_t>(q)] = kept;
    }
    for (int q = 0; q < m; ++q) {
      content[static_cast<std::size_t>(position_of_index(q, extra))] =
          next[static_cast<std::size_t>(q)];
    }
    steps.push_back(s);
  }
  *final_content = content[static_cast<std::size_t>(me)];
  return steps;
}

struct RectRecord {
  std::int32_t block, x0, y0, x1, y1;
};

}  // namespace

CompositeScheme parse_composite_scheme(std::string_view text) {
  if (text == "direct") return CompositeScheme::Direct;
  if (text == "binary-swap") return CompositeScheme::BinarySwap;
  throw UserError("compositing scheme '" + std::string(text) +
                  "' is not known: use direct or binary-swap");
}

std::string_view to_string(CompositeScheme scheme) {
  switch (scheme) {
    case CompositeScheme::Direct:
      return "direct";
    case CompositeScheme::BinarySwap:
      return "binary-swap";
  }
  return "unknown";
}

int swap_round_count(int ranks) {
  DELTACAST_CHECK(ranks >= 1);
  const int m = largest_power_of_two(ranks);
  return log2_of(m) + (m == ranks ? 0 : 1);
}

Rect swap_part(const Rect& screen, int ranks, int position) {
  DELTACAST_CHECK(position >= 0 && position < ranks);
  const int m = largest_power_of_two(ranks);
  const int extra = ranks - m;
  if (position < 2 * extra && position % 2 == 1) return Rect{};
  const int q = position < 2 * extra ? position / 2 : position - extra;
  Rect part = screen;
  for (int k = 0; k < log2_of(m); ++k) {
    const auto [first, second] = halves(part);
    part = clip((q & (1 << k)) == 0 ? first : second);
  }
  return part;
}

SwapResult binary_swap(Communicator& comm, const LocalImage& mine, const Rect& screen,
                       const std::vector<int>& visibility_rank, WirePixelFormat format,
                       SwapStats* stats) {
  const int n = comm.size();
  const auto ranks = static_cast<std::size_t>(n);
  DELTACAST_CHECK_EQ(visibility_rank.size(), ranks);
  const Rect my_rect = intersect(mine.image.rect(), screen);

  // Every rank's block and content rect, so every receive's size is known in advance.
  const RectRecord record{mine.block, my_rect.x0, my_rect.y0, my_rect.x1, my_rect.y1};
  std::byte bytes[sizeof record];
  std::memcpy(bytes, &record, sizeof record);
  const std::vector<std::byte> all = comm.allgather(bytes);
  SwapResult result;
  result.positions.assign(ranks, -1);
  std::vector<int> rank_at(ranks, -1);
  std::vector<Rect> content(ranks);
  for (std::size_t r = 0; r < ranks; ++r) {
    RectRecord peer;
    std::memcpy(&peer, all.data() + r * sizeof peer, sizeof peer);
    DELTACAST_CHECK(peer.block >= 0 && peer.block < n);
    const int position = visibility_rank[static_cast<std::size_t>(peer.block)];
    DELTACAST_CHECK(position >= 0 && position < n);
    DELTACAST_CHECK_EQ(rank_at[static_cast<std::size_t>(position)], -1);
    rank_at[static_cast<std::size_t>(position)] = static_cast<int>(r);
    result.positions[r] = position;
    content[static_cast<std::size_t>(position)] = Rect{peer.x0, peer.y0, peer.x1, peer.y1};
  }
  const int me = result.positions[static_cast<std::size_t>(comm.rank())];
  Rect final_content;
  const std::vector<Step> steps = plan_rounds(screen, content, me, &final_content);

  // What this rank holds: its local image rounded to the wire format, then each round's merge.
  Image held(my_rect);
  for (int y = my_rect.y0; y < my_rect.y1; ++y) {
    for (int x = my_rect.x0; x < my_rect.x1; ++x) {
      held.at(x, y) = wire_rounded(mine.image.at(x, y), format);
    }
  }

  SwapStats local;
  local.bytes_to.assign(ranks, 0);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const Step& s = steps[k];
    const int partner = s.partner < 0 ? -1 : rank_at[static_cast<std::size_t>(s.partner)];
    std::vector<std::byte> out;
    std::vector<SendBuffer> sends;
    std::vector<ReceiveSpec> receives;
    if (!s.send.empty()) {
      append_fragment(out, kCompositedBlock, static_cast<int>(k), held, s.send, format);
      sends.push_back(SendBuffer{partner, out});
    }
    if (!s.receive.empty()) {
      receives.push_back(ReceiveSpec{partner, fragment_wire_bytes(s.receive, format)});
    }
    const TrafficCounters before = comm.counters();
    const std::vector<std::vector<std::byte>> got = comm.exchange(sends, receives);
    const TrafficCounters& after = comm.counters();
    SwapRound round;
    round.bytes_sent = after.bytes_sent - before.bytes_sent;
    round.messages_sent = after.messages_sent - before.messages_sent;
    round.bytes_to.assign(ranks, 0);
    for (std::size_t d = 0; d < ranks; ++d) {
      if (d != static_cast<std::size_t>(comm.rank())) {
        round.bytes_to[d] = after.bytes_to[d] - before.bytes_to[d];
      }
    }
    round.pixels_sent = static_cast<std::uint64_t>(s.send.area());

    // The merged content: what stays of this rank's, and the partner's, in visibility order.
    Image merged(bounding(s.keep, s.receive));
    for (int y = s.keep.y0; y < s.keep.y1; ++y) {
      for (int x = s.keep.x0; x < s.keep.x1; ++x) merged.at(x, y) = held.at(x, y);
    }
    if (!s.receive.empty()) {
      DELTACAST_CHECK_EQ(got.size(), std::size_t{1});
      const std::vector<Fragment> fragments = decode_fragments(got[0], format);
      if (fragments.size() != 1 || !(fragments[0].image.rect() == s.receive) ||
          fragments[0].region != static_cast<int>(k)) {
        throw InternalError("binary swap: round " + std::to_string(k) + " from rank " +
                            std::to_string(partner) + " did not carry the expected part");
      }
      const Image& theirs = fragments[0].image;
      for (int y = s.receive.y0; y < s.receive.y1; ++y) {
        for (int x = s.receive.x0; x < s.receive.x1; ++x) {
          Rgba& p = merged.at(x, y);
          p = s.front ? over(p, theirs.at(x, y)) : over(theirs.at(x, y), p);
        }
      }
      local.over_px += static_cast<std::uint64_t>(s.receive.area());
      round.pixels_received = static_cast<std::uint64_t>(s.receive.area());
    }
    held = std::move(merged);
    local.bytes_sent += round.bytes_sent;
    local.messages_sent += round.messages_sent;
    local.pixels_sent += round.pixels_sent;
    local.pixels_received += round.pixels_received;
    for (std::size_t d = 0; d < ranks; ++d) local.bytes_to[d] += round.bytes_to[d];
    local.rounds.push_back(std::move(round));
  }
  DELTACAST_CHECK(held.rect() == final_content);

  const Rect part = swap_part(screen, n, me);
  DELTACAST_CHECK(intersect(final_content, part) == final_content);
  result.part = Image(part);
  for (int y = final_content.y0; y < final_content.y1; ++y) {
    for (int x = final_content.x0; x < final_content.x1; ++x) {
      result.part.at(x, y) = held.at(x, y);
    }
  }
  if (stats != nullptr) *stats = std::move(local);
  return result;
}

Image gather_swap_parts(Communicator& comm, const Rect& screen, const SwapResult& mine, int root,
                        WirePixelFormat format) {
  const int n = comm.size();
  DELTACAST_CHECK_EQ(mine.positions.size(), static_cast<std::size_t>(n));
  const int me = mine.positions[static_cast<std::size_t>(comm.rank())];
  DELTACAST_CHECK(mine.part.rect() == swap_part(screen, n, me));
  std::vector<std::byte> bytes;
  if (!mine.part.empty()) {
    append_fragment(bytes, kCompositedBlock, me, mine.part, mine.part.rect(), format);
  }
  std::vector<std::size_t> counts;
  if (comm.rank() == root) {
    for (int r = 0; r < n; ++r) {
      const Rect part = swap_part(screen, n, mine.positions[static_cast<std::size_t>(r)]);
      counts.push_back(part.empty() ? 0 : fragment_wire_bytes(part, format));
    }
  }
  const std::vector<std::byte> all = comm.gatherv(bytes, counts, root);
  if (comm.rank() != root) return Image{};

  const std::vector<Fragment> parts = decode_fragments(all, format);
  Image frame(screen);
  std::int64_t covered = 0;
  for (const Fragment& f : parts) {
    const Rect expected = f.region >= 0 && f.region < n ? swap_part(screen, n, f.region) : Rect{};
    if (f.block != kCompositedBlock || expected.empty() || !(f.image.rect() == expected)) {
      throw InternalError("gather: a binary-swap part arrived that no rank holds (position " +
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
