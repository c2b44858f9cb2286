// The one number and list parser of options, header fields and text files (internal to
// deltacast: the libraries and programs use it; it is not part of their interfaces).
//
// Rules, the same everywhere: surrounding blanks are ignored, one leading '+' is allowed, the
// whole field must be the number (decimal; no hex), and lists keep their empty fields so that
// they can be refused.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace deltacast::detail {

inline std::string_view trimmed(std::string_view s) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// The whole of `s`, blanks and one '+' aside, as a T by std::from_chars, or nothing (out of T's
// range included).
template <class T>
std::optional<T> parse_whole(std::string_view s) {
  s = trimmed(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  T v{};
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// The whole of `s` as an integer, or nothing.
inline std::optional<std::int64_t> parse_int(std::string_view s) {
  return parse_whole<std::int64_t>(s);
}

// The whole of `s` as a number (nan and inf included), or nothing.
inline std::optional<double> parse_number(std::string_view s) {
  return parse_whole<double>(s);
}

// The whole of `s` as an int; false when it is not one or does not fit.
inline bool parse_int(std::string_view s, int* out) {
  const auto v = parse_whole<int>(s);
  if (v) *out = *v;
  return v.has_value();
}

// The whole of `s` as a finite float of normal size or zero; false for anything else (nan, inf,
// a value beyond float's range, or one so small that float holds it only as a subnormal).
inline bool parse_float(std::string_view s, float* out) {
  const auto v = parse_whole<float>(s);
  if (!v || !std::isfinite(*v) || std::fpclassify(*v) == FP_SUBNORMAL) return false;
  *out = *v;
  return true;
}

// Pieces of `s` between `separator`s (empty pieces kept) or, for ' ', between runs of blanks.
inline std::vector<std::string_view> split(std::string_view s, char separator) {
  std::vector<std::string_view> parts;
  if (separator == ' ') {
    std::size_t i = 0;
    while (i < s.size()) {
      while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
      std::size_t j = i;
      while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
      if (j > i) parts.push_back(s.substr(i, j - i));
      i = j;
    }
    return parts;
  }
  std::size_t start = 0;
  while (true) {
    const std::size_t k = s.find(separator, start);
    parts.push_back(s.substr(start, k == std::string_view::npos ? k : k - start));
    if (k == std::string_view::npos) break;
    start = k + 1;
  }
  return parts;
}

}  // namespace deltacast::detail
