// Image-partition rendering (paper Sec. 4.2): every rank owns screen tiles (the compositing
// regions, dealt by --assign) and renders whole rays for them, fetching each frame the bricks its
// rays meet (brick_need.h: the blocks of the decomposition, with their ghost voxels) from their
// home ranks and keeping up to --cache bytes of fetched bricks, least recently used evicted first.
// The volume moves; pixels do not, beyond the gather of the tiles at the root.
#pragma once

#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "deltacast/block_decomposition.h"
#include "deltacast/camera.h"
#include "deltacast/communicator.h"
#include "deltacast/frame_stats.h"
#include "deltacast/image.h"
#include "deltacast/min_max_octree.h"
#include "deltacast/network_model.h"
#include "deltacast/ray_caster.h"
#include "deltacast/regions.h"
#include "deltacast/voxel_block.h"
#include "deltacast/wire_format.h"

namespace deltacast {

// Marks `report` as an image-partition frame and fills in the paper's eqs. 5-7 for a volume of
// `volume_bytes` (d), caches of `cache_bytes` per rank and `ranks` nodes (n): r = min(n, 1 + n C /
// d), each node holding its own block (d / n) and up to C of others'.
void image_partition_model(FrameReport& report, double volume_bytes, std::uint64_t cache_bytes,
                           int ranks, const MachineParams& machine);

// The bookkeeping of a brick cache of `capacity` bytes: which fetched bricks are held, in order of
// last use. A frame asks missing() for the bricks to fetch, then use() every brick it renders
// (fetched ones first added), and finally trim() evicts the least recently used until the held
// bytes fit the capacity. The bricks of one frame are held through that frame whatever the
// capacity (0 = nothing is kept across frames).
class BrickLru {
 public:
  explicit BrickLru(std::uint64_t capacity) : capacity_(capacity) {}

  // The bricks of `need` (ascending) that are neither `home` nor held, ascending.
  std::vector<int> missing(std::span<const int> need, int home) const;
  // Holds `brick` (of `bytes`) as the most recently used; it may already be held.
  void use(int brick, std::uint64_t bytes);
  // Evicts least recently used bricks until held_bytes() <= capacity; returns them, oldest first.
  std::vector<int> trim();

  bool holds(int brick) const { return where_.count(brick) != 0; }
  std::uint64_t held_bytes() const { return held_bytes_; }
  std::size_t held_count() const { return order_.size(); }

 private:
  std::uint64_t capacity_ = 0;
  std::uint64_t held_bytes_ = 0;
  std::list<std::pair<int, std::uint64_t>> order_;  // least recently used first
  std::map<int, std::list<std::pair<int, std::uint64_t>>::iterator> where_;
};

// What one rank's brick redistribution of a frame moved.
struct BrickFetchStats {
  std::uint64_t bricks_needed = 0;   // bricks the tiles' rays meet (home included)
  std::uint64_t bricks_fetched = 0;  // received this frame
  std::uint64_t bytes_sent = 0;      // bricks sent to other ranks
  std::uint64_t messages_sent = 0;
  std::uint64_t bytes_received = 0;
  std::vector<std::uint64_t> bytes_to;  // brick bytes to each rank (own = 0)
};

// A rank's image-partition state across frames: its home block (the pipeline's), its tiles and
// its cache of fetched bricks with their octrees and renderers. A frame is fetch(), render() and
// finish_frame(), in that order.
class ImagePartition {
 public:
  // `home` (block `home_block`, this rank's, with `ghost` voxels) and `home_renderer` must outlive
  // this; `mine` are the owned regions of `regions`.
  ImagePartition(const GridInfo& grid, const BlockGrid& blocks, int ghost, int home_block,
                 const VoxelBlock& home, const BlockRenderer& home_renderer,
                 const RenderSettings& settings, const RegionGrid& regions, std::vector<int> mine,
                 std::uint64_t cache_bytes);
  ~ImagePartition();
  ImagePartition(const ImagePartition&) = delete;
  ImagePartition& operator=(const ImagePartition&) = delete;

  // Collective: this rank's brick-need set for `camera`, the requests of every rank (an allgather
  // of one byte per brick), and one exchange in which each home rank sends its block to the ranks
  // that asked for it. Counted as the redistribution.
  BrickFetchStats fetch(Communicator& comm, const Camera& camera);
  // The fragments of this rank's tiles: each needed brick rendered within each tile its bounding
  // rectangle meets (block = the brick, region = the tile), for composite().
  std::vector<Fragment> render(const Camera& camera, RenderStats* stats) const;
  // Marks the frame's bricks used and evicts fetched bricks down to the cache's capacity; returns
  // the bytes of fetched bricks still held.
  std::uint64_t finish_frame();

  // Bytes of brick `b` on the wire: its stored voxels (owned and ghosts) as float32.
  std::uint64_t brick_bytes(int b) const;

 private:
  struct Held;
  GridInfo grid_;
  BlockGrid blocks_;
  int ghost_;
  int home_block_;
  const VoxelBlock& home_;
  const BlockRenderer& home_renderer_;
  RenderSettings settings_;
  RegionGrid regions_;
  std::vector<int> mine_;
  std::vector<Rect> tile_rects_;
  BrickLru lru_;
  std::map<int, std::unique_ptr<Held>> held_;
  std::vector<int> need_;  // of the current frame, ascending
};

}  // namespace deltacast
