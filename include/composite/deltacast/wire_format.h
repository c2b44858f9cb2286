// The bytes of a pixel fragment as they travel between ranks (redistribution and gather).
//
// A message is zero or more fragments back to back. One fragment is a 32-byte header followed by
// its pixels; all fields are native little-endian (the build refuses big-endian targets):
//
//   offset  size  field
//        0     2  magic, uint16 0x4344 (the bytes "DC")
//        2     1  version, uint8 kFragmentVersion (2)
//        3     1  pixel format, uint8: 0 float32, 1 half, 2 unorm8 (WirePixelFormat), plus
//                 kSparseFormatBit (0x80) for the sparse layout below
//        4     4  block number, int32 (kCompositedBlock for a composited region in gather)
//        8     4  region number, int32, >= 0
//       12    16  rect x0, y0, x1, y1, int32 each: global screen pixels, half-open, non-empty
//       28     4  pixel count, uint32, == (x1 - x0) * (y1 - y0)
//       32   b*n  pixels, row-major over the rect, each premultiplied r, g, b, a in the format:
//                 float32: 4 IEEE binary32 (b = 16)
//                 half:    4 IEEE binary16, rounded to nearest, ties to even (b = 8)
//                 unorm8:  4 uint8, round(255 * clamp(channel, 0, 1)), half away from zero (b = 4)
//
// The sparse layout (--sparse on; IceT's active-pixel encoding) carries only the active pixels: a
// pixel is empty when its b bytes in the format are all zero (alpha and colour 0 after the wire's
// rounding), active otherwise. The same header (pixel count still the rect's area), then:
//
//       32     4  run pair count P, uint32, >= 1
//       36   8*P  P pairs of uint32 (empty run, active run) over the rect's pixels, row-major:
//                 the runs alternate, so every empty run but the first and every active run but
//                 the last is >= 1, and the runs add up to the pixel count
//   36+8*P  b*A   the A active pixels (the active runs' sum), in order, in the format
//
// So an all-empty fragment is 44 bytes (one pair: area, 0), an all-active one 44 + b * area, and a
// decoded sparse fragment is bit for bit the dense one (an empty pixel decodes to +0 in every
// format). Decoding accepts only this canonical form (no zero-length inner run, no active pixel of
// zero bytes), so encoding what was decoded gives back the same bytes.
//
// Version 1 was the 4-byte magic "DCFR" with float32 pixels only; its first bytes read as magic
// "DC" and version 'F' (70), so an old message is rejected, not misread.
//
// The header is a multiple of 16 bytes so the pixels of a fragment that starts at an aligned offset
// are aligned for every format (decoding copies anyway and does not rely on it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "deltacast/enum_names.h"
#include "deltacast/image.h"

