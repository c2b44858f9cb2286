#include "deltacast/swap_composite.h"

#include <bit>
#include <charconv>
#include <cstring>
#include <string>
#include <utility>

#include "deltacast/gather.h"

namespace deltacast {
namespace {

// The smallest rect holding both (either may be empty).
Rect hull(const Rect& a, const Rect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return Rect{std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
              std::max(a.y1, b.y1)};
}

Rect canonical(const Rect& r) {
  return r.empty() ? Rect{} : r;
}

// One group of a round: positions front to back. A fold group gives its first member the whole
// part and the others nothing.
struct Group {
  std::vector<int> members;
  bool fold = false;
};
using Round = std::vector<Group>;

// The pieces of a group's part, one per member.
std::vector<Rect> pieces(const Rect& d, const Group& g) {
  const auto k = static_cast<std::int64_t>(g.members.size());
  std::vector<Rect> out(static_cast<std::size_t>(k));
  if (g.fold) {
    out[0] = canonical(d);
    return out;
  }
  const bool across_x = d.width() >= d.height();
  const std::int64_t length = across_x ? d.width() : d.height();
  for (std::int64_t t = 0; t < k; ++t) {
    const auto lo = static_cast<int>(t * length / k), hi = static_cast<int>((t + 1) * length / k);
    Rect r = d;
    if (across_x) {
      r.x0 = d.x0 + lo;
      r.x1 = d.x0 + hi;
    } else {
      r.y0 = d.y0 + lo;
      r.y1 = d.y0 + hi;
    }
    out[static_cast<std::size_t>(t)] = canonical(r);
  }
  return out;
}

int largest_power_of_two(int n) {
  int m = 1;
  while (m <= n / 2) m *= 2;
  return m;
}

// Radix-k rounds over `count` participants, participant q being position position_of(q).
template <class F>
void radix_rounds(const std::vector<int>& factors, int count, F position_of,
                  std::vector<Round>& rounds) {
  int stride = 1;
  for (int k : factors) {
    Round round;
    for (int q = 0; q < count; ++q) {
      if ((q / stride) % k != 0) continue;
      Group g;
      for (int j = 0; j < k; ++j) g.members.push_back(position_of(q + j * stride));
      round.push_back(std::move(g));
    }
    rounds.push_back(std::move(round));
    stride *= k;
  }
  DELTACAST_CHECK_EQ(stride, count);
}

std::vector<Round> schedule(const CompositeChoice& choice, int n) {
  DELTACAST_CHECK(n >= 1);
  std::vector<Round> rounds;
  if (choice.scheme == CompositeScheme::RadixK) {
    check_composite_choice(choice, n);
    const std::vector<int> factors = choice.factors.empty() ? radix_k_factors(n) : choice.factors;
    radix_rounds(
        factors, n, [](int q) { return q; }, rounds);
  } else {
    DELTACAST_CHECK(choice.scheme == CompositeScheme::BinarySwap);
    const int m = largest_power_of_two(n);
    const int extra = n - m;
    if (extra > 0) {
      Round fold;
      for (int i = 0; i < extra; ++i) fold.push_back(Group{{2 * i, 2 * i + 1}, true});
      rounds.push_back(std::move(fold));
    }
    const std::vector<int> twos(
        static_cast<std::size_t>(std::countr_zero(static_cast<unsigned>(m))), 2);
    radix_rounds(
        twos, m, [extra](int q) { return q < extra ? 2 * q : q + extra; }, rounds);
  }
  return rounds;
}

// Every position's part after every round of `rounds`.
std::vector<Rect> final_parts(const Rect& screen, const std::vector<Round>& rounds, int n) {
  std::vector<Rect> part(static_cast<std::size_t>(n), canonical(screen));
  for (const Round& round : rounds) {
    for (const Group& g : round) {
      const std::vector<Rect> p = pieces(part[static_cast<std::size_t>(g.members[0])], g);
      for (std::size_t j = 0; j < g.members.size(); ++j) {
        part[static_cast<std::size_t>(g.members[j])] = p[j];
      }
    }
  }
  return part;
}

// This rank's share of one round.
struct Step {
  std::vector<int> members;   // the group, front to back (empty: idle this round)
  std::size_t me = 0;         // this rank's index in it
  std::vector<Rect> send;     // per member: this rank's content in that member's piece
  std::vector<Rect> receive;  // per member: that member's content in this rank's piece
};

struct RectRecord {
  std::int32_t block, x0, y0, x1, y1;
};

}  // namespace

CompositeChoice parse_composite_choice(std::string_view text) {
  const auto refuse = [&](const std::string& why) {
    throw UserError("compositing scheme '" + std::string(text) + "' " + why +
                    ": use direct, binary-swap, radix-k or radix-k:K1,K2,... (factors >= 2 whose "
                    "product is the rank count)");
  };
  if (text == "direct") return {CompositeScheme::Direct, {}};
  if (text == "binary-swap") return {CompositeScheme::BinarySwap, {}};
  if (text == "radix-k") return {CompositeScheme::RadixK, {}};
  constexpr std::string_view prefix = "radix-k:";
  if (text.substr(0, prefix.size()) != prefix) refuse("is not known");
  CompositeChoice choice{CompositeScheme::RadixK, {}};
  std::string_view rest = text.substr(prefix.size());
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    int k = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), k);
    if (item.empty() || ec != std::errc{} || end != item.data() + item.size() || k < 2) {
      refuse("has a factor '" + std::string(item) + "' that is not an integer >= 2");
    }
    choice.factors.push_back(k);
    if (choice.factors.size() > 64) refuse("has more than 64 factors");
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  return choice;
}

