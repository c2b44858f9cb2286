#include "adaptive_sampling.h"

#include "contribution_mask.h"
#include "workers.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

namespace deltacast::detail {

namespace {

// The ray of pixel (x, y); not cast where the mask says it is exactly empty. Lattice points
// outside the image rect are cast whole.
Rgba cast_point(const Camera& camera, const BlockCaster& caster, const ContributionMask& mask,
                int x, int y, RenderStats& stats) {
  const bool inside = mask.inside(x, y);
  if (inside && !mask.marked(x, y)) return {};
  ++stats.rays_cast;
  // With the octree on, the ray's samples outside its pixel's depths are skipped too.
  if (inside && caster.settings().octree) {
    return caster.cast(camera.ray(x, y), stats, mask.depths(x, y));
  }
  return caster.cast(camera.ray(x, y), stats);
}

bool hit(const Rgba& c) {
  return c.a > 0.0f;
}

float spread(const Rgba& a, const Rgba& b, const Rgba& c) {
  const auto range = [](float x, float y, float z) {
    return std::max({x, y, z}) - std::min({x, y, z});
  };
  return std::max(
      {range(a.r, b.r, c.r), range(a.g, b.g, c.g), range(a.b, b.b, c.b), range(a.a, b.a, c.a)});
}

// One lattice square: its pixels [x0, x0 + s) x [y0, y0 + s), with the lattice points of its
// closed area cast on demand. Processing a square reads nothing another square writes, so the
// image does not depend on how squares are shared among threads.
class SquareSampler {
 public:
  SquareSampler(const Camera& camera, const BlockCaster& caster, const ContributionMask& mask,
                float tolerance, int s)
      : camera_(camera),
        caster_(caster),
        mask_(mask),
        tolerance_(tolerance),
        s_(s),
        values_(static_cast<std::size_t>((s + 1) * (s + 1))),
        cast_(values_.size()) {}

  // `after_left`: the square just processed by this sampler is the left neighbour, whose right
  // edge is this square's left edge. Its cast values are carried over, which saves casts but
  // changes no pixel: a value is the same whichever square casts it.
  void run(int x0, int y0, bool after_left, const Rgba corners[4], Image& image,
           RenderStats& stats) {
    x0_ = x0;
    y0_ = y0;
    for (int y = 0; y <= s_; ++y) {
      const std::size_t left = slot({0, y}), right = slot({s_, y});
      if (after_left) {
        values_[left] = values_[right];
        cast_[left] = cast_[right];
      } else {
        cast_[left] = 0;
      }
      for (int x = 1; x <= s_; ++x) cast_[left + static_cast<std::size_t>(x)] = 0;
    }
    const glm::ivec2 p00(0, 0), p10(s_, 0), p01(0, s_), p11(s_, s_);
    put(p00, corners[0]);
    put(p10, corners[1]);
    put(p01, corners[2]);
    put(p11, corners[3]);
    // Two right isosceles triangles; each is (right-angle vertex, hypotenuse end, other end).
    subdivide(p10, p00, p11, image, stats);
    subdivide(p01, p11, p00, image, stats);
    stats.interpolated_px += interpolated(image.rect());
  }

 private:
  std::size_t slot(const glm::ivec2& p) const {
    return static_cast<std::size_t>(p.y * (s_ + 1) + p.x);
  }
  // The pixels of this square inside `rect` whose values were interpolated, not cast.
  std::uint64_t interpolated(const Rect& rect) const {
    std::uint64_t n = 0;
    for (int y = std::max(0, rect.y0 - y0_); y < std::min(s_, rect.y1 - y0_); ++y) {
      for (int x = std::max(0, rect.x0 - x0_); x < std::min(s_, rect.x1 - x0_); ++x) {
        n += cast_[slot({x, y})] == 0 ? 1u : 0u;
      }
    }
    return n;
  }
  void put(const glm::ivec2& p, const Rgba& c) {
    values_[slot(p)] = c;
    cast_[slot(p)] = 1;
  }
  const Rgba& value(const glm::ivec2& p, RenderStats& stats) {
    if (!cast_[slot(p)]) {
      put(p, cast_point(camera_, caster_, mask_, x0_ + p.x, y0_ + p.y, stats));
    }
    return values_[slot(p)];
  }

  void subdivide(const glm::ivec2& apex, const glm::ivec2& a, const glm::ivec2& b, Image& image,
                 RenderStats& stats) {
    const Rgba ca = value(a, stats), cb = value(b, stats), cc = value(apex, stats);
    const glm::ivec2 sum = a + b;
    const bool smallest = (sum.x & 1) != 0 || (sum.y & 1) != 0;  // midpoint between pixels
    if (!smallest) {
      bool split = hit(ca) != hit(cb) || hit(ca) != hit(cc) || spread(ca, cb, cc) > tolerance_;
      if (!split && !hit(ca)) {
        // All three corners miss: interpolating zeros is right only if no ray inside can meet a
        // node that contributes.
        const glm::ivec2 lo = glm::min(glm::min(a, b), apex), hi = glm::max(glm::max(a, b), apex);
        split = mask_.any(x0_ + lo.x, y0_ + lo.y, x0_ + hi.x + 1, y0_ + hi.y + 1);
      }
      if (split) {
        const glm::ivec2 m = sum / 2;
        subdivide(m, apex, a, image, stats);
        subdivide(m, b, apex, image, stats);
        return;
      }
    }
    fill(apex, a, b, cc, ca, cb, image);
  }

