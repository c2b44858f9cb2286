// Fuzz target: the Gaussian sources JSON parser, then one evaluation of the field it accepted.
#include <string>

#include "deltacast/check.h"
#include "deltacast/gaussian_field.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const deltacast::GaussianField field = deltacast::parse_gaussian_sources(text, "fuzz.json");
    DELTACAST_CHECK(!field.points.empty() || !field.lines.empty());
    (void)field.value(glm::vec3(0.5f));
  } catch (const deltacast::UserError&) {
  }
  return 0;
}
