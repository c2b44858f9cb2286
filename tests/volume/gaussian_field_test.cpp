#include "deltacast/gaussian_field.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deltacast/check.h"

namespace deltacast {
namespace {

const float kExpMinusHalf = std::exp(-0.5f);

TEST(GaussianField, PointSourceHasItsAmplitudeAtTheCentreAndFallsOffWithSigma) {
  GaussianField f;
  f.points = {{{0.4f, 0.5f, 0.6f}, 2.5f, 0.1f}};
  EXPECT_FLOAT_EQ(f.value({0.4f, 0.5f, 0.6f}), 2.5f);
  EXPECT_NEAR(f.value({0.5f, 0.5f, 0.6f}), 2.5f * kExpMinusHalf, 1e-5f);
  const glm::vec3 diagonal = glm::normalize(glm::vec3(1.0f, -2.0f, 0.5f)) * 0.1f;
  EXPECT_NEAR(f.value(glm::vec3(0.4f, 0.5f, 0.6f) + diagonal), 2.5f * kExpMinusHalf, 1e-5f);
  EXPECT_NEAR(f.value({0.4f, 0.3f, 0.6f}), 2.5f * std::exp(-2.0f), 1e-5f);
}

TEST(GaussianField, LineSourceDistanceIsToTheSegmentClampedAtItsEnds) {
  GaussianField f;
  f.lines = {{{0.2f, 0.5f, 0.5f}, {0.8f, 0.5f, 0.5f}, 1.5f, 0.05f}};
  // Anywhere along the segment the value is the amplitude.
  EXPECT_FLOAT_EQ(f.value({0.2f, 0.5f, 0.5f}), 1.5f);
  EXPECT_FLOAT_EQ(f.value({0.5f, 0.5f, 0.5f}), 1.5f);
  EXPECT_FLOAT_EQ(f.value({0.8f, 0.5f, 0.5f}), 1.5f);
  // One sigma off the middle, perpendicular.
  EXPECT_NEAR(f.value({0.5f, 0.55f, 0.5f}), 1.5f * kExpMinusHalf, 1e-5f);
  EXPECT_NEAR(f.value({0.3f, 0.5f, 0.45f}), 1.5f * kExpMinusHalf, 1e-5f);
  // Past an end the distance is to the end point, not to the infinite line.
  EXPECT_NEAR(f.value({0.85f, 0.5f, 0.5f}), 1.5f * kExpMinusHalf, 1e-5f);
  EXPECT_NEAR(f.value({0.15f, 0.5f, 0.5f}), 1.5f * kExpMinusHalf, 1e-5f);
  EXPECT_NEAR(f.value({0.9f, 0.55f, 0.5f}), 1.5f * std::exp(-2.5f), 1e-5f);
  EXPECT_NEAR(f.value({0.1f, 0.5f, 0.45f}), 1.5f * std::exp(-2.5f), 1e-5f);
}

TEST(GaussianField, DegenerateSegmentActsAsAPoint) {
  GaussianField f;
  f.lines = {{{0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, 1.0f, 0.1f}};
  EXPECT_FLOAT_EQ(f.value({0.5f, 0.5f, 0.5f}), 1.0f);
  EXPECT_NEAR(f.value({0.5f, 0.6f, 0.5f}), kExpMinusHalf, 1e-5f);
}

TEST(GaussianField, OverlappingSourcesSum) {
  GaussianField a, b, both;
  a.points = {{{0.4f, 0.5f, 0.5f}, 1.0f, 0.1f}};
  b.lines = {{{0.3f, 0.2f, 0.5f}, {0.6f, 0.8f, 0.5f}, 0.7f, 0.08f}};
  both.points = a.points;
  both.lines = b.lines;
  for (const glm::vec3 p : {glm::vec3(0.45f, 0.5f, 0.5f), glm::vec3(0.5f, 0.4f, 0.55f)}) {
    EXPECT_FLOAT_EQ(both.value(p), a.value(p) + b.value(p));
    EXPECT_GT(a.value(p), 0.1f);
    EXPECT_GT(b.value(p), 0.1f);
  }
}

TEST(GaussianField, TermsBeyondTheCutoffAreExactlyZero) {
  GaussianField f;
  f.points = {{{0.5f, 0.5f, 0.5f}, 1.0f, 0.05f}};
  const float cutoff_radius = 0.05f * std::sqrt(2.0f * kGaussianCutoffExponent);
  EXPECT_GT(f.value({0.5f + 0.99f * cutoff_radius, 0.5f, 0.5f}), 0.0f);
  EXPECT_EQ(f.value({0.5f + 1.01f * cutoff_radius, 0.5f, 0.5f}), 0.0f);
  EXPECT_EQ(f.value({0.0f, 0.0f, 0.0f}), 0.0f);
}

GaussianField test_field() {
  GaussianField f = default_gaussian_field();
  // Sources on and outside the faces exercise the clipping of each source's support.
  f.points.push_back({{-0.05f, 0.5f, 1.02f}, 0.6f, 0.07f});
  f.lines.push_back({{0.9f, -0.2f, 0.1f}, {1.3f, 0.4f, 0.05f}, 0.9f, 0.06f});
  return f;
}

TEST(SampleField, EqualsValueAtTheVoxelCentres) {
  const GaussianField f = test_field();
  const GridInfo grid{
      {20, 17, 23}, glm::vec3(-0.1f, 0.0f, 0.05f), glm::vec3(0.06f, 0.065f, 0.045f)};
  const Box3i whole{glm::ivec3(0), grid.dims};
  const std::vector<float> v = sample_field(f, grid, whole);
  ASSERT_EQ(static_cast<std::int64_t>(v.size()), whole.count());
  std::size_t n = 0;
  int nonzero = 0;
  for (int z = 0; z < grid.dims.z; ++z)
    for (int y = 0; y < grid.dims.y; ++y)
      for (int x = 0; x < grid.dims.x; ++x, ++n) {
        EXPECT_FLOAT_EQ(v[n], f.value(grid.voxel_centre({x, y, z}))) << x << "," << y << "," << z;
        nonzero += v[n] > 0.0f ? 1 : 0;
      }
  EXPECT_GT(nonzero, 0);
}

TEST(SampleField, SubBoxEqualsThePartOfTheWhole) {
  const GaussianField f = test_field();
  const GridInfo grid = unit_cube_grid({24, 19, 21});
  const Box3i whole{glm::ivec3(0), grid.dims};
  const std::vector<float> all = sample_field(f, grid, whole);
  const std::vector<Box3i> boxes = {{{0, 0, 0}, {24, 19, 21}}, {{3, 4, 5}, {11, 9, 20}},
                                    {{23, 0, 0}, {24, 19, 1}}, {{10, 10, 10}, {11, 11, 11}},
                                    {{0, 7, 2}, {24, 8, 21}},  {{5, 5, 5}, {5, 9, 9}}};
  for (const Box3i& box : boxes) {
    const std::vector<float> part = sample_field(f, grid, box);
    ASSERT_EQ(static_cast<std::int64_t>(part.size()), box.count());
    std::size_t n = 0;
    for (int z = box.lo.z; z < box.hi.z; ++z)
      for (int y = box.lo.y; y < box.hi.y; ++y)
        for (int x = box.lo.x; x < box.hi.x; ++x, ++n) {
          const std::size_t w = static_cast<std::size_t>((z * grid.dims.y + y) * grid.dims.x + x);
          ASSERT_EQ(part[n], all[w]) << x << "," << y << "," << z;
        }
  }
}

TEST(SampleField, RefusesABoxOutsideTheVolume) {
  const GaussianField f = default_gaussian_field();
  const GridInfo grid = unit_cube_grid({8, 8, 8});
  EXPECT_THROW(sample_field(f, grid, {{-1, 0, 0}, {4, 4, 4}}), InternalError);
  EXPECT_THROW(sample_field(f, grid, {{0, 0, 0}, {4, 9, 4}}), InternalError);
}

TEST(DefaultGaussianField, ReadsAsAnIsosurfaceInsideTheCubeAt64) {
  const GaussianField f = default_gaussian_field();
  ASSERT_GE(f.points.size(), 3u);
  ASSERT_GE(f.lines.size(), 2u);
  for (const PointSource& s : f.points) {
    EXPECT_GE(s.sigma, 0.03f);
    EXPECT_GT(f.value(s.centre), 0.5f);
  }
  for (const LineSource& s : f.lines) {
    EXPECT_GE(s.sigma, 0.03f);
    EXPECT_GT(f.value(0.5f * (s.a + s.b)), 0.5f);
  }
  const GridInfo grid = unit_cube_grid({64, 64, 64});
  const Box3i whole{glm::ivec3(0), grid.dims};
  const std::vector<float> v = sample_field(f, grid, whole);
  std::size_t n = 0, inside = 0;
  float face_max = 0.0f;
  for (int z = 0; z < 64; ++z)
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x, ++n) {
        inside += v[n] >= 0.5f ? 1u : 0u;
        const bool on_face = x < 4 || y < 4 || z < 4 || x >= 60 || y >= 60 || z >= 60;
        if (on_face) face_max = std::max(face_max, v[n]);
      }
  // Mostly empty space, and nothing comes near the iso value close to the faces.
  EXPECT_GT(inside, 0u);
  EXPECT_LT(static_cast<double>(inside) / static_cast<double>(v.size()), 0.05);
  EXPECT_LT(face_max, 0.1f);
}

std::string to_json(const GaussianField& f) {
  std::ostringstream s;
  s << std::setprecision(std::numeric_limits<float>::max_digits10);
  const auto vec = [&](const glm::vec3& v) {
    s << "[" << v.x << ", " << v.y << ", " << v.z << "]";
  };
  s << "{\"points\": [";
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    const PointSource& p = f.points[i];
    s << (i ? ", " : "") << "{\"centre\": ";
    vec(p.centre);
    s << ", \"amplitude\": " << p.amplitude << ", \"sigma\": " << p.sigma << "}";
  }
  s << "], \"lines\": [";
  for (std::size_t i = 0; i < f.lines.size(); ++i) {
    const LineSource& l = f.lines[i];
    s << (i ? ", " : "") << "{\"a\": ";
    vec(l.a);
    s << ", \"b\": ";
    vec(l.b);
    s << ", \"amplitude\": " << l.amplitude << ", \"sigma\": " << l.sigma << "}";
  }
  s << "]}";
  return s.str();
}

void expect_same(const GaussianField& a, const GaussianField& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  ASSERT_EQ(a.lines.size(), b.lines.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].centre, b.points[i].centre);
    EXPECT_EQ(a.points[i].amplitude, b.points[i].amplitude);
    EXPECT_EQ(a.points[i].sigma, b.points[i].sigma);
  }
  for (std::size_t i = 0; i < a.lines.size(); ++i) {
    EXPECT_EQ(a.lines[i].a, b.lines[i].a);
    EXPECT_EQ(a.lines[i].b, b.lines[i].b);
    EXPECT_EQ(a.lines[i].amplitude, b.lines[i].amplitude);
    EXPECT_EQ(a.lines[i].sigma, b.lines[i].sigma);
  }
}

