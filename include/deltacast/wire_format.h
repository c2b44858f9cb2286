// The bytes of a pixel fragment as they travel between ranks (redistribution and gather).
//
// A message is zero or more fragments back to back. One fragment is a 32-byte header followed by
// its pixels; all fields are native little-endian (the build refuses big-endian targets):
//
//   offset  size  field
//        0     4  magic, uint32 0x52464344 (the bytes "DCFR")
//        4     4  block number, int32 (kCompositedBlock for a composited region in gather)
//        8     4  region number, int32, >= 0
//       12    16  rect x0, y0, x1, y1, int32 each: global screen pixels, half-open, non-empty
//       28     4  pixel count, uint32, == (x1 - x0) * (y1 - y0)
//       32  16*n  pixels, row-major over the rect, each premultiplied r, g, b, a as IEEE float32
//
// The header is 16-byte aligned in size so the pixels of a fragment starting at an aligned offset
// are aligned too (decoding copies anyway and does not rely on it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "deltacast/image.h"

namespace deltacast {

// Pixels of one block's local image that fall into one screen region. image.rect() is the
// intersection of the sender's rect with the region's rect.
struct Fragment {
  int block = 0;
  int region = 0;
  Image image;
};

inline constexpr std::uint32_t kFragmentMagic = 0x52464344u;
inline constexpr std::size_t kFragmentHeaderBytes = 32;
inline constexpr std::size_t kFragmentPixelBytes = 16;
inline constexpr int kCompositedBlock = -1;

// Encoded size of a fragment covering `rect` (non-empty).
std::size_t fragment_wire_bytes(const Rect& rect);

// Appends the fragment made of source's pixels inside `rect` (non-empty, inside source.rect()).
void append_fragment(std::vector<std::byte>& out, int block, int region, const Image& source,
                     const Rect& rect);

// Decodes every fragment of a message. Throws InternalError (and never reads past the end) on a
// wrong magic, an empty rect, a pixel count that does not match the rect, a negative region, or a
// buffer that ends inside a header or inside the pixels.
std::vector<Fragment> decode_fragments(std::span<const std::byte> bytes);

}  // namespace deltacast
