// Images in global screen pixels: premultiplied RGBA float32, row-major, half-open rectangles.
//
// Screen pixel (x, y) has x to the right and y downwards (row 0 is the top row of the picture),
// matching EXR and PNG scanline order. A Rect is [x0, x1) x [y0, y1); inclusive bounds only appear
// at the EXR boundary.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "deltacast/check.h"

namespace deltacast {

struct Rect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;

  int width() const { return std::max(0, x1 - x0); }
  int height() const { return std::max(0, y1 - y0); }
  std::int64_t area() const { return std::int64_t{width()} * height(); }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
  friend bool operator==(const Rect&, const Rect&) = default;
};

inline Rect intersect(const Rect& a, const Rect& b) {
  Rect r{std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
  if (r.empty()) return Rect{};
  return r;
}

// Premultiplied colour and opacity.
struct Rgba {
  float r = 0, g = 0, b = 0, a = 0;
  friend bool operator==(const Rgba&, const Rgba&) = default;
};

// Porter-Duff "over" for premultiplied colour: front drawn over back.
inline Rgba over(const Rgba& front, const Rgba& back) {
  const float t = 1.0f - front.a;
  return {front.r + t * back.r, front.g + t * back.g, front.b + t * back.b, front.a + t * back.a};
}

// A rectangle of premultiplied RGBA pixels in global screen coordinates.
class Image {
 public:
  Image() = default;
  explicit Image(const Rect& rect)
      : rect_(rect), pixels_(static_cast<std::size_t>(rect.empty() ? 0 : rect.area())) {}

  const Rect& rect() const { return rect_; }
  bool empty() const { return rect_.empty(); }

  // Index of global pixel (x, y), which must lie inside rect().
  std::size_t offset(int x, int y) const {
    return static_cast<std::size_t>(y - rect_.y0) * static_cast<std::size_t>(rect_.width()) +
           static_cast<std::size_t>(x - rect_.x0);
  }
  Rgba& at(int x, int y) { return pixels_[offset(x, y)]; }
  const Rgba& at(int x, int y) const { return pixels_[offset(x, y)]; }

  std::vector<Rgba>& pixels() { return pixels_; }
  const std::vector<Rgba>& pixels() const { return pixels_; }

 private:
  Rect rect_;
  std::vector<Rgba> pixels_;
};

// The image one rank renders of its block: the bounding rectangle of the block's screen
// projection (clipped to the screen), and which block it is, for visibility ordering.
struct LocalImage {
  int block = 0;  // block number in x,y,z order (== rank)
  Image image;    // rect may be empty when the block projects outside the screen
};

}  // namespace deltacast