std::string to_string(const CompositeChoice& choice) {
  switch (choice.scheme) {
    case CompositeScheme::Direct:
      return "direct";
    case CompositeScheme::BinarySwap:
      return "binary-swap";
    case CompositeScheme::RadixK: {
      std::string s = "radix-k";
      for (std::size_t i = 0; i < choice.factors.size(); ++i) {
        s.push_back(i == 0 ? ':' : ',');
        s.append(std::to_string(choice.factors[i]));
      }
      return s;
    }
  }
  return "unknown";
}

std::vector<int> radix_k_factors(int ranks) {
  DELTACAST_CHECK(ranks >= 1);
  constexpr int kTarget = 8;
  std::vector<int> factors;
  int left = ranks;
  while (left > 1) {
    int k = 0;
    if (left % kTarget == 0) {
      k = kTarget;
    } else {
      for (int f = kTarget - 1; f >= 2 && k == 0; --f) {
        if (left % f == 0) k = f;
      }
      for (int f = kTarget + 1; k == 0; ++f) {
        if (left % f == 0) k = f;
      }
    }
    factors.push_back(k);
    left /= k;
  }
  return factors;
}

CompositeChoice resolved_composite(const CompositeChoice& choice, int ranks) {
  CompositeChoice c = choice;
  if (c.scheme == CompositeScheme::RadixK && c.factors.empty()) c.factors = radix_k_factors(ranks);
  return c;
}

void check_composite_choice(const CompositeChoice& choice, int ranks) {
  if (choice.scheme != CompositeScheme::RadixK || choice.factors.empty()) return;
  long long product = 1;
  for (int k : choice.factors) {
    product *= k;
    if (product > ranks) break;
  }
  if (product != ranks) {
    throw UserError(
        "--composite " + to_string(choice) + ": the factors multiply to " +
        (product > ranks ? "more than " + std::to_string(ranks) : std::to_string(product)) +
        " but there are " + std::to_string(ranks) + " ranks: give factors >= 2 whose product is " +
        std::to_string(ranks) + ", or radix-k alone");
  }
}

