#include "deltacast/camera.h"

#include <gtest/gtest.h>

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

TEST(Camera, BoundingRectHoldsEveryPixelWhoseRayMeetsTheBox) {
  const Box3f box{{0.2f, 0.3f, 0.1f}, {0.6f, 0.5f, 0.45f}};
  for (bool ortho : {false, true}) {
    CameraSpec spec;
    spec.eye = {1.9f, 1.2f, 2.4f};
    spec.look_at = {0.5f, 0.5f, 0.5f};
    spec.orthographic = ortho;
    spec.ortho_height = 1.5f;
    spec.width_px = 96;
    spec.height_px = 80;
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
