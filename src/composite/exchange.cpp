#include "deltacast/exchange.h"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <string>

namespace deltacast {
namespace {

// What every rank learns about every other rank before any pixel moves: 5 int32, native order.
struct RectRecord {
  std::int32_t block, x0, y0, x1, y1;
};

struct PeerRect {
  int block = 0;
  Rect rect;
};

std::vector<PeerRect> allgather_rects(Communicator& comm, const LocalImage& mine) {
  const Rect& r = mine.image.rect();
  const RectRecord record{mine.block, r.x0, r.y0, r.x1, r.y1};
  std::byte bytes[sizeof record];
  std::memcpy(bytes, &record, sizeof record);
  const std::vector<std::byte> all = comm.allgather(bytes);
  std::vector<PeerRect> rects(static_cast<std::size_t>(comm.size()));
  for (std::size_t i = 0; i < rects.size(); ++i) {
    RectRecord peer;
    std::memcpy(&peer, all.data() + i * sizeof peer, sizeof peer);
    rects[i] = PeerRect{peer.block, Rect{peer.x0, peer.y0, peer.x1, peer.y1}};
  }
  return rects;
}

// One fragment a receiver expects from one source.
struct Expected {
  int block = 0;
  int region = 0;
  Rect rect;
};

struct Plan {
  std::vector<std::vector<Expected>> from;  // per source rank; empty for this rank
  std::vector<std::size_t> bytes_from;      // per source rank
};

// bytes_from is exact for dense fragments and an upper bound for sparse ones.
Plan plan_receives(const std::vector<PeerRect>& rects, const RegionGrid& grid,
                   const std::vector<int>& owner, int me, WirePixelFormat format,
                   FragmentEncoding encoding) {
  Plan plan;
  plan.from.resize(rects.size());
  plan.bytes_from.assign(rects.size(), 0);
  for (std::size_t source = 0; source < rects.size(); ++source) {
    if (static_cast<int>(source) == me) continue;
    for (int region : regions_overlapping(grid, rects[source].rect)) {
      if (owner[static_cast<std::size_t>(region)] != me) continue;
      const Rect r = intersect(rects[source].rect, grid.rect(region));
      plan.from[source].push_back(Expected{rects[source].block, region, r});
      plan.bytes_from[source] += fragment_max_bytes(r, format, encoding);
    }
  }
  return plan;
}

void check_received(const std::vector<Fragment>& got, const std::vector<Expected>& expected,
                    int source) {
  const auto mismatch = [&](const std::string& what) {
    throw InternalError("redistribution: fragments from rank " + std::to_string(source) +
                        " differ from the expected set: " + what);
  };
  if (got.size() != expected.size()) {
    mismatch(std::to_string(got.size()) + " received, " + std::to_string(expected.size()) +
             " expected");
  }
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (got[i].block != expected[i].block || got[i].region != expected[i].region ||
        !(got[i].image.rect() == expected[i].rect)) {
      mismatch("fragment " + std::to_string(i) + " is block " + std::to_string(got[i].block) +
               " region " + std::to_string(got[i].region) + ", expected block " +
               std::to_string(expected[i].block) + " region " + std::to_string(expected[i].region));
    }
  }
}

// Sparse parts have sizes only their senders know, and MPI_Alltoallv needs every size at both
// ends: first one alltoallv of a uint64 size to every other rank (n - 1 messages of 8 bytes per
// rank, counted as traffic), then the parts.
std::vector<std::size_t> exchange_part_sizes(Communicator& comm,
                                             const std::vector<std::vector<std::byte>>& out) {
  const std::size_t n = out.size();
  const auto me = static_cast<std::size_t>(comm.rank());
  std::vector<std::uint64_t> sizes;
  std::vector<std::size_t> counts(n, sizeof(std::uint64_t));
  counts[me] = 0;
  for (std::size_t dest = 0; dest < n; ++dest) {
    if (dest != me) sizes.push_back(out[dest].size());
  }
  const std::vector<std::byte> got =
      comm.alltoallv(std::as_bytes(std::span<const std::uint64_t>(sizes)), counts, counts);
  std::vector<std::size_t> bytes_from(n, 0);
  std::size_t i = 0;
  for (std::size_t source = 0; source < n; ++source) {
    if (source == me) continue;
    std::uint64_t size = 0;
    std::memcpy(&size, got.data() + i * sizeof size, sizeof size);
    bytes_from[source] = static_cast<std::size_t>(size);
    ++i;
  }
  return bytes_from;
}

std::vector<std::vector<std::byte>> send_alltoallv(Communicator& comm,
                                                   const std::vector<std::vector<std::byte>>& out,
                                                   std::vector<std::size_t> bytes_from,
                                                   FragmentEncoding encoding) {
  if (encoding == FragmentEncoding::Sparse) {
    const std::vector<std::size_t> bounds = bytes_from;
    bytes_from = exchange_part_sizes(comm, out);
    for (std::size_t s = 0; s < bounds.size(); ++s) {
      DELTACAST_CHECK_LE(bytes_from[s], bounds[s]);
      // Nothing is expected from a rank that has no fragment for this one, and nothing comes.
      DELTACAST_CHECK((bytes_from[s] == 0) == (bounds[s] == 0));
    }
  }
  std::vector<std::size_t> send_counts(out.size());
  std::vector<std::byte> send;
  send.reserve(std::accumulate(out.begin(), out.end(), std::size_t{0},
                               [](std::size_t n, const auto& b) { return n + b.size(); }));
  for (std::size_t dest = 0; dest < out.size(); ++dest) {
    send_counts[dest] = out[dest].size();
    send.insert(send.end(), out[dest].begin(), out[dest].end());
  }
  const std::vector<std::byte> received = comm.alltoallv(send, send_counts, bytes_from);
  std::vector<std::vector<std::byte>> parts(out.size());
  std::size_t offset = 0;
  for (std::size_t source = 0; source < parts.size(); ++source) {
    const auto begin = received.begin() + static_cast<std::ptrdiff_t>(offset);
    parts[source].assign(begin, begin + static_cast<std::ptrdiff_t>(bytes_from[source]));
    offset += bytes_from[source];
  }
  return parts;
}

std::vector<std::vector<std::byte>> send_point_to_point(
    Communicator& comm, const std::vector<std::vector<std::byte>>& out,
    const std::vector<std::size_t>& bytes_from, FragmentEncoding encoding) {
  std::vector<SendBuffer> sends;
  for (std::size_t dest = 0; dest < out.size(); ++dest) {
    if (!out[dest].empty()) sends.push_back(SendBuffer{static_cast<int>(dest), out[dest]});
  }
  std::vector<ReceiveSpec> receives;
  for (std::size_t source = 0; source < bytes_from.size(); ++source) {
    if (bytes_from[source] > 0) {
      receives.push_back(ReceiveSpec{static_cast<int>(source), bytes_from[source],
                                     encoding == FragmentEncoding::Sparse});
    }
  }
  std::vector<std::vector<std::byte>> got = comm.exchange(sends, receives);
  std::vector<std::vector<std::byte>> parts(out.size());
  for (std::size_t i = 0; i < receives.size(); ++i) {
    parts[static_cast<std::size_t>(receives[i].source)] = std::move(got[i]);
  }
  return parts;
}

}  // namespace