TEST(ParseGaussianSources, RoundTripsTheDefaultField) {
  const GaussianField f = default_gaussian_field();
  expect_same(parse_gaussian_sources(to_json(f), "default.json"), f);
}

TEST(ParseGaussianSources, AcceptsEitherListAloneAndIntegers) {
  const GaussianField p = parse_gaussian_sources(
      R"({"points": [{"centre": [0, 1, 0.5], "amplitude": 2, "sigma": 0.1}]})", "p.json");
  ASSERT_EQ(p.points.size(), 1u);
  EXPECT_TRUE(p.lines.empty());
  EXPECT_EQ(p.points[0].centre, glm::vec3(0.0f, 1.0f, 0.5f));
  EXPECT_EQ(p.points[0].amplitude, 2.0f);
  const GaussianField l = parse_gaussian_sources(
      R"({"lines": [{"a": [0, 0, 0], "b": [1, 1, 1], "amplitude": -0.5, "sigma": 0.2}]})",
      "l.json");
  ASSERT_EQ(l.lines.size(), 1u);
  EXPECT_EQ(l.lines[0].b, glm::vec3(1.0f));
  EXPECT_EQ(l.lines[0].amplitude, -0.5f);
}

void expect_refused(const std::string& json, const std::vector<std::string>& must_contain) {
  try {
    parse_gaussian_sources(json, "my_sources.json");
    ADD_FAILURE() << "accepted " << json;
  } catch (const UserError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(m.rfind("my_sources.json", 0), 0u) << m;
    for (const std::string& s : must_contain) EXPECT_NE(m.find(s), std::string::npos) << m;
  }
}

