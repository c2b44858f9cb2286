// Internal to deltacast::render: the pixels of a block's image whose ray may meet an octree node
// that can contribute, for skipping empty screen space exactly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "block_caster.h"
#include "deltacast/camera.h"
#include "deltacast/image.h"
#include "workers.h"

namespace deltacast::detail {

// The union of the conservative screen rectangles (Camera::bounding_rect, grown by a pixel) of the
// octree nodes that may contribute (BlockCaster::skippable() == 0). A ray outside it only meets
// skippable nodes, so casting it gives exactly (0, 0, 0, 0): in dvr every sample it would take is
// transparent; in iso every pair of consecutive samples lies in nodes whose ranges are on one side
// of the isovalue, because with a step of at most one voxel per axis the cells of consecutive
// samples share a voxel, so a node below and a node above the isovalue are never consecutive. With
// a larger step in iso mode that argument fails, and the mask marks every pixel. Kept as per-pixel
// marks, and with box_queries a summed-area table for O(1) box queries (any(): adaptive sampling
// asks them, the full image does not). Needs caster.octree().
//
// With a perspective camera a pixel of those rectangles is marked only where its own ray meets
// one of the nodes (grown by a hundredth of a voxel); with an orthographic one, every pixel of
// them. Per marked pixel the mask also keeps the depths between which its ray can be inside one
// of those nodes (the ray's own stretches, or the nodes' depth ranges, Camera::bounding_rect):
// the samples before and after lie in skippable nodes only, so a ray may start and end there
// (BlockCaster::cast, with two samples of margin) with the same result.
//
// With a pool of threads > 1 the nodes to mark are collected and the pixels marked by its threads
// (the subtrees below the top levels taken in turn, then a band of rows each); every pixel's depths
// are a min and a max over the same nodes, so the mask does not depend on the thread count. The
// CPU time the pool's threads spend on it goes to stats->worker_cpu_s.
class ContributionMask {
 public:
  ContributionMask(const Camera& camera, const BlockCaster& caster, const Rect& rect,
                   WorkerPool* pool = nullptr, RenderStats* stats = nullptr,
                   bool box_queries = false);

  bool inside(int x, int y) const { return rect_.contains(x, y); }
  // Whether pixel (x, y) (global, inside the rect) may be non-empty.
  bool marked(int x, int y) const { return near_[index(x, y)] <= far_[index(x, y)]; }
  // For row y (inside the rect), columns [x, y) outside which no pixel of the row is marked.
  glm::ivec2 columns(int y) const { return spans_[static_cast<std::size_t>(y - rect_.y0)]; }
  // Whether any pixel of [x0, x1) x [y0, y1) (global, clipped to the rect) is marked; only with
  // box_queries.
  bool any(int x0, int y0, int x1, int y1) const;
  // Marked pixels.
  std::int64_t count() const;
  // The pixels of `rect` whose centres lie within Camera::grown_extent of a box (its corners'
  // extent `corners`) grown by `grow` per axis, with slack for rounding: with a perspective
  // camera, those whose rays may meet the grown box. All of `rect` where grown_extent gives
  // none.
  static Rect ray_rect(const Camera& camera, const Camera::CornerExtent& corners,
                       const glm::vec3& grow, const Rect& rect);
  // For a marked pixel, the depths [x, y] along its ray outside which no node that can contribute
  // lies; (-inf, inf) where the mask marks every pixel.
  glm::vec2 depths(int x, int y) const { return {near_[index(x, y)], far_[index(x, y)]}; }

 private:
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y - rect_.y0) * static_cast<std::size_t>(w_) +
           static_cast<std::size_t>(x - rect_.x0);
  }
  std::size_t sum_index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(w_ + 1) +
           static_cast<std::size_t>(x);
  }

  struct Mark {  // a node to mark: its world box, screen rectangle and depth range
    Box3f box;
    Rect rect;
    glm::vec2 depths;
    Rect rays;  // perspective: the pixels of rect whose rays may meet the grown box
  };

  static std::vector<std::uint32_t> nearest_first(const std::vector<Mark>& marks);
  std::vector<Mark> collect_marks(const Camera& camera, const BlockCaster& caster, WorkerPool* pool,
                                  int threads, RenderStats& stats) const;
  // Per row of the rect, the columns [x, y) that the marks' pixels to test cover (Mark::rays with
  // a perspective camera, else Mark::rect).
  std::vector<glm::ivec2> column_spans(const std::vector<Mark>& marks, bool perspective) const;
  // The first rows of `bands` bands of the rect, then its end: about as many pixels of the rows'
  // columns (spans_) in each.
  std::vector<int> band_edges(int bands) const;
  // Marks the pixels and depths of every node that may contribute, with `threads` of `pool`'s
  // threads.
  void mark(const Camera& camera, const BlockCaster& caster, WorkerPool* pool, int threads,
            RenderStats& stats);
  // Rows [rows.x, rows.y) of the rect only.
  void mark_rect(const Mark& m, glm::ivec2 rows);
  void set_up_rays(const Camera& camera, glm::ivec2 rows, const std::vector<glm::ivec2>& spans,
                   float* ray_data) const;
  // The marks in `order`.
  void mark_rays(const Camera& camera, const GridInfo& grid, const std::vector<Mark>& marks,
                 const std::vector<std::uint32_t>& order, const float* ray_data, glm::ivec2 rows);

  Rect rect_;
  int w_;
  // Per pixel, the depths; a pixel is marked when near <= far (unmarked: inf, -inf).
  std::vector<float> near_, far_;
  std::vector<glm::ivec2> spans_;  // per row, column_spans
  std::vector<int> sums_;          // with box_queries: marked pixels above and left of each corner
};

}  // namespace deltacast::detail
