// NRRD volume files (http://teem.sourceforge.net/nrrd/format.html), the subset a scalar volume
// needs:
//   magic      NRRD0001 .. NRRD0005
//   dimension  3, or 4 with a first axis of size 1
//   type       signed char, int8, int8_t, uchar, unsigned char, uint8, uint8_t, short, short int,
//              signed short, signed short int, int16, int16_t, ushort, unsigned short,
//              unsigned short int, uint16, uint16_t, int, signed int, int32, int32_t, uint,
//              unsigned int, uint32, uint32_t, float, double
//   encoding   raw, gzip (gz)
//   endian     little, big (required for types wider than a byte)
//   sizes, spacings, space directions (axis-aligned: diagonal with positive entries; they take
//   precedence over spacings), space origin, min, max, byte skip (-1 for raw: data at the end of
//   the file; for gzip it counts decompressed bytes), line skip, data file (detached data,
//   relative to the header's directory; "LIST" and numbered file lists are not read).
// Descriptive fields (content, kinds, centers, labels, units, space, thicknesses, axis mins/maxs,
// measurement frame, ...) and key:=value pairs are accepted and ignored; any other field or value
// is refused with one line naming the file, the field, the value and what is accepted.
//
// World space: NRRD's space origin is the centre of the first sample, so GridInfo::origin is
// space origin - spacing / 2 (without a space origin, GridInfo::origin is 0).
//
// Reading: a raw-encoded NRRD is read per box with positioned reads, like a raw file. A gzip NRRD
// cannot be entered in the middle: every read_box decompresses the stream from its start up to
// the end of its box, keeping only the bytes of the box (memory grows with the box and a fixed
// buffer, not the volume; time grows with the box's position in the file).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "deltacast/grid.h"
#include "deltacast/scalar_type.h"
#include "deltacast/volume_source.h"

namespace deltacast {

enum class NrrdEncoding { Raw, Gzip };

struct NrrdHeader {
  glm::ivec3 dims{0};
  ScalarType type = ScalarType::UInt8;
  std::optional<ByteOrder> byte_order;  // absent only for single-byte types
  NrrdEncoding encoding = NrrdEncoding::Raw;
  glm::vec3 spacing{1.0f};
  std::optional<glm::vec3> space_origin;  // centre of the first sample
  std::optional<ValueRange> value_range;  // from "min:" and "max:"
  std::string data_file;                  // empty: data follow the header in the same file
  std::int64_t line_skip = 0;
  std::int64_t byte_skip = 0;  // -1: the data are the last bytes of the file (raw only)

  GridInfo grid() const;
};

// Parses the header text (from the magic line up to, not including, the blank line that ends it).
// `source_name` names the file in error messages. Throws UserError.
NrrdHeader parse_nrrd_header(const std::string& text, const std::string& source_name);

// Opens a .nrrd or .nhdr file: parses its header, finds the data and checks that the file holds
// as many bytes as the header claims (for gzip: that the compressed data are not empty; truncation
// shows when read_box reaches it). Throws UserError.
std::unique_ptr<VolumeSource> open_nrrd_volume(const std::string& path);

}  // namespace deltacast
