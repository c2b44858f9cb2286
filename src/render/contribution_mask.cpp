#include "contribution_mask.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <tuple>
#include <utility>

#include <emmintrin.h>

#include "deltacast/check.h"
#include "floor_lanes.h"
#include "workers.h"

namespace deltacast::detail {

namespace {
// A node whose rectangle is already this small is marked whole rather than split further (still
// conservative, and cheaper than projecting its children).
constexpr std::int64_t kMarkWholeAreaPx = 16;
// With several threads, the nodes this many levels below the root are the subtrees they take in
// turn (at most 8^3 of them).
constexpr int kSharedLevels = 3;

// How far the slab tests grow each node's box: a hundredth of a voxel.
glm::vec3 slab_growth(const GridInfo& grid) {
  return 0.01f * glm::abs(grid.spacing);
}
}  // namespace

// The marks' indices by near depth, ties broken by the box, so the order is the same whatever
// order the threads collected the nodes in: a radix sort of the depths' bits (ordered as the
// floats are; -0 before +0), then the rare runs of equal depths sorted by their boxes.
std::vector<std::uint32_t> ContributionMask::nearest_first(const std::vector<Mark>& marks) {
  const std::size_t n = marks.size();
  std::vector<std::uint64_t> keys(n), spare(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t u = 0;
    std::memcpy(&u, &marks[i].depths.x, sizeof u);
    u = (u & 0x80000000u) != 0 ? ~u : (u | 0x80000000u);
    keys[i] = (std::uint64_t{u} << 32) | i;
  }
  for (int shift = 32; shift < 64; shift += 8) {
    std::size_t count[257] = {};
    for (const std::uint64_t k : keys) ++count[((k >> shift) & 0xff) + 1];
    for (int b = 0; b < 256; ++b) count[b + 1] += count[b];
    for (const std::uint64_t k : keys) spare[count[(k >> shift) & 0xff]++] = k;
    keys.swap(spare);
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(keys[i]);
  const auto box_less = [&](std::uint32_t a, std::uint32_t b) {
    const Box3f &p = marks[a].box, &q = marks[b].box;
    return std::tie(p.lo.x, p.lo.y, p.lo.z, p.hi.x, p.hi.y, p.hi.z) <
           std::tie(q.lo.x, q.lo.y, q.lo.z, q.hi.x, q.hi.y, q.hi.z);
  };
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && (keys[j] >> 32) == (keys[i] >> 32)) ++j;
    if (j - i > 1) {
      std::sort(order.begin() + static_cast<std::ptrdiff_t>(i),
                order.begin() + static_cast<std::ptrdiff_t>(j), box_less);
    }
    i = j;
  }
  return order;
}

void ContributionMask::mark_rect(const Mark& m, glm::ivec2 rows) {
  for (int y = std::max(m.rect.y0, rows.x); y < std::min(m.rect.y1, rows.y); ++y) {
    float* near = near_.data() + index(m.rect.x0, y);
    float* far = far_.data() + index(m.rect.x0, y);
    for (int x = 0; x < m.rect.width(); ++x) {
      near[x] = std::min(near[x], m.depths.x);
      far[x] = std::max(far[x], m.depths.y);
    }
  }
}

Rect ContributionMask::ray_rect(const Camera& camera, const Camera::CornerExtent& corners,
                                const glm::vec3& grow, const Rect& rect) {
  glm::vec2 lo(0.0f), hi(0.0f);
  if (!camera.grown_extent(corners, grow, &lo, &hi)) return rect;
  // Pixel x's ray goes through x + 0.5. The slack is orders of magnitude above the rounding of
  // the corners' projection and of the slab test. The four roundings at once, ceil(a) as
  // -floor(-a).
  const glm::vec2 slack = 0.05f + 1e-5f * glm::max(glm::abs(lo), glm::abs(hi));
  lo = lo - slack - 0.5f;
  hi = hi + slack - 0.5f;
  const __m128 k_max = _mm_set1_ps(1e9f);
  const __m128 edges = _mm_min_ps(
      _mm_max_ps(_mm_setr_ps(lo.x, lo.y, hi.x, hi.y), _mm_sub_ps(_mm_setzero_ps(), k_max)), k_max);
  alignas(16) std::int32_t f[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(f),
                  floor_lanes(_mm_xor_ps(edges, _mm_setr_ps(-0.0f, -0.0f, 0.0f, 0.0f))));
  return intersect({-f[0], -f[1], f[2] + 1, f[3] + 1}, rect);
}

