// Internal to deltacast::app: what the option and file parsers add to text_fields.h.
#pragma once

#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "deltacast/text_fields.h"

namespace deltacast::detail {

// "1 rank", "4 ranks": a count with its noun, plural when the count is not 1.
inline std::string counted(long long n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

// "x,y,z" of three finite numbers.
inline bool parse_float3(std::string_view text, glm::vec3* out) {
  const auto parts = split(text, ',');
  return parts.size() == 3 && parse_float(parts[0], &out->x) && parse_float(parts[1], &out->y) &&
         parse_float(parts[2], &out->z);
}

}  // namespace deltacast::detail
