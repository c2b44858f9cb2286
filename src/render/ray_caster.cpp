#include "deltacast/ray_caster.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "adaptive_sampling.h"
#include "block_caster.h"
#include "contribution_mask.h"
#include "shading.h"
#include "workers.h"

namespace deltacast {

float step_world(const GridInfo& grid, const RenderSettings& settings) {
  const float min_spacing = std::min({grid.spacing.x, grid.spacing.y, grid.spacing.z});
  return settings.step_vox * min_spacing;
}

float opacity_unit_world(const GridInfo& grid, const RenderSettings& settings) {
  if (settings.opacity_unit > 0.0f) return settings.opacity_unit;
  const glm::vec3 extent = glm::vec3(grid.dims) * grid.spacing;
  return std::max({extent.x, extent.y, extent.z}) / 128.0f;
}

int ghost_voxels(const RenderSettings& settings) {
  // Shaded dvr reads one voxel either side of an owned sample for its gradient, which is within
  // what the previous sample and the isosurface's refinement already need.
  return VoxelBlock::ghost_for_reach(settings.step_vox);
}

Box3f owned_world_box(const GridInfo& grid, const Box3i& owned) {
  return {grid.world_of_index(owned.lo), grid.world_of_index(owned.hi)};
}

Interval intersect_box(const glm::vec3& origin, const glm::vec3& dir, const glm::vec3& lo,
                       const glm::vec3& hi) {
  float t0 = -std::numeric_limits<float>::infinity();
  float t1 = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (dir[a] == 0.0f) {
      if (origin[a] < lo[a] || origin[a] > hi[a]) return {};
      continue;
    }
    const float inv = 1.0f / dir[a];
    float ta = (lo[a] - origin[a]) * inv;
    float tb = (hi[a] - origin[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return {t0, t1};
}

namespace detail {

bool setup_ray(const Ray& ray, const GridInfo& grid, float dt, RaySetup* out) {
  if (!make_sample_ray(ray, grid, dt, out)) return false;
  out->inv_u_dir = 1.0f / out->u_dir;
  for (int a = 0; a < 3; ++a) {
    out->origin4[a] = out->u_origin[a];
    out->dir4[a] = out->u_dir[a];
  }
  return true;
}

CellSampler::CellSampler(const VoxelBlock& voxels) {
  const GridInfo& grid = voxels.grid();
  const glm::ivec3 size = voxels.box().size();
  const glm::ivec3 lo = voxels.box().lo;
  base_ = voxels.values().data();
  sy_ = size.x;
  sz_ = static_cast<std::ptrdiff_t>(size.x) * size.y;
  offset0_ = -(lo.x + lo.y * sy_ + lo.z * sz_);
  const glm::ivec3 step = glm::min(grid.dims - 1, glm::ivec3(1));
  dx_ = step.x;
  dy_ = step.y * sy_;
  dz_ = step.z * sz_;
  hi_x_ = static_cast<float>(grid.dims.x - 1);
  hi_y_ = static_cast<float>(grid.dims.y - 1);
  hi_z_ = static_cast<float>(grid.dims.z - 1);
  const glm::ivec3 cap = glm::max(grid.dims - 2, glm::ivec3(0));
  cap_x_ = cap.x;
  cap_y_ = cap.y;
  cap_z_ = cap.z;
#if defined(__SSE2__)
  hi4_ = _mm_setr_ps(hi_x_, hi_y_, hi_z_, 0.0f);
  cap4_ = _mm_setr_ps(static_cast<float>(cap_x_), static_cast<float>(cap_y_),
                      static_cast<float>(cap_z_), 0.0f);
  hi4_x_ = _mm_set1_ps(hi_x_);
  hi4_y_ = _mm_set1_ps(hi_y_);
  hi4_z_ = _mm_set1_ps(hi_z_);
  cap4_x_ = _mm_set1_ps(static_cast<float>(cap_x_));
  cap4_y_ = _mm_set1_ps(static_cast<float>(cap_y_));
  cap4_z_ = _mm_set1_ps(static_cast<float>(cap_z_));
  lo4_x_ = _mm_set1_epi32(lo.x);
  lo4_y_ = _mm_set1_epi32(lo.y);
  lo4_z_ = _mm_set1_epi32(lo.z);
  size4_x_ = _mm_set1_epi32(size.x);
  size4_y_ = _mm_set1_epi32(size.y);
#endif
  count_ = static_cast<std::ptrdiff_t>(voxels.values().size());
  dims_ = grid.dims;
  lo_ = lo;
  size_ = size;
}

BlockCaster::BlockCaster(const VoxelBlock& voxels, const MinMaxOctree* octree, const Box3i& owned,
                         const RenderSettings& settings)
    : voxels_(voxels), settings_(settings), sampler_(voxels), octree_(octree) {
  box_lo_ = glm::vec3(owned.lo) - 0.5f;
  box_hi_ = glm::vec3(owned.hi) - 0.5f;
  dt_ = step_world(voxels.grid(), settings);
  inv_dt_ = 1.0f / dt_;
  if (settings.mode == RenderMode::Dvr) {
    table_ = StepTable(settings.tf, dt_, opacity_unit_world(voxels.grid(), settings));
    shade_ = settings.shade;
    half_inv_spacing_ = 0.5f * (1.0f / voxels.grid().spacing);
    specular_floor_ = specular_floor(settings.iso.shininess);
  }
  if (!octree_) return;
  DELTACAST_CHECK(octree_->box() == voxels.box());
  skipping_ = settings.octree;
  lo_ = octree_->box().lo;
#if defined(__SSE2__)
  lo4_ = _mm_setr_epi32(lo_.x, lo_.y, lo_.z, 0);
#endif
  cap_ = glm::max(voxels.grid().dims - 2, glm::ivec3(0));
#if defined(__SSE2__)
  cap4i_ = _mm_setr_epi32(cap_.x, cap_.y, cap_.z, 0);
#endif
  for (int level = 0; level < octree_->levels(); ++level) {
    counts_.push_back(octree_->node_counts(level));
    offsets_.push_back(octree_->node_offset(level, glm::ivec3(0)));
  }
  bricks_x_ = counts_[0].x;
  bricks_y_ = counts_[0].y;
  skip_.resize(octree_->node_total());
  const float iso = settings.iso.value;
  const bool dvr = settings.mode == RenderMode::Dvr;
  for (std::size_t i = 0; i < skip_.size(); ++i) {
    const ValueRange r = octree_->ranges()[i];
    if (dvr) {
      skip_[i] = table_.transparent_over(r.min, r.max) ? kSkipTransparent : 0;
    } else {
      skip_[i] = r.max < iso ? kSkipBelow : (r.min >= iso ? kSkipAbove : 0);
    }
  }
  // Per brick, the coarsest level up to which every node holding it has the brick's flag: the
  // node that a skip starting in the brick jumps over. Found top-down for every node: a node's
  // level is its parent's when the parent has the node's flag, else its own.
  const int levels = octree_->levels();
  std::vector<std::uint8_t> up(skip_.size());
  for (int level = levels - 1; level >= 0; --level) {
    const glm::ivec3 n = counts_[static_cast<std::size_t>(level)];
    for (int z = 0; z < n.z; ++z) {
      for (int y = 0; y < n.y; ++y) {
        for (int x = 0; x < n.x; ++x) {
          const glm::ivec3 node(x, y, z);
          const std::size_t i = octree_->node_offset(level, node);
          up[i] = static_cast<std::uint8_t>(level);
          if (level + 1 < levels) {
            const std::size_t parent = octree_->node_offset(level + 1, node >> 1);
            if (skip_[parent] == skip_[i]) up[i] = up[parent];
          }
        }
      }
    }
  }
  up.resize(static_cast<std::size_t>(counts_[0].x) * static_cast<std::size_t>(counts_[0].y) *
            static_cast<std::size_t>(counts_[0].z));
  skip_level_ = std::move(up);
  brick_skip_.assign(skip_.begin(),
                     skip_.begin() + static_cast<std::ptrdiff_t>(skip_level_.size()));
  brick_skip_.resize(brick_skip_.size() + 3, 0);
  wide_ = wide_available();
  // Bottom-up: a node is whole when it may contribute and so does every brick in it.
  whole_.assign(skip_.size(), 0);
  for (int level = 0; level < levels; ++level) {
    const glm::ivec3 n = counts_[static_cast<std::size_t>(level)];
    for (int z = 0; z < n.z; ++z) {
      for (int y = 0; y < n.y; ++y) {
        for (int x = 0; x < n.x; ++x) {
          const glm::ivec3 node(x, y, z);
          const std::size_t i = octree_->node_offset(level, node);
          bool whole = skip_[i] == 0;
          if (whole && level > 0) {
            const glm::ivec3 below = counts_[static_cast<std::size_t>(level) - 1];
            for (int c = 0; c < 8 && whole; ++c) {
              const glm::ivec3 child = 2 * node + glm::ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
              if (glm::all(glm::lessThan(child, below))) {
                whole = whole_[octree_->node_offset(level - 1, child)] != 0;
              }
            }
          }
          whole_[i] = whole ? 1 : 0;
        }
      }
    }
  }
}

bool BlockCaster::wide_available() {
#if DELTACAST_WIDE_LANES
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

namespace {

// The end of the run of samples from k that lie in one node (in_node), from an estimate m > k that
// may overshoot by rounding, mostly by one sample: then the run's last sample is searched for in
// [k, m - 1). An estimate that falls short is left as it is (it only costs the caller a step).
template <class InNode>
std::int64_t corrected_run_end(std::int64_t k, std::int64_t m, const InNode& in_node) {
  if (!(m - 1 > k && !in_node(m - 1))) return m;
  std::int64_t in = k, out = m - 1;
  if (out - 1 > in && in_node(out - 1)) {
    in = out - 1;
  } else {
    if (out - 1 > in) out = out - 1;
    while (out - in > 1) {
      const std::int64_t mid = in + (out - in) / 2;
      (in_node(mid) ? in : out) = mid;
    }
  }
  return in + 1;
}

}  // namespace

// The first sample from k on whose brick's flag is not `flag` (k_end + 1 if none), where sample k's
// brick has that flag: the callers skip exactly such samples, since a flag other than 0 says the
// same (transparent, or all on the previous sample's side of the isovalue) everywhere.
//
// Each step jumps over the coarsest node with the flag that holds sample k's cell (skip_level_):
// the cell index of a computed sample position is monotone in k along each axis (every operation
// from k to the cell is monotone), so the samples of one node form a run of k. The run's end is
// estimated from where the ray leaves the node and then checked against the computed positions;
// an estimate that falls short only costs another step.
#if defined(__SSE2__)
// The node's exit along the three axes at once, in lanes 0-2 (lane 3 never valid), and the
// sample estimate by a multiply with 1 / dt: both only estimates, which the checks make exact.
std::int64_t BlockCaster::skip_end(const RaySetup& r, std::int64_t k, std::int64_t k_end,
                                   std::uint8_t flag) const {
  const __m128 o = _mm_load_ps(r.origin4), d = _mm_load_ps(r.dir4);
  const float t0 = r.t0, dt = dt_;
  // Sample j's position, computed as locate(r, j) does.
  const auto at = [&](std::int64_t j) {
    return _mm_add_ps(o, _mm_mul_ps(_mm_set1_ps(t0 + static_cast<float>(j) * dt), d));
  };
  const __m128 inv = _mm_setr_ps(r.inv_u_dir.x, r.inv_u_dir.y, r.inv_u_dir.z, 0.0f);
  const __m128i up = _mm_castps_si128(_mm_cmpgt_ps(d, _mm_setzero_ps()));
  const __m128i down = _mm_castps_si128(_mm_cmplt_ps(d, _mm_setzero_ps()));
  const __m128i up_one = _mm_srli_epi32(up, 31);
  const __m128 inf = _mm_set1_ps(std::numeric_limits<float>::infinity());
  __m128i cell;
  __m128 frac;
  sampler_.locate_lanes(at(k), &cell, &frac);
  std::size_t brick = brick_index(brick_lanes(cell));
  assert(skip_[brick] == flag);
  for (;;) {
    const __m128i shift = _mm_cvtsi32_si128(MinMaxOctree::kBrickShift + skip_level_[brick]);
    const __m128i node = _mm_sra_epi32(_mm_sub_epi32(cell, lo4_), shift);
    // The face the ray leaves by per axis: the node's upper face moving up (an exit only below
    // the last cell), its lower face moving down (only above cell 0).
    const __m128i face = _mm_add_epi32(lo4_, _mm_sll_epi32(_mm_add_epi32(node, up_one), shift));
    const __m128 valid = _mm_castsi128_ps(
        _mm_or_si128(_mm_andnot_si128(_mm_cmpgt_epi32(face, cap4i_), up),
                     _mm_and_si128(_mm_cmpgt_epi32(face, _mm_setzero_si128()), down)));
    const __m128 te = _mm_mul_ps(_mm_sub_ps(_mm_cvtepi32_ps(face), o), inv);
    __m128 t = _mm_or_ps(_mm_and_ps(valid, te), _mm_andnot_ps(valid, inf));
    t = _mm_min_ps(t, _mm_shuffle_ps(t, t, _MM_SHUFFLE(1, 0, 3, 2)));
    t = _mm_min_ps(t, _mm_shuffle_ps(t, t, _MM_SHUFFLE(2, 3, 0, 1)));
    const float x = (_mm_cvtss_f32(t) - t0) * inv_dt_;
    // At least k + 1; NaN or beyond k_end gives k_end + 1, which the check below corrects.
    std::int64_t m = k_end + 1;
    if (x < static_cast<float>(k_end)) {
      m = x > static_cast<float>(k) ? static_cast<std::int64_t>(x) + 1 : k + 1;
    }
    const auto in_node = [&](std::int64_t j) {
      __m128i c;
      __m128 f;
      sampler_.locate_lanes(at(j), &c, &f);
      const __m128i n = _mm_sra_epi32(_mm_sub_epi32(c, lo4_), shift);
      return _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(n, node))) == 0xf;
    };
    m = corrected_run_end(k, m, in_node);
    if (m > k_end) return m;
    k = m;
    sampler_.locate_lanes(at(k), &cell, &frac);
    brick = brick_index(brick_lanes(cell));
    if (skip_[brick] != flag) return k;
  }
}
#else
std::int64_t BlockCaster::skip_end(const RaySetup& r, std::int64_t k, std::int64_t k_end,
                                   std::uint8_t flag) const {
  CellSampler::Cell cell = locate(r, k);
  assert(brick_flag(cell) == flag);
  for (;;) {
    const int shift = MinMaxOctree::kBrickShift + skip_level_[brick_index(cell)];
    const int nx = (cell.x - lo_.x) >> shift, ny = (cell.y - lo_.y) >> shift,
              nz = (cell.z - lo_.z) >> shift;
    float t_exit = std::numeric_limits<float>::infinity();
    const auto exit_axis = [&](float d, float o, float inv, int lo, int node, int cap) {
      if (d > 0.0f) {
        const int c_hi = lo + ((node + 1) << shift);
        if (c_hi <= cap) t_exit = std::min(t_exit, (static_cast<float>(c_hi) - o) * inv);
      } else if (d < 0.0f) {
        const int c_lo = lo + (node << shift);
        if (c_lo > 0) t_exit = std::min(t_exit, (static_cast<float>(c_lo) - o) * inv);
      }
    };
    exit_axis(r.u_dir.x, r.u_origin.x, r.inv_u_dir.x, lo_.x, nx, cap_.x);
    exit_axis(r.u_dir.y, r.u_origin.y, r.inv_u_dir.y, lo_.y, ny, cap_.y);
    exit_axis(r.u_dir.z, r.u_origin.z, r.inv_u_dir.z, lo_.z, nz, cap_.z);
    const float x = (t_exit - r.t0) / dt_;
    // x >= 0 but for rounding, where truncation only errs high, which the check below corrects.
    std::int64_t m = x < static_cast<float>(k_end) ? static_cast<std::int64_t>(x) + 1 : k_end + 1;
    m = std::max(m, k + 1);
    const auto in_node = [&](std::int64_t j) {
      const CellSampler::Cell c = locate(r, j);
      return ((c.x - lo_.x) >> shift) == nx && ((c.y - lo_.y) >> shift) == ny &&
             ((c.z - lo_.z) >> shift) == nz;
    };
    m = corrected_run_end(k, m, in_node);
    if (m > k_end) return m;
    k = m;
    cell = locate(r, k);
    if (brick_flag(cell) != flag) return k;
  }
}
#endif

Rgba BlockCaster::cast(const Ray& ray, RenderStats& stats, glm::vec2 depths) const {
  RaySetup r;
  if (!setup_ray(ray, voxels_.grid(), dt_, &r)) return {};
  if (!(depths.x <= depths.y)) return {};
  // The samples to visit: within the depths, if given, and owned (decided from their float
  // positions, sample_range.h). A sample whose computed position lies in a node is within rounding
  // of the ray's point at its t, so its t is within the node's depth range but for that rounding,
  // which the two samples of margin cover; in iso mode the crossing after the last such sample is
  // one sample further.
  std::int64_t from = 0, to = r.k_max;
  if (std::isfinite(depths.x)) {
    const double first = std::floor((static_cast<double>(depths.x) - static_cast<double>(r.t0)) /
                                    static_cast<double>(r.dt)) -
                         2.0;
    if (first > static_cast<double>(to)) return {};
    if (first > 0.0) from = static_cast<std::int64_t>(first);
  }
  if (std::isfinite(depths.y)) {
    const double last = std::ceil((static_cast<double>(depths.y) - static_cast<double>(r.t0)) /
                                  static_cast<double>(r.dt)) +
                        2.0;
    if (last < static_cast<double>(from)) return {};
    if (last < static_cast<double>(to)) to = static_cast<std::int64_t>(last);
  }
  const SampleRun run = owned_samples(r, box_lo_, box_hi_, from, to);
  if (run.empty()) return {};
  const std::int64_t k_lo = run.begin, k_hi = run.end - 1;
  ++stats.rays;
#if defined(__SSE2__)
  if (settings_.mode == RenderMode::Dvr) {
    // cast_dvr_lanes holds sample indices in 32 bits.
    constexpr std::int64_t kLimit = std::numeric_limits<std::int32_t>::max() - 8;
    if (sampler_.quads() && k_lo >= -kLimit && k_hi <= kLimit) {
#if DELTACAST_WIDE_LANES
      if (wide_ && skipping_) return cast_dvr_lanes8(r, k_lo, k_hi, stats);
#endif
      return cast_dvr_lanes(r, k_lo, k_hi, stats);
    }
  } else if (sampler_.pairs()) {
    return cast_iso_lanes(r, k_lo, k_hi, stats);
  }
#endif
  return settings_.mode == RenderMode::Dvr ? cast_dvr(r, k_lo, k_hi, stats)
                                           : cast_iso(r, k_lo, k_hi, stats);
}

namespace {
[[maybe_unused]] inline bool inside(const glm::vec3& u, const glm::vec3& lo, const glm::vec3& hi) {
  return u.x >= lo.x && u.y >= lo.y && u.z >= lo.z && u.x < hi.x && u.y < hi.y && u.z < hi.z;
}
}  // namespace

namespace {

// Front-to-back accumulation of premultiplied RGBA: acc += (1 - acc.a) * s, per channel in float,
// the same operations whether done four channels at once or one by one.
#if defined(__SSE2__)
// A premultiplied sample in a register lit by the headlight's terms: light_premultiplied's
// operations on the colour lanes (rgb * colour + alpha * specular, then the smaller of that and
// alpha), alpha kept.
inline __m128 lit_sample(__m128 s, const detail::LightTerms& t) {
  const __m128 alpha = _mm_shuffle_ps(s, s, 0xff);
  const __m128 rgb = _mm_min_ps(
      _mm_add_ps(_mm_mul_ps(s, _mm_set1_ps(t.colour)), _mm_mul_ps(alpha, _mm_set1_ps(t.specular))),
      alpha);
  const __m128 colour_lanes = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
  return _mm_or_ps(_mm_and_ps(colour_lanes, rgb), _mm_andnot_ps(colour_lanes, s));
}

inline float alpha_of(__m128 s) {
  return _mm_cvtss_f32(_mm_shuffle_ps(s, s, 0xff));
}

class Accumulator {
 public:
  // `light(s)` returns the sample s lit (or s itself, unshaded).
  template <class Light>
  void add_lookup(const StepTable& table, float value, const Light& light) {
    const StepTable::Entry e = table.entry(value);
    const float* p = table.data() + 4 * static_cast<std::ptrdiff_t>(e.i);
    const __m128 a = _mm_loadu_ps(p), b = _mm_loadu_ps(p + 4);
    const __m128 s = light(_mm_add_ps(a, _mm_mul_ps(_mm_set1_ps(e.f), _mm_sub_ps(b, a))));
    const __m128 w = _mm_sub_ps(_mm_set1_ps(1.0f), _mm_shuffle_ps(acc_, acc_, 0xff));
    acc_ = _mm_add_ps(acc_, _mm_mul_ps(w, s));
  }
  float alpha() const { return _mm_cvtss_f32(_mm_shuffle_ps(acc_, acc_, 0xff)); }
  Rgba rgba() const {
    alignas(16) float v[4];
    _mm_store_ps(v, acc_);
    return {v[0], v[1], v[2], v[3]};
  }

 private:
  __m128 acc_ = _mm_setzero_ps();
};
#else
class Accumulator {
 public:
  template <class Light>
  void add_lookup(const StepTable& table, float value, const Light& light) {
    acc_ += (1.0f - acc_.a) * light(table.lookup(value));
  }
  float alpha() const { return acc_.a; }
  Rgba rgba() const { return {acc_.r, acc_.g, acc_.b, acc_.a}; }

 private:
  glm::vec4 acc_{0.0f};
};
#endif

}  // namespace

Rgba BlockCaster::cast_dvr(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                           RenderStats& stats) const {
  Accumulator acc;
  std::uint64_t taken = 0;
  const float art = settings_.art_threshold;
  for (std::int64_t k = k_lo; k <= k_hi;) {
    assert(inside(position(r, k), box_lo_, box_hi_));
    const CellSampler::Cell c = locate(r, k);
    if (skipping_) {
      if (const std::uint8_t flag = brick_flag(c); flag != 0) {
        k = skip_end(r, k, k_hi, flag);
        continue;
      }
    }
    ++taken;
    if (shade_) {
      // Only samples that add something are lit: a transparent one adds zero either way.
#if defined(__SSE2__)
      acc.add_lookup(table_, sampler_.read(c), [&](__m128 s) {
        if (!(alpha_of(s) > 0.0f)) return s;
        ++stats.shadings;
        return lit_sample(s, dvr_light(r, k));
      });
#else
      acc.add_lookup(table_, sampler_.read(c), [&](const glm::vec4& s) {
        if (!(s.a > 0.0f)) return s;
        ++stats.shadings;
        return light_premultiplied(s, dvr_light(r, k));
      });
#endif
    } else {
      acc.add_lookup(table_, sampler_.read(c), [](const auto& s) { return s; });
    }
    if (acc.alpha() >= art) break;
    ++k;
  }
  stats.samples += taken;
  return acc.rgba();
}

// A crossing lies between samples k-1 and k when they fall on different sides of the isovalue.
// Only the side of k-1 is needed to test; its value is read again only to refine a crossing.
// A run of samples inside a node whose whole range lies on the previous sample's side holds no
// crossing, so it is jumped over unread.
Rgba BlockCaster::cast_iso(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                           RenderStats& stats) const {
  const IsoSettings& iso = settings_.iso;
  glm::vec4 acc(0.0f);
  std::uint64_t taken = 0;
  bool have_prev = false;   // the side of sample k-1 is known
  bool prev_value = false;  // and so is its value, in prev
  bool prev_below = false;
  float prev = 0.0f;
  for (std::int64_t k = k_lo; k <= k_hi;) {
    assert(inside(position(r, k), box_lo_, box_hi_));
    const CellSampler::Cell c = locate(r, k);
    if (skipping_ && have_prev) {
      const std::uint8_t flag = brick_flag(c);
      if (flag != 0 && (flag == kSkipBelow) == prev_below) {
        k = skip_end(r, k, k_hi, flag);
        prev_value = false;
        continue;
      }
    }
    if (!have_prev && k > 0) {
      prev = sampler_.sample(position(r, k - 1));
      prev_below = prev < iso.value;
      have_prev = prev_value = true;
    }
    const float v = sampler_.read(c);
    const bool below = v < iso.value;
    ++taken;
    if (have_prev && prev_below != below && add_crossing(r, k, prev_value, prev, v, &acc, stats))
      break;
    prev = v;
    prev_below = below;
    have_prev = prev_value = true;
    ++k;
  }
  stats.samples += taken;
  return {acc.r, acc.g, acc.b, acc.a};
}

LightTerms BlockCaster::dvr_light(const RaySetup& r, std::int64_t k) const {
  const glm::vec3 g = sampler_.central_differences(locate(r, k));
  return dvr_light_terms(g * half_inv_spacing_, r.dir, settings_.iso, specular_floor_);
}

bool BlockCaster::add_crossing(const RaySetup& r, std::int64_t k, bool prev_known, float prev,
                               float v, glm::vec4* acc, RenderStats& stats) const {
  ++stats.shadings;
  const IsoSettings& iso = settings_.iso;
  if (!prev_known) prev = sampler_.sample(position(r, k - 1));
  const glm::vec3 hit = refine(r, k, prev, v);
  const glm::vec3 colour = shade_surface(voxels_.gradient_index(hit), r.dir, iso);
  const float a = iso.opacity;
  *acc += (1.0f - acc->a) * glm::vec4(colour * a, a);
  return acc->a >= settings_.art_threshold;
}

#if defined(__SSE2__)
namespace {

// The accumulation of a batch of samples (cast_dvr_lanes and cast_dvr_lanes8): the leading m,
// in order, but for those marked in `clear`, which add nothing; sample b's table entries are e[b]
// and e[b] + 1 with weight f[b] (StepTable::lookup). Returns the samples taken: m, or up to the one
// whose opacity reached `art`, which sets *done. `light(b, s)` returns sample b's s lit (shaded
// dvr) or s itself.
template <class Light>
inline int accumulate_leading(const StepTable& table, const std::int32_t* e, const float* f, int m,
                              unsigned clear, float art, __m128* acc, bool* done,
                              const Light& light) {
  const __m128 one = _mm_set1_ps(1.0f);
  __m128 a = *acc;
  int taken = m;
  for (unsigned todo = ((1u << m) - 1u) & ~clear; todo != 0; todo &= todo - 1u) {
    const int b = __builtin_ctz(todo);
    const float* p = table.data() + 4 * static_cast<std::ptrdiff_t>(e[b]);
    const __m128 lo = _mm_loadu_ps(p), hi = _mm_loadu_ps(p + 4);
    const __m128 s = light(b, _mm_add_ps(lo, _mm_mul_ps(_mm_set1_ps(f[b]), _mm_sub_ps(hi, lo))));
    a = _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(one, _mm_shuffle_ps(a, a, 0xff)), s));
    if (_mm_cvtss_f32(_mm_shuffle_ps(a, a, 0xff)) >= art) {
      *done = true;
      taken = b + 1;
      break;
    }
  }
  *acc = a;
  return taken;
}

}  // namespace

int BlockCaster::accumulate_batch(const RaySetup& r, std::int64_t k, const std::int32_t* e,
                                  const float* f, int m, unsigned clear, float art, __m128* acc,
                                  bool* done, RenderStats& stats) const {
  if (!shade_) {
    return accumulate_leading(table_, e, f, m, clear, art, acc, done,
                              [](int, __m128 s) { return s; });
  }
  return accumulate_leading(table_, e, f, m, clear, art, acc, done, [&](int b, __m128 s) {
    // Only samples that add something are lit: a transparent one adds zero either way.
    if (!(alpha_of(s) > 0.0f)) return s;
    ++stats.shadings;
    return lit_sample(s, dvr_light(r, k + b));
  });
}

// Samples go four at a time, sample k + j in lane j: their positions, cells, bricks, reads and
// table entries do not depend on the accumulator, so they are computed together, four
// independent chains in the same instructions, and then accumulated in sample order with the
// termination test after each. Only the leading samples of the four that lie in the run and in
// bricks that may contribute are accumulated; the first in a brick that cannot starts a skip,
// and the ones after it were computed for nothing. Each sample's operations are those of
// Accumulator::add_lookup(table_, read(locate(r, k))), lane by lane.
Rgba BlockCaster::cast_dvr_lanes(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                                 RenderStats& stats) const {
  const float t0 = r.t0, dt = dt_;
  const __m128 ox = _mm_set1_ps(r.origin4[0]), oy = _mm_set1_ps(r.origin4[1]),
               oz = _mm_set1_ps(r.origin4[2]);
  const __m128 dx = _mm_set1_ps(r.dir4[0]), dy = _mm_set1_ps(r.dir4[1]),
               dz = _mm_set1_ps(r.dir4[2]);
  const __m128 t0s = _mm_set1_ps(t0), dts = _mm_set1_ps(dt);
  const __m128i clear_below = _mm_set1_epi32(table_.clear_below());
  const __m128 t_lo = _mm_set1_ps(table_.index_lo()), t_scale = _mm_set1_ps(table_.index_scale());
  const __m128 t_last = _mm_set1_ps(table_.index_last());
  const float art = settings_.art_threshold;
  const bool skipping = skipping_;
  // k fits 32 bits (cast() checks), so converting it from 32 bits gives the same float.
  const __m128i lane = _mm_setr_epi32(0, 1, 2, 3);
  const __m128i k_hi4 = _mm_set1_epi32(static_cast<std::int32_t>(k_hi));
  const __m128i lo_x = _mm_set1_epi32(lo_.x), lo_y = _mm_set1_epi32(lo_.y),
                lo_z = _mm_set1_epi32(lo_.z);
  const __m128i bricks_x = _mm_set1_epi32(bricks_x_), bricks_y = _mm_set1_epi32(bricks_y_);
  const std::uint8_t* skip = skip_.data();
  __m128 acc = _mm_setzero_ps();
  std::uint64_t taken = 0;
  std::int64_t k = k_lo;
  for (;;) {
    assert(inside(position(r, k), box_lo_, box_hi_));
    const __m128i kj = _mm_add_epi32(_mm_set1_epi32(static_cast<std::int32_t>(k)), lane);
    const __m128i past = _mm_cmpgt_epi32(kj, k_hi4);
    // Past the run's end the last sample is read again (a read outside the run could fall
    // outside the block), never accumulated.
    const __m128i kc = _mm_or_si128(_mm_and_si128(past, k_hi4), _mm_andnot_si128(past, kj));
    const __m128 t = _mm_add_ps(t0s, _mm_mul_ps(_mm_cvtepi32_ps(kc), dts));
    const CellSampler::Cells4 c =
        sampler_.locate4(_mm_add_ps(ox, _mm_mul_ps(t, dx)), _mm_add_ps(oy, _mm_mul_ps(t, dy)),
                         _mm_add_ps(oz, _mm_mul_ps(t, dz)));
    // Bit j: sample k + j is in the run and, skipping, in a brick that may contribute.
    unsigned keep = ~static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(past))) & 0xfu;
    alignas(16) std::int32_t brick[4];
    if (skipping) {
      const auto axis = [](__m128i cell, __m128i lo) {
        return _mm_srai_epi32(_mm_sub_epi32(cell, lo), MinMaxOctree::kBrickShift);
      };
      const __m128i w = _mm_add_epi32(axis(c.y, lo_y), mul32(axis(c.z, lo_z), bricks_y));
      _mm_store_si128(reinterpret_cast<__m128i*>(brick),
                      _mm_add_epi32(axis(c.x, lo_x), mul32(w, bricks_x)));
      unsigned open = 0;
      for (int b = 0; b < 4; ++b) open |= static_cast<unsigned>(skip[brick[b]] == 0) << b;
      keep &= open;
    }
    // The leading samples to accumulate.
    const int m = __builtin_ctz(~keep);
    bool done = false;
    if (m > 0) {
      // StepTable::lookup of each lane's value: the clamped table position, then the entries.
      __m128 x = _mm_mul_ps(_mm_sub_ps(sampler_.read4(c), t_lo), t_scale);
      x = _mm_min_ps(t_last, _mm_max_ps(_mm_setzero_ps(), x));  // StepTable::entry's clamp
      const __m128i xi = _mm_cvttps_epi32(x);
      alignas(16) float f[4];
      alignas(16) std::int32_t e[4];
      _mm_store_ps(f, _mm_sub_ps(x, _mm_cvtepi32_ps(xi)));
      _mm_store_si128(reinterpret_cast<__m128i*>(e), xi);
      // Samples in the table's leading zero stretch add exactly nothing (acc + w * 0 == acc).
      const unsigned clear = static_cast<unsigned>(
          _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(clear_below, xi))));
      const int j = accumulate_batch(r, k, e, f, m, clear, art, &acc, &done, stats);
      taken += static_cast<std::uint64_t>(j);
      k += j;
    }
    if (done || k > k_hi) break;
    if (m < 4) {
      // Sample k is in a brick that cannot contribute.
      k = skip_end(r, k, k_hi, skip[brick[m]]);
      if (k > k_hi) break;
    }
  }
  stats.samples += taken;
  alignas(16) float rgba[4];
  _mm_store_ps(rgba, acc);
  return {rgba[0], rgba[1], rgba[2], rgba[3]};
}

