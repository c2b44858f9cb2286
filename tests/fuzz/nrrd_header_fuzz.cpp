// Fuzz target: the NRRD header parser on arbitrary header text. UserError is the documented answer
// to a bad header; a parsed header must describe a grid that the readers can trust.
#include <string>

#include "deltacast/check.h"
#include "deltacast/nrrd.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const deltacast::NrrdHeader header = deltacast::parse_nrrd_header(text, "fuzz.nhdr");
    DELTACAST_CHECK(header.dims.x >= 1 && header.dims.y >= 1 && header.dims.z >= 1);
    DELTACAST_CHECK(header.line_skip >= 0 && header.byte_skip >= -1);
    (void)header.grid();
  } catch (const deltacast::UserError&) {
  }
  return 0;
}
