// Redistribution, compositing and gather on every rank count ctest runs, against a naive serial
// compositor; plus the MPI communicator's collectives and traffic counters. Each test's verdict
// is collected from every rank (tests/mpi/mpi_test_main.h).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "deltacast/collective.h"
#include "deltacast/compositing.h"
#include "deltacast/exchange.h"
#include "deltacast/gather.h"
#include "deltacast/regions.h"
#include "deltacast/swap_composite.h"
#include "mpi_test_main.h"

namespace deltacast {
namespace {

// The checks of one test: each failed one is a failure of the test on this rank, with its text.
class Verdict {
 public:
  void expect(bool ok, const std::string& what) {
    if (!ok) ADD_FAILURE() << what;
  }
};

// Deterministic in the seed alone (mt19937_64's output sequence is fixed by the standard; the
// standard distributions are not, so values are made from raw outputs).
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  float unit() { return static_cast<float>(engine_() >> 40) / 16777216.0f; }
  int in(int lo, int hi) {  // [lo, hi]
    return lo + static_cast<int>(engine_() % static_cast<std::uint64_t>(hi - lo + 1));
  }

 private:
  std::mt19937_64 engine_;
};

// The synthetic local image of `rank`: some empty, some running off the screen (clipped).
LocalImage synthetic_image(int rank, int width_px, int height_px, std::uint64_t seed,
                           double extent) {
  Random rng(seed * 1000003u + static_cast<std::uint64_t>(rank));
  LocalImage local{rank, Image{}};
  if (rank % 5 == 3) return local;
  const int w = std::max(1, static_cast<int>(extent * width_px * (0.5 + double{rng.unit()})));
  const int h = std::max(1, static_cast<int>(extent * height_px * (0.5 + double{rng.unit()})));
  const int x0 = rng.in(-w / 2, width_px - w / 2);
  const int y0 = rng.in(-h / 2, height_px - h / 2);
  const Rect rect = intersect(Rect{x0, y0, x0 + w, y0 + h}, Rect{0, 0, width_px, height_px});
  local.image = Image(rect);
  for (Rgba& p : local.image.pixels()) {
    p.a = rng.unit();
    p.r = rng.unit() * p.a;
    p.g = rng.unit() * p.a;
    p.b = rng.unit() * p.a;
  }
  return local;
}

// A shared random front-to-back order of the blocks: composite() must follow any order given.
std::vector<int> synthetic_visibility_rank(int blocks, std::uint64_t seed) {
  std::vector<int> order(static_cast<std::size_t>(blocks));
  std::iota(order.begin(), order.end(), 0);
  Random rng(seed + 77);
  for (std::size_t i = order.size(); i > 1; --i) {
    std::swap(order[i - 1], order[static_cast<std::size_t>(rng.in(0, static_cast<int>(i) - 1))]);
  }
  std::vector<int> rank(order.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    rank[static_cast<std::size_t>(order[i])] = static_cast<int>(i);
  return rank;
}

struct Case {
  int width_px, height_px, region_px;
  Assignment assignment;
  std::uint64_t seed;
  std::string name() const {
    std::ostringstream s;
    s << width_px << "x" << height_px << " region " << region_px << " " << to_string(assignment)
      << " seed " << seed;
    return s.str();
  }
};

bool same_fragments(const std::vector<Fragment>& a, const std::vector<Fragment>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].block != b[i].block || a[i].region != b[i].region ||
        !(a[i].image.rect() == b[i].image.rect()) || a[i].image.pixels() != b[i].image.pixels()) {
      return false;
    }
  }
  return true;
}

// Bytes per pixel of each format, written out here rather than asked of the library.
std::uint64_t counted_pixel_bytes(WirePixelFormat format) {
  switch (format) {
    case WirePixelFormat::Float32:
      return 16;
    case WirePixelFormat::Half:
      return 8;
    case WirePixelFormat::Unorm8:
      return 4;
  }
  return 0;
}

// Error of one channel of one fragment after the wire, for channels in [0, 1]: half keeps 11
// significant bits, so below 1 the error is at most half an ulp of [0.5, 1), 2^-12; unorm8
// rounds to steps of 1/255, at most 1/510 plus half a float ulp.
double channel_error_bound(WirePixelFormat format) {
  switch (format) {
    case WirePixelFormat::Float32:
      return 0;
    case WirePixelFormat::Half:
      return 0x1p-12;
    case WirePixelFormat::Unorm8:
      return 1.0 / 510.0 + 0x1p-25;
  }
  return 0;
}

