// The sample types a volume file can hold, their byte order, and decoding them to float.
//
// Pure functions, no I/O. Decoding maps each stored sample to the nearest float (integers of more
// than 24 bits and doubles round; a double beyond float range becomes infinite, which the readers
// refuse like any other non-finite value).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "deltacast/enum_names.h"

namespace deltacast {

enum class ScalarType { UInt8, Int8, UInt16, Int16, UInt32, Int32, Float32, Float64 };

enum class ByteOrder { Little, Big };

// The raw options' spellings (--type, --endian).
inline constexpr EnumTable<ScalarType, 8> kScalarTypes{"sample type",
                                                       {{{ScalarType::UInt8, "uint8"},
                                                         {ScalarType::Int8, "int8"},
                                                         {ScalarType::UInt16, "uint16"},
                                                         {ScalarType::Int16, "int16"},
                                                         {ScalarType::UInt32, "uint32"},
                                                         {ScalarType::Int32, "int32"},
                                                         {ScalarType::Float32, "float32"},
                                                         {ScalarType::Float64, "float64"}}}};
inline constexpr EnumTable<ByteOrder, 2> kByteOrders{
    "byte order", {{{ByteOrder::Little, "little"}, {ByteOrder::Big, "big"}}}};

std::size_t scalar_size_bytes(ScalarType type);

// The raw-option spelling: "uint8", "int8", "uint16", "int16", "uint32", "int32", "float32",
// "float64".
std::string scalar_type_name(ScalarType type);

// "little" or "big".
std::string byte_order_name(ByteOrder order);

ByteOrder native_byte_order();

// Decodes out.size() samples from `bytes` (which holds exactly out.size() * scalar_size_bytes(type)
// bytes, stored in `order`) into `out`.
void decode_samples(std::span<const std::byte> bytes, ScalarType type, ByteOrder order,
                    std::span<float> out);

}  // namespace deltacast
