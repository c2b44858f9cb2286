#include "deltacast/wire_format.h"

#include <Imath/half.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <string>

namespace deltacast {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the fragment wire format is native little-endian");
static_assert(sizeof(Rgba) == kFragmentPixelBytes, "Rgba must be four packed floats");

struct Header {
  std::uint16_t magic;
  std::uint8_t version, format;
  std::int32_t block, region, x0, y0, x1, y1;
  std::uint32_t pixel_count;
};
static_assert(sizeof(Header) == kFragmentHeaderBytes);

[[noreturn]] void corrupt(std::size_t offset, const std::string& what) {
  throw InternalError("corrupt fragment message at byte " + std::to_string(offset) + ": " + what);
}

void encode_row(std::byte* out, const Rgba* pixels, std::size_t count, WirePixelFormat format) {
  switch (format) {
    case WirePixelFormat::Float32:
      std::memcpy(out, pixels, count * sizeof(Rgba));
      return;
    case WirePixelFormat::Half:
      for (std::size_t i = 0; i < count; ++i) {
        const Rgba& p = pixels[i];
        const std::uint16_t h[4] = {half_from_float(p.r), half_from_float(p.g),
                                    half_from_float(p.b), half_from_float(p.a)};
        std::memcpy(out + i * sizeof h, h, sizeof h);
      }
      return;
    case WirePixelFormat::Unorm8:
      for (std::size_t i = 0; i < count; ++i) {
        const Rgba& p = pixels[i];
        const std::uint8_t q[4] = {unorm8_from_float(p.r), unorm8_from_float(p.g),
                                   unorm8_from_float(p.b), unorm8_from_float(p.a)};
        std::memcpy(out + i * sizeof q, q, sizeof q);
      }
      return;
  }
  DELTACAST_CHECK(false);
}

void decode_pixels(Rgba* pixels, const std::byte* in, std::size_t count, WirePixelFormat format) {
  switch (format) {
    case WirePixelFormat::Float32:
      std::memcpy(pixels, in, count * sizeof(Rgba));
      return;
    case WirePixelFormat::Half:
      for (std::size_t i = 0; i < count; ++i) {
        std::uint16_t h[4];
        std::memcpy(h, in + i * sizeof h, sizeof h);
        pixels[i] = {float_from_half(h[0]), float_from_half(h[1]), float_from_half(h[2]),
                     float_from_half(h[3])};
      }
      return;
    case WirePixelFormat::Unorm8:
      for (std::size_t i = 0; i < count; ++i) {
        std::uint8_t q[4];
        std::memcpy(q, in + i * sizeof q, sizeof q);
        pixels[i] = {float_from_unorm8(q[0]), float_from_unorm8(q[1]), float_from_unorm8(q[2]),
                     float_from_unorm8(q[3])};
      }
      return;
  }
  DELTACAST_CHECK(false);
}

bool known_format(std::uint8_t code) {
  return code <= static_cast<std::uint8_t>(WirePixelFormat::Unorm8);
}

}  // namespace

WirePixelFormat parse_wire_pixel_format(std::string_view text) {
  return parse_enum(kWirePixelFormats, text);
}

std::string_view to_string(WirePixelFormat format) {
  return name_of(kWirePixelFormats, format);
}

std::size_t wire_pixel_bytes(WirePixelFormat format) {
  switch (format) {
    case WirePixelFormat::Float32:
      return 16;
    case WirePixelFormat::Half:
      return 8;
    case WirePixelFormat::Unorm8:
      return 4;
  }
  DELTACAST_CHECK(false);
  return 0;
}

// Imath's half (OpenEXR's) rounds to nearest, ties to even, and keeps NaN a NaN: what the wire
// format specifies (tests/composite/wire_pixel_format_test.cpp checks every float against a search
// of the halves).
std::uint16_t half_from_float(float x) {
  return Imath::half(x).bits();
}

float float_from_half(std::uint16_t h) {
  Imath::half v;
  v.setBits(h);
  return static_cast<float>(v);
}

