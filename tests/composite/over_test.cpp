#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "deltacast/image.h"

namespace deltacast {
namespace {

Rgba random_premultiplied(std::mt19937& rng) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const float a = unit(rng);
  return {unit(rng) * a, unit(rng) * a, unit(rng) * a, a};
}

float max_abs_diff(const Rgba& p, const Rgba& q) {
  return std::max(
      {std::abs(p.r - q.r), std::abs(p.g - q.g), std::abs(p.b - q.b), std::abs(p.a - q.a)});
}

TEST(Over, TransparentIsTheIdentity) {
  std::mt19937 rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Rgba c = random_premultiplied(rng);
    EXPECT_EQ(over(Rgba{}, c), c);
    EXPECT_EQ(over(c, Rgba{}), c);
  }
}

TEST(Over, OpaqueFrontHidesBack) {
  std::mt19937 rng(2);
  for (int i = 0; i < 1000; ++i) {
    Rgba front = random_premultiplied(rng);
    front.a = 1.0f;
    EXPECT_EQ(over(front, random_premultiplied(rng)), front);
  }
}

TEST(Over, KnownHalfOverOpaque) {
  const Rgba half_red{0.5f, 0, 0, 0.5f}, blue{0, 0, 1, 1};
  EXPECT_EQ(over(half_red, blue), (Rgba{0.5f, 0, 0.5f, 1}));
}

TEST(Over, Associative) {
  std::mt19937 rng(3);
  for (int i = 0; i < 100000; ++i) {
    const Rgba a = random_premultiplied(rng), b = random_premultiplied(rng),
               c = random_premultiplied(rng);
    ASSERT_LT(max_abs_diff(over(over(a, b), c), over(a, over(b, c))), 1e-6f);
  }
}

}  // namespace
}  // namespace deltacast