// How the per-fragment error d accumulates over the n fragments composited at a pixel. The
// frame is C = sum_i c_i T_i with T_i = prod_{j<i} (1 - a_j). Replace the exact fragments by the
// rounded ones one at a time, front to back: changing fragment m alone, with the ones in front
// already rounded (transmittance T' in [0, 1], as rounded alphas stay in [0, 1]) and the ones
// behind exact (their composite B in [0, 1]), changes
//   colour by T' (dc_m - da_m B), at most 2d (d for the backmost fragment, where B = 0);
//   alpha  by T' da_m (1 - B_a),  at most d.
// So colour is within (2n - 1) d and alpha within n d. The colour bound is reached when a
// fragment's colour rounds up and its alpha rounds down in front of a bright opaque back, so
// n d alone does not bound colour. Float32 compositing adds its own rounding on top.
constexpr double kFloatSlack = 1e-6;

// A pixel is empty on the wire when all four channels come back +0 (its bytes in the format are
// all zero: no other value of any format decodes to +0).
bool empty_on_wire(const Rgba& p, WirePixelFormat format) {
  const Rgba q = wire_rounded(p, format);
  for (float c : {q.r, q.g, q.b, q.a}) {
    if (std::bit_cast<std::uint32_t>(c) != 0) return false;
  }
  return true;
}

// The sparse size of the fragment of `image` inside `r`, from its pixels: header, run pair count,
// one pair per run of active pixels plus one when the rect ends with an empty run, the active
// pixels.
std::uint64_t counted_sparse_bytes(const Image& image, const Rect& r, WirePixelFormat format) {
  std::uint64_t active = 0, active_runs = 0;
  bool previous_active = false, last_empty = false;
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) {
      const bool a = !empty_on_wire(image.at(x, y), format);
      if (a) ++active;
      if (a && !previous_active) ++active_runs;
      previous_active = a;
      last_empty = !a;
    }
  }
  const std::uint64_t pairs = active_runs + (last_empty ? 1 : 0);
  return kFragmentHeaderBytes + 4 + 8 * pairs + counted_pixel_bytes(format) * active;
}

// The synthetic image with holes: whole rows, a diagonal band and single pixels made transparent,
// -0 kept in one channel of a few (not empty in float32), and faint pixels that only the small
// formats round to empty.
LocalImage with_holes(LocalImage local) {
  const Rect& r = local.image.rect();
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) {
      Rgba& p = local.image.at(x, y);
      const int k = (3 * x + 5 * y) % 11;
      if (y % 4 == 1 || k < 4) p = Rgba{};
      if (k == 5) p = Rgba{-0.0f, 0, 0, 0};
      if (k == 6) p = Rgba{1e-7f, 0, 0, 1e-7f};
    }
  }
  return local;
}