#if DELTACAST_WIDE_LANES
namespace {

#define DELTACAST_AVX2 __attribute__((target("avx2"), always_inline)) inline

// Local indices of cell - 1 .. cell + 2 along one axis, clamped to [0, last] in global terms.
DELTACAST_AVX2 void clamped_around(__m256i cell, int lo, int last, __m256i* out) {
  const __m256i top = _mm256_set1_epi32(last), base = _mm256_set1_epi32(lo);
  for (int i = 0; i < 4; ++i) {
    const __m256i n = _mm256_add_epi32(cell, _mm256_set1_epi32(i - 1));
    out[i] =
        _mm256_sub_epi32(_mm256_min_epi32(_mm256_max_epi32(n, _mm256_setzero_si256()), top), base);
  }
}

DELTACAST_AVX2 __m256 gather_voxels(const float* base, __m256i x, __m256i y, __m256i z,
                                    __m256i size_x, __m256i size_y) {
  const __m256i at = _mm256_add_epi32(
      x, _mm256_mullo_epi32(_mm256_add_epi32(y, _mm256_mullo_epi32(z, size_y)), size_x));
  return _mm256_i32gather_ps(base, at, 4);
}

DELTACAST_AVX2 __m256 lerp8(__m256 t, __m256 p, __m256 q) {
  return _mm256_add_ps(p, _mm256_mul_ps(t, _mm256_sub_ps(q, p)));
}

// CellSampler::read's interpolation of eight corner values g[n], corner n = (n & 1, (n >> 1) & 1,
// n >> 2).
DELTACAST_AVX2 __m256 trilinear8(const __m256* g, __m256 fx, __m256 fy, __m256 fz) {
  const __m256 c00 = lerp8(fx, g[0], g[1]), c10 = lerp8(fx, g[2], g[3]);
  const __m256 c01 = lerp8(fx, g[4], g[5]), c11 = lerp8(fx, g[6], g[7]);
  return lerp8(fz, lerp8(fy, c00, c10), lerp8(fy, c01, c11));
}

// 64-bit lanes 0 2 1 3 of v: the order _mm256_shuffle_ps of two pair gathers leaves undone.
DELTACAST_AVX2 __m256 lanes_in_order(__m256 v) {
  return _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(v), _MM_SHUFFLE(3, 1, 2, 0)));
}

