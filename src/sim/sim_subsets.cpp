#include "deltacast/sim_subsets.h"

#include <cstdint>
#include <string>

#include "deltacast/block_decomposition.h"
#include "deltacast/check.h"

namespace deltacast {

const char* subset_shape_name(SubsetShape shape) {
  return name_of(kSubsetShapes, shape).data();  // the table's names are string literals
}

SubsetShape parse_subset_shape(std::string_view text) {
  for (const EnumName<SubsetShape>& entry : kSubsetShapes.names) {
    if (same_without_case(std::string(entry.name) + "s", text)) return entry.value;  // plural
  }
  return parse_enum(kSubsetShapes, text, "--subsets");
}

glm::ivec2 near_square_factorization(int n) {
  DELTACAST_CHECK_GE(n, 1);
  int b = 1;
  for (int f = 1; std::int64_t{f} * f <= n; ++f) {
    if (n % f == 0) b = f;
  }
  return {n / b, b};
}

glm::ivec3 subset_counts(SubsetShape shape, int n) {
  if (n < 1) {
    throw UserError("--n " + std::to_string(n) + " is not a number of subsets: give 1 or more");
  }
  switch (shape) {
    case SubsetShape::kSlab:
      return {1, n, 1};
    case SubsetShape::kShaft: {
      const glm::ivec2 f = near_square_factorization(n);
      return {f.x, f.y, 1};
    }
    case SubsetShape::kBlock:
      return near_cubic_factorization(n);
  }
  DELTACAST_CHECK(false);
  return {};
}

}  // namespace deltacast
