#include "deltacast/sample_range.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "deltacast/ray_caster.h"

namespace deltacast {

bool make_sample_ray(const Ray& ray, const GridInfo& grid, float dt, SampleRay* out) {
  glm::vec3 inv_u_dir;
  return make_sample_ray(ray, grid, 1.0f / grid.spacing, dt, out, &inv_u_dir);
}

bool make_sample_ray(const Ray& ray, const GridInfo& grid, const glm::vec3& inv_spacing, float dt,
                     SampleRay* out, glm::vec3* inv_u_dir) {
  out->u_origin = (ray.origin - grid.origin) * inv_spacing - 0.5f;
  out->u_dir = ray.dir * inv_spacing;
  out->dir = ray.dir;
  out->dt = dt;
  *inv_u_dir = 1.0f / out->u_dir;
  const Interval whole = intersect_box(out->u_origin, out->u_dir, *inv_u_dir, glm::vec3(-0.5f),
                                       glm::vec3(grid.dims) - 0.5f);
  if (whole.empty() || whole.t1 < 0.0f) return false;
  out->t0 = std::max(whole.t0, 0.0f);
  // Two samples of slack past the exit: the run search below decides ownership exactly, this
  // only bounds it, the same way for every block.
  const double span =
      (static_cast<double>(whole.t1) - static_cast<double>(out->t0)) / static_cast<double>(dt);
  out->k_max = static_cast<std::int64_t>(std::ceil(span)) + 2;
  return true;
}

namespace {

// The smallest k in [0, k_max + 1] for which `pred(k)` holds, where pred is false up to some k and
// true from there on (k_max + 1 when it never holds). `guess` is tried first.
template <class Pred>
std::int64_t first_true(std::int64_t k_max, double guess, Pred pred) {
  const std::int64_t end = k_max + 1;
  std::int64_t k = end;
  if (std::isfinite(guess)) {
    k = static_cast<std::int64_t>(std::clamp(std::ceil(guess), 0.0, static_cast<double>(end)));
  }
  const bool here = k == end || pred(k);
  const bool before = k > 0 && pred(k - 1);
  if (here && !before) return k;
  std::int64_t lo = 0, hi = end;  // answer in [lo, hi]
  if (here) {
    hi = k - 1;  // pred(k - 1) holds
  } else {
    lo = k + 1;
  }
  while (lo < hi) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    if (pred(mid)) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  return lo;
}

}  // namespace

SampleRun owned_samples(const SampleRay& ray, const glm::vec3& lo, const glm::vec3& hi) {
  SampleRun run{0, ray.k_max + 1};
  for (int a = 0; a < 3 && !run.empty(); ++a) {
    const float d = ray.u_dir[a];
    const double dd = static_cast<double>(d), o = static_cast<double>(ray.u_origin[a]);
    if (d == 0.0f) {
      const float u = ray.position(0)[a];
      if (!(u >= lo[a] && u < hi[a])) return {};
      continue;
    }
    // position(k)[a], the same operations on one axis.
    const float ou = ray.u_origin[a], t0 = ray.t0, dt = ray.dt;
    const auto coord = [=](std::int64_t k) { return ou + (t0 + static_cast<float>(k) * dt) * d; };
    // Real-arithmetic guess of the sample number where the coordinate reaches x.
    const auto guess = [&](float x) {
      return (static_cast<double>(x) - o - static_cast<double>(ray.t0) * dd) /
             (static_cast<double>(ray.dt) * dd);
    };
    std::int64_t begin = 0, end = 0;
    if (d > 0.0f) {
      begin =
          first_true(ray.k_max, guess(lo[a]), [&](std::int64_t k) { return coord(k) >= lo[a]; });
      end = first_true(ray.k_max, guess(hi[a]), [&](std::int64_t k) { return coord(k) >= hi[a]; });
    } else {
      begin = first_true(ray.k_max, guess(hi[a]), [&](std::int64_t k) { return coord(k) < hi[a]; });
      end = first_true(ray.k_max, guess(lo[a]), [&](std::int64_t k) { return coord(k) < lo[a]; });
    }
    run.begin = std::max(run.begin, begin);
    run.end = std::min(run.end, end);
  }
  if (run.empty()) return {};
  return run;
}

SampleRun owned_samples(const SampleRay& ray, const glm::vec3& lo, const glm::vec3& hi,
                        std::int64_t from, std::int64_t to) {
  from = std::max<std::int64_t>(from, 0);
  to = std::min(to, ray.k_max);
  if (to < from) return {};
  const auto in_box = [&](std::int64_t k) {
    const glm::vec3 u = ray.position(k);
    return u.x >= lo.x && u.y >= lo.y && u.z >= lo.z && u.x < hi.x && u.y < hi.y && u.z < hi.z;
  };
  // The owned samples are one run of k, so with both ends inside it so is everything between.
  const bool first_in = in_box(from), last_in = in_box(to);
  if (first_in && last_in) return {from, to + 1};
  const SampleRun all = owned_samples(ray, lo, hi);
  const SampleRun run{std::max(all.begin, from), std::min(all.end, to + 1)};
  if (run.empty()) return {};
  return run;
}

}  // namespace deltacast