// Voxels (x, x + 1) of eight rows: the local index of x per lane in `at`. Returns the x voxels in
// `first` and the x + 1 ones in `second`, lane by lane.
DELTACAST_AVX2 void gather_pairs(const float* base, __m256i at, __m256* first, __m256* second) {
  // The masked form, every lane on: the plain one starts from an undefined register, which GCC
  // reports as maybe uninitialized.
  const double* pairs = reinterpret_cast<const double*>(base);
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi32(-1)), none = _mm256_setzero_pd();
  const __m256 lo =
      _mm256_castpd_ps(_mm256_mask_i32gather_pd(none, pairs, _mm256_castsi256_si128(at), all, 4));
  const __m256 hi = _mm256_castpd_ps(
      _mm256_mask_i32gather_pd(none, pairs, _mm256_extracti128_si256(at, 1), all, 4));
  // Lanes 0 1 4 5 | 2 3 6 7 after the shuffles.
  *first = lanes_in_order(_mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0)));
  *second = lanes_in_order(_mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1)));
}

#undef DELTACAST_AVX2

}  // namespace

// Per lane: the cell's neighbours from cell - 1 to cell + 2 clamped to the volume, as
// CellSampler::central_differences takes them, their 32 voxels gathered; the corners' differences,
// interpolated x, then y, then z; then dvr_light_terms' operations.
__attribute__((target("avx2"))) void BlockCaster::dvr_light8(const RaySetup& r, __m256i nx,
                                                             __m256i ny, __m256i nz, __m256 fx,
                                                             __m256 fy, __m256 fz, unsigned lanes,
                                                             float* colour, float* specular) const {
  const CellSampler::Layout v = sampler_.layout();
  const glm::ivec3 dims = voxels_.grid().dims;
  __m256i xs[4], ys[4], zs[4];  // index 1 is the cell's own corner, 2 the one above it
  clamped_around(nx, v.lo.x, dims.x - 1, xs);
  clamped_around(ny, v.lo.y, dims.y - 1, ys);
  clamped_around(nz, v.lo.z, dims.z - 1, zs);
  const __m256i size_x = _mm256_set1_epi32(v.size.x), size_y = _mm256_set1_epi32(v.size.y);
  // The 4 x 4 x 4 neighbourhood less its edges and corners: what the differences read. Where
  // no lane's x neighbours are clamped (cell - 1 >= 0, cell + 2 < dims), they are adjacent and go
  // in pairs: half the elements to gather.
  __m256 at[4][4][4];
  const bool unclamped_x = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_or_si256(
                               _mm256_cmpgt_epi32(_mm256_set1_epi32(1), nx),
                               _mm256_cmpgt_epi32(nx, _mm256_set1_epi32(dims.x - 3))))) == 0;
  for (int k = 0; k < 4; ++k) {
    for (int j = 0; j < 4; ++j) {
      const bool inner = (j == 1 || j == 2) && (k == 1 || k == 2);
      if (!inner && !((j == 1 || j == 2) || (k == 1 || k == 2))) continue;  // an edge row
      if (unclamped_x) {
        const __m256i row =
            _mm256_mullo_epi32(_mm256_add_epi32(ys[j], _mm256_mullo_epi32(zs[k], size_y)), size_x);
        if (inner) {
          gather_pairs(v.base, _mm256_add_epi32(xs[0], row), &at[k][j][0], &at[k][j][1]);
          gather_pairs(v.base, _mm256_add_epi32(xs[2], row), &at[k][j][2], &at[k][j][3]);
        } else {
          gather_pairs(v.base, _mm256_add_epi32(xs[1], row), &at[k][j][1], &at[k][j][2]);
        }
        continue;
      }
      for (int i = inner ? 0 : 1; i < (inner ? 4 : 3); ++i) {
        at[k][j][i] = gather_voxels(v.base, xs[i], ys[j], zs[k], size_x, size_y);
      }
    }
  }
  __m256 dx[8], dy[8], dz[8];
  for (int n = 0; n < 8; ++n) {
    const int a = 1 + (n & 1), b = 1 + ((n >> 1) & 1), d = 1 + (n >> 2);
    dx[n] = _mm256_sub_ps(at[d][b][a + 1], at[d][b][a - 1]);
    dy[n] = _mm256_sub_ps(at[d][b + 1][a], at[d][b - 1][a]);
    dz[n] = _mm256_sub_ps(at[d + 1][b][a], at[d - 1][b][a]);
  }
  const __m256 gx = _mm256_mul_ps(trilinear8(dx, fx, fy, fz), _mm256_set1_ps(half_inv_spacing_.x));
  const __m256 gy = _mm256_mul_ps(trilinear8(dy, fx, fy, fz), _mm256_set1_ps(half_inv_spacing_.y));
  const __m256 gz = _mm256_mul_ps(trilinear8(dz, fx, fy, fz), _mm256_set1_ps(half_inv_spacing_.z));
  const __m256 len2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(gx, gx), _mm256_mul_ps(gy, gy)),
                                    _mm256_mul_ps(gz, gz));
  const __m256 along = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(gx, _mm256_set1_ps(r.dir.x)),
                                                   _mm256_mul_ps(gy, _mm256_set1_ps(r.dir.y))),
                                     _mm256_mul_ps(gz, _mm256_set1_ps(r.dir.z)));
  const __m256 magnitude = _mm256_andnot_ps(_mm256_set1_ps(-0.0f), along);
  // std::min(x, 1) is x unless 1 < x, as here; x is never NaN (|g.l| <= |g|).
  const __m256 facing =
      _mm256_min_ps(_mm256_div_ps(magnitude, _mm256_sqrt_ps(len2)), _mm256_set1_ps(1.0f));
  const IsoSettings& w = settings_.iso;
  const __m256 lit =
      _mm256_add_ps(_mm256_set1_ps(w.ambient), _mm256_mul_ps(_mm256_set1_ps(w.diffuse), facing));
  // A direction only where 0 < len2 < infinity (dvr_light_terms).
  const __m256 directed = _mm256_and_ps(
      _mm256_cmp_ps(len2, _mm256_setzero_ps(), _CMP_GT_OQ),
      _mm256_cmp_ps(len2, _mm256_set1_ps(std::numeric_limits<float>::infinity()), _CMP_LT_OQ));
  _mm256_store_ps(colour, _mm256_blendv_ps(_mm256_set1_ps(w.ambient + w.diffuse), lit, directed));
  alignas(32) float d[8];
  _mm256_store_ps(d, facing);
  const unsigned shown = lanes & static_cast<unsigned>(_mm256_movemask_ps(directed));
  for (int j = 0; j < 8; ++j) {
    const bool shine = ((shown >> j) & 1u) != 0 && !(d[j] < specular_floor_);
    specular[j] = shine ? w.specular * std::pow(d[j], w.shininess) : 0.0f;
  }
}

