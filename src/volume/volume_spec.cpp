#include "deltacast/volume_spec.h"

#include <optional>
#include <string_view>

#include "deltacast/check.h"

namespace deltacast {

namespace {

constexpr std::string_view kPrefix = "gaussian";

// A size in 1..kMaxVolumeSize written as plain decimal digits; nothing else (no sign, spaces).
std::optional<int> parse_size(std::string_view s) {
  if (s.empty() || s.size() > 6) return std::nullopt;
  int v = 0;
  for (const char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  if (v < 1 || v > kMaxVolumeSize) return std::nullopt;
  return v;
}

[[noreturn]] void refuse(const std::string& text) {
  throw UserError("--volume " + text +
                  ": the analytic volume is written gaussian (128^3), gaussian:SIZE or "
                  "gaussian:XxYxZ, each size an integer from 1 to " +
                  std::to_string(kMaxVolumeSize));
}

}  // namespace

bool names_gaussian_volume(const std::string& text) {
  const std::string_view t(text);
  return t == kPrefix || (t.size() > kPrefix.size() && t.substr(0, kPrefix.size()) == kPrefix &&
                          t[kPrefix.size()] == ':');
}

GaussianSpec parse_gaussian_spec(const std::string& text) {
  if (!names_gaussian_volume(text)) refuse(text);
  GaussianSpec spec;
  if (text.size() == kPrefix.size()) return spec;

  // One size, or three separated by 'x'.
  const std::string_view rest = std::string_view(text).substr(kPrefix.size() + 1);
  int sizes[3] = {0, 0, 0};
  int count = 0;
  std::size_t start = 0;
  while (true) {
    const std::size_t x = rest.find('x', start);
    const std::optional<int> v =
        parse_size(rest.substr(start, x == std::string_view::npos ? x : x - start));
    if (!v || count == 3) refuse(text);
    sizes[count++] = *v;
    if (x == std::string_view::npos) break;
    start = x + 1;
  }
  if (count == 2) refuse(text);
  spec.dims = count == 1 ? glm::ivec3(sizes[0]) : glm::ivec3(sizes[0], sizes[1], sizes[2]);
  return spec;
}

}  // namespace deltacast
