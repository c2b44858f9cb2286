// Raw volume files: samples of one scalar type in x-fastest order, after an optional header that
// is skipped, with no compression.
//
// The layout comes from the user (--dims, --type, --endian, --spacing, --header-skip); the parse
// helpers turn those option strings into a RawSpec and throw UserError naming the option and the
// accepted form. The world origin of a raw volume is 0: its box runs from 0 to dims * spacing.
//
// read_box reads the box's x-runs with positioned reads (pread), merging runs that are adjacent in
// the file, so a rank holds only its box (and one run's bytes) in memory.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "deltacast/grid.h"
#include "deltacast/scalar_type.h"
#include "deltacast/volume_source.h"

namespace deltacast {

// dims of 0 and no type mean the user gave none: open_raw_volume refuses them with a line asking
// for --dims and --type.
struct RawSpec {
  glm::ivec3 dims{0};
  std::optional<ScalarType> type;
  ByteOrder byte_order = ByteOrder::Little;
  glm::vec3 spacing{1.0f};
  std::int64_t header_skip_bytes = 0;
};

// "--dims X,Y,Z": three integers in 1..kMaxVolumeSize.
glm::ivec3 parse_raw_dims(const std::string& text);
// "--type uint8|int8|uint16|int16|uint32|int32|float32|float64".
ScalarType parse_raw_type(const std::string& text);
// "--endian little|big".
ByteOrder parse_raw_endian(const std::string& text);
// "--spacing SX,SY,SZ" (three finite positive numbers) or "--spacing S" (the same on every axis).
glm::vec3 parse_raw_spacing(const std::string& text);
// "--header-skip BYTES": a non-negative integer.
std::int64_t parse_raw_header_skip(const std::string& text);

// Where the samples of a volume lie in a file, uncompressed.
struct RawLayout {
  std::string path;
  glm::ivec3 dims{0};
  ScalarType type = ScalarType::UInt8;
  ByteOrder byte_order = ByteOrder::Little;
  std::int64_t data_offset_bytes = 0;

  std::int64_t data_bytes() const;
};

// Values of `box` read from the file with positioned reads, x fastest. Throws UserError when the
// file cannot be read or a value is not finite.
std::vector<float> read_raw_box(const RawLayout& layout, const Box3i& box);

// Opens `path` as a raw volume. Throws UserError when the file is missing or its size is not
// header_skip_bytes + dims.x * dims.y * dims.z * size of type.
std::unique_ptr<VolumeSource> open_raw_volume(const std::string& path, const RawSpec& spec);

}  // namespace deltacast
