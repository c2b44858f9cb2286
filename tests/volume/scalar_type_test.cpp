#include "deltacast/scalar_type.h"

#include <cstddef>
#include <vector>

#include <gtest/gtest.h>

namespace deltacast {
namespace {

std::vector<float> decoded(std::vector<unsigned char> raw, ScalarType type, ByteOrder order) {
  std::vector<float> out(raw.size() / scalar_size_bytes(type));
  decode_samples(std::as_bytes(std::span(raw)), type, order, out);
  return out;
}

TEST(ScalarType, SizesAndNames) {
  EXPECT_EQ(scalar_size_bytes(ScalarType::UInt8), 1u);
  EXPECT_EQ(scalar_size_bytes(ScalarType::Int8), 1u);
  EXPECT_EQ(scalar_size_bytes(ScalarType::UInt16), 2u);
  EXPECT_EQ(scalar_size_bytes(ScalarType::Int16), 2u);
  EXPECT_EQ(scalar_size_bytes(ScalarType::UInt32), 4u);
  EXPECT_EQ(scalar_size_bytes(ScalarType::Int32), 4u);
  EXPECT_EQ(scalar_size_bytes(ScalarType::Float32), 4u);
  EXPECT_EQ(scalar_size_bytes(ScalarType::Float64), 8u);
  EXPECT_EQ(scalar_type_name(ScalarType::Int16), "int16");
  EXPECT_EQ(byte_order_name(ByteOrder::Big), "big");
}

TEST(ScalarType, DecodesKnownBytes) {
  using B = ByteOrder;
  EXPECT_EQ(decoded({0xff, 0x80}, ScalarType::UInt8, B::Big), (std::vector<float>{255, 128}));
  EXPECT_EQ(decoded({0xff, 0x80}, ScalarType::Int8, B::Little), (std::vector<float>{-1, -128}));
  EXPECT_EQ(decoded({0x12, 0x34}, ScalarType::UInt16, B::Big), (std::vector<float>{0x1234}));
  EXPECT_EQ(decoded({0x12, 0x34}, ScalarType::UInt16, B::Little), (std::vector<float>{0x3412}));
  EXPECT_EQ(decoded({0x80, 0x00}, ScalarType::Int16, B::Big), (std::vector<float>{-32768}));
  EXPECT_EQ(decoded({0x00, 0x00, 0x01, 0x00}, ScalarType::UInt32, B::Big),
            (std::vector<float>{256}));
  EXPECT_EQ(decoded({0xff, 0xff, 0xff, 0xff}, ScalarType::Int32, B::Little),
            (std::vector<float>{-1}));
  EXPECT_EQ(decoded({0xc0, 0x20, 0x00, 0x00}, ScalarType::Float32, B::Big),
            (std::vector<float>{-2.5f}));
  EXPECT_EQ(decoded({0x00, 0x00, 0x20, 0xc0}, ScalarType::Float32, B::Little),
            (std::vector<float>{-2.5f}));
  // 0.1 as a double rounds to the float 0.1f.
  EXPECT_EQ(decoded({0x3f, 0xb9, 0x99, 0x99, 0x99, 0x99, 0x99, 0x9a}, ScalarType::Float64, B::Big),
            (std::vector<float>{0.1f}));
}

}  // namespace
}  // namespace deltacast