// Sparse fragments: bit for bit the dense ones, and the bytes counted from the pixels.
void check_sparse(Communicator& comm, const Case& c, WirePixelFormat format, Verdict& v) {
  const int me = comm.rank(), n = comm.size();
  const RegionGrid grid = make_region_grid(c.width_px, c.height_px, c.region_px);
  const std::vector<int> owner = assign_regions(grid, n, c.assignment, c.seed);
  const LocalImage mine = with_holes(synthetic_image(me, c.width_px, c.height_px, c.seed, 0.4));
  std::uint64_t expected_bytes = 0, expected_messages = 0, empty_px = 0, sent_px = 0;
  std::vector<std::uint64_t> to(static_cast<std::size_t>(n), 0);
  for (int region = 0; region < grid.count(); ++region) {
    const Rect r = intersect(mine.image.rect(), grid.rect(region));
    const int o = owner[static_cast<std::size_t>(region)];
    if (r.empty() || o == me) continue;
    to[static_cast<std::size_t>(o)] += counted_sparse_bytes(mine.image, r, format);
    sent_px += static_cast<std::uint64_t>(r.area());
    for (int y = r.y0; y < r.y1; ++y) {
      for (int x = r.x0; x < r.x1; ++x) empty_px += empty_on_wire(mine.image.at(x, y), format);
    }
  }
  for (std::uint64_t b : to) {
    expected_bytes += b;
    expected_messages += b > 0 ? 1 : 0;
  }
  ExchangeStats dense_stats;
  const std::vector<Fragment> dense =
      redistribute(comm, mine, grid, owner, ExchangeMethod::PointToPoint, &dense_stats, format);
  for (ExchangeMethod method : {ExchangeMethod::Alltoallv, ExchangeMethod::PointToPoint}) {
    const std::string what = c.name() + " sparse " + std::string(to_string(method)) + " " +
                             std::string(to_string(format));
    // alltoallv first sends every other rank the size of its part, 8 bytes each.
    const bool sizes = method == ExchangeMethod::Alltoallv && n > 1;
    ExchangeStats stats;
    const std::vector<Fragment> sparse =
        redistribute(comm, mine, grid, owner, method, &stats, format, FragmentEncoding::Sparse);
    v.expect(same_fragments(dense, sparse), what + ": fragments differ from the dense ones");
    const std::uint64_t want =
        expected_bytes + (sizes ? 8u * static_cast<std::uint64_t>(n - 1) : 0);
    v.expect(stats.bytes_sent == want, what + ": bytes sent " + std::to_string(stats.bytes_sent) +
                                           " vs counted " + std::to_string(want));
    v.expect(
        stats.messages_sent == (sizes ? static_cast<std::uint64_t>(n - 1) : 0) + expected_messages,
        what + ": messages sent");
    v.expect(stats.pixels_sent == dense_stats.pixels_sent, what + ": pixels sent");
    v.expect(stats.bytes_kept_local == dense_stats.bytes_kept_local, what + ": bytes kept local");
  }
  // The gather of the composited regions, sparse: the dense frame bit for bit, and from a non-root
  // rank the bytes counted from its regions' pixels.
  const std::vector<Image> regions =
      composite(dense, regions_of(owner, me), grid, synthetic_visibility_rank(n, c.seed), nullptr);
  std::uint64_t gather_expected = 0;
  for (const Image& region : regions) {
    gather_expected += counted_sparse_bytes(region, region.rect(), format);
  }
  const Image dense_frame = gather(comm, grid, owner, regions, 0, format);
  const std::uint64_t before = comm.counters().bytes_sent;
  const Image sparse_frame =
      gather(comm, grid, owner, regions, 0, format, FragmentEncoding::Sparse);
  const std::uint64_t gather_sent = comm.counters().bytes_sent - before;
  v.expect(gather_sent == (me == 0 ? 0 : gather_expected),
           c.name() + " sparse gather: bytes sent " + std::to_string(gather_sent) + " vs counted " +
               std::to_string(gather_expected));
  if (me == 0) {
    v.expect(sparse_frame.rect() == dense_frame.rect() &&
                 std::memcmp(sparse_frame.pixels().data(), dense_frame.pixels().data(),
                             dense_frame.pixels().size() * sizeof(Rgba)) == 0,
             c.name() + " sparse gather: frame differs from the dense one");
  }
  // The holes must matter: a fair share of the pixels sent are empty, and with regions of 16 px
  // and more (runs long enough to pay for their pairs) sparse sends less than dense.
  if (sent_px >= 100) {
    v.expect(4 * empty_px >= sent_px, c.name() + ": too few empty pixels in the sparse case");
    if (c.region_px >= 16) {
      v.expect(expected_bytes < dense_stats.bytes_sent, c.name() + ": sparse not smaller");
    }
  }
}

