// Helpers for tests that write their own small volume files into a fresh temporary directory.
#pragma once

#include <unistd.h>
#include <zlib.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deltacast/check.h"
#include "deltacast/scalar_type.h"

namespace deltacast::testing {

// A directory removed with everything in it when the test ends.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("deltacast_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

// `values` stored as `type` in `order` (each value must be representable in type).
inline std::string encode(const std::vector<double>& values, ScalarType type, ByteOrder order) {
  std::string bytes;
  const std::size_t n = scalar_size_bytes(type);
  for (const double v : values) {
    unsigned char b[8] = {};
    switch (type) {
      case ScalarType::UInt8: {
        const auto x = static_cast<std::uint8_t>(v);
        std::memcpy(b, &x, n);
        break;
      }
      case ScalarType::Int8: {
        const auto x = static_cast<std::int8_t>(v);
        std::memcpy(b, &x, n);
        break;
      }
      case ScalarType::UInt16: {
        const auto x = static_cast<std::uint16_t>(v);
        std::memcpy(b, &x, n);
        break;
      }
      case ScalarType::Int16: {
        const auto x = static_cast<std::int16_t>(v);
        std::memcpy(b, &x, n);
        break;
      }
      case ScalarType::UInt32: {
        const auto x = static_cast<std::uint32_t>(v);
        std::memcpy(b, &x, n);
        break;
      }
      case ScalarType::Int32: {
        const auto x = static_cast<std::int32_t>(v);
        std::memcpy(b, &x, n);
        break;
      }
      case ScalarType::Float32: {
        const auto x = static_cast<float>(v);
        std::memcpy(b, &x, n);
        break;
      }
      case ScalarType::Float64:
        std::memcpy(b, &v, n);
        break;
    }
    const bool native_little = std::endian::native == std::endian::little;
    if ((order == ByteOrder::Little) != native_little) {
      for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    }
    bytes.append(reinterpret_cast<const char*>(b), n);
  }
  return bytes;
}

// A gzip member holding `bytes`.
inline std::string gzip(const std::string& bytes) {
  z_stream z{};
  DELTACAST_CHECK_EQ(deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::string out(deflateBound(&z, static_cast<uLong>(bytes.size())) + 64, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  z.avail_in = static_cast<uInt>(bytes.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  DELTACAST_CHECK_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

// What a call throws as UserError; fails the test when it throws nothing. The message must be
// one line.
template <class F>
std::string user_error_of(F&& f) {
  try {
    f();
  } catch (const UserError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what;
  }
  ADD_FAILURE() << "expected a UserError";
  return {};
}

inline const std::vector<ScalarType> kAllTypes = {
    ScalarType::UInt8,  ScalarType::Int8,  ScalarType::UInt16,  ScalarType::Int16,
    ScalarType::UInt32, ScalarType::Int32, ScalarType::Float32, ScalarType::Float64};

}  // namespace deltacast::testing
