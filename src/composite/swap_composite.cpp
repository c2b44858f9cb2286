// The rounds of swap compositing: every rank's place in the visibility order, then per round the
// pieces sent and received and the merge of this rank's part.
#include "deltacast/swap_composite.h"

#include <cstring>
#include <string>
#include <utility>

#include "swap_schedule.h"

namespace deltacast {
namespace {

using detail::canonical;
using detail::SwapGroup;

struct RectRecord {
  std::int32_t block, x0, y0, x1, y1;
};

// Where every rank stands in the visibility order and what it holds at first.
struct Places {
  std::vector<int> position_of;  // per rank
  std::vector<int> rank_at;      // per position
  std::vector<Rect> content;     // per position: the bounding rect of what it holds
};

// One allgather of every rank's block and content rect, so every receive's size is known in
// advance.
Places place_ranks(Communicator& comm, int block, const Rect& my_rect,
                   const std::vector<int>& visibility_rank) {
  const int n = comm.size();
  const auto ranks = static_cast<std::size_t>(n);
  const RectRecord record{block, my_rect.x0, my_rect.y0, my_rect.x1, my_rect.y1};
  std::byte bytes[sizeof record];
  std::memcpy(bytes, &record, sizeof record);
  const std::vector<std::byte> all = comm.allgather(bytes);
  Places p;
  p.position_of.assign(ranks, -1);
  p.rank_at.assign(ranks, -1);
  p.content.resize(ranks);
  for (std::size_t r = 0; r < ranks; ++r) {
    RectRecord peer;
    std::memcpy(&peer, all.data() + r * sizeof peer, sizeof peer);
    DELTACAST_CHECK(peer.block >= 0 && peer.block < n);
    const int position = visibility_rank[static_cast<std::size_t>(peer.block)];
    DELTACAST_CHECK(position >= 0 && position < n);
    DELTACAST_CHECK_EQ(p.rank_at[static_cast<std::size_t>(position)], -1);
    p.rank_at[static_cast<std::size_t>(position)] = static_cast<int>(r);
    p.position_of[r] = position;
    p.content[static_cast<std::size_t>(position)] =
        canonical(Rect{peer.x0, peer.y0, peer.x1, peer.y1});
  }
  return p;
}

// This rank's share of one round.
struct Step {
  std::vector<int> members;   // the group, front to back (empty: idle this round)
  std::size_t me = 0;         // this rank's index in it
  std::vector<Rect> send;     // per member: this rank's content in that member's piece
  std::vector<Rect> receive;  // per member: that member's content in this rank's piece
};

// Moves every position's part and content (next_content) on by one round; returns the step of
// position `me` in it.
Step plan_round(const std::vector<SwapGroup>& round, int me, const std::vector<Rect>& content,
                std::vector<Rect>& next_content, std::vector<Rect>& part) {
  Step step;
  next_content = content;
  for (const SwapGroup& g : round) {
    const Rect common = part[static_cast<std::size_t>(g.members[0])];
    for (int member : g.members) DELTACAST_CHECK(part[static_cast<std::size_t>(member)] == common);
    const std::vector<Rect> p = detail::pieces(common, g);
    for (std::size_t j = 0; j < g.members.size(); ++j) {
      const auto pj = static_cast<std::size_t>(g.members[j]);
      Rect merged;
      for (int other : g.members) {
        merged = detail::hull(merged, intersect(content[static_cast<std::size_t>(other)], p[j]));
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
  return step;
}

// The messages of one step: the encoded pieces this rank sends and the ones it expects.
struct Messages {
  std::vector<std::vector<std::byte>> out;  // per member (the send buffers' storage)
  std::vector<SendBuffer> sends;
  std::vector<ReceiveSpec> receives;
  std::vector<std::size_t> received_from;  // member index of each receive
  std::uint64_t active_px = 0;
};

void encode_step(const Step& step, int round, const Image& held, const std::vector<int>& rank_at,
                 WirePixelFormat format, FragmentEncoding encoding, Messages& m) {
  m.out.resize(step.members.size());
  for (std::size_t t = 0; t < step.members.size(); ++t) {
    if (t == step.me) continue;
    const int peer = rank_at[static_cast<std::size_t>(step.members[t])];
    if (!step.send[t].empty()) {
      append_fragment(m.out[t], kCompositedBlock, round, held, step.send[t], format, encoding,
                      &m.active_px);
      m.sends.push_back(SendBuffer{peer, m.out[t]});
    }
    if (!step.receive[t].empty()) {
      m.receives.push_back(ReceiveSpec{peer, fragment_max_bytes(step.receive[t], format, encoding),
                                       encoding == FragmentEncoding::Sparse});
      m.received_from.push_back(t);
    }
  }
}

// The traffic of one round: the communicator's counters after it less those before it.
void count_traffic(const TrafficCounters& before, const TrafficCounters& after, int my_rank,
                   std::size_t ranks, SwapRound& round) {
  round.bytes_sent = after.bytes_sent - before.bytes_sent;
  round.messages_sent = after.messages_sent - before.messages_sent;
  round.bytes_to.assign(ranks, 0);
  for (std::size_t d = 0; d < ranks; ++d) {
    if (d != static_cast<std::size_t>(my_rank)) {
      round.bytes_to[d] = after.bytes_to[d] - before.bytes_to[d];
    }
  }
}

// The pieces of this rank's part composited front to back: its own from `held`, the others
// decoded from `got`. Returns the merged image over `merged_rect`.
Image merge_step(const Step& step, int round_index, const Messages& m,
                 const std::vector<std::vector<std::byte>>& got, const Image& held,
                 const Rect& merged_rect, WirePixelFormat format, SwapRound& round) {
  std::vector<Image> theirs(step.members.size());
  for (std::size_t i = 0; i < m.receives.size(); ++i) {
    const std::size_t t = m.received_from[i];
    std::vector<Fragment> f = decode_fragments(got[i], format);
    if (f.size() != 1 || !(f[0].image.rect() == step.receive[t]) || f[0].region != round_index) {
      throw InternalError("swap compositing: round " + std::to_string(round_index) + " from rank " +
                          std::to_string(m.receives[i].source) +
                          " did not carry the expected piece");
    }
    theirs[t] = std::move(f[0].image);
    round.pixels_received += static_cast<std::uint64_t>(step.receive[t].area());
  }
  Image merged(merged_rect);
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
  return merged;
}

void add_round(SwapRound round, SwapStats& total) {
  total.over_px += round.over_px;
  total.merge.cpu_s += round.merge.cpu_s;
  total.merge.wall_s += round.merge.wall_s;
  total.bytes_sent += round.bytes_sent;
  total.messages_sent += round.messages_sent;
  total.pixels_sent += round.pixels_sent;
  total.active_px_sent += round.active_px_sent;
  total.pixels_received += round.pixels_received;
  for (std::size_t d = 0; d < total.bytes_to.size(); ++d) total.bytes_to[d] += round.bytes_to[d];
  total.rounds.push_back(std::move(round));
}

// src's pixels inside `rect`, each rounded to the wire format.
Image wire_rounded_copy(const Image& src, const Rect& rect, WirePixelFormat format) {
  Image out(rect);
  copy_wire_rounded(src, rect, format, out);
  return out;
}

}  // namespace

SwapResult swap_composite(Communicator& comm, const LocalImage& mine, const Rect& screen,
                          const std::vector<int>& visibility_rank, const CompositeChoice& choice,
                          WirePixelFormat format, SwapStats* stats, FragmentEncoding encoding,
                          const std::function<void(const SwapRound&)>& after_merge) {
  const int n = comm.size();
  const auto ranks = static_cast<std::size_t>(n);
  DELTACAST_CHECK_EQ(visibility_rank.size(), ranks);
  const Rect my_rect = intersect(mine.image.rect(), screen);
  const detail::SwapSchedule rounds = detail::swap_schedule(choice, n);
  Places places = place_ranks(comm, mine.block, my_rect, visibility_rank);
  std::vector<Rect>& content = places.content;
  const int me = places.position_of[static_cast<std::size_t>(comm.rank())];

  // What this rank holds: its local image rounded to the wire format, then each round's merge.
  Image held = wire_rounded_copy(mine.image, my_rect, format);
  SwapStats local;
  local.bytes_to.assign(ranks, 0);
  std::vector<Rect> part(ranks, canonical(screen));
  for (std::size_t k = 0; k < rounds.size(); ++k) {
    std::vector<Rect> next_content;
    const Step step = plan_round(rounds[k], me, content, next_content, part);
    Messages messages;
    encode_step(step, static_cast<int>(k), held, places.rank_at, format, encoding, messages);
    const TrafficCounters before = comm.counters();
    const std::vector<std::vector<std::byte>> got =
        comm.exchange(messages.sends, messages.receives);
    SwapRound round;
    round.active_px_sent = messages.active_px;
    count_traffic(before, comm.counters(), comm.rank(), ranks, round);
    if (!step.members.empty()) {
      const PhaseClock merge_clock(comm);
      held = merge_step(step, static_cast<int>(k), messages, got, held,
                        next_content[static_cast<std::size_t>(me)], format, round);
      round.merge = merge_clock.elapsed();
      if (after_merge) after_merge(round);
      round.merge.wall_s = merge_clock.elapsed().wall_s;
    }
    content = std::move(next_content);
    add_round(std::move(round), local);
  }
  const Rect& final_content = content[static_cast<std::size_t>(me)];
  DELTACAST_CHECK(held.rect() == final_content);
  const Rect my_part = part[static_cast<std::size_t>(me)];
  DELTACAST_CHECK(intersect(final_content, my_part) == final_content);
  SwapResult result;
  result.positions = std::move(places.position_of);
  result.part = Image(my_part);
  for (int y = final_content.y0; y < final_content.y1; ++y) {
    for (int x = final_content.x0; x < final_content.x1; ++x) {
      result.part.at(x, y) = held.at(x, y);
    }
  }
  if (stats != nullptr) *stats = std::move(local);
  return result;
}

}  // namespace deltacast
