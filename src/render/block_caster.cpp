// BlockCaster: one ray's samples within the owned box, each sent to the kernel for its mode and
// the processor's lanes.
#include "block_caster.h"

#include <cmath>
#include <limits>

#include "deltacast/check.h"

namespace deltacast::detail {

bool setup_ray(const Ray& ray, const GridInfo& grid, float dt, RaySetup* out) {
  return setup_ray(ray, grid, 1.0f / grid.spacing, dt, out);
}

bool setup_ray(const Ray& ray, const GridInfo& grid, const glm::vec3& inv_spacing, float dt,
               RaySetup* out) {
  if (!make_sample_ray(ray, grid, inv_spacing, dt, out, &out->inv_u_dir)) return false;
  for (int a = 0; a < 3; ++a) {
    out->origin4[a] = out->u_origin[a];
    out->dir4[a] = out->u_dir[a];
  }
  return true;
}

BlockCaster::BlockCaster(const VoxelBlock& voxels, const MinMaxOctree* octree, const Box3i& owned,
                         const RenderSettings& settings)
    : voxels_(voxels),
      settings_(settings),
      sampler_(voxels),
      layout_(sampler_.layout()),
      octree_(octree) {
  box_lo_ = glm::vec3(owned.lo) - 0.5f;
  box_hi_ = glm::vec3(owned.hi) - 0.5f;
  dt_ = step_world(voxels.grid(), settings);
  inv_dt_ = 1.0f / dt_;
  inv_spacing_ = 1.0f / voxels.grid().spacing;
  half_inv_spacing_ = 0.5f * (1.0f / voxels.grid().spacing);
  if (settings.mode == RenderMode::Dvr) {
    table_ = StepTable(settings.tf, dt_, opacity_unit_world(voxels.grid(), settings));
    table_entries_ = table_.data();
    shade_ = settings.shade;
    specular_floor_ = specular_floor(settings.iso.shininess);
  }
  if (!octree_) return;
  DELTACAST_CHECK(octree_->box() == voxels.box());
  skipping_ = settings.octree;
  lo_ = octree_->box().lo;
  lo4_ = _mm_setr_epi32(lo_.x, lo_.y, lo_.z, 0);
  const glm::ivec3 cap = glm::max(voxels.grid().dims - 2, glm::ivec3(0));
  cap4i_ = _mm_setr_epi32(cap.x, cap.y, cap.z, 0);
  wide_ = wide_available();
  widest_ = widest_available();
  build_skip_tables();
}

bool BlockCaster::wide_available() {
#if DELTACAST_WIDE_LANES
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

bool BlockCaster::widest_available() {
#if DELTACAST_WIDE_LANES
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}

bool BlockCaster::find_samples(const Ray& ray, glm::vec2 depths, RaySetup* out, std::int64_t* k_lo,
                               std::int64_t* k_hi) const {
  RaySetup& r = *out;
  if (!(depths.x <= depths.y)) return false;
  if (!setup_ray(ray, voxels_.grid(), inv_spacing_, dt_, &r)) return false;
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
    if (first > static_cast<double>(to)) return false;
    if (first > 0.0) from = static_cast<std::int64_t>(first);
  }
  if (std::isfinite(depths.y)) {
    const double last = std::ceil((static_cast<double>(depths.y) - static_cast<double>(r.t0)) /
                                  static_cast<double>(r.dt)) +
                        2.0;
    if (last < static_cast<double>(from)) return false;
    if (last < static_cast<double>(to)) to = static_cast<std::int64_t>(last);
  }
  const SampleRun run = owned_samples(r, box_lo_, box_hi_, from, to);
  if (run.empty()) return false;
  *k_lo = run.begin;
  *k_hi = run.end - 1;
  return true;
}

// cast_dvr_lanes holds sample indices in 32 bits.
constexpr std::int64_t kLaneLimit = std::numeric_limits<std::int32_t>::max() - 16;

bool BlockCaster::wide_run(std::int64_t k_lo, std::int64_t k_hi) const {
  return DELTACAST_WIDE_LANES && settings_.mode == RenderMode::Dvr && wide_ && skipping_ &&
         sampler_.quads() && k_lo >= -kLaneLimit && k_hi <= kLaneLimit;
}

Rgba BlockCaster::cast_run(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi,
                           RenderStats& stats) const {
  ++stats.rays;
  if (settings_.mode == RenderMode::Dvr) {
#if DELTACAST_WIDE_LANES
    if (wide_run(k_lo, k_hi)) {
      return sixteen_lanes() ? cast_dvr_lanes16(r, k_lo, k_hi, stats)
                             : cast_dvr_lanes8(r, k_lo, k_hi, stats);
    }
#endif
    if (sampler_.quads() && k_lo >= -kLaneLimit && k_hi <= kLaneLimit) {
      return cast_dvr_lanes(r, k_lo, k_hi, stats);
    }
  } else if (sampler_.pairs()) {
    return cast_iso_lanes(r, k_lo, k_hi, stats);
  }
  return settings_.mode == RenderMode::Dvr ? cast_dvr(r, k_lo, k_hi, stats)
                                           : cast_iso(r, k_lo, k_hi, stats);
}

Rgba BlockCaster::cast(const Ray& ray, RenderStats& stats, glm::vec2 depths) const {
  RaySetup r;
  std::int64_t k_lo = 0, k_hi = 0;
  if (!find_samples(ray, depths, &r, &k_lo, &k_hi)) return {};
  return cast_run(r, k_lo, k_hi, stats);
}

void BlockCaster::cast_pair(const Ray& a, glm::vec2 depths_a, const Ray& b, glm::vec2 depths_b,
                            RenderStats& stats, Rgba* out_a, Rgba* out_b) const {
  RaySetup ra, rb;
  std::int64_t a_lo = 0, a_hi = 0, b_lo = 0, b_hi = 0;
  const bool has_a = find_samples(a, depths_a, &ra, &a_lo, &a_hi);
  const bool has_b = find_samples(b, depths_b, &rb, &b_lo, &b_hi);
#if DELTACAST_WIDE_LANES
  if (has_a && has_b && wide_run(a_lo, a_hi) && wide_run(b_lo, b_hi)) {
    stats.rays += 2;
    if (sixteen_lanes()) {
      cast_dvr_lanes16_pair(ra, a_lo, a_hi, rb, b_lo, b_hi, stats, out_a, out_b);
    } else {
      cast_dvr_lanes8_pair(ra, a_lo, a_hi, rb, b_lo, b_hi, stats, out_a, out_b);
    }
    return;
  }
#endif
  *out_a = has_a ? cast_run(ra, a_lo, a_hi, stats) : Rgba{};
  *out_b = has_b ? cast_run(rb, b_lo, b_hi, stats) : Rgba{};
}

}  // namespace deltacast::detail