// Per pixel: 1 / heading per axis (a zero component's a huge number of its sign, so the slab test
// keeps a ray lying inside the slab and drops one outside) and |heading|, the factor from the
// heading's parameter to the distance t along the normalised ray; four planes of near_.size().
void ContributionMask::set_up_rays(const Camera& camera, glm::ivec2 rows,
                                   const std::vector<glm::ivec2>& spans, float* ray_data) const {
  const std::size_t px = near_.size();
  float* const ix = ray_data;
  float* const iy = ix + px;
  float* const iz = iy + px;
  float* const len = iz + px;
  // Camera::heading(x, y) from its column's terms (once per call) and its row's.
  std::vector<glm::vec3> column_terms(static_cast<std::size_t>(rect_.width()));
  for (int x = rect_.x0; x < rect_.x1; ++x) {
    column_terms[static_cast<std::size_t>(x - rect_.x0)] = camera.ray_column(x);
  }
  for (int y = rows.x; y < rows.y; ++y) {
    const glm::ivec2 span = spans[static_cast<std::size_t>(y - rect_.y0)];
    const glm::vec3 row = camera.ray_row(y);
    for (int x = span.x; x < span.y; ++x) {
      const glm::vec3 h = column_terms[static_cast<std::size_t>(x - rect_.x0)] + row;
      const std::size_t i = index(x, y);
      const auto inverse = [](float c) { return c != 0.0f ? 1.0f / c : std::copysign(1e30f, c); };
      ix[i] = inverse(h.x);
      iy[i] = inverse(h.y);
      iz[i] = inverse(h.z);
      len[i] = glm::length(h);
    }
  }
}

