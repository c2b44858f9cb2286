// Text from users' files and values as error lines show it.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
#include <string_view>

namespace deltacast {

// At most `max_chars` characters of `text` with every byte that is not printable ASCII (terminal
// escapes, newlines, UTF-8) written as \xHH and quotes and backslashes escaped, then "..." when
// the text was longer: so that a header line, a value or a key from a file can be named in an
// error line without echoing control sequences or megabytes.
inline std::string escape_input(std::string_view text, std::size_t max_chars = 80) {
  std::string out;
  std::size_t shown = 0;
  for (const char ch : text) {
    if (shown == max_chars) break;
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c >= 0x20 && c < 0x7f) {
      out += ch;
    } else {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
    ++shown;
  }
  if (shown < text.size()) out += "...";
  return out;
}

// escape_input in double quotes (the "..." of a cut text after the closing quote).
inline std::string quote_input(std::string_view text, std::size_t max_chars = 80) {
  std::string out(1, '"');
  out.append(escape_input(text.substr(0, std::min(text.size(), max_chars)), max_chars));
  out.push_back('"');
  if (text.size() > max_chars) out.append("...");
  return out;
}

}  // namespace deltacast
