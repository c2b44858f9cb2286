// exr_compare A.exr B.exr: exit 0 when both files have the same data window and bit-identical
// RGBA channels (compared as float32 bit patterns, so -0 differs from +0 and NaNs compare by
// payload), 1 when they differ (the first differing pixel is printed), 2 when a file cannot be
// read.
#include <cstdint>
#include <cstring>
#include <exception>
#include <iostream>

#include "deltacast/image_io.h"

namespace {

bool same_bits(float a, float b) {
  std::uint32_t x = 0, y = 0;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: exr_compare A.exr B.exr\n";
    return 2;
  }
  try {
    const deltacast::Image a = deltacast::read_exr(argv[1]);
    const deltacast::Image b = deltacast::read_exr(argv[2]);
    const deltacast::Rect& ra = a.rect();
    const deltacast::Rect& rb = b.rect();
    if (ra.x0 != rb.x0 || ra.y0 != rb.y0 || ra.x1 != rb.x1 || ra.y1 != rb.y1) {
      std::cout << "data windows differ\n";
      return 1;
    }
    for (int y = ra.y0; y < ra.y1; ++y) {
      for (int x = ra.x0; x < ra.x1; ++x) {
        const deltacast::Rgba& p = a.at(x, y);
        const deltacast::Rgba& q = b.at(x, y);
        if (!same_bits(p.r, q.r) || !same_bits(p.g, q.g) || !same_bits(p.b, q.b) ||
            !same_bits(p.a, q.a)) {
          std::cout << "pixel (" << x << ", " << y << ") differs: " << p.r << " " << p.g << " "
                    << p.b << " " << p.a << " vs " << q.r << " " << q.g << " " << q.b << " " << q.a
                    << "\n";
          return 1;
        }
      }
    }
    std::cout << "identical: " << ra.width() << "x" << ra.height() << " pixels\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "exr_compare: " << e.what() << "\n";
    return 2;
  }
}
