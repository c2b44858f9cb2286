#include "deltacast/raw_reader.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "deltacast/block_decomposition.h"
#include "volume_files.h"

namespace deltacast {
namespace {

using testing::encode;
using testing::kAllTypes;
using testing::TempDir;
using testing::user_error_of;
using testing::write_file;

// The type's extremes first, then a pattern that fits every type (fractions for the floats).
std::vector<double> sample_values(ScalarType type, std::int64_t count) {
  double lo = 0, hi = 0;
  switch (type) {
    case ScalarType::UInt8:
      hi = 255;
      break;
    case ScalarType::Int8:
      lo = -128, hi = 127;
      break;
    case ScalarType::UInt16:
      hi = 65535;
      break;
    case ScalarType::Int16:
      lo = -32768, hi = 32767;
      break;
    case ScalarType::UInt32:
      hi = 4294967295.0;
      break;
    case ScalarType::Int32:
      lo = -2147483648.0, hi = 2147483647.0;
      break;
    case ScalarType::Float32:
      lo = -3.0e38, hi = 3.0e38;
      break;
    case ScalarType::Float64:
      lo = -1.0e30, hi = 1.0e30;
      break;
  }
  const bool is_signed = lo < 0;
  const bool is_float = type == ScalarType::Float32 || type == ScalarType::Float64;
  std::vector<double> v{lo, hi};
  for (std::int64_t i = 2; i < count; ++i) {
    v.push_back(static_cast<double>((i * 37) % 100) - (is_signed ? 50.0 : 0.0) +
                (is_float ? 0.25 : 0.0));
  }
  return v;
}

std::vector<float> as_floats(const std::vector<double>& v) {
  std::vector<float> f;
  for (const double x : v) f.push_back(static_cast<float>(x));
  return f;
}

Box3i whole(const glm::ivec3& dims) {
  return {glm::ivec3(0), dims};
}

TEST(RawReader, EveryTypeAndByteOrderReadsBack) {
  const TempDir dir;
  const glm::ivec3 dims(5, 4, 3);
  for (const ScalarType type : kAllTypes) {
    for (const ByteOrder order : {ByteOrder::Little, ByteOrder::Big}) {
      SCOPED_TRACE(scalar_type_name(type) + " " + byte_order_name(order));
      const auto values = sample_values(type, 60);
      const std::string path = dir.file("v.raw");
      write_file(path, encode(values, type, order));
      RawSpec spec;
      spec.dims = dims;
      spec.type = type;
      spec.byte_order = order;
      const auto source = open_raw_volume(path, spec);
      EXPECT_EQ(source->read_box(whole(dims)), as_floats(values));
      EXPECT_EQ(source->description().type, type);
      EXPECT_EQ(source->description().kind, VolumeKind::Raw);
    }
  }
}

TEST(RawReader, KnownBytesDecode) {
  const TempDir dir;
  const std::string path = dir.file("k.raw");
  // 0x0102 = 258 big-endian, 0x0201 = 513 little-endian; int16 0xfffe = -2.
  write_file(path, std::string("\x01\x02\xff\xfe", 4));
  RawSpec spec;
  spec.dims = {2, 1, 1};
  spec.type = ScalarType::UInt16;
  spec.byte_order = ByteOrder::Big;
  EXPECT_EQ(open_raw_volume(path, spec)->read_box(whole(spec.dims)),
            (std::vector<float>{258.0f, 65534.0f}));
  spec.byte_order = ByteOrder::Little;
  EXPECT_EQ(open_raw_volume(path, spec)->read_box(whole(spec.dims)),
            (std::vector<float>{513.0f, 65279.0f}));
  spec.type = ScalarType::Int16;
  spec.byte_order = ByteOrder::Big;
  EXPECT_EQ(open_raw_volume(path, spec)->read_box(whole(spec.dims)),
            (std::vector<float>{258.0f, -2.0f}));
  // float32 1.0 is 0x3f800000.
  write_file(path, std::string("\x3f\x80\x00\x00", 4));
  spec.dims = {1, 1, 1};
  spec.type = ScalarType::Float32;
  EXPECT_EQ(open_raw_volume(path, spec)->read_box(whole(spec.dims)), (std::vector<float>{1.0f}));
}

TEST(RawReader, HeaderSkipIsSkipped) {
  const TempDir dir;
  const std::string path = dir.file("h.raw");
  const std::vector<double> values = {1, 2, 3, 4, 5, 6, 7, 8};
  write_file(path, std::string(17, 'H') + encode(values, ScalarType::Int16, ByteOrder::Big));
  RawSpec spec;
  spec.dims = {2, 2, 2};
  spec.type = ScalarType::Int16;
  spec.byte_order = ByteOrder::Big;
  spec.header_skip_bytes = 17;
  EXPECT_EQ(open_raw_volume(path, spec)->read_box(whole(spec.dims)), as_floats(values));
}

TEST(RawReader, SubBoxesOfOddDimsEqualTheWholeRead) {
  const TempDir dir;
  const glm::ivec3 dims(7, 5, 3);
  std::vector<double> values;
  for (int i = 0; i < 7 * 5 * 3; ++i) values.push_back(i * 0.5 - 10.0);
  const std::string path = dir.file("odd.raw");
  write_file(path, encode(values, ScalarType::Float32, ByteOrder::Little));
  RawSpec spec;
  spec.dims = dims;
  spec.type = ScalarType::Float32;
  const auto source = open_raw_volume(path, spec);
  const auto all = source->read_box(whole(dims));
  ASSERT_EQ(all, as_floats(values));
  const auto at = [&](int x, int y, int z) {
    return all[static_cast<std::size_t>((z * dims.y + y) * dims.x + x)];
  };
  for (const glm::ivec3 counts : {glm::ivec3(2, 2, 2), glm::ivec3(3, 2, 1), glm::ivec3(7, 1, 3)}) {
    const BlockGrid blocks = make_block_grid(dims, counts);
    for (int ghost : {0, 1, 2}) {
      for (int b = 0; b < blocks.block_count(); ++b) {
        const Box3i box = blocks.stored(b, ghost);
        const auto part = source->read_box(box);
        ASSERT_EQ(static_cast<std::int64_t>(part.size()), box.count());
        std::size_t k = 0;
        for (int z = box.lo.z; z < box.hi.z; ++z)
          for (int y = box.lo.y; y < box.hi.y; ++y)
            for (int x = box.lo.x; x < box.hi.x; ++x) ASSERT_EQ(part[k++], at(x, y, z));
        const ValueRange r = value_range(part);
        EXPECT_EQ(r.min, part.front());  // values grow with the index
        EXPECT_EQ(r.max, part.back());
      }
    }
  }
}

TEST(RawReader, AnisotropicSpacingReachesTheGrid) {
  const TempDir dir;
  const std::string path = dir.file("a.raw");
  write_file(path, std::string(4 * 3 * 2, '\0'));
  RawSpec spec;
  spec.dims = {4, 3, 2};
  spec.type = ScalarType::UInt8;
  spec.spacing = parse_raw_spacing("1,1,2.5");
  const GridInfo g = open_raw_volume(path, spec)->grid();
  EXPECT_EQ(g.dims, glm::ivec3(4, 3, 2));
  EXPECT_EQ(g.spacing, glm::vec3(1.0f, 1.0f, 2.5f));
  EXPECT_EQ(g.origin, glm::vec3(0.0f));
  EXPECT_EQ(g.world_box().hi, glm::vec3(4.0f, 3.0f, 5.0f));
  EXPECT_EQ(g.voxel_centre({0, 0, 1}), glm::vec3(0.5f, 0.5f, 3.75f));
}

TEST(RawReader, ParseHelpersAcceptTheDocumentedForms) {
  EXPECT_EQ(parse_raw_dims("64,64,32"), glm::ivec3(64, 64, 32));
  EXPECT_EQ(parse_raw_dims("1,1,65536"), glm::ivec3(1, 1, 65536));
  for (const ScalarType t : kAllTypes) EXPECT_EQ(parse_raw_type(scalar_type_name(t)), t);
  EXPECT_EQ(parse_raw_endian("little"), ByteOrder::Little);
  EXPECT_EQ(parse_raw_endian("big"), ByteOrder::Big);
  EXPECT_EQ(parse_raw_spacing("1,1,2.5"), glm::vec3(1.0f, 1.0f, 2.5f));
  EXPECT_EQ(parse_raw_spacing("0.5"), glm::vec3(0.5f));
  EXPECT_EQ(parse_raw_header_skip("0"), 0);
  EXPECT_EQ(parse_raw_header_skip("4096"), 4096);
}

TEST(RawReader, ParseHelpersRefuseWithTheOptionNamed) {
  for (const char* bad : {"0,4,4", "4,4", "4,4,4,4", "a,4,4", "-1,4,4", "4,4,65537", "", "4,,4"}) {
    EXPECT_NE(user_error_of([&] { parse_raw_dims(bad); }).find("--dims"), std::string::npos) << bad;
  }
  EXPECT_EQ(parse_raw_type("UINT8"), ScalarType::UInt8);  // without regard to case
  for (const char* bad : {"float", "uint64", "int64", ""}) {
    const std::string e = user_error_of([&] { parse_raw_type(bad); });
    EXPECT_NE(e.find("--type"), std::string::npos);
    EXPECT_NE(e.find("float64"), std::string::npos);
  }
  EXPECT_NE(user_error_of([] { parse_raw_endian("middle"); }).find("little or big"),
            std::string::npos);
  for (const char* bad : {"0,1,1", "1,1", "-1", "nan", "inf,1,1", "1,1,x"}) {
    EXPECT_NE(user_error_of([&] { parse_raw_spacing(bad); }).find("--spacing"), std::string::npos)
        << bad;
  }
  for (const char* bad : {"-1", "x", "1.5", ""}) {
    EXPECT_NE(user_error_of([&] { parse_raw_header_skip(bad); }).find("--header-skip"),
              std::string::npos)
        << bad;
  }
}

TEST(RawReader, RefusesMissingFileWrongSizeAndMissingLayout) {
  const TempDir dir;
  RawSpec spec;
  spec.dims = {4, 4, 4};
  spec.type = ScalarType::UInt16;
  const std::string missing = dir.file("missing.raw");
  EXPECT_NE(user_error_of([&] { open_raw_volume(missing, spec); }).find(missing),
            std::string::npos);

  const std::string path = dir.file("s.raw");
  for (const std::size_t bytes : {std::size_t{127}, std::size_t{129}, std::size_t{0}}) {
    write_file(path, std::string(bytes, '\0'));
    const std::string e = user_error_of([&] { open_raw_volume(path, spec); });
    EXPECT_NE(e.find(path), std::string::npos);
    EXPECT_NE(e.find("exactly 128"), std::string::npos) << e;
  }
  write_file(path, std::string(128 + 10, '\0'));
  spec.header_skip_bytes = 9;
  EXPECT_NE(user_error_of([&] { open_raw_volume(path, spec); }).find("exactly 137"),
            std::string::npos);
  spec.header_skip_bytes = 10;
  EXPECT_NO_THROW(open_raw_volume(path, spec));

  RawSpec no_dims;
  no_dims.type = ScalarType::UInt8;
  EXPECT_NE(user_error_of([&] { open_raw_volume(path, no_dims); }).find("--dims"),
            std::string::npos);
  RawSpec zero_dims = spec;
  zero_dims.dims = {4, 0, 4};
  EXPECT_NE(user_error_of([&] { open_raw_volume(path, zero_dims); }).find("--dims"),
            std::string::npos);
  RawSpec no_type;
  no_type.dims = {4, 4, 4};
  EXPECT_NE(user_error_of([&] { open_raw_volume(path, no_type); }).find("--type"),
            std::string::npos);
}

TEST(RawReader, RefusesNonFiniteValuesNamingTheVoxel) {
  const TempDir dir;
  const std::string path = dir.file("nan.raw");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  RawSpec spec;
  spec.dims = {3, 2, 2};
  for (const ScalarType type : {ScalarType::Float32, ScalarType::Float64}) {
    for (const double bad : {nan, inf, -inf}) {
      std::vector<double> values(12, 1.0);
      values[3 * 2 + 2] = bad;  // voxel (2,0,1)
      write_file(path, encode(values, type, ByteOrder::Big));
      spec.type = type;
      spec.byte_order = ByteOrder::Big;
      const auto source = open_raw_volume(path, spec);
      const std::string e = user_error_of([&] { source->read_box(whole(spec.dims)); });
      EXPECT_NE(e.find(path), std::string::npos);
      EXPECT_NE(e.find("(2,0,1)"), std::string::npos) << e;
      EXPECT_NE(e.find(std::isnan(bad) ? "NaN" : "infinite"), std::string::npos) << e;
      // A box that does not reach the bad voxel reads fine.
      EXPECT_EQ(source->read_box({{0, 0, 0}, {3, 2, 1}}), std::vector<float>(6, 1.0f));
    }
  }
  // A double beyond float range has no float value.
  std::vector<double> values(12, 1.0);
  values[0] = 1e300;
  write_file(path, encode(values, ScalarType::Float64, ByteOrder::Little));
  spec.type = ScalarType::Float64;
  spec.byte_order = ByteOrder::Little;
  EXPECT_NE(user_error_of([&] {
              open_raw_volume(path, spec)->read_box(whole(spec.dims));
            }).find("beyond float range"),
            std::string::npos);
}

TEST(RawReader, LargeBoxesMergeRunsAcrossTheChunkLimit) {
  // 600 x 600 x 4 uint32 rows are 2400 bytes; whole-x boxes merge rows into 4 MiB runs, so a
  // whole read crosses several merged runs.
  const TempDir dir;
  const glm::ivec3 dims(600, 600, 4);
  std::vector<double> values(600 * 600 * 4);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<double>(i);
  const std::string path = dir.file("big.raw");
  write_file(path, encode(values, ScalarType::UInt32, ByteOrder::Little));
  RawSpec spec;
  spec.dims = dims;
  spec.type = ScalarType::UInt32;
  const auto source = open_raw_volume(path, spec);
  EXPECT_EQ(source->read_box(whole(dims)), as_floats(values));
  const auto slab = source->read_box({{0, 100, 1}, {600, 600, 3}});
  EXPECT_EQ(slab.front(), static_cast<float>((1 * 600 + 100) * 600));
  EXPECT_EQ(slab.back(), static_cast<float>((2 * 600 + 599) * 600 + 599));
}

}  // namespace
}  // namespace deltacast
