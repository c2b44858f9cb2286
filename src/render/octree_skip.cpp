// The octree's skip tables for one block and the jump over the samples they let a ray skip.
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "block_caster.h"

namespace deltacast::detail {

// The per-node flags of the block's octree (skippable()): dvr, transparent through the node's value
// range; iso, wholly below or wholly at or above the isovalue.
void BlockCaster::set_skip_flags() {
  skip_.resize(octree_->node_total());
  const float iso = settings_.iso.value;
  const bool dvr = settings_.mode == RenderMode::Dvr;
  for (std::size_t i = 0; i < skip_.size(); ++i) {
    const ValueRange r = octree_->ranges()[i];
    if (dvr) {
      skip_[i] = table_.transparent_over(r.min, r.max) ? kSkipTransparent : 0;
    } else {
      skip_[i] = r.max < iso ? kSkipBelow : (r.min >= iso ? kSkipAbove : 0);
    }
  }
}

// Per brick, the coarsest level up to which every node holding it has the brick's flag: the
// node that a skip starting in the brick jumps over. Found top-down for every node: a node's
// level is its parent's when the parent has the node's flag, else its own.
void BlockCaster::set_skip_levels() {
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
  brick_flags_ = reinterpret_cast<const int*>(brick_skip_.data());
}

// Bottom-up: a node is whole when it may contribute and so does every brick in it.
void BlockCaster::set_whole() {
  whole_.assign(skip_.size(), 0);
  for (int level = 0; level < octree_->levels(); ++level) {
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

void BlockCaster::build_skip_tables() {
  for (int level = 0; level < octree_->levels(); ++level) {
    counts_.push_back(octree_->node_counts(level));
  }
  // node_world_box takes each axis from the node's index along it alone.
  node_coords_.resize(counts_.size());
  for (int level = 0; level < octree_->levels(); ++level) {
    for (int a = 0; a < 3; ++a) {
      std::vector<glm::vec2>& c =
          node_coords_[static_cast<std::size_t>(level)][static_cast<std::size_t>(a)];
      for (int i = 0; i < counts_[static_cast<std::size_t>(level)][a]; ++i) {
        glm::ivec3 node(0);
        node[a] = i;
        const Box3f box = octree_->node_world_box(grid(), level, node);
        c.emplace_back(box.lo[a], box.hi[a]);
      }
    }
  }
  bricks_x_ = counts_[0].x;
  bricks_y_ = counts_[0].y;
  set_skip_flags();
  set_skip_levels();
  set_whole();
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

}  // namespace deltacast::detail