void check_case(Communicator& comm, const Case& c, WirePixelFormat format, Verdict& v) {
  const int me = comm.rank(), n = comm.size();
  const RegionGrid grid = make_region_grid(c.width_px, c.height_px, c.region_px);
  const std::vector<int> owner = assign_regions(grid, n, c.assignment, c.seed);
  const LocalImage mine = synthetic_image(me, c.width_px, c.height_px, c.seed, 0.4);
  const std::vector<int> visibility = synthetic_visibility_rank(n, c.seed);

  // Bytes this rank must send, counted from the rects over every region, not through the
  // library's region enumeration.
  const std::uint64_t pixel_bytes = counted_pixel_bytes(format);
  std::vector<std::uint64_t> expected_to(static_cast<std::size_t>(n), 0);
  std::uint64_t expected_pixels = 0, expected_local = 0;
  for (int region = 0; region < grid.count(); ++region) {
    const Rect r = intersect(mine.image.rect(), grid.rect(region));
    if (r.empty()) continue;
    const int o = owner[static_cast<std::size_t>(region)];
    const std::uint64_t bytes =
        kFragmentHeaderBytes + pixel_bytes * static_cast<std::uint64_t>(r.area());
    if (o == me) {
      expected_local += bytes;
    } else {
      expected_to[static_cast<std::size_t>(o)] += bytes;
      expected_pixels += static_cast<std::uint64_t>(r.area());
    }
  }
  const std::uint64_t expected_bytes =
      std::accumulate(expected_to.begin(), expected_to.end(), std::uint64_t{0});
  const auto expected_messages = static_cast<std::uint64_t>(
      std::count_if(expected_to.begin(), expected_to.end(), [](std::uint64_t b) { return b > 0; }));

  std::vector<Fragment> first;
  for (ExchangeMethod method : {ExchangeMethod::Alltoallv, ExchangeMethod::PointToPoint}) {
    const std::string what =
        c.name() + " " + std::string(to_string(method)) + " " + std::string(to_string(format));
    ExchangeStats stats;
    std::vector<Fragment> fragments = redistribute(comm, mine, grid, owner, method, &stats, format);
    v.expect(stats.bytes_sent == expected_bytes,
             what + ": bytes sent " + std::to_string(stats.bytes_sent) + " vs counted " +
                 std::to_string(expected_bytes));
    v.expect(stats.bytes_to == expected_to, what + ": per-destination bytes");
    v.expect(stats.messages_sent == expected_messages, what + ": messages sent");
    v.expect(stats.pixels_sent == expected_pixels, what + ": pixels sent");
    v.expect(pixels_to_send(mine.image.rect(), grid, owner, me) == expected_pixels,
             what + ": pixels_to_send");
    std::uint64_t received = 0, all_fragments = 0;
    for (const Fragment& f : fragments) {
      const auto area = static_cast<std::uint64_t>(f.image.rect().area());
      all_fragments += area;
      if (f.block != mine.block) received += area;
    }
    v.expect(stats.pixels_received == received, what + ": pixels received");
    v.expect(stats.bytes_kept_local == expected_local, what + ": bytes kept local");
    if (method == ExchangeMethod::Alltoallv) {
      first = std::move(fragments);
    } else {
      v.expect(same_fragments(first, fragments), what + ": fragments differ from alltoallv's");
    }

    CompositeStats cs;
    const std::vector<Image> regions =
        composite(method == ExchangeMethod::Alltoallv ? first : fragments, regions_of(owner, me),
                  grid, visibility, &cs);
    v.expect(cs.over_px == all_fragments, what + ": over() calls");
    const Image frame = gather(comm, grid, owner, regions, 0);
    // Gathered in the wire format, the frame is the float frame rounded through that format.
    const Image frame_in_format = gather(comm, grid, owner, regions, 0, format);
    if (me != 0) {
      v.expect(frame.empty(), what + ": non-root gather result not empty");
      continue;
    }
    bool same_rounding = frame_in_format.rect() == frame.rect();
    for (std::size_t i = 0; same_rounding && i < frame.pixels().size(); ++i) {
      same_rounding = frame_in_format.pixels()[i] == wire_rounded(frame.pixels()[i], format);
    }
    v.expect(same_rounding, what + ": frame gathered in the wire format is not the rounded frame");
    // The oracles: every rank's image regenerated and blended per pixel front to back, once as
    // rendered and once rounded through the format (which the exchange must match to float
    // rounding); and how many fragments cover each pixel.
    std::vector<int> order(static_cast<std::size_t>(n));
    for (int b = 0; b < n; ++b)
      order[static_cast<std::size_t>(visibility[static_cast<std::size_t>(b)])] = b;
    Image oracle(grid.screen()), rounded_oracle(grid.screen());
    std::vector<int> depth(oracle.pixels().size(), 0);
    for (int b : order) {
      const LocalImage other = synthetic_image(b, c.width_px, c.height_px, c.seed, 0.4);
      const Rect& r = other.image.rect();
      for (int y = r.y0; y < r.y1; ++y) {
        for (int x = r.x0; x < r.x1; ++x) {
          oracle.at(x, y) = over(oracle.at(x, y), other.image.at(x, y));
          rounded_oracle.at(x, y) =
              over(rounded_oracle.at(x, y), wire_rounded(other.image.at(x, y), format));
          ++depth[oracle.offset(x, y)];
        }
      }
    }
    v.expect(frame.rect() == grid.screen(), what + ": frame rect");
    if (!(frame.rect() == grid.screen())) continue;
    const double d = channel_error_bound(format);
    double worst_rounded = 0, worst_excess = 0;
    int max_depth = 0;
    for (std::size_t i = 0; i < oracle.pixels().size(); ++i) {
      const Rgba& p = frame.pixels()[i];
      const Rgba& q = oracle.pixels()[i];
      const Rgba& w = rounded_oracle.pixels()[i];
      const double k = depth[i];
      max_depth = std::max(max_depth, depth[i]);
      const double colour_bound = k == 0 ? 0 : (2 * k - 1) * d + kFloatSlack;
      const double alpha_bound = k * d + kFloatSlack;
      const auto excess = [](float a, float b, double bound) {
        return std::abs(double{a} - double{b}) - bound;
      };
      worst_excess =
          std::max({worst_excess, excess(p.r, q.r, colour_bound), excess(p.g, q.g, colour_bound),
                    excess(p.b, q.b, colour_bound), excess(p.a, q.a, alpha_bound)});
      worst_rounded =
          std::max({worst_rounded, double{std::abs(p.r - w.r)}, double{std::abs(p.g - w.g)},
                    double{std::abs(p.b - w.b)}, double{std::abs(p.a - w.a)}});
    }
    v.expect(worst_excess <= 0,
             what + ": frame exceeds the error bound against the serial oracle by " +
                 std::to_string(worst_excess) + " (up to " + std::to_string(max_depth) +
                 " fragments a pixel)");
    v.expect(worst_rounded <= kFloatSlack,
             what + ": frame differs from the rounded serial oracle by " +
                 std::to_string(worst_rounded));
  }
}

