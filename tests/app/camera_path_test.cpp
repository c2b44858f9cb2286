// Camera paths: the keyframe format, the interpolation (keys hit exactly, two keys a straight
// line, Catmull-Rom through the middle key, up and fovy), frame times, and malformed files
// refused with one line naming the file and line.
#include "deltacast/camera_path.h"

#include <gtest/gtest.h>

#include <string>

#include "deltacast/check.h"

namespace deltacast {
namespace {

void expect_near(const glm::vec3& a, const glm::vec3& b, float tol = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_camera_path(text, "keys.path");
  } catch (const UserError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_NE(what.find("keys.path"), std::string::npos) << what;
    return what;
  }
  ADD_FAILURE() << "accepted: " << text;
  return {};
}

const char* kThreeKeys =
    "# a comment line\n"
    "\n"
    "0   0,0,4   0,0,0   0,1,0   30   # trailing comment\n"
    "1   2,0,2   0,0,0   1,1,0   40\n"
    "3   2,2,2   1,1,1   0,1,0   60\n";

TEST(CameraPath, ParsesKeys) {
  const CameraPath p = parse_camera_path(kThreeKeys, "keys.path");
  ASSERT_EQ(p.keys.size(), 3u);
  EXPECT_EQ(p.keys[1].time, 1.0f);
  expect_near(p.keys[1].eye, {2, 0, 2});
  expect_near(p.keys[2].look_at, {1, 1, 1});
  expect_near(p.keys[1].up, glm::normalize(glm::vec3(1, 1, 0)));  // normalized
  EXPECT_EQ(p.keys[2].fovy_deg, 60.0f);
}

TEST(CameraPath, HitsEveryKeyExactly) {
  const CameraPath p = parse_camera_path(kThreeKeys, "keys.path");
  CameraSpec base;
  base.width_px = 64;
  base.orthographic = true;
  for (const CameraKey& k : p.keys) {
    const CameraSpec c = camera_at_time(p, k.time, base);
    expect_near(c.eye, k.eye);
    expect_near(c.look_at, k.look_at);
    expect_near(c.up, k.up);
    EXPECT_NEAR(c.fovy_deg, k.fovy_deg, 1e-5f);
    EXPECT_FALSE(c.orthographic);
    EXPECT_EQ(c.width_px, 64);
  }
  // Before the first and after the last key the end keys hold.
  expect_near(camera_at_time(p, -5.0f, base).eye, p.keys.front().eye);
  expect_near(camera_at_time(p, 9.0f, base).eye, p.keys.back().eye);
}

TEST(CameraPath, TwoKeysAreAStraightLineAtConstantSpeed) {
  const CameraPath p = parse_camera_path("0 0,0,0 0,0,-1 0,1,0 20\n2 4,2,0 4,2,-1 0,1,0 40\n", "x");
  const CameraSpec base;
  for (int i = 0; i <= 8; ++i) {
    const float t = 0.25f * static_cast<float>(i);
    const CameraSpec c = camera_at_time(p, t, base);
    expect_near(c.eye, glm::vec3(2.0f * t, t, 0.0f));
    expect_near(c.look_at, glm::vec3(2.0f * t, t, -1.0f));
    EXPECT_NEAR(c.fovy_deg, 20.0f + 10.0f * t, 1e-4f);
  }
}

TEST(CameraPath, CatmullRomTangentsAndUpBlend) {
  const CameraPath p = parse_camera_path(kThreeKeys, "keys.path");
  const CameraSpec base;
  // Segment [0, 1]: tangents m0 = (k1 - k0) / 1 (one-sided), m1 = (k2 - k0) / 3; at s = 1/2 the
  // Hermite form gives (k0 + k1) / 2 + (m0 - m1) / 8.
  const glm::vec3 k0(0, 0, 4), k1(2, 0, 2), k2(2, 2, 2);
  const glm::vec3 m0 = k1 - k0, m1 = (k2 - k0) / 3.0f;
  const CameraSpec c = camera_at_time(p, 0.5f, base);
  expect_near(c.eye, 0.5f * (k0 + k1) + (m0 - m1) / 8.0f);
  // Up: normalized lerp of (0,1,0) and normalize(1,1,0).
  const glm::vec3 up = 0.5f * glm::vec3(0, 1, 0) + 0.5f * glm::normalize(glm::vec3(1, 1, 0));
  expect_near(c.up, glm::normalize(up));
  EXPECT_NEAR(c.fovy_deg, 35.0f, 1e-4f);
  // Segment [1, 3] at its middle, t = 2: fovy linear between 40 and 60.
  EXPECT_NEAR(camera_at_time(p, 2.0f, base).fovy_deg, 50.0f, 1e-4f);
}

TEST(CameraPath, FrameTimesSpanTheKeys) {
  const CameraPath p = parse_camera_path(kThreeKeys, "keys.path");
  const CameraSpec base;
  expect_near(camera_path_frame(p, 0, 1, base).eye, p.keys.front().eye);
  expect_near(camera_path_frame(p, 0, 4, base).eye, p.keys.front().eye);
  expect_near(camera_path_frame(p, 3, 4, base).eye, p.keys.back().eye);
  // Frame 1 of 4 is at time 1 (= key 1).
  expect_near(camera_path_frame(p, 1, 4, base).eye, p.keys[1].eye);
  const CameraPath one = parse_camera_path("5 1,2,3 0,0,0 0,1,0 45\n", "x");
  for (int f = 0; f < 3; ++f) expect_near(camera_path_frame(one, f, 3, base).eye, {1, 2, 3});
}

TEST(CameraPath, MalformedKeysAreRefusedWithOneLine) {
  EXPECT_NE(error_of("").find("no keys"), std::string::npos);
  EXPECT_NE(error_of("# only a comment\n").find("no keys"), std::string::npos);
  EXPECT_NE(error_of("0 0,0,4 0,0,0 0,1,0\n").find("line 1"), std::string::npos);
  EXPECT_NE(error_of("0 0,0,4 0,0,0 0,1,0 30 7\n").find("line 1"), std::string::npos);
  EXPECT_NE(error_of("0 0,0,4 0,0,0 0,1,0 30\n1 0,0 0,0,0 0,1,0 30\n").find("line 2"),
            std::string::npos);
  EXPECT_NE(error_of("0 0,0,4, 0,0,0 0,1,0 30\n").find("line 1"), std::string::npos);
  EXPECT_NE(error_of("0 0,0,4 0,0,0 0,1,0 abc\n").find("line 1"), std::string::npos);
  EXPECT_NE(error_of("x 0,0,4 0,0,0 0,1,0 30\n").find("line 1"), std::string::npos);
  EXPECT_NE(error_of("0 nan,0,4 0,0,0 0,1,0 30\n").find("line 1"), std::string::npos);
  EXPECT_NE(error_of("0 0,0,4 0,0,0 0,1,0 180\n").find("fovy 180"), std::string::npos);
  EXPECT_NE(error_of("0 0,0,4 0,0,0 0,0,0 30\n").find("up 0,0,0"), std::string::npos);
  const std::string order = error_of(
      "0 0,0,4 0,0,0 0,1,0 30\n1 0,0,3 0,0,0 0,1,0 30\n"
      "1 0,0,2 0,0,0 0,1,0 30\n");
  EXPECT_NE(order.find("line 3"), std::string::npos) << order;
  EXPECT_NE(order.find("increase"), std::string::npos) << order;
}

TEST(CameraPath, MissingFileIsRefused) {
  try {
    (void)load_camera_path("/nonexistent/zoom.path");
    ADD_FAILURE() << "accepted a missing file";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/zoom.path"), std::string::npos);
  }
}

TEST(CameraPath, ShippedZoomPathParses) {
  const CameraPath p = load_camera_path(DELTACAST_SOURCE_DIR "/data/paths/zoom_to_block.path");
  ASSERT_EQ(p.keys.size(), 3u);
  EXPECT_EQ(p.keys.front().time, 0.0f);
  EXPECT_EQ(p.keys.back().time, 1.0f);
  // Ends just inside the unit cube, next to its centre.
  EXPECT_LT(glm::length(p.keys.back().eye - glm::vec3(0.5f)), 0.05f);
}

}  // namespace
}  // namespace deltacast
