#include "deltacast/camera.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include "deltacast/check.h"
#include "deltacast/ray_caster.h"

namespace deltacast {
namespace {

float distance_to_ray(const Ray& ray, const glm::vec3& p) {
  const glm::vec3 d = p - ray.origin;
  return glm::length(d - glm::dot(d, ray.dir) * ray.dir);
}

TEST(Camera, CentrePixelRayPassesThroughLookAt) {
  for (bool ortho : {false, true}) {
    CameraSpec spec;
    spec.eye = {2.0f, 1.5f, -1.0f};
    spec.look_at = {0.3f, 0.6f, 0.4f};
    spec.up = {0.0f, 0.0f, 1.0f};
    spec.width_px = 65;
    spec.height_px = 33;
    spec.orthographic = ortho;
    const Camera camera(spec);
    const Ray ray = camera.ray(32, 16);
    EXPECT_NEAR(glm::length(ray.dir), 1.0f, 1e-6f);
    EXPECT_LT(distance_to_ray(ray, spec.look_at), 1e-5f) << "ortho=" << ortho;
    EXPECT_GT(glm::dot(ray.dir, spec.look_at - spec.eye), 0.0f);
  }
}

TEST(Camera, ScreenAxesFollowUpVector) {
  CameraSpec spec;  // looks down -z with y up
  spec.width_px = 100;
  spec.height_px = 100;
  const Camera camera(spec);
  EXPECT_LT(camera.ray(0, 50).dir.x, 0.0f);   // left of the screen looks to -x
  EXPECT_GT(camera.ray(99, 50).dir.x, 0.0f);  // right looks to +x
  EXPECT_GT(camera.ray(50, 0).dir.y, 0.0f);   // top row looks up
  EXPECT_LT(camera.ray(50, 99).dir.y, 0.0f);
}

TEST(Camera, FieldOfViewSpansTheImageHeight) {
  CameraSpec spec;
  spec.fovy_deg = 60.0f;
  spec.width_px = 200;
  spec.height_px = 100;
  const Camera camera(spec);
  // The top edge of the screen (y = 0, not a pixel centre) is at fovy/2 above the axis: check via
  // projection, which is the inverse of ray().
  const glm::vec3 p = spec.eye + glm::vec3(0.0f, std::tan(glm::radians(30.0f)), -1.0f);
  const auto s = camera.project(p);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->y, 0.0f, 1e-3f);
  EXPECT_NEAR(s->x, 100.0f, 1e-3f);
}

TEST(Camera, ProjectInvertsRay) {
  CameraSpec spec;
  spec.eye = {1.7f, -0.4f, 2.2f};
  spec.width_px = 64;
  spec.height_px = 48;
  const Camera camera(spec);
  for (int y = 0; y < 48; y += 7) {
    for (int x = 0; x < 64; x += 9) {
      const Ray r = camera.ray(x, y);
      const auto s = camera.project(r.origin + 2.5f * r.dir);
      ASSERT_TRUE(s.has_value());
      EXPECT_NEAR(s->x, static_cast<float>(x) + 0.5f, 1e-3f);
      EXPECT_NEAR(s->y, static_cast<float>(y) + 0.5f, 1e-3f);
    }
  }
}

// The contribution mask's slab tests take heading() for the pixel's ray: normalised, it is the
// ray's direction bit for bit.
TEST(Camera, HeadingNormalisedIsTheRaysDirection) {
  CameraSpec spec;
  spec.eye = {-1.3f, 2.4f, 0.7f};
  spec.look_at = {0.4f, 0.5f, 0.6f};
  spec.up = {0.2f, 0.1f, 1.0f};
  spec.width_px = 37;
  spec.height_px = 23;
  const Camera camera(spec);
  for (int y = 0; y < spec.height_px; ++y) {
    for (int x = 0; x < spec.width_px; ++x) {
      const glm::vec3 d = glm::normalize(camera.heading(x, y)), r = camera.ray(x, y).dir;
      ASSERT_TRUE(d.x == r.x && d.y == r.y && d.z == r.z) << x << "," << y;
    }
  }
}

// A 96x80 view of the unit cube's centre from `eye`, perspective or orthographic (height 1.5).
CameraSpec centre_view(const glm::vec3& eye, bool ortho, const glm::vec3& up) {
  CameraSpec spec;
  spec.eye = eye;
  spec.look_at = {0.5f, 0.5f, 0.5f};
  spec.up = up;
  spec.orthographic = ortho;
  spec.ortho_height = 1.5f;
  spec.width_px = 96;
  spec.height_px = 80;
  return spec;
}

TEST(Camera, BoundingRectHoldsEveryPixelWhoseRayMeetsTheBox) {
  const Box3f box{{0.2f, 0.3f, 0.1f}, {0.6f, 0.5f, 0.45f}};
  for (bool ortho : {false, true}) {
    const CameraSpec spec = centre_view({1.9f, 1.2f, 2.4f}, ortho, {0.0f, 1.0f, 0.0f});
    const Camera camera(spec);
    const Rect rect = camera.bounding_rect(box);
    int hits = 0;
    for (int y = 0; y < spec.height_px; ++y) {
      for (int x = 0; x < spec.width_px; ++x) {
        const Ray r = camera.ray(x, y);
        if (!intersect_box(r.origin, r.dir, box.lo, box.hi).empty()) {
          ++hits;
          EXPECT_TRUE(rect.contains(x, y)) << x << "," << y;
        }
      }
    }
    EXPECT_GT(hits, 50);
    EXPECT_LT(rect.area(), 2 * hits + 4 * (rect.width() + rect.height()));
  }
}

// bounding_rect projects the corners several at a time; its rectangle is the one of the corners
// as project() places them, and an orthographic view's depths their extent along the view, bit
// for bit, for boxes of every size, in front of the eye, around it and behind it.
TEST(Camera, BoundingRectIsThatOfTheProjectedCorners) {
  std::mt19937 rng(18);
  std::uniform_real_distribution<float> coord(-1.5f, 2.5f), size(0.0f, 0.7f);
  int in_front = 0, behind = 0;
  for (bool ortho : {false, true}) {
    for (const glm::vec3 eye : {glm::vec3(1.9f, 1.2f, 2.4f), glm::vec3(0.5f, -2.5f, 0.7f)}) {
      const Camera camera(centre_view(eye, ortho, {0.0f, 0.0f, 1.0f}));
      for (int i = 0; i < 2000; ++i) {
        const glm::vec3 lo(coord(rng), coord(rng), coord(rng));
        const Box3f box{lo, lo + glm::vec3(size(rng), size(rng), size(rng))};
        glm::vec2 s_lo(std::numeric_limits<float>::max()), s_hi(-s_lo);
        float t_lo = std::numeric_limits<float>::max(), t_hi = -t_lo;
        bool seen = true;
        for (int c = 0; c < 8; ++c) {
          const glm::vec3 p((c & 1) ? box.hi.x : box.lo.x, (c & 2) ? box.hi.y : box.lo.y,
                            (c & 4) ? box.hi.z : box.lo.z);
          const std::optional<glm::vec2> s = camera.project(p);
          t_lo = std::min(t_lo, glm::dot(p - eye, camera.forward()));
          t_hi = std::max(t_hi, glm::dot(p - eye, camera.forward()));
          if (!s) {
            seen = false;
            continue;
          }
          s_lo = glm::min(s_lo, *s);
          s_hi = glm::max(s_hi, *s);
        }
        glm::vec2 depths;
        const Rect rect = camera.bounding_rect(box, &depths);
        EXPECT_EQ(camera.bounding_rect(box), rect);
        EXPECT_EQ(camera.depth_range(box), depths);
        if (!seen) {
          ++behind;
          EXPECT_EQ(rect, camera.screen()) << i;
          continue;
        }
        ++in_front;
        const Rect expected = intersect({static_cast<int>(std::floor(s_lo.x - 0.5f)) - 1,
                                         static_cast<int>(std::floor(s_lo.y - 0.5f)) - 1,
                                         static_cast<int>(std::ceil(s_hi.x - 0.5f)) + 2,
                                         static_cast<int>(std::ceil(s_hi.y - 0.5f)) + 2},
                                        camera.screen());
        ASSERT_EQ(rect, expected) << (ortho ? "orthographic" : "perspective") << " box " << i;
        if (ortho) {
          const float slack =
              1e-4f * (std::abs(t_lo) + std::abs(t_hi) + glm::length(box.hi - box.lo)) + 1e-6f;
          EXPECT_EQ(depths, glm::vec2(t_lo - slack, t_hi + slack)) << "box " << i;
        }
      }
    }
  }
  EXPECT_GT(in_front, 4000);
  EXPECT_GT(behind, 50);
}

TEST(Camera, BoxAroundTheEyeCoversTheScreen) {
  CameraSpec spec;
  spec.eye = {0.5f, 0.5f, 0.5f};
  spec.look_at = {0.5f, 0.5f, 0.0f};
  const Camera camera(spec);
  EXPECT_EQ(camera.bounding_rect({glm::vec3(0.0f), glm::vec3(1.0f)}), camera.screen());
}

TEST(Camera, RejectsDegenerateSpecs) {
  CameraSpec spec;
  spec.look_at = spec.eye;
  EXPECT_THROW(Camera{spec}, UserError);
  spec = CameraSpec{};
  spec.up = spec.look_at - spec.eye;
  EXPECT_THROW(Camera{spec}, UserError);
  spec = CameraSpec{};
  spec.fovy_deg = 180.0f;
  EXPECT_THROW(Camera{spec}, UserError);
  spec = CameraSpec{};
  spec.width_px = 0;
  EXPECT_THROW(Camera{spec}, UserError);
  spec = CameraSpec{};
  spec.orthographic = true;
  spec.ortho_height = 0.0f;
  EXPECT_THROW(Camera{spec}, UserError);
}

TEST(Camera, OrbitKeepsDistanceAndTurnsAboutUp) {
  CameraSpec spec;
  spec.eye = {0.5f, 0.5f, 3.0f};
  const CameraSpec quarter = orbit(spec, 9, 10.0f);
  EXPECT_NEAR(glm::distance(quarter.eye, spec.look_at), 2.5f, 1e-5f);
  EXPECT_NEAR(quarter.eye.y, 0.5f, 1e-5f);
  EXPECT_NEAR(quarter.eye.x, 3.0f, 1e-5f);  // +90 degrees about +y takes +z to +x
  EXPECT_NEAR(quarter.eye.z, 0.5f, 1e-5f);
}

TEST(RayBox, KnownIntersections) {
  const glm::vec3 lo(0.0f), hi(1.0f);
  Interval i = intersect_box({-1.0f, 0.5f, 0.5f}, {1.0f, 0.0f, 0.0f}, lo, hi);
  EXPECT_FLOAT_EQ(i.t0, 1.0f);
  EXPECT_FLOAT_EQ(i.t1, 2.0f);
  const glm::vec3 diag = glm::normalize(glm::vec3(1.0f));
  i = intersect_box(glm::vec3(-1.0f), diag, lo, hi);
  EXPECT_NEAR(i.t0, std::sqrt(3.0f), 1e-5f);
  EXPECT_NEAR(i.t1, 2.0f * std::sqrt(3.0f), 1e-5f);
  i = intersect_box({0.5f, 0.5f, 0.5f}, {0.0f, 0.0f, -1.0f}, lo, hi);  // from inside
  EXPECT_FLOAT_EQ(i.t0, -0.5f);
  EXPECT_FLOAT_EQ(i.t1, 0.5f);
  EXPECT_TRUE(intersect_box({-1.0f, 2.0f, 0.5f}, {1.0f, 0.0f, 0.0f}, lo, hi).empty());
  EXPECT_TRUE(
      intersect_box({-1.0f, -1.0f, 0.5f}, glm::normalize(glm::vec3(1.0f, -1.0f, 0.0f)), lo, hi)
          .empty());
}

}  // namespace
}  // namespace deltacast