ExchangeMethod parse_exchange_method(std::string_view text) {
  return parse_enum(kExchangeMethods, text);
}

std::string_view to_string(ExchangeMethod method) {
  return name_of(kExchangeMethods, method);
}

std::uint64_t pixels_to_send(const Rect& rect, const RegionGrid& grid,
                             const std::vector<int>& owner, int me) {
  std::uint64_t n = 0;
  for (int region : regions_overlapping(grid, rect)) {
    if (owner[static_cast<std::size_t>(region)] != me) {
      n += static_cast<std::uint64_t>(intersect(rect, grid.rect(region)).area());
    }
  }
  return n;
}

std::vector<Fragment> redistribute(Communicator& comm, const LocalImage& mine,
                                   const RegionGrid& grid, const std::vector<int>& owner,
                                   ExchangeMethod method, ExchangeStats* stats,
                                   WirePixelFormat format, FragmentEncoding encoding) {
  const int me = comm.rank();
  const auto ranks = static_cast<std::size_t>(comm.size());
  DELTACAST_CHECK_EQ(owner.size(), static_cast<std::size_t>(grid.count()));
  for (int o : owner) DELTACAST_CHECK(o >= 0 && o < comm.size());
  const Rect& my_rect = mine.image.rect();
  if (!my_rect.empty()) {
    DELTACAST_CHECK_EQ(mine.image.pixels().size(), static_cast<std::size_t>(my_rect.area()));
  }

  const std::vector<PeerRect> rects = allgather_rects(comm, mine);
  DELTACAST_CHECK(rects[static_cast<std::size_t>(me)].rect == my_rect);
  const Plan plan = plan_receives(rects, grid, owner, me, format, encoding);

  ExchangeStats local;
  local.bytes_to.assign(ranks, 0);
  std::vector<Fragment> fragments;
  std::vector<std::vector<std::byte>> out(ranks);
  for (int region : regions_overlapping(grid, my_rect)) {
    const Rect r = intersect(my_rect, grid.rect(region));
    DELTACAST_CHECK(!r.empty());
    const int dest = owner[static_cast<std::size_t>(region)];
    if (dest == me) {
      Fragment kept{mine.block, region, Image(r)};
      copy_wire_rounded(mine.image, r, format, kept.image);
      fragments.push_back(std::move(kept));
      local.bytes_kept_local += fragment_wire_bytes(r, format);
    } else {
      append_fragment(out[static_cast<std::size_t>(dest)], mine.block, region, mine.image, r,
                      format, encoding, &local.active_px_sent);
      local.pixels_sent += static_cast<std::uint64_t>(r.area());
      ++local.fragments_sent;
    }
  }

  const TrafficCounters before = comm.counters();
  const std::vector<std::vector<std::byte>> parts =
      method == ExchangeMethod::Alltoallv
          ? send_alltoallv(comm, out, plan.bytes_from, encoding)
          : send_point_to_point(comm, out, plan.bytes_from, encoding);
  const TrafficCounters& after = comm.counters();
  local.bytes_sent = after.bytes_sent - before.bytes_sent;
  local.messages_sent = after.messages_sent - before.messages_sent;
  for (std::size_t dest = 0; dest < ranks; ++dest) {
    local.bytes_to[dest] = after.bytes_to[dest] - before.bytes_to[dest];
    // Plus the size of the part, with sparse parts through alltoallv (exchange_part_sizes).
    const std::uint64_t sizes = encoding == FragmentEncoding::Sparse &&
                                        method == ExchangeMethod::Alltoallv &&
                                        dest != static_cast<std::size_t>(me)
                                    ? sizeof(std::uint64_t)
                                    : 0;
    DELTACAST_CHECK_EQ(local.bytes_to[dest], std::uint64_t{out[dest].size()} + sizes);
  }

  for (std::size_t source = 0; source < ranks; ++source) {
    if (static_cast<int>(source) == me) continue;
    std::vector<Fragment> got = decode_fragments(parts[source], format);
    check_received(got, plan.from[source], static_cast<int>(source));
    for (Fragment& f : got) {
      local.pixels_received += static_cast<std::uint64_t>(f.image.rect().area());
      fragments.push_back(std::move(f));
    }
  }
  std::stable_sort(fragments.begin(), fragments.end(), [](const Fragment& a, const Fragment& b) {
    return a.region != b.region ? a.region < b.region : a.block < b.block;
  });
  if (stats != nullptr) *stats = std::move(local);
  return fragments;
}

}  // namespace deltacast