// Perspective: each pixel of a node's rectangle is marked only where its own ray meets the node
// (a slab test against the box grown by a hundredth of a voxel, far more than the rounding that
// separates a sample's computed position from the ray's point), with the depths of that stretch.
// Only the pixels of Mark::rays are tested: the others' rays miss the grown box.
// The nodes go nearest first, and a pixel whose depths already reach past the node's depth range
// on both sides is not tested again (the node's depth range holds the stretch, so the min and the
// max would not change: the result does not depend on the order).
void ContributionMask::mark_rays(const Camera& camera, const GridInfo& grid,
                                 const std::vector<Mark>& marks,
                                 const std::vector<std::uint32_t>& order, const float* ray_data,
                                 glm::ivec2 rows) {
  const std::size_t px = near_.size();
  const float* const ix = ray_data;
  const float* const iy = ix + px;
  const float* const iz = iy + px;
  const float* const len = iz + px;
  const glm::vec3 eye = camera.spec().eye;
  const glm::vec3 grow = slab_growth(grid);
  for (const std::uint32_t k : order) {
    const Mark& m = marks[k];
    const glm::vec3 lo = m.box.lo - grow - eye, hi = m.box.hi + grow - eye;
    for (int y = std::max(m.rays.y0, rows.x); y < std::min(m.rays.y1, rows.y); ++y) {
      const std::size_t row = index(m.rays.x0, y);
      const auto count = static_cast<std::size_t>(m.rays.width());
      float* const near = near_.data() + row;
      float* const far = far_.data() + row;
      std::size_t i = 0;
      const __m128 lx = _mm_set1_ps(lo.x), ly = _mm_set1_ps(lo.y), lz = _mm_set1_ps(lo.z);
      const __m128 hx = _mm_set1_ps(hi.x), hy = _mm_set1_ps(hi.y), hz = _mm_set1_ps(hi.z);
      const __m128 dn = _mm_set1_ps(m.depths.x), df = _mm_set1_ps(m.depths.y);
      for (; i + 4 <= count; i += 4) {
        const __m128 n = _mm_loadu_ps(near + i), f = _mm_loadu_ps(far + i);
        if (_mm_movemask_ps(_mm_and_ps(_mm_cmple_ps(n, dn), _mm_cmpge_ps(f, df))) == 0xf) continue;
        // The same operations as the scalar loop below, four pixels at once.
        const __m128 a = _mm_loadu_ps(ix + row + i), b = _mm_loadu_ps(iy + row + i),
                     c = _mm_loadu_ps(iz + row + i), l = _mm_loadu_ps(len + row + i);
        const __m128 ax = _mm_mul_ps(lx, a), bx = _mm_mul_ps(hx, a);
        const __m128 ay = _mm_mul_ps(ly, b), by = _mm_mul_ps(hy, b);
        const __m128 az = _mm_mul_ps(lz, c), bz = _mm_mul_ps(hz, c);
        const __m128 s0 =
            _mm_max_ps(_mm_max_ps(_mm_min_ps(ax, bx), _mm_min_ps(ay, by)), _mm_min_ps(az, bz));
        const __m128 s1 =
            _mm_min_ps(_mm_min_ps(_mm_max_ps(ax, bx), _mm_max_ps(ay, by)), _mm_max_ps(az, bz));
        const __m128 hit = _mm_and_ps(_mm_cmple_ps(s0, s1), _mm_cmpge_ps(s1, _mm_setzero_ps()));
        const __m128 t0 = _mm_mul_ps(s0, l), t1 = _mm_mul_ps(s1, l);
        _mm_storeu_ps(near + i,
                      _mm_or_ps(_mm_and_ps(hit, _mm_min_ps(n, t0)), _mm_andnot_ps(hit, n)));
        _mm_storeu_ps(far + i,
                      _mm_or_ps(_mm_and_ps(hit, _mm_max_ps(f, t1)), _mm_andnot_ps(hit, f)));
      }
      for (; i < count; ++i) {
        if (near[i] <= m.depths.x && far[i] >= m.depths.y) continue;
        const std::size_t p = row + i;
        const float ax = lo.x * ix[p], bx = hi.x * ix[p];
        const float ay = lo.y * iy[p], by = hi.y * iy[p];
        const float az = lo.z * iz[p], bz = hi.z * iz[p];
        const float s0 = std::max(std::max(std::min(ax, bx), std::min(ay, by)), std::min(az, bz));
        const float s1 = std::min(std::min(std::max(ax, bx), std::max(ay, by)), std::max(az, bz));
        if (s0 <= s1 && s1 >= 0.0f) {
          near[i] = std::min(near[i], s0 * len[p]);
          far[i] = std::max(far[i], s1 * len[p]);
        }
      }
    }
  }
}

