#include "deltacast/camera.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

#include <limits>

#include <glm/gtc/quaternion.hpp>

#include <emmintrin.h>

#include "deltacast/check.h"
#include "floor_lanes.h"

namespace deltacast {

Camera::Camera(const CameraSpec& spec) : spec_(spec) {
  if (spec.width_px <= 0 || spec.height_px <= 0) {
    std::ostringstream s;
    s << "image size " << spec.width_px << "x" << spec.height_px
      << " is empty: give a width and height of at least 1 pixel";
    throw UserError(s.str());
  }
  // Lengths are squared in float below, so the view distance and the up vector's length are
  // checked in double first: outside [kMinCameraLength, kMaxCameraLength] a squared length
  // overflows or vanishes, and a direction from it is zero or NaN.
  const auto length_of = [](const glm::dvec3& v) { return glm::length(v); };
  const auto usable = [](double length) {
    return length >= kMinCameraLength && length <= kMaxCameraLength;  // false for NaN
  };
  const double distance = length_of(glm::dvec3(spec.look_at) - glm::dvec3(spec.eye));
  if (distance == 0.0) {
    throw UserError("--eye and --look-at are the same point: the camera needs a view direction");
  }
  if (!usable(distance)) {
    std::ostringstream s;
    s << "--eye and --look-at are " << distance << " apart: give points from " << kMinCameraLength
      << " to " << kMaxCameraLength << " apart";
    throw UserError(s.str());
  }
  if (!usable(length_of(glm::dvec3(spec.up)))) {
    std::ostringstream s;
    s << "--up has length " << length_of(glm::dvec3(spec.up)) << ": give an up vector of length "
      << kMinCameraLength << " to " << kMaxCameraLength;
    throw UserError(s.str());
  }
  const glm::vec3 view = spec.look_at - spec.eye;
  forward_ = glm::normalize(view);
  const glm::vec3 side = glm::cross(forward_, spec.up);
  if (glm::length(side) < 1e-6f * std::max(1.0f, glm::length(spec.up))) {
    throw UserError("--up is zero or parallel to the view direction: give an up vector across it");
  }
  right_ = glm::normalize(side);
  up_ = glm::cross(right_, forward_);
  if (spec.orthographic) {
    if (!(spec.ortho_height > 0.0f)) {
      std::ostringstream s;
      s << "--ortho " << spec.ortho_height << " is not a view height: give a positive height";
      throw UserError(s.str());
    }
    half_h_ = 0.5f * spec.ortho_height;
  } else {
    if (!(spec.fovy_deg > 0.0f && spec.fovy_deg < 180.0f)) {
      std::ostringstream s;
      s << "--fovy " << spec.fovy_deg << " is out of range: give degrees in (0, 180)";
      throw UserError(s.str());
    }
    half_h_ = std::tan(0.5f * glm::radians(spec.fovy_deg));
  }
  half_w_ = half_h_ * static_cast<float>(spec.width_px) / static_cast<float>(spec.height_px);
}

// The ray is (eye + sx right) + sy up along forward (orthographic) or from the eye along
// normalize((forward + sx right) + sy up) (perspective), cut after the column's sum.
glm::vec3 Camera::ray_column(int x) const {
  return (spec_.orthographic ? spec_.eye : forward_) + screen_x(x) * right_;
}

Ray Camera::ray_of(const glm::vec3& column, const glm::vec3& row) const {
  if (spec_.orthographic) return {column + row, forward_};
  return {spec_.eye, glm::normalize(column + row)};
}

Ray Camera::ray(int x, int y) const {
  return ray_of(ray_column(x), ray_row(y));
}

std::optional<glm::vec2> Camera::project(const glm::vec3& world) const {
  const glm::vec3 d = world - spec_.eye;
  float px = glm::dot(d, right_);
  float py = glm::dot(d, up_);
  if (!spec_.orthographic) {
    const float z = glm::dot(d, forward_);
    if (!(z > 1e-6f)) return std::nullopt;
    px /= z;
    py /= z;
  }
  const float x = (px / half_w_ + 1.0f) * 0.5f * static_cast<float>(spec_.width_px);
  const float y = (1.0f - py / half_h_) * 0.5f * static_cast<float>(spec_.height_px);
  return glm::vec2(x, y);
}

Rect Camera::bounding_rect(const Box3f& box) const {
  CornerExtent c;
  float t_lo = 0.0f, t_hi = 0.0f;
  corners(box, &c, &t_lo, &t_hi);
  return rect_of(c);
}

// The eight corners in two sets of four lanes (corner c has bit 0 for x, 1 for y, 2 for z: the
// low lanes lo.z, the high ones hi.z), each lane taking the operations project() takes for one
// point, so every corner's screen position and depth are those of project() bit for bit. The
// minima and maxima do not depend on the order of the corners.
bool Camera::corners(const Box3f& box, CornerExtent* c, float* t_lo, float* t_hi) const {
  const glm::vec3 e = spec_.eye;
  const __m128 dx =
      _mm_sub_ps(_mm_setr_ps(box.lo.x, box.hi.x, box.lo.x, box.hi.x), _mm_set1_ps(e.x));
  const __m128 dy =
      _mm_sub_ps(_mm_setr_ps(box.lo.y, box.lo.y, box.hi.y, box.hi.y), _mm_set1_ps(e.y));
  const __m128 dz[2] = {_mm_set1_ps(box.lo.z - e.z), _mm_set1_ps(box.hi.z - e.z)};
  // dot(d, axis) as glm computes it: (x x' + y y') + z z'.
  const auto dot = [&](int half, const glm::vec3& a) {
    const __m128 xy =
        _mm_add_ps(_mm_mul_ps(dx, _mm_set1_ps(a.x)), _mm_mul_ps(dy, _mm_set1_ps(a.y)));
    return _mm_add_ps(xy, _mm_mul_ps(dz[half], _mm_set1_ps(a.z)));
  };
  const __m128 big = _mm_set1_ps(std::numeric_limits<float>::max());
  __m128 lo_x = big, lo_y = big, hi_x = _mm_sub_ps(_mm_setzero_ps(), big), hi_y = hi_x;
  __m128 t_min = big, t_max = hi_x;
  __m128 z_min = big, tan_x = _mm_setzero_ps(), tan_y = _mm_setzero_ps();
  const __m128 sign = _mm_set1_ps(-0.0f);
  bool behind = false;
  const __m128 half_w = _mm_set1_ps(half_w_), half_h = _mm_set1_ps(half_h_);
  const __m128 one = _mm_set1_ps(1.0f), half = _mm_set1_ps(0.5f);
  const __m128 width = _mm_set1_ps(static_cast<float>(spec_.width_px));
  const __m128 height = _mm_set1_ps(static_cast<float>(spec_.height_px));
  for (int h = 0; h < 2; ++h) {
    __m128 px = dot(h, right_), py = dot(h, up_);
    const __m128 z = dot(h, forward_);
    if (spec_.orthographic) {
      t_min = _mm_min_ps(z, t_min);
      t_max = _mm_max_ps(z, t_max);
    } else {
      if (_mm_movemask_ps(_mm_cmpgt_ps(z, _mm_set1_ps(1e-6f))) != 0xf) behind = true;
      px = _mm_div_ps(px, z);
      py = _mm_div_ps(py, z);
      z_min = _mm_min_ps(z, z_min);
      tan_x = _mm_max_ps(_mm_andnot_ps(sign, px), tan_x);
      tan_y = _mm_max_ps(_mm_andnot_ps(sign, py), tan_y);
    }
    const __m128 sx = _mm_mul_ps(_mm_mul_ps(_mm_add_ps(_mm_div_ps(px, half_w), one), half), width);
    const __m128 sy = _mm_mul_ps(_mm_mul_ps(_mm_sub_ps(one, _mm_div_ps(py, half_h)), half), height);
    lo_x = _mm_min_ps(sx, lo_x);
    lo_y = _mm_min_ps(sy, lo_y);
    hi_x = _mm_max_ps(sx, hi_x);
    hi_y = _mm_max_ps(sy, hi_y);
  }
  const auto lane_min = [](__m128 v) {
    v = _mm_min_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
    return _mm_cvtss_f32(_mm_min_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1))));
  };
  const auto lane_max = [](__m128 v) {
    v = _mm_max_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
    return _mm_cvtss_f32(_mm_max_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1))));
  };
  c->lo = glm::vec2(lane_min(lo_x), lane_min(lo_y));
  c->hi = glm::vec2(lane_max(hi_x), lane_max(hi_y));
  c->z_min = lane_min(z_min);
  c->tan_max = glm::vec2(lane_max(tan_x), lane_max(tan_y));
  c->seen = !behind;
  *t_lo = lane_min(t_min);
  *t_hi = lane_max(t_max);
  return c->seen;
}

