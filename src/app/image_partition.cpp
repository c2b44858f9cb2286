#include "deltacast/image_partition.h"

#include <algorithm>
#include <cstring>

#include "deltacast/brick_need.h"
#include "deltacast/check.h"

namespace deltacast {

void image_partition_model(FrameReport& report, double volume_bytes, std::uint64_t cache_bytes,
                           int ranks, const MachineParams& machine) {
  const double n = ranks;
  report.image_partition = true;
  report.volume_bytes = volume_bytes;
  report.replication = volume_bytes > 0.0
                           ? std::min(n, 1.0 + n * static_cast<double>(cache_bytes) / volume_bytes)
                           : n;
  report.eq5_bytes = image_partition_bytes(volume_bytes, report.replication, n);
  report.eq6_s = image_partition_time_2d_s(report.eq5_bytes, n, machine.link_bytes_per_s);
  report.eq7_s = image_partition_time_3d_s(report.eq5_bytes, n, machine.link_bytes_per_s);
}

std::vector<int> BrickLru::missing(std::span<const int> need, int home) const {
  std::vector<int> out;
  for (const int b : need) {
    if (b != home && !holds(b)) out.push_back(b);
  }
  return out;
}

void BrickLru::use(int brick, std::uint64_t bytes) {
  if (const auto it = where_.find(brick); it != where_.end()) {
    order_.splice(order_.end(), order_, it->second);
    return;
  }
  order_.emplace_back(brick, bytes);
  where_[brick] = std::prev(order_.end());
  held_bytes_ += bytes;
}

std::vector<int> BrickLru::trim() {
  std::vector<int> evicted;
  while (held_bytes_ > capacity_ && !order_.empty()) {
    const auto [brick, bytes] = order_.front();
    order_.pop_front();
    where_.erase(brick);
    held_bytes_ -= bytes;
    evicted.push_back(brick);
  }
  return evicted;
}

// A fetched brick: its voxels, their octree and a renderer of its owned box.
struct ImagePartition::Held {
  VoxelBlock voxels;
  MinMaxOctree octree;
  std::unique_ptr<BlockRenderer> renderer;
};

ImagePartition::ImagePartition(const GridInfo& grid, const BlockGrid& blocks, int ghost,
                               int home_block, const VoxelBlock& home,
                               const BlockRenderer& home_renderer, const RenderSettings& settings,
                               const RegionGrid& regions, std::vector<int> mine,
                               std::uint64_t cache_bytes)
    : grid_(grid),
      blocks_(blocks),
      ghost_(ghost),
      home_block_(home_block),
      home_(home),
      home_renderer_(home_renderer),
      settings_(settings),
      regions_(regions),
      mine_(std::move(mine)),
      lru_(cache_bytes) {
  for (const int region : mine_) tile_rects_.push_back(regions_.rect(region));
}

ImagePartition::~ImagePartition() = default;

std::uint64_t ImagePartition::brick_bytes(int b) const {
  return static_cast<std::uint64_t>(blocks_.stored(b, ghost_).count()) * sizeof(float);
}

BrickFetchStats ImagePartition::fetch(Communicator& comm, const Camera& camera) {
  const int me = comm.rank();
  DELTACAST_CHECK_EQ(me, home_block_);
  const auto n = static_cast<std::size_t>(comm.size());
  DELTACAST_CHECK_EQ(blocks_.block_count(), comm.size());
  BrickFetchStats stats;
  stats.bytes_to.assign(n, 0);
  need_ = bricks_needed(camera, grid_, blocks_, tile_rects_);
  stats.bricks_needed = need_.size();
  const std::vector<int> missing = lru_.missing(need_, me);

  // Which rank asks which home for its brick: row r of the allgather is rank r's requests.
  std::vector<std::uint8_t> asks(n, 0);
  for (const int b : missing) asks[static_cast<std::size_t>(b)] = 1;
  const std::vector<std::byte> all = comm.allgather(std::as_bytes(std::span(asks)));
  DELTACAST_CHECK_EQ(all.size(), n * n);

  const std::span<const std::byte> mine = std::as_bytes(std::span(home_.values()));
  DELTACAST_CHECK_EQ(mine.size(), brick_bytes(me));
  std::vector<SendBuffer> sends;
  for (std::size_t r = 0; r < n; ++r) {
    if (static_cast<int>(r) != me && all[r * n + static_cast<std::size_t>(me)] != std::byte{0}) {
      sends.push_back({static_cast<int>(r), mine});
      stats.bytes_to[r] = mine.size();
      stats.bytes_sent += mine.size();
      ++stats.messages_sent;
    }
  }
  std::vector<ReceiveSpec> receives;
  for (const int b : missing) receives.push_back({b, static_cast<std::size_t>(brick_bytes(b))});
  std::vector<std::vector<std::byte>> received = comm.exchange(sends, receives);

  for (std::size_t i = 0; i < missing.size(); ++i) {
    const int b = missing[i];
    const Box3i stored = blocks_.stored(b, ghost_);
    std::vector<float> values(static_cast<std::size_t>(stored.count()));
    std::memcpy(values.data(), received[i].data(), received[i].size());
    stats.bytes_received += received[i].size();
    auto held = std::make_unique<Held>();
    held->voxels = VoxelBlock(grid_, stored, std::move(values));
    held->octree = MinMaxOctree(held->voxels);
    held->renderer =
        std::make_unique<BlockRenderer>(held->voxels, held->octree, blocks_.owned(b), settings_);
    held_[b] = std::move(held);
    lru_.use(b, brick_bytes(b));
  }
  stats.bricks_fetched = missing.size();
  return stats;
}

std::vector<Fragment> ImagePartition::render(const Camera& camera, RenderStats* stats) const {
  std::vector<Fragment> fragments;
  for (const int b : need_) {
    const BlockRenderer& renderer = b == home_block_ ? home_renderer_ : *held_.at(b)->renderer;
    const Rect rect = camera.bounding_rect(owned_world_box(grid_, blocks_.owned(b)));
    for (std::size_t t = 0; t < mine_.size(); ++t) {
      if (intersect(rect, tile_rects_[t]).empty()) continue;
      Image image = renderer.render(camera, tile_rects_[t], stats);
      if (!image.empty()) fragments.push_back({b, mine_[t], std::move(image)});
    }
  }
  std::sort(fragments.begin(), fragments.end(), [](const Fragment& a, const Fragment& b) {
    return a.region != b.region ? a.region < b.region : a.block < b.block;
  });
  return fragments;
}

std::uint64_t ImagePartition::finish_frame() {
  for (const int b : need_) {
    if (held_.count(b) != 0) lru_.use(b, brick_bytes(b));
  }
  for (const int b : lru_.trim()) held_.erase(b);
  return lru_.held_bytes();
}

}  // namespace deltacast
