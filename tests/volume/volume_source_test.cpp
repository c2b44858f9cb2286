#include "deltacast/volume_source.h"

#include <gtest/gtest.h>

#include "deltacast/raw_reader.h"
#include "volume_files.h"

namespace deltacast {
namespace {

using testing::encode;
using testing::TempDir;
using testing::user_error_of;
using testing::write_file;

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(VolumeSource, GaussianMatchesSampleField) {
  const auto source = open_volume("gaussian:12x10x8", nullptr, "");
  const GridInfo g = source->grid();
  EXPECT_EQ(g.dims, glm::ivec3(12, 10, 8));
  EXPECT_EQ(g.spacing, glm::vec3(1.0f) / glm::vec3(12, 10, 8));
  const Box3i box{{2, 3, 1}, {9, 10, 6}};
  EXPECT_EQ(source->read_box(box), sample_field(default_gaussian_field(), g, box));
  EXPECT_EQ(source->description().kind, VolumeKind::Gaussian);
  EXPECT_TRUE(contains(describe(source->description(), g), "built-in sources"));
  EXPECT_EQ(open_volume("gaussian", nullptr, "")->grid().dims, glm::ivec3(kDefaultGaussianSize));
}

TEST(VolumeSource, GaussianReadsItsSourcesFile) {
  const TempDir dir;
  const std::string path = dir.file("s.json");
  write_file(path, R"({"points": [{"centre": [0.5, 0.5, 0.5], "amplitude": 2, "sigma": 0.2}]})");
  const auto source = open_volume("gaussian:9", nullptr, path);
  const auto values = source->read_box({glm::ivec3(4), glm::ivec3(5)});
  ASSERT_EQ(values.size(), 1u);
  EXPECT_FLOAT_EQ(values[0], 2.0f);  // the centre voxel sits on the point source
  EXPECT_EQ(source->description().path, path);
}

TEST(VolumeSource, OpenVolumeDecidesByName) {
  const TempDir dir;
  const std::string raw = dir.file("v.RAW");
  write_file(raw, encode({1, 2, 3, 4, 5, 6, 7, 8}, ScalarType::Int8, ByteOrder::Little));
  RawSpec spec;
  spec.dims = {2, 2, 2};
  spec.type = ScalarType::Int8;
  spec.spacing = {1.0f, 2.0f, 3.0f};
  const auto source = open_volume(raw, &spec, "");
  EXPECT_EQ(source->description().kind, VolumeKind::Raw);
  EXPECT_EQ(source->grid().spacing, glm::vec3(1.0f, 2.0f, 3.0f));
  EXPECT_EQ(value_range(source->read_box({glm::ivec3(0), glm::ivec3(2)})),
            (ValueRange{1.0f, 8.0f}));
  EXPECT_EQ(describe(source->description(), source->grid()),
            raw + ": 2x2x2 int8, spacing 1,2,3, origin 0,0,0");

  const std::string nrrd = dir.file("v.nrrd");
  write_file(nrrd, "NRRD0004\ntype: int8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n" +
                       encode({1, 2, 3, 4, 5, 6, 7, 8}, ScalarType::Int8, ByteOrder::Little));
  EXPECT_EQ(open_volume(nrrd, nullptr, "")->description().kind, VolumeKind::Nrrd);

  EXPECT_TRUE(contains(user_error_of([&] { open_volume(raw, nullptr, ""); }), "--dims"));
  EXPECT_TRUE(contains(user_error_of([&] { open_volume(nrrd, &spec, ""); }), "describe raw files"));
  EXPECT_TRUE(
      contains(user_error_of([&] { open_volume("gaussian:8", &spec, ""); }), "describe raw files"));
  EXPECT_TRUE(contains(user_error_of([&] { open_volume(nrrd, nullptr, "s.json"); }), "--sources"));
  EXPECT_TRUE(contains(user_error_of([&] { open_volume("ct.vtk", nullptr, ""); }), ".nhdr"));
  EXPECT_TRUE(contains(user_error_of([&] { open_volume("dir.raw/ct", nullptr, ""); }), ".nhdr"));
  EXPECT_TRUE(
      contains(user_error_of([&] { open_volume("gaussian:0", nullptr, ""); }), "gaussian:SIZE"));
  EXPECT_TRUE(contains(user_error_of([&] { open_volume(dir.file("gone.nhdr"), nullptr, ""); }),
                       "gone.nhdr"));
  // A raw file that is missing says so, not that its layout is missing.
  const std::string gone = user_error_of([&] { open_volume(dir.file("gone.raw"), nullptr, ""); });
  EXPECT_TRUE(contains(gone, "gone.raw: cannot open it")) << gone;
  EXPECT_FALSE(contains(gone, "--dims")) << gone;
}

TEST(VolumeSource, ValueRangeMerges) {
  ValueRange r;
  EXPECT_TRUE(r.empty());
  EXPECT_TRUE(value_range({}).empty());
  r.include(value_range(std::vector<float>{3.0f, -1.0f}));
  r.include(ValueRange{0.0f, 5.0f});
  EXPECT_EQ(r, (ValueRange{-1.0f, 5.0f}));
  r.include(ValueRange{});  // an empty range changes nothing
  EXPECT_EQ(r, (ValueRange{-1.0f, 5.0f}));
}

}  // namespace
}  // namespace deltacast