// A corner p moved by d (|d| <= grow per axis) has its offset N = (p - eye).axis change by at most
// g_axis = sum grow |axis| and its depth Z by at most g_f, so N / Z moves by at most
// (g_axis Z + |N| g_f) / (Z (Z - g_f)) <= (g_axis + |N / Z| g_f) / (z_min - g_f).
bool Camera::grown_extent(const CornerExtent& c, const glm::vec3& grow, glm::vec2* lo,
                          glm::vec2* hi) const {
  if (!c.seen || spec_.orthographic) return false;
  const auto moved = [&](const glm::vec3& axis) { return glm::dot(grow, glm::abs(axis)); };
  const float g_f = moved(forward_);
  const float room = c.z_min - g_f;
  if (!(room > 1e-6f)) return false;
  const glm::vec2 tan((moved(right_) + c.tan_max.x * g_f) / room,
                      (moved(up_) + c.tan_max.y * g_f) / room);
  // Screen pixels per unit of N / Z along x and y.
  const glm::vec2 px(0.5f * static_cast<float>(spec_.width_px) / half_w_,
                     0.5f * static_cast<float>(spec_.height_px) / half_h_);
  *lo = c.lo - tan * px;
  *hi = c.hi + tan * px;
  return true;
}

glm::vec2 Camera::depths_of(const Box3f& box, float t_lo, float t_hi) const {
  if (!spec_.orthographic) {
    // The nearest point of the box, which need not be a corner, and a bound on the farthest:
    // the centre's distance plus half the diagonal.
    t_lo = glm::length(glm::clamp(spec_.eye, box.lo, box.hi) - spec_.eye);
    t_hi = glm::length(0.5f * (box.lo + box.hi) - spec_.eye) + 0.5f * glm::length(box.hi - box.lo);
  }
  // Relative slack for the rounding of these sums and of the rays' own positions.
  const float slack =
      1e-4f * (std::abs(t_lo) + std::abs(t_hi) + glm::length(box.hi - box.lo)) + 1e-6f;
  return {t_lo - slack, t_hi + slack};
}