void check_communicator(Communicator& comm, Verdict& v) {
  const int me = comm.rank(), n = comm.size();
  const auto un = static_cast<std::uint64_t>(n);
  v.expect(comm.allreduce(std::uint64_t(me), ReduceOp::Sum) == un * (un - 1) / 2, "allreduce sum");
  v.expect(comm.allreduce(double(me) + 0.5, ReduceOp::Min) == 0.5, "allreduce min");
  v.expect(comm.allreduce(double(me), ReduceOp::Max) == double(n - 1), "allreduce max");
  v.expect(comm.all_agree(true), "all_agree(true)");
  v.expect(!comm.all_agree(me != n - 1), "all_agree with one rank false");

  comm.reset_counters();
  const std::byte record[4] = {std::byte(me), std::byte(1), std::byte(2), std::byte(3)};
  const std::vector<std::byte> all = comm.allgather(record);
  bool ok = all.size() == 4u * un;
  for (int r = 0; ok && r < n; ++r) ok = all[4u * static_cast<std::size_t>(r)] == std::byte(r);
  v.expect(ok, "allgather");
  v.expect(comm.counters().bytes_sent == 4 * (un - 1), "allgather bytes counted");
  v.expect(comm.counters().messages_sent == un - 1, "allgather messages counted");
  v.expect(comm.counters().bytes_to_self == 4, "allgather self bytes counted");

  // gatherv: rank r sends r+1 bytes of value r.
  std::vector<std::byte> part(static_cast<std::size_t>(me + 1), std::byte(me));
  std::vector<std::size_t> counts;
  for (int r = 0; r < n; ++r) counts.push_back(static_cast<std::size_t>(r + 1));
  const std::vector<std::byte> gathered =
      comm.gatherv(part, me == 0 ? counts : std::vector<std::size_t>{}, 0);
  if (me == 0) {
    std::vector<std::byte> expected;
    for (int r = 0; r < n; ++r)
      expected.insert(expected.end(), static_cast<std::size_t>(r + 1), std::byte(r));
    v.expect(gathered == expected, "gatherv at root");
  } else {
    v.expect(gathered.empty(), "gatherv elsewhere");
  }

  std::byte value[3] = {std::byte(me), std::byte(me), std::byte(me)};
  comm.broadcast(value, n - 1);
  v.expect(value[0] == std::byte(n - 1) && value[2] == std::byte(n - 1), "broadcast");

  // alltoallv: rank s sends (s + d) % 3 bytes of value s to rank d.
  std::vector<std::size_t> send_counts, recv_counts;
  std::vector<std::byte> send;
  for (int d = 0; d < n; ++d) {
    send_counts.push_back(static_cast<std::size_t>((me + d) % 3));
    send.insert(send.end(), send_counts.back(), std::byte(me));
    recv_counts.push_back(static_cast<std::size_t>((d + me) % 3));
  }
  const std::vector<std::byte> received = comm.alltoallv(send, send_counts, recv_counts);
  std::vector<std::byte> expected;
  for (int s = 0; s < n; ++s)
    expected.insert(expected.end(), recv_counts[static_cast<std::size_t>(s)], std::byte(s));
  v.expect(received == expected, "alltoallv");

  // exchange around a ring, two messages to the right neighbour.
  comm.reset_counters();
  const int right = (me + 1) % n, left = (me + n - 1) % n;
  const std::vector<std::byte> a(5, std::byte(me)), b(2, std::byte(me + 100));
  const SendBuffer sends[] = {{right, a}, {right, b}};
  const ReceiveSpec receives[] = {{left, 5}, {left, 2}};
  const auto got = comm.exchange(sends, receives);
  v.expect(got.size() == 2 && got[0] == std::vector<std::byte>(5, std::byte(left)) &&
               got[1] == std::vector<std::byte>(2, std::byte(left + 100)),
           "exchange ring");
  const bool alone = n == 1;
  v.expect(comm.counters().bytes_sent == (alone ? 0u : 7u), "exchange bytes counted");
  v.expect(comm.counters().bytes_to_self == (alone ? 7u : 0u), "exchange self bytes counted");
  v.expect(comm.counters().bytes_to[static_cast<std::size_t>(right)] == 7, "exchange bytes_to");
}

