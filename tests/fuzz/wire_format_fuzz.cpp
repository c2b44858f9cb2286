// Fuzz target: the fragment decoder on arbitrary bytes. The first byte chooses the pixel format the
// receiver expects, the rest is the message. InternalError is the documented answer to a corrupt
// message. What decodes must encode back to the same bytes, in the layout it came in (dense or
// sparse), for the formats whose decoding is one-to-one (float32 and unorm8; half is not, since a
// signalling NaN comes back quiet).
#include <cstring>
#include <span>
#include <vector>

#include "deltacast/check.h"
#include "deltacast/wire_format.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace deltacast;
  if (size == 0) return 0;
  const auto format = static_cast<WirePixelFormat>(data[0] % 3);
  const std::span<const std::byte> message(reinterpret_cast<const std::byte*>(data) + 1, size - 1);
  std::vector<Fragment> fragments;
  try {
    fragments = decode_fragments(message, format);
  } catch (const InternalError&) {
    return 0;
  }
  if (format == WirePixelFormat::Half) return 0;
  std::vector<std::byte> again;
  for (const Fragment& f : fragments) {
    append_fragment(again, f.block, f.region, f.image, f.image.rect(), format, f.encoding);
  }
  DELTACAST_CHECK_EQ(again.size(), message.size());
  DELTACAST_CHECK(again.empty() || std::memcmp(again.data(), message.data(), again.size()) == 0);
  return 0;
}