std::uint8_t unorm8_from_float(float x) {
  if (!(x > 0.0f)) return 0;  // also NaN
  if (x >= 1.0f) return 255;
  // In double, 255 * x is exact, so the rounding below is the only one.
  return static_cast<std::uint8_t>(std::floor(double{x} * 255.0 + 0.5));
}

float float_from_unorm8(std::uint8_t q) {
  return static_cast<float>(q) / 255.0f;
}

Rgba wire_rounded(const Rgba& p, WirePixelFormat format) {
  if (format == WirePixelFormat::Float32) return p;
  Rgba out;
  std::byte bytes[sizeof(Rgba)];
  encode_row(bytes, &p, 1, format);
  decode_pixels(&out, bytes, 1, format);
  return out;
}

void copy_wire_rounded(const Image& source, const Rect& rect, WirePixelFormat format, Image& dest) {
  if (rect.empty()) return;
  DELTACAST_CHECK(intersect(rect, source.rect()) == rect);
  DELTACAST_CHECK(intersect(rect, dest.rect()) == rect);
  const auto width = static_cast<std::size_t>(rect.width());
  for (int y = rect.y0; y < rect.y1; ++y) {
    const Rgba* in = &source.at(rect.x0, y);
    Rgba* out = &dest.at(rect.x0, y);
    if (format == WirePixelFormat::Float32) {
      std::copy(in, in + width, out);
    } else {
      for (std::size_t i = 0; i < width; ++i) out[i] = wire_rounded(in[i], format);
    }
  }
}

std::size_t fragment_wire_bytes(const Rect& rect, WirePixelFormat format) {
  DELTACAST_CHECK(!rect.empty());
  return kFragmentHeaderBytes + static_cast<std::size_t>(rect.area()) * wire_pixel_bytes(format);
}

std::size_t fragment_max_bytes(const Rect& rect, WirePixelFormat format,
                               FragmentEncoding encoding) {
  if (encoding == FragmentEncoding::Dense) return fragment_wire_bytes(rect, format);
  const auto area = static_cast<std::size_t>(rect.area());
  return fragment_wire_bytes(rect, format) + sizeof(std::uint32_t) +
         (area / 2 + 1) * 2 * sizeof(std::uint32_t);
}