TEST(ExchangeMpi, CommunicatorCollectivesAndCounters) {
  Verdict v;
  check_communicator(mpi_test::world(), v);
}

TEST(ExchangeMpi, AgreedErrorsCarryTheLowestFailingRanksMessage) {
  Communicator& comm = mpi_test::world();
  const int n = comm.size();
  EXPECT_EQ(agreed(comm, [&] { return comm.rank() + 1; }), comm.rank() + 1);
  // Every rank from the middle on fails, each with its own message: every rank hears the first.
  const int first = n / 2;
  try {
    (void)agreed(comm, [&] {
      if (comm.rank() >= first) throw UserError("rank " + std::to_string(comm.rank()) + " failed");
      return 0;
    });
    ADD_FAILURE() << "no rank threw";
  } catch (const AgreedUserError& e) {
    EXPECT_EQ(std::string(e.what()), "rank " + std::to_string(first) + " failed");
  }
  // Same-sized typed records to the root, in rank order.
  const std::uint64_t mine[2] = {static_cast<std::uint64_t>(comm.rank()), 7};
  const std::vector<std::uint64_t> all =
      gather_to_root(comm, std::span<const std::uint64_t>(mine), 0);
  if (comm.rank() == 0) {
    ASSERT_EQ(all.size(), 2 * static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) {
      EXPECT_EQ(all[2 * static_cast<std::size_t>(r)], static_cast<std::uint64_t>(r));
      EXPECT_EQ(all[2 * static_cast<std::size_t>(r) + 1], 7u);
    }
  } else {
    EXPECT_TRUE(all.empty());
  }
}

// The root's output that fails (a runtime error, as a full disk gives) reaches every rank as an
// AgreedRunError with its message, a user error as an AgreedUserError; work that succeeds
// everywhere throws nowhere.
TEST(ExchangeMpi, AgreedRunCarriesTheRootsFailureAndItsKind) {
  Communicator& comm = mpi_test::world();
  const bool root = comm.rank() == kRoot;
  int ran = 0;
  agreed_run(comm, [&] { ++ran; });
  EXPECT_EQ(ran, 1);
  try {
    agreed_run(comm, [&] {
      if (root) throw std::runtime_error("cannot write f.exr: No space left on device");
    });
    ADD_FAILURE() << "no rank threw";
  } catch (const AgreedRunError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write f.exr: No space left on device");
  }
  try {
    agreed_run(comm, [&] {
      if (root) throw UserError("f.exr names a folder");
    });
    ADD_FAILURE() << "no rank threw";
  } catch (const AgreedUserError& e) {
    EXPECT_EQ(std::string(e.what()), "f.exr names a folder");
  }
}