// cast_dvr_lanes with sample k + j in lane j of eight: the same operations per lane in the same
// order (no fused multiply-add: this function is compiled for AVX2 alone), the corner values and
// the flags fetched by gathers. Only used with skipping on (the flags come from brick_skip_).
__attribute__((target("avx2"))) Rgba BlockCaster::cast_dvr_lanes8(const RaySetup& r,
                                                                  std::int64_t k_lo,
                                                                  std::int64_t k_hi,
                                                                  RenderStats& stats) const {
  const CellSampler::Layout v = sampler_.layout();
  const __m256 ox = _mm256_set1_ps(r.origin4[0]), oy = _mm256_set1_ps(r.origin4[1]),
               oz = _mm256_set1_ps(r.origin4[2]);
  const __m256 dx = _mm256_set1_ps(r.dir4[0]), dy = _mm256_set1_ps(r.dir4[1]),
               dz = _mm256_set1_ps(r.dir4[2]);
  const __m256 t0s = _mm256_set1_ps(r.t0), dts = _mm256_set1_ps(dt_);
  const __m256 zero = _mm256_setzero_ps();
  const __m256 hi_x = _mm256_set1_ps(v.hi.x), hi_y = _mm256_set1_ps(v.hi.y),
               hi_z = _mm256_set1_ps(v.hi.z);
  const __m256 cap_x = _mm256_set1_ps(static_cast<float>(v.cap.x)),
               cap_y = _mm256_set1_ps(static_cast<float>(v.cap.y)),
               cap_z = _mm256_set1_ps(static_cast<float>(v.cap.z));
  const __m256i vlo_x = _mm256_set1_epi32(v.lo.x), vlo_y = _mm256_set1_epi32(v.lo.y),
                vlo_z = _mm256_set1_epi32(v.lo.z);
  const __m256i size_x = _mm256_set1_epi32(v.size.x), size_y = _mm256_set1_epi32(v.size.y);
  const __m256i lo_x = _mm256_set1_epi32(lo_.x), lo_y = _mm256_set1_epi32(lo_.y),
                lo_z = _mm256_set1_epi32(lo_.z);
  const __m256i bricks_x = _mm256_set1_epi32(bricks_x_), bricks_y = _mm256_set1_epi32(bricks_y_);
  const __m256i low_byte = _mm256_set1_epi32(0xff);
  const __m256 t_lo = _mm256_set1_ps(table_.index_lo()),
               t_scale = _mm256_set1_ps(table_.index_scale()),
               t_last = _mm256_set1_ps(table_.index_last());
  const float* base = v.base;
  const int* flags = reinterpret_cast<const int*>(brick_skip_.data());
  const __m256i clear_below = _mm256_set1_epi32(table_.clear_below());
  const float art = settings_.art_threshold;
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i k_hi8 = _mm256_set1_epi32(static_cast<std::int32_t>(k_hi));
  __m128 acc = _mm_setzero_ps();
  std::uint64_t taken = 0;
  std::int64_t k = k_lo;
  for (;;) {
    assert(inside(position(r, k), box_lo_, box_hi_));
    const __m256i kj = _mm256_add_epi32(_mm256_set1_epi32(static_cast<std::int32_t>(k)), lane);
    const __m256i past = _mm256_cmpgt_epi32(kj, k_hi8);
    const __m256i kc = _mm256_blendv_epi8(kj, k_hi8, past);
    const __m256 t = _mm256_add_ps(t0s, _mm256_mul_ps(_mm256_cvtepi32_ps(kc), dts));
    // CellSampler::locate4, axis by axis.
    const __m256 ux = _mm256_add_ps(ox, _mm256_mul_ps(t, dx));
    const __m256 uy = _mm256_add_ps(oy, _mm256_mul_ps(t, dy));
    const __m256 uz = _mm256_add_ps(oz, _mm256_mul_ps(t, dz));
    const __m256 cx = _mm256_min_ps(hi_x, _mm256_max_ps(zero, ux));
    const __m256 cy = _mm256_min_ps(hi_y, _mm256_max_ps(zero, uy));
    const __m256 cz = _mm256_min_ps(hi_z, _mm256_max_ps(zero, uz));
    const __m256 ix = _mm256_min_ps(cap_x, _mm256_cvtepi32_ps(_mm256_cvttps_epi32(cx)));
    const __m256 iy = _mm256_min_ps(cap_y, _mm256_cvtepi32_ps(_mm256_cvttps_epi32(cy)));
    const __m256 iz = _mm256_min_ps(cap_z, _mm256_cvtepi32_ps(_mm256_cvttps_epi32(cz)));
    const __m256 fx = _mm256_sub_ps(cx, ix), fy = _mm256_sub_ps(cy, iy), fz = _mm256_sub_ps(cz, iz);
    const __m256i nx = _mm256_cvttps_epi32(ix), ny = _mm256_cvttps_epi32(iy),
                  nz = _mm256_cvttps_epi32(iz);
    // Bit j: sample k + j is in the run and in a brick that may contribute.
    const __m256i brick = _mm256_add_epi32(
        _mm256_srai_epi32(_mm256_sub_epi32(nx, lo_x), MinMaxOctree::kBrickShift),
        _mm256_mullo_epi32(
            _mm256_add_epi32(
                _mm256_srai_epi32(_mm256_sub_epi32(ny, lo_y), MinMaxOctree::kBrickShift),
                _mm256_mullo_epi32(
                    _mm256_srai_epi32(_mm256_sub_epi32(nz, lo_z), MinMaxOctree::kBrickShift),
                    bricks_y)),
            bricks_x));
    const __m256i flag = _mm256_and_si256(_mm256_i32gather_epi32(flags, brick, 1), low_byte);
    const unsigned open = static_cast<unsigned>(
        _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(flag, _mm256_setzero_si256()))));
    const unsigned keep =
        open & ~static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(past))) & 0xffu;
    // The leading samples to accumulate.
    const int m = __builtin_ctz(~keep);
    bool done = false;
    if (m > 0) {
      // CellSampler::read4: the corner offset, the eight corners, x, then y, then z.
      const __m256i at = _mm256_add_epi32(
          _mm256_sub_epi32(nx, vlo_x),
          _mm256_mullo_epi32(
              _mm256_add_epi32(_mm256_sub_epi32(ny, vlo_y),
                               _mm256_mullo_epi32(_mm256_sub_epi32(nz, vlo_z), size_y)),
              size_x));
      const __m256 v000 = _mm256_i32gather_ps(base, at, 4);
      const __m256 v100 = _mm256_i32gather_ps(base + 1, at, 4);
      const __m256 v010 = _mm256_i32gather_ps(base + v.dy, at, 4);
      const __m256 v110 = _mm256_i32gather_ps(base + v.dy + 1, at, 4);
      const __m256 v001 = _mm256_i32gather_ps(base + v.dz, at, 4);
      const __m256 v101 = _mm256_i32gather_ps(base + v.dz + 1, at, 4);
      const __m256 v011 = _mm256_i32gather_ps(base + v.dz + v.dy, at, 4);
      const __m256 v111 = _mm256_i32gather_ps(base + v.dz + v.dy + 1, at, 4);
      const __m256 c00 = _mm256_add_ps(v000, _mm256_mul_ps(fx, _mm256_sub_ps(v100, v000)));
      const __m256 c10 = _mm256_add_ps(v010, _mm256_mul_ps(fx, _mm256_sub_ps(v110, v010)));
      const __m256 c01 = _mm256_add_ps(v001, _mm256_mul_ps(fx, _mm256_sub_ps(v101, v001)));
      const __m256 c11 = _mm256_add_ps(v011, _mm256_mul_ps(fx, _mm256_sub_ps(v111, v011)));
      const __m256 c0 = _mm256_add_ps(c00, _mm256_mul_ps(fy, _mm256_sub_ps(c10, c00)));
      const __m256 c1 = _mm256_add_ps(c01, _mm256_mul_ps(fy, _mm256_sub_ps(c11, c01)));
      const __m256 value = _mm256_add_ps(c0, _mm256_mul_ps(fz, _mm256_sub_ps(c1, c0)));
      // StepTable::lookup's table position, clamped as StepTable::entry does.
      __m256 x = _mm256_mul_ps(_mm256_sub_ps(value, t_lo), t_scale);
      x = _mm256_min_ps(t_last, _mm256_max_ps(zero, x));
      const __m256i xi = _mm256_cvttps_epi32(x);
      const unsigned clear = static_cast<unsigned>(
          _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(clear_below, xi))));
      alignas(32) float f[8];
      alignas(32) std::int32_t e[8];
      _mm256_store_ps(f, _mm256_sub_ps(x, _mm256_cvtepi32_ps(xi)));
      _mm256_store_si256(reinterpret_cast<__m256i*>(e), xi);
      int j = 0;
      if (shade_) {
        alignas(32) float colour[8], specular[8];
        // The lanes to light: those accumulated whose sample has some opacity (alpha as
        // accumulate_leading interpolates it); often none, at the edges of what may contribute.
        unsigned lanes = 0;
        for (unsigned todo = ((1u << m) - 1u) & ~clear; todo != 0; todo &= todo - 1u) {
          const int b = __builtin_ctz(todo);
          const float* p = table_.data() + 4 * static_cast<std::ptrdiff_t>(e[b]);
          if (p[3] + f[b] * (p[7] - p[3]) > 0.0f) lanes |= 1u << b;
        }
        if (lanes != 0) dvr_light8(r, nx, ny, nz, fx, fy, fz, lanes, colour, specular);
        j = accumulate_leading(table_, e, f, m, clear, art, &acc, &done, [&](int b, __m128 s) {
          if (!(alpha_of(s) > 0.0f)) return s;
          ++stats.shadings;
          return lit_sample(s, LightTerms{colour[b], specular[b]});
        });
      } else {
        j = accumulate_batch(r, k, e, f, m, clear, art, &acc, &done, stats);
      }
      taken += static_cast<std::uint64_t>(j);
      k += j;
    }
    if (done || k > k_hi) break;
    if (m < 8) {
      // Sample k is in a brick that cannot contribute.
      alignas(32) std::int32_t fl[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(fl), flag);
      k = skip_end(r, k, k_hi, static_cast<std::uint8_t>(fl[m]));
      if (k > k_hi) break;
    }
  }
  stats.samples += taken;
  alignas(16) float rgba[4];
  _mm_store_ps(rgba, acc);
  return {rgba[0], rgba[1], rgba[2], rgba[3]};
}
#endif