std::size_t append_fragment(std::vector<std::byte>& out, int block, int region, const Image& source,
                            const Rect& rect, WirePixelFormat format, FragmentEncoding encoding,
                            std::uint64_t* active_px) {
  DELTACAST_CHECK(!rect.empty());
  DELTACAST_CHECK(intersect(rect, source.rect()) == rect);
  DELTACAST_CHECK_GE(region, 0);
  DELTACAST_CHECK_LE(rect.area(), std::int64_t{UINT32_MAX});
  const bool sparse = encoding == FragmentEncoding::Sparse;
  const auto code = static_cast<std::uint8_t>(static_cast<std::uint8_t>(format) |
                                              (sparse ? kSparseFormatBit : 0u));
  const Header header{
      kFragmentMagic, kFragmentVersion, code,    block,   region,
      rect.x0,        rect.y0,          rect.x1, rect.y1, static_cast<std::uint32_t>(rect.area())};
  const std::size_t start = out.size();
  const auto width = static_cast<std::size_t>(rect.width());
  const std::size_t pixel_bytes = wire_pixel_bytes(format);
  const std::size_t row_bytes = width * pixel_bytes;
  if (!sparse) {
    if (active_px != nullptr) *active_px += static_cast<std::uint64_t>(rect.area());
    out.resize(start + fragment_wire_bytes(rect, format));
    std::byte* p = out.data() + start;
    std::memcpy(p, &header, sizeof header);
    p += sizeof header;
    for (int y = rect.y0; y < rect.y1; ++y) {
      encode_row(p, &source.at(rect.x0, y), width, format);
      p += row_bytes;
    }
    return out.size() - start;
  }
  // Runs alternate empty, active, ... starting with a (possibly empty) empty run.
  std::vector<std::uint32_t> runs;
  std::vector<std::byte> active;
  std::vector<std::byte> row(row_bytes);
  std::uint32_t run = 0;
  bool in_active = false;
  for (int y = rect.y0; y < rect.y1; ++y) {
    encode_row(row.data(), &source.at(rect.x0, y), width, format);
    for (std::size_t i = 0; i < width; ++i) {
      const std::byte* px = row.data() + i * pixel_bytes;
      const bool empty =
          std::all_of(px, px + pixel_bytes, [](std::byte b) { return b == std::byte{0}; });
      if (empty == in_active) {
        runs.push_back(run);
        run = 0;
        in_active = !in_active;
      }
      ++run;
      if (!empty) active.insert(active.end(), px, px + pixel_bytes);
    }
  }
  runs.push_back(run);
  if (runs.size() % 2 == 1) runs.push_back(0);
  const auto pairs = static_cast<std::uint32_t>(runs.size() / 2);
  out.resize(start + sizeof header + sizeof pairs + runs.size() * sizeof(std::uint32_t) +
             active.size());
  std::byte* p = out.data() + start;
  std::memcpy(p, &header, sizeof header);
  p += sizeof header;
  std::memcpy(p, &pairs, sizeof pairs);
  p += sizeof pairs;
  std::memcpy(p, runs.data(), runs.size() * sizeof(std::uint32_t));
  p += runs.size() * sizeof(std::uint32_t);
  if (!active.empty()) std::memcpy(p, active.data(), active.size());
  if (active_px != nullptr) *active_px += active.size() / pixel_bytes;
  DELTACAST_CHECK_LE(out.size() - start, fragment_max_bytes(rect, format, encoding));
  return out.size() - start;
}

namespace {

// A fragment's header, checked, and what it says.
struct FragmentHead {
  Header h;
  Rect rect;
  WirePixelFormat format;
  bool sparse;
};

FragmentHead read_head(std::span<const std::byte> bytes, std::size_t offset,
                       WirePixelFormat expected) {
  if (bytes.size() - offset < kFragmentHeaderBytes) corrupt(offset, "message ends inside a header");
  Header h;
  std::memcpy(&h, bytes.data() + offset, sizeof h);
  if (h.magic != kFragmentMagic) corrupt(offset, "bad magic " + std::to_string(h.magic));
  if (h.version != kFragmentVersion) {
    corrupt(offset, "version " + std::to_string(h.version) + ", expected " +
                        std::to_string(kFragmentVersion));
  }
  const bool sparse = (h.format & kSparseFormatBit) != 0;
  const auto code = static_cast<std::uint8_t>(h.format & ~kSparseFormatBit);
  if (!known_format(code)) corrupt(offset, "unknown pixel format " + std::to_string(h.format));
  const auto format = static_cast<WirePixelFormat>(code);
  if (format != expected) {
    corrupt(offset, "pixel format " + std::string(to_string(format)) + ", expected " +
                        std::string(to_string(expected)));
  }
  if (h.region < 0) corrupt(offset, "negative region " + std::to_string(h.region));
  // In 64 bits: a corrupt rect must not overflow Rect::width() before it is rejected.
  const std::int64_t width = std::int64_t{h.x1} - h.x0, height = std::int64_t{h.y1} - h.y0;
  if (width <= 0 || height <= 0 || width > INT32_MAX || height > INT32_MAX) {
    corrupt(offset, "empty or oversized rect");
  }
  if (width * height != std::int64_t{h.pixel_count}) {
    corrupt(offset, "pixel count " + std::to_string(h.pixel_count) + " does not match the rect");
  }
  return {h, Rect{h.x0, h.y0, h.x1, h.y1}, format, sparse};
}

// The runs of a sparse fragment, checked against its pixel count; *offset moves past them.
std::vector<std::uint32_t> read_runs(std::span<const std::byte> bytes, std::size_t* offset,
                                     std::uint32_t pixel_count, std::uint64_t* active) {
  std::uint32_t pairs = 0;
  if (bytes.size() - *offset < sizeof pairs) corrupt(*offset, "message ends inside the runs");
  std::memcpy(&pairs, bytes.data() + *offset, sizeof pairs);
  *offset += sizeof pairs;
  if (pairs == 0 || std::uint64_t{pairs} > std::uint64_t{pixel_count} / 2 + 1) {
    corrupt(*offset,
            std::to_string(pairs) + " run pairs for " + std::to_string(pixel_count) + " pixels");
  }
  if ((bytes.size() - *offset) / (2 * sizeof(std::uint32_t)) < pairs) {
    corrupt(*offset, "message ends inside the runs");
  }
  std::vector<std::uint32_t> runs(2 * std::size_t{pairs});
  std::memcpy(runs.data(), bytes.data() + *offset, runs.size() * sizeof(std::uint32_t));
  *offset += runs.size() * sizeof(std::uint32_t);
  std::uint64_t total = 0;
  *active = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const bool first = i == 0, last = i + 1 == runs.size();
    if (runs[i] == 0 && !first && !last) corrupt(*offset, "an inner run of length 0");
    total += runs[i];
    if (i % 2 == 1) *active += runs[i];
  }
  if (total != pixel_count) {
    corrupt(*offset,
            "runs of " + std::to_string(total) + " pixels for " + std::to_string(pixel_count));
  }
  return runs;
}

