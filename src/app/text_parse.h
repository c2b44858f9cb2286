// Internal to deltacast::app: the number and list parsing shared by the option and file parsers.
#pragma once

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace deltacast::detail {

// "1 rank", "4 ranks": a count with its noun, plural when the count is not 1.
inline std::string counted(long long n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

// "a,b,," -> {"a", "b", "", ""}: empty fields are kept so that they can be refused.
inline std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, sep)) parts.push_back(part);
  if (!text.empty() && text.back() == sep) parts.emplace_back();
  return parts;
}

// The whole text is one finite number.
inline bool parse_float(const std::string& text, float* out) {
  if (text.empty()) return false;
  std::size_t used = 0;
  try {
    *out = std::stof(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size() && std::isfinite(*out);
}

inline bool parse_int(const std::string& text, int* out) {
  if (text.empty()) return false;
  std::size_t used = 0;
  try {
    *out = std::stoi(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size();
}

// "x,y,z" of three finite numbers.
inline bool parse_float3(const std::string& text, glm::vec3* out) {
  const auto parts = split(text, ',');
  return parts.size() == 3 && parse_float(parts[0], &out->x) && parse_float(parts[1], &out->y) &&
         parse_float(parts[2], &out->z);
}

}  // namespace deltacast::detail
