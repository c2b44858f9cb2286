#include "deltacast/image_partition.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

namespace deltacast {
namespace {

// An independent count of the bytes a cache of `capacity` bytes fetches over a sequence of need
// sets: each held brick carries the frame of its last use, and eviction removes the held brick
// with the oldest, lowest brick number first among a frame's ties, as the frame uses its bricks
// in ascending order.
std::uint64_t reference_fetched_bytes(const std::vector<std::vector<int>>& frames, int home,
                                      const std::vector<std::uint64_t>& bytes,
                                      std::uint64_t capacity) {
  std::map<int, long> last_use;  // brick -> use stamp
  long stamp = 0;
  std::uint64_t fetched = 0;
  for (const std::vector<int>& need : frames) {
    for (const int b : need) {
      if (b == home) continue;
      if (last_use.count(b) == 0) fetched += bytes[static_cast<std::size_t>(b)];
      last_use[b] = stamp++;
    }
    for (;;) {
      std::uint64_t held = 0;
      for (const auto& [b, s] : last_use) held += bytes[static_cast<std::size_t>(b)];
      if (held <= capacity || last_use.empty()) break;
      const auto oldest =
          std::min_element(last_use.begin(), last_use.end(),
                           [](const auto& a, const auto& b) { return a.second < b.second; });
      last_use.erase(oldest);
    }
  }
  return fetched;
}

std::uint64_t lru_fetched_bytes(const std::vector<std::vector<int>>& frames, int home,
                                const std::vector<std::uint64_t>& bytes, std::uint64_t capacity,
                                std::uint64_t* held_at_end) {
  BrickLru lru(capacity);
  std::uint64_t fetched = 0;
  for (const std::vector<int>& need : frames) {
    const std::vector<int> missing = lru.missing(need, home);
    for (const int b : missing) {
      EXPECT_FALSE(lru.holds(b));
      fetched += bytes[static_cast<std::size_t>(b)];
    }
    for (const int b : need) {
      if (b != home) lru.use(b, bytes[static_cast<std::size_t>(b)]);
    }
    lru.trim();
    EXPECT_LE(lru.held_bytes(), capacity);
    EXPECT_FALSE(lru.holds(home));
  }
  *held_at_end = lru.held_bytes();
  return fetched;
}

TEST(BrickLru, FetchedBytesMatchAnIndependentCount) {
  std::mt19937 rng(7);
  const int bricks = 12, home = 5;
  std::vector<std::uint64_t> bytes(bricks);
  for (auto& b : bytes) b = 1000 + rng() % 500;
  std::uint64_t total = 0;
  for (const auto b : bytes) total += b;
  // A sliding window of needed bricks, as an orbit turns the view a little each frame.
  std::vector<std::vector<int>> frames;
  for (int f = 0; f < 40; ++f) {
    std::vector<int> need;
    for (int b = 0; b < bricks; ++b) {
      if ((b + f / 3) % bricks < 6 || rng() % 9 == 0) need.push_back(b);
    }
    frames.push_back(need);
  }
  std::uint64_t no_cache = 0, once = 0;
  std::vector<bool> seen(bricks, false);
  for (const auto& need : frames) {
    for (const int b : need) {
      if (b == home) continue;
      no_cache += bytes[static_cast<std::size_t>(b)];
      if (!seen[static_cast<std::size_t>(b)]) once += bytes[static_cast<std::size_t>(b)];
      seen[static_cast<std::size_t>(b)] = true;
    }
  }
  std::uint64_t previous = ~std::uint64_t{0};
  for (const std::uint64_t capacity :
       {std::uint64_t{0}, std::uint64_t{1200}, std::uint64_t{4000}, std::uint64_t{8000}, total}) {
    std::uint64_t held = 0;
    const std::uint64_t fetched = lru_fetched_bytes(frames, home, bytes, capacity, &held);
    EXPECT_EQ(fetched, reference_fetched_bytes(frames, home, bytes, capacity))
        << "capacity " << capacity;
    EXPECT_LE(fetched, previous) << "a larger cache fetched more, capacity " << capacity;
    previous = fetched;
    if (capacity == 0) {
      EXPECT_EQ(fetched, no_cache);
      EXPECT_EQ(held, 0u);
    }
    if (capacity == total) {
      EXPECT_EQ(fetched, once);
    }
  }
  EXPECT_LT(once, no_cache);
}

TEST(BrickLru, EvictsTheLeastRecentlyUsed) {
  BrickLru lru(30);
  lru.use(1, 10);
  lru.use(2, 10);
  lru.use(3, 10);
  lru.use(1, 10);  // 2 is now the oldest
  lru.use(4, 10);
  EXPECT_EQ(lru.held_bytes(), 40u);
  EXPECT_EQ(lru.trim(), std::vector<int>{2});
  EXPECT_TRUE(lru.holds(1) && lru.holds(3) && lru.holds(4) && !lru.holds(2));
  const std::vector<int> need{1, 2, 3, 9};
  EXPECT_EQ(lru.missing(need, 9), std::vector<int>{2});
}

}  // namespace
}  // namespace deltacast

namespace deltacast {
namespace {

TEST(ImagePartitionModel, EqFiveForTheRunsCache) {
  const MachineParams machine;
  const double d = 8e6;
  FrameReport none;
  image_partition_model(none, d, 0, 8, machine);
  EXPECT_TRUE(none.image_partition);
  EXPECT_DOUBLE_EQ(none.replication, 1.0);
  EXPECT_DOUBLE_EQ(none.eq5_bytes, d - d / 8);
  EXPECT_DOUBLE_EQ(none.eq6_s, none.eq5_bytes / (1.2 * std::sqrt(8.0) * machine.link_bytes_per_s));
  EXPECT_DOUBLE_EQ(none.eq7_s,
                   none.eq5_bytes / (1.2 * std::pow(8.0, 2.0 / 3.0) * machine.link_bytes_per_s));
  // Each node holds its eighth and a cache of another eighth: r = 2.
  FrameReport some;
  image_partition_model(some, d, 1'000'000, 8, machine);
  EXPECT_DOUBLE_EQ(some.replication, 2.0);
  EXPECT_DOUBLE_EQ(some.eq5_bytes, d - 2 * d / 8);
  // A cache of the whole volume replicates it on every node: nothing moves.
  FrameReport all;
  image_partition_model(all, d, 8'000'000, 8, machine);
  EXPECT_DOUBLE_EQ(all.replication, 8.0);
  EXPECT_DOUBLE_EQ(all.eq5_bytes, 0.0);
}

}  // namespace
}  // namespace deltacast
