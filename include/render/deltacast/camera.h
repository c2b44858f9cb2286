// Pinhole (perspective) or orthographic camera, given as users of VTK/ParaView give it.
//
// eye, look_at and up are world positions/vectors; fovy_deg is the vertical field of view in
// degrees (VTK's ViewAngle). An orthographic camera has a view height in world units instead (VTK's
// ParallelScale is half of it). Screen pixel (x, y) has x to the right, y downwards; its ray goes
// through the pixel centre (x + 0.5, y + 0.5). Ray directions are unit length, so ray parameters
// are world distances.
#pragma once

#include <optional>

#include <glm/glm.hpp>

#include "deltacast/grid.h"
#include "deltacast/image.h"

namespace deltacast {

// The view distance |look_at - eye| and the length of `up` a Camera accepts.
inline constexpr double kMinCameraLength = 1e-18;
inline constexpr double kMaxCameraLength = 1e18;

struct CameraSpec {
  glm::vec3 eye{0.5f, 0.5f, 3.0f};
  glm::vec3 look_at{0.5f, 0.5f, 0.5f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fovy_deg = 30.0f;
  bool orthographic = false;
  float ortho_height = 1.0f;
  int width_px = 256;
  int height_px = 256;
};

struct Ray {
  glm::vec3 origin{0.0f};
  glm::vec3 dir{0.0f, 0.0f, -1.0f};  // unit length
};

class Camera {
 public:
  // Throws UserError for a degenerate camera (eye == look_at, up parallel to the view direction,
  // fovy outside (0, 180), non-positive image size or ortho height).
  explicit Camera(const CameraSpec& spec);

  const CameraSpec& spec() const { return spec_; }
  int width_px() const { return spec_.width_px; }
  int height_px() const { return spec_.height_px; }
  Rect screen() const { return {0, 0, spec_.width_px, spec_.height_px}; }
  glm::vec3 forward() const { return forward_; }

  Ray ray(int x, int y) const;
  // ray(x, y) from its column's and its row's terms, the same bits: a row's pixels share the
  // row's term and a frame's rows the columns'. ray_column(x) is the ray's origin (orthographic)
  // or unnormalised direction (perspective) before its row's part, ray_row(y) that part.
  glm::vec3 ray_column(int x) const;
  glm::vec3 ray_row(int y) const { return screen_y(y) * up_; }
  Ray ray_of(const glm::vec3& column, const glm::vec3& row) const;
  // For a perspective camera, ray(x, y).dir before it is normalised: forward + sx right + sy up,
  // the same line from the eye.
  glm::vec3 heading(int x, int y) const { return ray_column(x) + ray_row(y); }

  // Continuous screen position of a world point (pixel centres at +0.5), or nothing when the point
  // is not in front of a perspective eye.
  std::optional<glm::vec2> project(const glm::vec3& world) const;

  // Pixels whose ray may meet the box: the bounding rectangle of its projection, grown by one pixel
  // and clipped to the screen. The whole screen when part of the box is behind a perspective eye.
  Rect bounding_rect(const Box3f& box) const;
  // The same, and in *depths the distances t along a ray (from its origin, in world units) at
  // which any pixel's ray can be inside the box, as [x, y]: the box's nearest distance from a
  // perspective eye and a bound on its farthest, or its corners' extent along an orthographic
  // view. Conservative, with slack for rounding.
  Rect bounding_rect(const Box3f& box, glm::vec2* depths) const;
  // Those depths alone.
  glm::vec2 depth_range(const Box3f& box) const;

  // A box's corners as bounding_rect projects them: their extent on screen [lo, hi] in continuous
  // pixel coordinates, and with a perspective camera their least depth along the view and their
  // greatest |offset| / depth along the screen's axes; seen is false when a corner is not in
  // front of a perspective eye.
  struct CornerExtent {
    glm::vec2 lo{0.0f}, hi{0.0f};
    float z_min = 0.0f;
    glm::vec2 tan_max{0.0f};
    bool seen = false;
  };
  // bounding_rect(box), and in *extent the corners' CornerExtent.
  Rect bounding_rect(const Box3f& box, CornerExtent* extent) const;
  // Perspective: a screen extent holding that of every box grown from the one `corners`
  // describes by at most `grow` per axis, the corners' extent widened by a bound (in real
  // arithmetic) on how far that growth moves a corner's projection. For such a box the ray
  // through a continuous screen point outside it misses the box (the box's projection is the
  // convex hull of its corners'), but for rounding. False when the corners are not seen, the
  // grown box may reach the eye's plane, or the camera is orthographic.
  bool grown_extent(const CornerExtent& corners, const glm::vec3& grow, glm::vec2* lo,
                    glm::vec2* hi) const;

  // A point standing in for the eye when ordering blocks front to back: the eye itself, or for an
  // orthographic camera a point far behind the screen along the view direction.
  glm::vec3 ordering_eye(const Box3f& scene) const;

 private:
  CameraSpec spec_;
  glm::vec3 forward_{0.0f}, right_{0.0f}, up_{0.0f};
  float half_h_ = 0.0f;  // tan(fovy/2) or ortho_height/2
  float half_w_ = 0.0f;

  // The corners' CornerExtent and, orthographic, their extent along the view in *t_lo, *t_hi;
  // returns c->seen (when false, the rest of *c is meaningless).
  bool corners(const Box3f& box, CornerExtent* c, float* t_lo, float* t_hi) const;
  // bounding_rect from the corners' extent.
  Rect rect_of(const CornerExtent& c) const;
  // bounding_rect's depths, from the corners' extent along an orthographic view.
  glm::vec2 depths_of(const Box3f& box, float t_lo, float t_hi) const;

  // Pixel column x's and row y's offsets on the image plane at unit distance (or, orthographic,
  // in world units), as ray() takes them.
  float screen_x(int x) const {
    return (2.0f * (static_cast<float>(x) + 0.5f) / static_cast<float>(spec_.width_px) - 1.0f) *
           half_w_;
  }
  float screen_y(int y) const {
    return (1.0f - 2.0f * (static_cast<float>(y) + 0.5f) / static_cast<float>(spec_.height_px)) *
           half_h_;
  }
};

// The camera of frame `frame` of an orbit: the eye turned by frame * degrees_per_frame about the
// up vector through the look-at point.
CameraSpec orbit(const CameraSpec& start, int frame, float degrees_per_frame);

// Entry and exit parameters of a ray with a box (slab method); empty when it misses.
struct Interval {
  float t0 = 0.0f, t1 = -1.0f;
  bool empty() const { return !(t1 >= t0); }
};
Interval intersect_box(const glm::vec3& origin, const glm::vec3& dir, const glm::vec3& lo,
                       const glm::vec3& hi);
// The same with inv = 1.0f / dir, computed by the caller (which may need it itself).
Interval intersect_box(const glm::vec3& origin, const glm::vec3& dir, const glm::vec3& inv,
                       const glm::vec3& lo, const glm::vec3& hi);

}  // namespace deltacast