// The nodes to mark: descending from the root only into nodes that may contribute, a node is
// marked whole when it is a brick, small on screen, or whole (its children would mark about the
// same pixels). With threads > 1 the subtrees at level defer_level are visited by the threads in
// turn; the caller's sort makes the order they are found in irrelevant.
std::vector<ContributionMask::Mark> ContributionMask::collect_marks(const Camera& camera,
                                                                    const BlockCaster& caster,
                                                                    WorkerPool* pool, int threads,
                                                                    RenderStats& stats) const {
  const MinMaxOctree& octree = *caster.octree();
  const GridInfo& grid = caster.grid();
  const std::vector<std::uint8_t>& skip = caster.skippable();
  const std::vector<std::uint8_t>& whole = caster.whole();
  const bool perspective = !camera.spec().orthographic;
  const glm::vec3 grow = slab_growth(grid);
  struct Node {
    int level;
    glm::ivec3 index;
  };
  // Collects the nodes to mark below `node` in `out`; with `defer`, the nodes at level
  // `defer_level` are left in it instead.
  const int defer_level = std::max(octree.levels() - 1 - kSharedLevels, 0);
  const auto visit = [&](const auto& self, int level, glm::ivec3 node, std::vector<Mark>& out,
                         std::vector<Node>* defer) -> void {
    if (defer != nullptr && level == defer_level) {
      defer->push_back({level, node});
      return;
    }
    const std::size_t offset = octree.node_offset(level, node);
    if (skip[offset] != 0) return;
    Mark m;
    m.box = caster.node_box(level, node);
    Camera::CornerExtent corners;
    m.rect = intersect(camera.bounding_rect(m.box, &corners), rect_);
    if (m.rect.empty()) return;
    if (level == 0 || m.rect.area() <= kMarkWholeAreaPx || whole[offset] != 0) {
      m.depths = camera.depth_range(m.box);
      if (perspective) m.rays = ray_rect(camera, corners, grow, m.rect);
      out.push_back(m);
      return;
    }
    const glm::ivec3 n = octree.node_counts(level - 1);
    for (int dz = 0; dz < 2; ++dz) {
      for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
          const glm::ivec3 c = 2 * node + glm::ivec3(dx, dy, dz);
          if (glm::all(glm::lessThan(c, n))) self(self, level - 1, c, out, defer);
        }
      }
    }
  };
  std::vector<Mark> marks;
  const glm::ivec3 root(0);
  if (threads == 1) {
    visit(visit, octree.levels() - 1, root, marks, nullptr);
    return marks;
  }
  std::vector<Node> subtrees;
  visit(visit, octree.levels() - 1, root, marks, &subtrees);
  std::vector<std::vector<Mark>> found(subtrees.size());
  std::atomic<std::size_t> next{0};
  detail::run_workers(
      pool, threads,
      [&](RenderStats&) {
        for (std::size_t i = next++; i < subtrees.size(); i = next++) {
          visit(visit, subtrees[i].level, subtrees[i].index, found[i], nullptr);
        }
      },
      stats);
  std::size_t count = marks.size();
  for (const std::vector<Mark>& f : found) count += f.size();
  marks.reserve(count);
  for (const std::vector<Mark>& f : found) marks.insert(marks.end(), f.begin(), f.end());
  return marks;
}

// The only pixels that mark_rays or mark_rect may mark, and (perspective) whose rays
// set_up_rays prepares.
std::vector<glm::ivec2> ContributionMask::column_spans(const std::vector<Mark>& marks,
                                                       bool perspective) const {
  std::vector<glm::ivec2> spans(static_cast<std::size_t>(rect_.height()),
                                glm::ivec2(rect_.x1, rect_.x0));
  for (const Mark& m : marks) {
    const Rect& r = perspective ? m.rays : m.rect;
    for (int y = r.y0; y < r.y1; ++y) {
      glm::ivec2& span = spans[static_cast<std::size_t>(y - rect_.y0)];
      span = {std::min(span.x, r.x0), std::max(span.y, r.x1)};
    }
  }
  return spans;
}

std::vector<int> ContributionMask::band_edges(int bands) const {
  const auto width = [&](int y) {
    const glm::ivec2 s = spans_[static_cast<std::size_t>(y - rect_.y0)];
    return std::int64_t{std::max(s.y - s.x, 0)};
  };
  std::int64_t total = 0;
  for (int y = rect_.y0; y < rect_.y1; ++y) total += width(y);
  // Band b starts at the first row with at least b / bands of the pixels above it.
  std::vector<int> edges{rect_.y0};
  std::int64_t above = 0;
  for (int y = rect_.y0; y < rect_.y1; above += width(y++)) {
    while (static_cast<int>(edges.size()) < bands && above * bands >= total * std::ssize(edges)) {
      edges.push_back(y);
    }
  }
  edges.resize(static_cast<std::size_t>(bands) + 1, rect_.y1);
  return edges;
}

