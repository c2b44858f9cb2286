#include "deltacast/ray_caster.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

namespace {

// Everything about one ray that does not depend on the block, computed the same way by every
// block so that sample positions agree bit for bit.
struct RaySetup {
  glm::vec3 u_origin;  // ray origin in continuous index space
  glm::vec3 u_dir;     // world-unit ray step in index space
  glm::vec3 dir;       // world direction
  float t0;            // first sample
};

bool setup_ray(const Ray& ray, const GridInfo& grid, RaySetup* out) {
  const glm::vec3 inv_spacing = 1.0f / grid.spacing;
  out->u_origin = (ray.origin - grid.origin) * inv_spacing - 0.5f;
  out->u_dir = ray.dir * inv_spacing;
  out->dir = ray.dir;
  const Interval whole =
      intersect_box(out->u_origin, out->u_dir, glm::vec3(-0.5f), glm::vec3(grid.dims) - 0.5f);
  if (whole.empty() || whole.t1 < 0.0f) return false;
  out->t0 = std::max(whole.t0, 0.0f);
  return true;
}

struct OwnedBox {
  glm::vec3 lo, hi;  // half-open, index space
  bool contains(const glm::vec3& u) const {
    return u.x >= lo.x && u.y >= lo.y && u.z >= lo.z && u.x < hi.x && u.y < hi.y && u.z < hi.z;
  }
};

glm::vec3 shade_iso(const glm::vec3& gradient, const glm::vec3& ray_dir, const IsoSettings& iso) {
  const glm::vec3 light = -ray_dir;  // headlight: the light sits at the eye
  const float len = glm::length(gradient);
  glm::vec3 n = len > 0.0f ? -gradient / len : light;
  if (glm::dot(n, light) < 0.0f) n = -n;  // two-sided
  const float diffuse = std::max(glm::dot(n, light), 0.0f);
  // With the light at the eye the half vector is the light direction itself.
  const float specular = std::pow(diffuse, iso.shininess);
  const glm::vec3 c =
      iso.colour * (iso.ambient + iso.diffuse * diffuse) + glm::vec3(iso.specular * specular);
  return glm::min(c, glm::vec3(1.0f));
}

class BlockCaster {
 public:
  BlockCaster(const VoxelBlock& voxels, const Box3i& owned, const RenderSettings& settings)
      : voxels_(voxels), settings_(settings) {
    box_.lo = glm::vec3(owned.lo) - 0.5f;
    box_.hi = glm::vec3(owned.hi) - 0.5f;
    dt_ = step_world(voxels.grid(), settings);
    if (settings.mode == RenderMode::Dvr) {
      table_ = StepTable(settings.tf, dt_, opacity_unit_world(voxels.grid(), settings));
    }
  }

  Rgba cast(const Ray& ray, RenderStats* stats) const {
    RaySetup r;
    if (!setup_ray(ray, voxels_.grid(), &r)) return {};
    const Interval in_block = intersect_box(r.u_origin, r.u_dir, box_.lo, box_.hi);
    if (in_block.empty() || in_block.t1 < r.t0) return {};
    // Candidate sample numbers, one wider on each side than the interval says: ownership is then
    // decided by the position test alone, the same way in every block.
    const float first = std::max(in_block.t0, r.t0);
    const auto k_lo =
        std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((first - r.t0) / dt_)) - 1);
    const auto k_hi = static_cast<std::int64_t>(std::ceil((in_block.t1 - r.t0) / dt_)) + 1;
    if (stats) ++stats->rays;
    return settings_.mode == RenderMode::Dvr ? cast_dvr(r, k_lo, k_hi, stats)
                                             : cast_iso(r, k_lo, k_hi, stats);
  }

 private:
  glm::vec3 position(const RaySetup& r, std::int64_t k) const {
    const float t = r.t0 + static_cast<float>(k) * dt_;
    return r.u_origin + t * r.u_dir;
  }

  Rgba cast_dvr(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi, RenderStats* stats) const {
    glm::vec4 acc(0.0f);
    std::uint64_t taken = 0;
    for (std::int64_t k = k_lo; k <= k_hi; ++k) {
      const glm::vec3 u = position(r, k);
      if (!box_.contains(u)) continue;
      ++taken;
      const glm::vec4 c = table_.lookup(voxels_.sample_index(u));
      acc += (1.0f - acc.a) * c;
      if (acc.a >= settings_.art_threshold) break;
    }
    if (stats) stats->samples += taken;
    return {acc.r, acc.g, acc.b, acc.a};
  }

  Rgba cast_iso(const RaySetup& r, std::int64_t k_lo, std::int64_t k_hi, RenderStats* stats) const {
    const IsoSettings& iso = settings_.iso;
    glm::vec4 acc(0.0f);
    std::uint64_t taken = 0;
    bool have_prev = false;
    float prev = 0.0f;
    for (std::int64_t k = k_lo; k <= k_hi; ++k) {
      const glm::vec3 u = position(r, k);
      if (!box_.contains(u)) {
        have_prev = false;
        continue;
      }
      if (!have_prev && k > 0) {
        prev = voxels_.sample_index(position(r, k - 1));
        have_prev = true;
      }
      const float v = voxels_.sample_index(u);
      ++taken;
      if (have_prev && ((prev < iso.value) != (v < iso.value))) {
        const glm::vec3 hit = refine(r, k, prev, v);
        const glm::vec3 colour = shade_iso(voxels_.gradient_index(hit), r.dir, iso);
        const float a = iso.opacity;
        acc += (1.0f - acc.a) * glm::vec4(colour * a, a);
        if (acc.a >= settings_.art_threshold) break;
      }
      prev = v;
      have_prev = true;
    }
    if (stats) stats->samples += taken;
    return {acc.r, acc.g, acc.b, acc.a};
  }

  // The crossing between samples k-1 (value a) and k (value b): a linear estimate improved by one
  // step of regula falsi on the interpolated field.
  glm::vec3 refine(const RaySetup& r, std::int64_t k, float a, float b) const {
    const float iso = settings_.iso.value;
    const float t_a = r.t0 + static_cast<float>(k - 1) * dt_;
    float lo = 0.0f, hi = 1.0f, f_lo = a - iso, f_hi = b - iso;
    float f = f_lo / (f_lo - f_hi);
    const float v = voxels_.sample_index(r.u_origin + (t_a + f * dt_) * r.u_dir) - iso;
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

  const VoxelBlock& voxels_;
  const RenderSettings& settings_;
  OwnedBox box_;
  float dt_ = 0.0f;
  StepTable table_;
};

}  // namespace

Image render_block(const Camera& camera, const VoxelBlock& voxels, const Box3i& owned,
                   const RenderSettings& settings, RenderStats* stats) {
  const Rect rect = camera.bounding_rect(owned_world_box(voxels.grid(), owned));
  Image image(rect);
  if (rect.empty() || owned.empty()) return image;
  const BlockCaster caster(voxels, owned, settings);
  for (int y = rect.y0; y < rect.y1; ++y) {
    for (int x = rect.x0; x < rect.x1; ++x) {
      image.at(x, y) = caster.cast(camera.ray(x, y), stats);
    }
  }
  return image;
}

}  // namespace deltacast