namespace deltacast {

// How pixels are encoded on the wire. Float32 is lossless; Half keeps 11 significant bits
// (relative error <= 2^-11, absolute <= 2^-12 for channels in [0, 1]); Unorm8 keeps 8 bits over
// [0, 1] (absolute error <= 1/510, plus half an ulp of the decoded float, for channels in [0, 1]).
// The Touchstone Delta renderer of the paper sent far fewer than 16 bytes per pixel, which is why
// the smaller formats exist: the traffic model prices the bytes of the chosen format.
enum class WirePixelFormat : std::uint8_t { Float32 = 0, Half = 1, Unorm8 = 2 };
inline constexpr EnumTable<WirePixelFormat, 3> kWirePixelFormats{
    "wire pixel format",
    {{{WirePixelFormat::Float32, "float32"},
      {WirePixelFormat::Half, "half"},
      {WirePixelFormat::Unorm8, "unorm8"}}}};

// "float32" | "half" | "unorm8"; anything else throws UserError naming the value.
WirePixelFormat parse_wire_pixel_format(std::string_view text);
std::string_view to_string(WirePixelFormat format);
// 16, 8 or 4.
std::size_t wire_pixel_bytes(WirePixelFormat format);

// IEEE binary16 <-> binary32. half_from_float rounds to nearest, ties to even, produces
// subnormals, overflows to infinity (|x| >= 65520) and keeps NaN a (quiet) NaN with its sign.
// float_from_half is exact.
std::uint16_t half_from_float(float x);
float float_from_half(std::uint16_t h);
// 8-bit unsigned normalized: x clamped to [0, 1] (NaN -> 0), times 255, rounded to nearest with
// ties away from zero (0.5 -> 128). float_from_unorm8(q) = q / 255, correctly rounded.
std::uint8_t unorm8_from_float(float x);
float float_from_unorm8(std::uint8_t q);

// What a pixel becomes after encoding and decoding in `format` (the identity for Float32).
Rgba wire_rounded(const Rgba& p, WirePixelFormat format);

// Writes source's pixels inside `rect` to the same pixels of `dest`, each wire_rounded (for
// Float32 a copy of rows): a fragment a rank keeps for itself, without encoding it. `rect` must lie
// inside both images.
void copy_wire_rounded(const Image& source, const Rect& rect, WirePixelFormat format, Image& dest);

// The layout of a fragment's pixels: all of them, or only the active ones with their runs.
enum class FragmentEncoding : std::uint8_t { Dense, Sparse };

// Pixels of one block's local image that fall into one screen region. image.rect() is the
// intersection of the sender's rect with the region's rect.
struct Fragment {
  int block = 0;
  int region = 0;
  Image image;
  FragmentEncoding encoding = FragmentEncoding::Dense;  // how it travelled (decode_fragments)
};

inline constexpr std::uint16_t kFragmentMagic = 0x4344u;
inline constexpr std::uint8_t kFragmentVersion = 2;
inline constexpr std::size_t kFragmentHeaderBytes = 32;
// Bytes per pixel of the Float32 format (wire_pixel_bytes(WirePixelFormat::Float32)).
inline constexpr std::size_t kFragmentPixelBytes = 16;
inline constexpr int kCompositedBlock = -1;
inline constexpr std::uint8_t kSparseFormatBit = 0x80;

// Encoded size of a fragment covering `rect` (non-empty) in `format`.
std::size_t fragment_wire_bytes(const Rect& rect, WirePixelFormat format);

// The most bytes a fragment covering `rect` (non-empty) can take: fragment_wire_bytes() for the
// dense layout; for the sparse one the header, area / 2 + 1 run pairs and every pixel (the size a
// receiver posts for a sparse message, whose exact size it cannot know in advance).
std::size_t fragment_max_bytes(const Rect& rect, WirePixelFormat format, FragmentEncoding encoding);

// Appends the fragment made of source's pixels inside `rect` (non-empty, inside source.rect()),
// converted to `format`, in the layout `encoding`; returns the bytes appended. `active_px`, when
// given, has the fragment's active pixels (those not all zero bytes on the wire) added to it; the
// dense layout does not look, so it adds the rect's area.
std::size_t append_fragment(std::vector<std::byte>& out, int block, int region, const Image& source,
                            const Rect& rect, WirePixelFormat format,
                            FragmentEncoding encoding = FragmentEncoding::Dense,
                            std::uint64_t* active_px = nullptr);

// Decodes every fragment of a message (either layout) back to float32 pixels. The receiver always
// knows the format it expects, so a fragment in any other format is an error. Throws InternalError
// (and never reads past the end) on a wrong magic or version, an unknown or unexpected pixel
// format, an empty rect, a pixel count that does not match the rect, a negative region, sparse
// runs that are not canonical or do not add up to the pixel count, an active pixel of zero bytes,
// or a buffer that ends inside a header, the runs or the pixels.
std::vector<Fragment> decode_fragments(std::span<const std::byte> bytes, WirePixelFormat expected);

}  // namespace deltacast
