// Fuzz target: the transfer-function file parser, then the step table built from what it accepted
// (the renderer builds one from every transfer function it is given).
#include <cmath>
#include <string>

#include "deltacast/check.h"
#include "deltacast/transfer_function.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const deltacast::TransferFunction tf = deltacast::parse_transfer_function(text, "fuzz.tf");
    DELTACAST_CHECK(!tf.points().empty());
    const deltacast::StepTable table(tf, 0.01f, tf.unit_distance.value_or(0.05f), 64);
    for (const auto& point : tf.points()) {
      const glm::vec4 c = table.lookup(point.value);
      DELTACAST_CHECK(std::isfinite(c.r) && std::isfinite(c.a) && c.a >= 0.0f && c.a <= 1.0f);
    }
  } catch (const deltacast::UserError&) {
  }
  return 0;
}