TEST(ExchangeMpi, EveryCaseMatchesTheSerialCompositor) {
  Communicator* comm = &mpi_test::world();
  Verdict v;
  std::vector<Case> cases;
  std::uint64_t seed = 1;
  for (const auto& [w, h] : {std::pair{64, 48}, std::pair{61, 37}}) {
    for (int px : {1, 5, 16, 100}) {
      for (Assignment a : {Assignment::Interleaved, Assignment::Random, Assignment::Contiguous}) {
        cases.push_back(Case{w, h, px, a, seed++});
      }
    }
  }
  for (WirePixelFormat format :
       {WirePixelFormat::Float32, WirePixelFormat::Half, WirePixelFormat::Unorm8}) {
    for (const Case& c : cases) {
      check_case(*comm, c, format, v);
      check_sparse(*comm, c, format, v);
    }
  }
}

TEST(ExchangeMpi, ZeroPixelsMoveTheSameBytes) {
  // A frame of zero pixels (the paper's redistribution-only test program) moves the same bytes.
  Communicator* comm = &mpi_test::world();
  Verdict v;
  {
    const RegionGrid grid{64, 64, 8};
    const auto owner = assign_regions(grid, comm->size(), Assignment::Random, 5);
    LocalImage zeros = synthetic_image(comm->rank(), 64, 64, 5, 0.4);
    LocalImage real = zeros;
    for (Rgba& p : zeros.image.pixels()) p = Rgba{};
    ExchangeStats s0, s1;
    redistribute(*comm, zeros, grid, owner, ExchangeMethod::PointToPoint, &s0);
    redistribute(*comm, real, grid, owner, ExchangeMethod::PointToPoint, &s1);
    v.expect(s0.bytes_sent == s1.bytes_sent && s0.bytes_to == s1.bytes_to,
             "zero-pixel redistribution moves the same bytes");
  }
}

TEST(ExchangeMpi, RadixKOfTheRankCountIsDirectSend) {
  Communicator* comm = &mpi_test::world();
  Verdict v;
  // Radix-k with the single factor n is direct send of n regions: on a screen of n squares side
  // by side its strips are the regions, the j-th from the front owned by the rank at position j
  // (here the blocks in reverse order), so every rank sends the same bytes in the same messages
  // and the frames are identical (the same over() calls in the same order).
  {
    const int n = comm->size();
    const RegionGrid grid{8 * n, 8, 8};
    std::vector<int> visibility(static_cast<std::size_t>(n)), owner(static_cast<std::size_t>(n));
    for (int b = 0; b < n; ++b) {
      visibility[static_cast<std::size_t>(b)] = n - 1 - b;
      owner[static_cast<std::size_t>(n - 1 - b)] = b;
    }
    const LocalImage mine = synthetic_image(comm->rank(), 8 * n, 8, 11, 0.5);
    for (WirePixelFormat format : {WirePixelFormat::Float32, WirePixelFormat::Unorm8}) {
      ExchangeStats direct;
      const std::vector<Fragment> fragments =
          redistribute(*comm, mine, grid, owner, ExchangeMethod::PointToPoint, &direct, format);
      const Image direct_frame = gather(
          *comm, grid, owner,
          composite(fragments, regions_of(owner, comm->rank()), grid, visibility), 0, format);
      const CompositeChoice one_round{CompositeScheme::RadixK,
                                      n > 1 ? std::vector<int>{n} : std::vector<int>{}};
      SwapStats radix;
      const SwapResult r =
          swap_composite(*comm, mine, grid.screen(), visibility, one_round, format, &radix);
      const Image radix_frame = gather_swap_parts(*comm, grid.screen(), one_round, r, 0, format);
      const std::string f(to_string(format));
      v.expect(radix.rounds.size() == (n > 1 ? 1u : 0u), "radix-k:n has one round, " + f);
      v.expect(radix.bytes_sent == direct.bytes_sent,
               "radix-k:n sends direct's bytes (" + std::to_string(radix.bytes_sent) + " against " +
                   std::to_string(direct.bytes_sent) + "), " + f);
      v.expect(radix.messages_sent == direct.messages_sent,
               "radix-k:n sends direct's messages, " + f);
      v.expect(radix.bytes_to == direct.bytes_to, "radix-k:n sends each rank direct's bytes, " + f);
      v.expect(radix.bytes_sent == std::uint64_t{0} || n > 1, "one rank sends nothing");
      if (comm->rank() == 0) {
        v.expect(radix_frame.rect() == direct_frame.rect() &&
                     radix_frame.pixels() == direct_frame.pixels(),
                 "radix-k:n composites direct's frame, " + f);
      }
    }
  }
}

}  // namespace
}  // namespace deltacast