  // Pixels of the triangle that this square owns and the image holds: cast values where cast,
  // barycentric interpolation of the corners elsewhere.
  void fill(const glm::ivec2& p0, const glm::ivec2& p1, const glm::ivec2& p2, const Rgba& c0,
            const Rgba& c1, const Rgba& c2, Image& image) const {
    const Rect& rect = image.rect();
    const glm::ivec2 lo = glm::max(glm::min(glm::min(p0, p1), p2), glm::ivec2(0));
    const glm::ivec2 hi = glm::min(glm::max(glm::max(p0, p1), p2), glm::ivec2(s_ - 1));
    const auto cross = [](const glm::ivec2& u, const glm::ivec2& v) {
      return u.x * v.y - u.y * v.x;
    };
    const int area = cross(p1 - p0, p2 - p0);
    const float inv_area = 1.0f / static_cast<float>(area);
    for (int y = lo.y; y <= hi.y; ++y) {
      const int gy = y0_ + y;
      if (gy < rect.y0 || gy >= rect.y1) continue;
      for (int x = lo.x; x <= hi.x; ++x) {
        const int gx = x0_ + x;
        if (gx < rect.x0 || gx >= rect.x1) continue;
        const glm::ivec2 q(x, y);
        const int w0 = cross(p1 - q, p2 - q), w1 = cross(p2 - q, p0 - q),
                  w2 = cross(p0 - q, p1 - q);
        const bool inside =
            area > 0 ? (w0 >= 0 && w1 >= 0 && w2 >= 0) : (w0 <= 0 && w1 <= 0 && w2 <= 0);
        if (!inside) continue;
        if (cast_[slot(q)]) {
          image.at(gx, gy) = values_[slot(q)];
          continue;
        }
        const float f0 = static_cast<float>(w0) * inv_area, f1 = static_cast<float>(w1) * inv_area,
                    f2 = static_cast<float>(w2) * inv_area;
        image.at(gx, gy) = {f0 * c0.r + f1 * c1.r + f2 * c2.r, f0 * c0.g + f1 * c1.g + f2 * c2.g,
                            f0 * c0.b + f1 * c1.b + f2 * c2.b, f0 * c0.a + f1 * c1.a + f2 * c2.a};
      }
    }
  }

  const Camera& camera_;
  const BlockCaster& caster_;
  const ContributionMask& mask_;
  float tolerance_;
  int s_;
  int x0_ = 0, y0_ = 0;
  std::vector<Rgba> values_;
  std::vector<std::uint8_t> cast_;
};

int floor_div(int a, int b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

// Runs work(i, stats) for i in [0, count) on `pool`'s threads, handing out one i at a time.
void parallel_for(int count, WorkerPool* pool, const std::function<void(int, RenderStats&)>& work,
                  RenderStats& stats) {
  std::atomic<int> next{0};
  const auto run = [&](RenderStats& s) {
    for (int i = next++; i < count; i = next++) work(i, s);
  };
  run_workers(pool, count, run, stats);
}

}  // namespace

void cast_adaptive(const Camera& camera, const BlockCaster& caster, WorkerPool* pool, Image& image,
                   RenderStats& stats) {
  const RenderSettings& settings = caster.settings();
  const Rect rect = image.rect();
  const int s = settings.adaptive_lattice_px;
  const ContributionMask mask(camera, caster, rect, pool, &stats, /*box_queries=*/true);
  // The squares meeting the rect, anchored at global multiples of s.
  const int sx0 = floor_div(rect.x0, s), sy0 = floor_div(rect.y0, s);
  const int nx = floor_div(rect.x1 - 1, s) - sx0 + 1, ny = floor_div(rect.y1 - 1, s) - sy0 + 1;
  // Coarse lattice points first, each cast once.
  std::vector<Rgba> lattice(static_cast<std::size_t>((nx + 1) * (ny + 1)));
  const auto point = [&](int i, int j) -> Rgba& {
    return lattice[static_cast<std::size_t>(j * (nx + 1) + i)];
  };
  parallel_for(
      ny + 1, pool,
      [&](int j, RenderStats& st) {
        for (int i = 0; i <= nx; ++i) {
          point(i, j) = cast_point(camera, caster, mask, (sx0 + i) * s, (sy0 + j) * s, st);
        }
      },
      stats);
  // Then the squares, a row of squares at a time, each with its own sampler per worker.
  parallel_for(
      ny, pool,
      [&](int j, RenderStats& st) {
        SquareSampler sampler(camera, caster, mask, settings.adaptive_tolerance, s);
        for (int i = 0; i < nx; ++i) {
          const Rgba corners[4] = {point(i, j), point(i + 1, j), point(i, j + 1),
                                   point(i + 1, j + 1)};
          sampler.run((sx0 + i) * s, (sy0 + j) * s, i > 0, corners, image, st);
        }
      },
      stats);
}

}  // namespace deltacast::detail