int swap_round_count(const CompositeChoice& choice, int ranks) {
  if (choice.scheme == CompositeScheme::Direct) return 0;
  return static_cast<int>(schedule(choice, ranks).size());
}

Rect swap_part(const Rect& screen, const CompositeChoice& choice, int ranks, int position) {
  DELTACAST_CHECK(position >= 0 && position < ranks);
  return final_parts(screen, schedule(choice, ranks), ranks)[static_cast<std::size_t>(position)];
}

SwapResult swap_composite(Communicator& comm, const LocalImage& mine, const Rect& screen,
                          const std::vector<int>& visibility_rank, const CompositeChoice& choice,
                          WirePixelFormat format, SwapStats* stats, FragmentEncoding encoding,
                          const std::function<void(const SwapRound&)>& after_merge) {
  const int n = comm.size();
  const auto ranks = static_cast<std::size_t>(n);
  DELTACAST_CHECK_EQ(visibility_rank.size(), ranks);
  const Rect my_rect = intersect(mine.image.rect(), screen);
  const std::vector<Round> rounds = schedule(choice, n);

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
    content[static_cast<std::size_t>(position)] =
        canonical(Rect{peer.x0, peer.y0, peer.x1, peer.y1});
  }
  const int me = result.positions[static_cast<std::size_t>(comm.rank())];

  // What this rank holds: its local image rounded to the wire format, then each round's merge.
  Image held(my_rect);
  for (int y = my_rect.y0; y < my_rect.y1; ++y) {
    for (int x = my_rect.x0; x < my_rect.x1; ++x) {
      held.at(x, y) = wire_rounded(mine.image.at(x, y), format);
    }
  }

  SwapStats local;
  local.bytes_to.assign(ranks, 0);
  std::vector<Rect> part(ranks, canonical(screen));
  for (std::size_t k = 0; k < rounds.size(); ++k) {
    // Every position's content and part after this round; this rank's step in it.
    Step step;
    std::vector<Rect> next_content = content;
    for (const Group& g : rounds[k]) {
      const Rect common = part[static_cast<std::size_t>(g.members[0])];
      for (int member : g.members)
        DELTACAST_CHECK(part[static_cast<std::size_t>(member)] == common);
      const std::vector<Rect> p = pieces(common, g);
      for (std::size_t j = 0; j < g.members.size(); ++j) {
        const auto pj = static_cast<std::size_t>(g.members[j]);
        Rect merged;
        for (int other : g.members) {
          merged = hull(merged, intersect(content[static_cast<std::size_t>(other)], p[j]));
        }
        next_content[pj] = merged;
        part[pj] = p[j];
        if (g.members[j] != me) continue;
        step.members = g.members;
        step.me = j;
        for (std::size_t t = 0; t < g.members.size(); ++t) {
          step.send.push_back(intersect(content[pj], p[t]));
          step.receive.push_back(intersect(content[static_cast<std::size_t>(g.members[t])], p[j]));
        }
      }
    }

    std::vector<std::vector<std::byte>> out(step.members.size());
    std::vector<SendBuffer> sends;
    std::vector<ReceiveSpec> receives;
    std::vector<std::size_t> received_from;  // member index of each receive
    std::uint64_t active_px = 0;
    for (std::size_t t = 0; t < step.members.size(); ++t) {
      if (t == step.me) continue;
      const int peer = rank_at[static_cast<std::size_t>(step.members[t])];
      if (!step.send[t].empty()) {
        append_fragment(out[t], kCompositedBlock, static_cast<int>(k), held, step.send[t], format,
                        encoding, &active_px);
        sends.push_back(SendBuffer{peer, out[t]});
      }
      if (!step.receive[t].empty()) {
        receives.push_back(ReceiveSpec{peer, fragment_max_bytes(step.receive[t], format, encoding),
                                       encoding == FragmentEncoding::Sparse});
        received_from.push_back(t);
      }
    }
    const TrafficCounters before = comm.counters();
    const std::vector<std::vector<std::byte>> got = comm.exchange(sends, receives);
    const TrafficCounters& after = comm.counters();
    SwapRound round;
    round.active_px_sent = active_px;
    round.bytes_sent = after.bytes_sent - before.bytes_sent;
    round.messages_sent = after.messages_sent - before.messages_sent;
    round.bytes_to.assign(ranks, 0);
    for (std::size_t d = 0; d < ranks; ++d) {
      if (d != static_cast<std::size_t>(comm.rank())) {
        round.bytes_to[d] = after.bytes_to[d] - before.bytes_to[d];
      }
    }

    if (!step.members.empty()) {
      const PhaseClock merge_clock(comm);
      // The pieces of this rank's part, front to back: its own from `held`, the others received.
      std::vector<Image> theirs(step.members.size());
      for (std::size_t i = 0; i < receives.size(); ++i) {
        const std::size_t t = received_from[i];
        std::vector<Fragment> f = decode_fragments(got[i], format);
        if (f.size() != 1 || !(f[0].image.rect() == step.receive[t]) ||
            f[0].region != static_cast<int>(k)) {
          throw InternalError("swap compositing: round " + std::to_string(k) + " from rank " +
                              std::to_string(receives[i].source) +
                              " did not carry the expected piece");
        }
        theirs[t] = std::move(f[0].image);
        round.pixels_received += static_cast<std::uint64_t>(step.receive[t].area());
      }
      Image merged(next_content[static_cast<std::size_t>(me)]);
      for (std::size_t t = 0; t < step.members.size(); ++t) {
        if (t != step.me) round.pixels_sent += static_cast<std::uint64_t>(step.send[t].area());
        const Rect& r = step.receive[t];  // this rank's own for t == me
        const Image& source = t == step.me ? held : theirs[t];
        round.over_px += static_cast<std::uint64_t>(r.area());
        for (int y = r.y0; y < r.y1; ++y) {
          for (int x = r.x0; x < r.x1; ++x) {
            Rgba& p = merged.at(x, y);
            p = over(p, source.at(x, y));
          }
        }
      }
      held = std::move(merged);
      round.merge = merge_clock.elapsed();
      if (after_merge) after_merge(round);
      round.merge.wall_s = merge_clock.elapsed().wall_s;
    }
    content = std::move(next_content);
    local.over_px += round.over_px;
    local.merge.cpu_s += round.merge.cpu_s;
    local.merge.wall_s += round.merge.wall_s;
    local.bytes_sent += round.bytes_sent;
    local.messages_sent += round.messages_sent;
    local.pixels_sent += round.pixels_sent;
    local.active_px_sent += round.active_px_sent;
    local.pixels_received += round.pixels_received;
    for (std::size_t d = 0; d < ranks; ++d) local.bytes_to[d] += round.bytes_to[d];
    local.rounds.push_back(std::move(round));
  }
  const Rect& final_content = content[static_cast<std::size_t>(me)];
  DELTACAST_CHECK(held.rect() == final_content);
  const Rect my_part = part[static_cast<std::size_t>(me)];
  DELTACAST_CHECK(intersect(final_content, my_part) == final_content);
  result.part = Image(my_part);
  for (int y = final_content.y0; y < final_content.y1; ++y) {
    for (int x = final_content.x0; x < final_content.x1; ++x) {
      result.part.at(x, y) = held.at(x, y);
    }
  }
  if (stats != nullptr) *stats = std::move(local);
  return result;
}

Image gather_swap_parts(Communicator& comm, const Rect& screen, const CompositeChoice& choice,
                        const SwapResult& mine, int root, WirePixelFormat format,
                        FragmentEncoding encoding) {
  const int n = comm.size();
  DELTACAST_CHECK_EQ(mine.positions.size(), static_cast<std::size_t>(n));
  const std::vector<Rect> parts = final_parts(screen, schedule(choice, n), n);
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
