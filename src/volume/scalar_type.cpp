#include "deltacast/scalar_type.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "deltacast/check.h"

namespace deltacast {

namespace {

template <class U>
U byte_swapped(U u) {
  if constexpr (sizeof(U) == 2) {
    return __builtin_bswap16(u);
  } else if constexpr (sizeof(U) == 4) {
    return __builtin_bswap32(u);
  } else {
    static_assert(sizeof(U) == 8);
    return __builtin_bswap64(u);
  }
}

template <std::size_t kBytes>
struct UnsignedOfSize;
template <>
struct UnsignedOfSize<1> {
  using Type = std::uint8_t;
};
template <>
struct UnsignedOfSize<2> {
  using Type = std::uint16_t;
};
template <>
struct UnsignedOfSize<4> {
  using Type = std::uint32_t;
};
template <>
struct UnsignedOfSize<8> {
  using Type = std::uint64_t;
};

template <class T>
float to_float(T v) {
  if constexpr (std::is_same_v<T, double>) {
    // A finite double beyond float range has no float; converting it would be undefined.
    constexpr double kMax = std::numeric_limits<float>::max();
    if (std::isfinite(v) && std::fabs(v) > kMax) {
      return v > 0 ? std::numeric_limits<float>::infinity()
                   : -std::numeric_limits<float>::infinity();
    }
  }
  return static_cast<float>(v);
}

template <class T>
void decode(std::span<const std::byte> bytes, bool swap, std::span<float> out) {
  using U = typename UnsignedOfSize<sizeof(T)>::Type;
  const std::byte* p = bytes.data();
  for (float& o : out) {
    U u;
    std::memcpy(&u, p, sizeof(U));
    if constexpr (sizeof(U) > 1) {
      if (swap) u = byte_swapped(u);
    }
    o = to_float(std::bit_cast<T>(u));
    p += sizeof(U);
  }
}

}  // namespace

std::size_t scalar_size_bytes(ScalarType type) {
  switch (type) {
    case ScalarType::UInt8:
    case ScalarType::Int8:
      return 1;
    case ScalarType::UInt16:
    case ScalarType::Int16:
      return 2;
    case ScalarType::UInt32:
    case ScalarType::Int32:
    case ScalarType::Float32:
      return 4;
    case ScalarType::Float64:
      return 8;
  }
  DELTACAST_CHECK(false);
}

std::string scalar_type_name(ScalarType type) {
  return std::string(name_of(kScalarTypes, type));
}

std::string byte_order_name(ByteOrder order) {
  return std::string(name_of(kByteOrders, order));
}

ByteOrder native_byte_order() {
  static_assert(std::endian::native == std::endian::little ||
                std::endian::native == std::endian::big);
  return std::endian::native == std::endian::little ? ByteOrder::Little : ByteOrder::Big;
}

void decode_samples(std::span<const std::byte> bytes, ScalarType type, ByteOrder order,
                    std::span<float> out) {
  DELTACAST_CHECK_EQ(bytes.size(), out.size() * scalar_size_bytes(type));
  const bool swap = order != native_byte_order();
  switch (type) {
    case ScalarType::UInt8:
      return decode<std::uint8_t>(bytes, swap, out);
    case ScalarType::Int8:
      return decode<std::int8_t>(bytes, swap, out);
    case ScalarType::UInt16:
      return decode<std::uint16_t>(bytes, swap, out);
    case ScalarType::Int16:
      return decode<std::int16_t>(bytes, swap, out);
    case ScalarType::UInt32:
      return decode<std::uint32_t>(bytes, swap, out);
    case ScalarType::Int32:
      return decode<std::int32_t>(bytes, swap, out);
    case ScalarType::Float32:
      return decode<float>(bytes, swap, out);
    case ScalarType::Float64:
      return decode<double>(bytes, swap, out);
  }
}

}  // namespace deltacast