Rgba BlockCaster::cast_iso_lanes(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                                 RenderStats& stats) const {
  const __m128 o = _mm_load_ps(r.origin4), d = _mm_load_ps(r.dir4);
  const float t0 = r.t0, dt = dt_;
  const auto at = [&](std::int64_t k) {
    return _mm_add_ps(o, _mm_mul_ps(_mm_set1_ps(t0 + static_cast<float>(k) * dt), d));
  };
  const float iso = settings_.iso.value;
  const bool skipping = skipping_;
  glm::vec4 acc(0.0f);
  std::uint64_t taken = 0;
  bool have_prev = false;   // the side of sample k-1 is known
  bool prev_value = false;  // and so is its value, in prev
  bool prev_below = false;
  float prev = 0.0f;
  std::int64_t k = k_lo;
  __m128i cell;
  __m128 frac;
  sampler_.locate_lanes(at(k), &cell, &frac);
  bool done = false;
  while (!done) {
    assert(inside(position(r, k), box_lo_, box_hi_));
    __m128i brick = _mm_setzero_si128();
    std::uint8_t flag = 0;
    if (skipping) {
      brick = brick_lanes(cell);
      flag = brick_flag(brick);
      if (have_prev && flag != 0 && (flag == kSkipBelow) == prev_below) {
        k = skip_end(r, k, k_hi, flag);
        prev_value = false;
        if (k > k_hi) break;
        sampler_.locate_lanes(at(k), &cell, &frac);
        continue;
      }
    }
    if (!have_prev && k > 0) {
      prev = sampler_.sample(position(r, k - 1));
      prev_below = prev < iso;
      have_prev = prev_value = true;
    }
    // The samples up to the next brick, or up to the next change of side: in a brick all on one
    // side (flag != 0) the first sample sets that side and the rest can be skipped, so only
    // bricks with flag 0 are read on.
    for (;;) {
      const float v = _mm_cvtss_f32(sampler_.read_lanes(cell, frac));
      const bool below = v < iso;
      ++taken;
      const bool crossed = have_prev && prev_below != below;
      if (crossed && add_crossing(r, k, prev_value, prev, v, &acc, stats)) {
        done = true;
        break;
      }
      prev = v;
      prev_below = below;
      have_prev = prev_value = true;
      if (++k > k_hi) {
        done = true;
        break;
      }
      sampler_.locate_lanes(at(k), &cell, &frac);
      if (skipping &&
          (crossed || flag != 0 ||
           _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(brick_lanes(cell), brick))) != 0xf)) {
        break;
      }
    }
  }
  stats.samples += taken;
  return {acc.r, acc.g, acc.b, acc.a};
}
#endif

