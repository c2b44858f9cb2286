#include "deltacast/wire_format.h"

#include <bit>
#include <cstring>
#include <string>

namespace deltacast {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the fragment wire format is native little-endian");
static_assert(sizeof(Rgba) == kFragmentPixelBytes, "Rgba must be four packed floats");

struct Header {
  std::uint32_t magic;
  std::int32_t block, region, x0, y0, x1, y1;
  std::uint32_t pixel_count;
};
static_assert(sizeof(Header) == kFragmentHeaderBytes);

[[noreturn]] void corrupt(std::size_t offset, const std::string& what) {
  throw InternalError("corrupt fragment message at byte " + std::to_string(offset) + ": " + what);
}

}  // namespace

std::size_t fragment_wire_bytes(const Rect& rect) {
  DELTACAST_CHECK(!rect.empty());
  return kFragmentHeaderBytes + static_cast<std::size_t>(rect.area()) * kFragmentPixelBytes;
}

void append_fragment(std::vector<std::byte>& out, int block, int region, const Image& source,
                     const Rect& rect) {
  DELTACAST_CHECK(!rect.empty());
  DELTACAST_CHECK(intersect(rect, source.rect()) == rect);
  DELTACAST_CHECK_GE(region, 0);
  DELTACAST_CHECK_LE(rect.area(), std::int64_t{UINT32_MAX});
  const Header header{kFragmentMagic, block,   region,  rect.x0,
                      rect.y0,        rect.x1, rect.y1, static_cast<std::uint32_t>(rect.area())};
  const std::size_t start = out.size();
  out.resize(start + fragment_wire_bytes(rect));
  std::byte* p = out.data() + start;
  std::memcpy(p, &header, sizeof header);
  p += sizeof header;
  const std::size_t row_bytes = static_cast<std::size_t>(rect.width()) * kFragmentPixelBytes;
  for (int y = rect.y0; y < rect.y1; ++y) {
    std::memcpy(p, &source.at(rect.x0, y), row_bytes);
    p += row_bytes;
  }
}

std::vector<Fragment> decode_fragments(std::span<const std::byte> bytes) {
  std::vector<Fragment> fragments;
  std::size_t offset = 0;
  while (offset < bytes.size()) {
    if (bytes.size() - offset < kFragmentHeaderBytes)
      corrupt(offset, "message ends inside a header");
    Header h;
    std::memcpy(&h, bytes.data() + offset, sizeof h);
    if (h.magic != kFragmentMagic) corrupt(offset, "bad magic " + std::to_string(h.magic));
    if (h.region < 0) corrupt(offset, "negative region " + std::to_string(h.region));
    // In 64 bits: a corrupt rect must not overflow Rect::width() before it is rejected.
    const std::int64_t width = std::int64_t{h.x1} - h.x0, height = std::int64_t{h.y1} - h.y0;
    if (width <= 0 || height <= 0 || width > INT32_MAX || height > INT32_MAX) {
      corrupt(offset, "empty or oversized rect");
    }
    const Rect rect{h.x0, h.y0, h.x1, h.y1};
    if (width * height != std::int64_t{h.pixel_count}) {
      corrupt(offset, "pixel count " + std::to_string(h.pixel_count) + " does not match the rect");
    }
    const std::size_t pixel_bytes = std::size_t{h.pixel_count} * kFragmentPixelBytes;
    offset += kFragmentHeaderBytes;
    if (bytes.size() - offset < pixel_bytes) corrupt(offset, "message ends inside the pixels");
    Fragment f{h.block, h.region, Image(rect)};
    std::memcpy(f.image.pixels().data(), bytes.data() + offset, pixel_bytes);
    offset += pixel_bytes;
    fragments.push_back(std::move(f));
  }
  return fragments;
}

}  // namespace deltacast