// A sparse fragment's active pixels, placed by its runs; *offset moves past them.
void decode_sparse(std::span<const std::byte> bytes, std::size_t* offset,
                   const std::vector<std::uint32_t>& runs, WirePixelFormat format, Rgba* pixels) {
  const std::size_t bpp = wire_pixel_bytes(format);
  std::size_t at = 0;
  for (std::size_t i = 0; i < runs.size(); i += 2) {
    at += runs[i];
    const std::size_t count = runs[i + 1];
    const std::byte* in = bytes.data() + *offset;
    for (std::size_t k = 0; k < count * bpp; k += bpp) {
      if (std::all_of(in + k, in + k + bpp, [](std::byte b) { return b == std::byte{0}; })) {
        corrupt(*offset + k, "an active pixel of zero bytes");
      }
    }
    decode_pixels(pixels + at, in, count, format);
    at += count;
    *offset += count * bpp;
  }
}

}  // namespace

std::vector<Fragment> decode_fragments(std::span<const std::byte> bytes, WirePixelFormat expected) {
  std::vector<Fragment> fragments;
  std::size_t offset = 0;
  while (offset < bytes.size()) {
    const FragmentHead head = read_head(bytes, offset, expected);
    const Header& h = head.h;
    const std::size_t bpp = wire_pixel_bytes(head.format);
    offset += kFragmentHeaderBytes;
    if (!head.sparse) {
      const std::size_t pixel_bytes = std::size_t{h.pixel_count} * bpp;
      if (bytes.size() - offset < pixel_bytes) corrupt(offset, "message ends inside the pixels");
      Fragment f{h.block, h.region, Image(head.rect), FragmentEncoding::Dense};
      decode_pixels(f.image.pixels().data(), bytes.data() + offset, h.pixel_count, head.format);
      offset += pixel_bytes;
      fragments.push_back(std::move(f));
      continue;
    }
    std::uint64_t active = 0;
    const std::vector<std::uint32_t> runs = read_runs(bytes, &offset, h.pixel_count, &active);
    if ((bytes.size() - offset) / bpp < active) corrupt(offset, "message ends inside the pixels");
    Fragment f{h.block, h.region, Image(head.rect), FragmentEncoding::Sparse};
    decode_sparse(bytes, &offset, runs, head.format, f.image.pixels().data());
    fragments.push_back(std::move(f));
  }
  return fragments;
}

}  // namespace deltacast