// The crossing between samples k-1 (value a) and k (value b): a linear estimate improved by one
// step of regula falsi on the interpolated field.
glm::vec3 BlockCaster::refine(const RaySetup& r, std::int64_t k, float a, float b) const {
  const float iso = settings_.iso.value;
  const float t_a = r.t0 + static_cast<float>(k - 1) * dt_;
  float lo = 0.0f, hi = 1.0f, f_lo = a - iso, f_hi = b - iso;
  float f = f_lo / (f_lo - f_hi);
  const float v = sampler_.sample(r.u_origin + (t_a + f * dt_) * r.u_dir) - iso;
  if ((v < 0.0f) == (f_lo < 0.0f)) {
    lo = f;
    f_lo = v;
  } else {
    hi = f;
    f_hi = v;
  }
  if (f_lo != f_hi) f = lo + (hi - lo) * f_lo / (f_lo - f_hi);
  return r.u_origin + (t_a + f * dt_) * r.u_dir;
}

}  // namespace detail

namespace {

void check_settings(const RenderSettings& settings) {
  if (settings.threads < 1) {
    std::ostringstream s;
    s << "threads " << settings.threads << " is not a thread count: give 1 or more";
    throw UserError(s.str());
  }
  const int l = settings.adaptive_lattice_px;
  if (settings.adaptive && (l < 1 || l > 64 || (l & (l - 1)) != 0)) {
    std::ostringstream s;
    s << "adaptive lattice " << l << " px is not a power of two in [1, 64]";
    throw UserError(s.str());
  }
}

// Rows taken at a time from a band's counter: few enough that the bands even out at the end.
constexpr int kRowsPerTake = 2;

// Every row of `rect`, shared out to `threads` workers; each pixel is computed alone, so the
// image does not depend on the thread count. The rows are cut into one contiguous band per
// worker, which it works through from the top, and a worker whose band is done takes rows from
// the next bands that are not: neighbouring rows read the same bricks, and on one core they share
// its cache (rows dealt out one at a time left each core's cache holding the whole frame's
// bricks). With `mask`, pixels it leaves unmarked are not cast: their rays are exactly empty, and
// the image already holds zero there.
void cast_rows(const Camera& camera, const detail::BlockCaster& caster,
               const detail::ContributionMask* mask, int threads, Image& image,
               RenderStats& stats) {
  const Rect rect = image.rect();
  const int workers = std::max(std::min(threads, rect.height()), 1);
  struct alignas(64) Band {
    std::atomic<int> next{0};
    int end = 0;
  };
  std::vector<Band> bands(static_cast<std::size_t>(workers));
  for (int b = 0; b < workers; ++b) {
    const auto edge = [&](int i) {
      return rect.y0 + static_cast<int>(std::int64_t{rect.height()} * i / workers);
    };
    bands[static_cast<std::size_t>(b)].next = edge(b);
    bands[static_cast<std::size_t>(b)].end = edge(b + 1);
  }
  std::atomic<int> next_worker{0};
  const auto work = [&](RenderStats& local) {
    const int own = next_worker++;
    for (int i = 0; i < workers; ++i) {
      Band& band = bands[static_cast<std::size_t>((own + i) % workers)];
      for (int y0 = band.next.fetch_add(kRowsPerTake); y0 < band.end;
           y0 = band.next.fetch_add(kRowsPerTake)) {
        for (int y = y0; y < std::min(y0 + kRowsPerTake, band.end); ++y) {
          for (int x = rect.x0; x < rect.x1; ++x) {
            if (mask && !mask->marked(x, y)) continue;
            image.at(x, y) = mask ? caster.cast(camera.ray(x, y), local, mask->depths(x, y))
                                  : caster.cast(camera.ray(x, y), local);
            ++local.rays_cast;
          }
        }
      }
    }
  };
  detail::run_workers(workers, work, stats);
}

// One frame of `caster`'s block seen by `camera`.
Image render_image(const Camera& camera, const detail::BlockCaster& caster, const Box3i& owned,
                   RenderStats* stats, const Rect* clip = nullptr) {
  const RenderSettings& settings = caster.settings();
  Rect rect = camera.bounding_rect(owned_world_box(caster.grid(), owned));
  if (clip) rect = intersect(rect, *clip);
  Image image(rect);
  if (rect.empty() || owned.empty()) return image;
  RenderStats local;
  local.pixels = static_cast<std::uint64_t>(rect.area());
  if (settings.adaptive) {
    detail::cast_adaptive(camera, caster, settings, image, local);
  } else {
    // Empty screen space is skipped with the octree, exactly (contribution_mask.h).
    std::optional<detail::ContributionMask> mask;
    if (settings.octree) mask.emplace(camera, caster, rect, settings.threads, &local);
    cast_rows(camera, caster, mask ? &*mask : nullptr, settings.threads, image, local);
  }
  if (stats) stats->add(local);
  return image;
}

}  // namespace