TEST(ParseGaussianSources, RefusesBadInputNamingTheFileAndField) {
  const std::string ok_point = R"({"centre": [0.5, 0.5, 0.5], "amplitude": 1, "sigma": 0.1})";
  expect_refused("{\"points\": [", {"not valid JSON"});
  expect_refused("[1, 2]", {"JSON object"});
  expect_refused("{}", {"no sources"});
  expect_refused(R"({"points": [], "lines": []})", {"no sources"});
  expect_refused(R"({"point": [)" + ok_point + "]}", {"\"point\"", "not a known key"});
  expect_refused(R"({"points": {"a": 1}})", {"points", "must be an array"});
  expect_refused(R"({"points": [1]})", {"points[0]", "must be an object"});
  expect_refused(
      R"({"points": [)" + ok_point +
          R"(, {"centre": [0.5, 0.5, 0.5], "amplitude": 1, "sigma": 0.1, "colour": 3}]})",
      {"points[1].colour", "not a known key"});
  expect_refused(R"({"points": [{"centre": [0.5, 0.5, 0.5], "amplitude": 1}]})",
                 {"points[0].sigma", "missing"});
  expect_refused(R"({"points": [{"amplitude": 1, "sigma": 0.1}]})",
                 {"points[0].centre", "missing"});
  expect_refused(R"({"points": [{"centre": [0.5, 0.5], "amplitude": 1, "sigma": 0.1}]})",
                 {"points[0].centre", "3 numbers"});
  expect_refused(R"({"points": [{"centre": [0.5, "x", 0.5], "amplitude": 1, "sigma": 0.1}]})",
                 {"points[0].centre[1]", "must be a number"});
  expect_refused(R"({"points": [{"centre": [0.5, 0.5, 0.5], "amplitude": "1", "sigma": 0.1}]})",
                 {"points[0].amplitude", "must be a number"});
  expect_refused(R"({"points": [{"centre": [0.5, 0.5, 0.5], "amplitude": 1, "sigma": 0}]})",
                 {"points[0].sigma", "greater than 0"});
  expect_refused(R"({"points": [{"centre": [0.5, 0.5, 0.5], "amplitude": 1, "sigma": -0.1}]})",
                 {"points[0].sigma", "greater than 0"});
  expect_refused(R"({"points": [{"centre": [0.5, 0.5, 0.5], "amplitude": 1e39, "sigma": 0.1}]})",
                 {"points[0].amplitude", "finite"});
  expect_refused(
      R"({"lines": [{"a": [0, 0, 0], "b": [1, 1, 1e999], "amplitude": 1, "sigma": 0.1}]})", {});
  expect_refused(R"({"lines": [{"a": [0, 0, 0], "amplitude": 1, "sigma": 0.1}]})",
                 {"lines[0].b", "missing"});
  expect_refused(R"({"lines": [{"a": [0, 0, 0], "b": [1, 1, 1], "amplitude": 1, "sigma": null}]})",
                 {"lines[0].sigma", "must be a number"});
  expect_refused(R"({"lines": [{"a": [0, 0, 0], "b": [1, 1, 1], "amplitude": 1, "sigma": 0.1,
                    "centre": [0, 0, 0]}]})",
                 {"lines[0].centre", "not a known key"});
}

TEST(LoadGaussianSources, ReadsAFileAndRefusesAMissingOne) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::filesystem::path path = dir / "deltacast_volume_test_sources.json";
  {
    std::ofstream out(path);
    out << to_json(default_gaussian_field());
  }
  expect_same(load_gaussian_sources(path.string()), default_gaussian_field());
  std::filesystem::remove(path);
  try {
    load_gaussian_sources(path.string());
    ADD_FAILURE() << "no UserError for a missing file";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace deltacast
