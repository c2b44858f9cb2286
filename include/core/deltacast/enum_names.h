// One table per enum for its names: printing (name_of), parsing (parse_enum, without regard to
// case) and the choices an option's help lists (enum_choices), so that the three always agree.
#pragma once

#include <array>
#include <cctype>
#include <cstddef>
#include <string>
#include <string_view>

#include "deltacast/check.h"
#include "deltacast/quote.h"

namespace deltacast {

template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

// `what` names the values in error lines ("region assignment"); callers that parse an option's
// value name the option instead.
template <class E, std::size_t N>
struct EnumTable {
  std::string_view what;
  std::array<EnumName<E>, N> names;
};

template <class E, std::size_t N>
constexpr std::string_view name_of(const EnumTable<E, N>& table, E value) {
  for (const EnumName<E>& entry : table.names) {
    if (entry.value == value) return entry.name;
  }
  return "unknown";
}

// "a, b or c" with `last` between the last two; "a | b | c" with " | " for both separators.
template <class E, std::size_t N>
std::string enum_choices(const EnumTable<E, N>& table, std::string_view separator = ", ",
                         std::string_view last = " or ") {
  std::string out;
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) out += i + 1 == N ? last : separator;
    out += table.names[i].name;
  }
  return out;
}

inline bool same_without_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

// The value named `text` (--mode DVR is --mode dvr); throws UserError
// "LABEL 'text' is not known: use a, b or c", LABEL being `label` or else the table's `what`.
template <class E, std::size_t N>
E parse_enum(const EnumTable<E, N>& table, std::string_view text, std::string_view label = {}) {
  for (const EnumName<E>& entry : table.names) {
    if (same_without_case(entry.name, text)) return entry.value;
  }
  throw UserError(std::string(label.empty() ? table.what : label) + " '" + escape_input(text) +
                  "' is not known: use " + enum_choices(table));
}

}  // namespace deltacast