BlockRenderer::BlockRenderer(const VoxelBlock& voxels, const MinMaxOctree& octree,
                             const Box3i& owned, const RenderSettings& settings)
    : owned_(owned) {
  check_settings(settings);
  caster_ = std::make_unique<detail::BlockCaster>(voxels, &octree, owned, settings);
}

BlockRenderer::~BlockRenderer() = default;
BlockRenderer::BlockRenderer(BlockRenderer&&) noexcept = default;
BlockRenderer& BlockRenderer::operator=(BlockRenderer&&) noexcept = default;

Image BlockRenderer::render(const Camera& camera, RenderStats* stats) const {
  return render_image(camera, *caster_, owned_, stats);
}

Image BlockRenderer::render(const Camera& camera, const Rect& clip, RenderStats* stats) const {
  return render_image(camera, *caster_, owned_, stats, &clip);
}

Image render_block(const Camera& camera, const VoxelBlock& voxels, const MinMaxOctree& octree,
                   const Box3i& owned, const RenderSettings& settings, RenderStats* stats) {
  return BlockRenderer(voxels, octree, owned, settings).render(camera, stats);
}

Image render_block(const Camera& camera, const VoxelBlock& voxels, const Box3i& owned,
                   const RenderSettings& settings, RenderStats* stats) {
  check_settings(settings);
  if (settings.octree || settings.adaptive) {
    const MinMaxOctree octree(voxels);
    return render_image(camera, detail::BlockCaster(voxels, &octree, owned, settings), owned,
                        stats);
  }
  return render_image(camera, detail::BlockCaster(voxels, nullptr, owned, settings), owned, stats);
}

}  // namespace deltacast