glm::vec2 Camera::depth_range(const Box3f& box) const {
  float t_lo = 0.0f, t_hi = 0.0f;
  if (spec_.orthographic) {
    CornerExtent c;
    corners(box, &c, &t_lo, &t_hi);
  }
  return depths_of(box, t_lo, t_hi);
}

Rect Camera::bounding_rect(const Box3f& box, glm::vec2* depths) const {
  CornerExtent c;
  float t_lo = 0.0f, t_hi = 0.0f;
  corners(box, &c, &t_lo, &t_hi);
  if (depths) *depths = depths_of(box, t_lo, t_hi);
  return rect_of(c);
}

Rect Camera::bounding_rect(const Box3f& box, CornerExtent* extent) const {
  float t_lo = 0.0f, t_hi = 0.0f;
  corners(box, extent, &t_lo, &t_hi);
  return rect_of(*extent);
}

Rect Camera::rect_of(const CornerExtent& c) const {
  if (!c.seen) return screen();
  const glm::vec2 lo = c.lo, hi = c.hi;
  // Pixel x is covered when its centre x + 0.5 lies in [lo, hi]; one pixel of slack absorbs the
  // difference between projected corners and the rays actually cast. The four roundings at once,
  // ceil(a) as -floor(-a).
  const __m128 k_max = _mm_set1_ps(1e9f), half = _mm_set1_ps(0.5f);
  const __m128 edges = _mm_sub_ps(_mm_min_ps(_mm_max_ps(_mm_setr_ps(lo.x, lo.y, hi.x, hi.y),
                                                        _mm_sub_ps(_mm_setzero_ps(), k_max)),
                                             k_max),
                                  half);
  const __m128 v = _mm_xor_ps(edges, _mm_setr_ps(0.0f, 0.0f, -0.0f, -0.0f));
  alignas(16) std::int32_t f[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(f), detail::floor_lanes(v));
  const Rect r{f[0] - 1, f[1] - 1, 2 - f[2], 2 - f[3]};
  return intersect(r, screen());
}

glm::vec3 Camera::ordering_eye(const Box3f& scene) const {
  if (!spec_.orthographic) return spec_.eye;
  // Parallel rays move along each axis in the sign of the view direction: put the stand-in eye
  // beyond the scene on the side they come from, or at the eye where they do not move.
  glm::vec3 e = spec_.eye;
  for (int a = 0; a < 3; ++a) {
    if (forward_[a] > 0.0f) e[a] = scene.lo[a] - 1.0f;
    if (forward_[a] < 0.0f) e[a] = scene.hi[a] + 1.0f;
  }
  return e;
}

CameraSpec orbit(const CameraSpec& start, int frame, float degrees_per_frame) {
  CameraSpec c = start;
  const float angle = glm::radians(degrees_per_frame * static_cast<float>(frame));
  const glm::vec3 axis = glm::normalize(start.up);
  c.eye = start.look_at + glm::angleAxis(angle, axis) * (start.eye - start.look_at);
  return c;
}

Interval intersect_box(const glm::vec3& origin, const glm::vec3& dir, const glm::vec3& lo,
                       const glm::vec3& hi) {
  return intersect_box(origin, dir, 1.0f / dir, lo, hi);
}

Interval intersect_box(const glm::vec3& origin, const glm::vec3& dir, const glm::vec3& inv,
                       const glm::vec3& lo, const glm::vec3& hi) {
  float t0 = -std::numeric_limits<float>::infinity();
  float t1 = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (dir[a] == 0.0f) {
      if (origin[a] < lo[a] || origin[a] > hi[a]) return {};
      continue;
    }
    float ta = (lo[a] - origin[a]) * inv[a];
    float tb = (hi[a] - origin[a]) * inv[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return {t0, t1};
}

}  // namespace deltacast