void ContributionMask::mark(const Camera& camera, const BlockCaster& caster, WorkerPool* pool,
                            int threads, RenderStats& stats) {
  const std::vector<Mark> marks = collect_marks(camera, caster, pool, threads, stats);
  const bool perspective = !camera.spec().orthographic;
  // Written (set_up_rays) and read (mark_rays) only within the rows' columns: left uninitialised.
  std::unique_ptr<float[]> ray_data;
  spans_ = column_spans(marks, perspective);
  // Nearest first (which pixel tests the depth check saves depends on it, not the mask): the
  // marks taken through their order rather than copied into it.
  std::vector<std::uint32_t> order;
  if (perspective) {
    ray_data.reset(new float[4 * near_.size()]);
    order = nearest_first(marks);
  }
  // Each thread marks a band of rows of its own, so no two write the same pixel: most nodes' rows
  // lie in one band. The bands hold about as many pixels of the rows' columns (those the marking
  // tests) each, not as many rows: the volume's rows on screen are wider in its middle.
  const std::vector<int> edges = band_edges(threads);
  std::atomic<int> next_band{0};
  detail::run_workers(
      pool, threads,
      [&](RenderStats&) {
        const int band = next_band++;
        const glm::ivec2 rows(edges[static_cast<std::size_t>(band)],
                              edges[static_cast<std::size_t>(band) + 1]);
        if (perspective) {
          set_up_rays(camera, rows, spans_, ray_data.get());
          mark_rays(camera, caster.grid(), marks, order, ray_data.get(), rows);
        } else {
          // Every pixel of a node's rectangle, with the node's depth range.
          for (const Mark& m : marks) mark_rect(m, rows);
        }
      },
      stats);
}

ContributionMask::ContributionMask(const Camera& camera, const BlockCaster& caster,
                                   const Rect& rect, WorkerPool* pool, RenderStats* stats,
                                   bool box_queries)
    : rect_(rect),
      w_(rect.width()),
      near_(static_cast<std::size_t>(rect.area()), std::numeric_limits<float>::infinity()),
      far_(static_cast<std::size_t>(rect.area()), -std::numeric_limits<float>::infinity()) {
  const RenderSettings& settings = caster.settings();
  const int threads = std::clamp(pool ? pool->threads() : 1, 1, std::max(rect.height(), 1));
  RenderStats unused;
  RenderStats& worker_stats = stats ? *stats : unused;
  if (settings.mode == RenderMode::Iso && settings.step_vox > 1.0f) {
    std::fill(near_.begin(), near_.end(), -std::numeric_limits<float>::infinity());
    std::fill(far_.begin(), far_.end(), std::numeric_limits<float>::infinity());
    spans_.assign(static_cast<std::size_t>(rect.height()), glm::ivec2(rect.x0, rect.x1));
  } else {
    mark(camera, caster, pool, threads, worker_stats);
  }
  if (!box_queries) return;
  const int h = rect.height();
  sums_.assign(static_cast<std::size_t>(w_ + 1) * static_cast<std::size_t>(h + 1), 0);
  for (int y = 0; y < h; ++y) {
    int row = 0;
    for (int x = 0; x < w_; ++x) {
      const std::size_t i =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x);
      row += near_[i] <= far_[i] ? 1 : 0;
      sums_[sum_index(x + 1, y + 1)] = sums_[sum_index(x + 1, y)] + row;
    }
  }
}

bool ContributionMask::any(int x0, int y0, int x1, int y1) const {
  DELTACAST_CHECK(!sums_.empty());
  x0 = std::max(x0, rect_.x0) - rect_.x0;
  y0 = std::max(y0, rect_.y0) - rect_.y0;
  x1 = std::min(x1, rect_.x1) - rect_.x0;
  y1 = std::min(y1, rect_.y1) - rect_.y0;
  if (x1 <= x0 || y1 <= y0) return false;
  return sums_[sum_index(x1, y1)] - sums_[sum_index(x0, y1)] - sums_[sum_index(x1, y0)] +
             sums_[sum_index(x0, y0)] >
         0;
}

std::int64_t ContributionMask::count() const {
  std::int64_t n = 0;
  for (std::size_t i = 0; i < near_.size(); ++i) n += near_[i] <= far_[i] ? 1 : 0;
  return n;
}

}  // namespace deltacast::detail
