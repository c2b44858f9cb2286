#include "deltacast/enum_names.h"

#include <string>

#include <gtest/gtest.h>

#include "deltacast/check.h"

namespace deltacast {
namespace {

enum class Colour { Red, Green, Blue };
constexpr EnumTable<Colour, 3> kColours{
    "colour", {{{Colour::Red, "red"}, {Colour::Green, "green"}, {Colour::Blue, "blue"}}}};

std::string error_of(std::string_view text, std::string_view label = {}) {
  try {
    (void)parse_enum(kColours, text, label);
  } catch (const UserError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(EnumNames, NamesParseBackWithoutRegardToCase) {
  for (const Colour c : {Colour::Red, Colour::Green, Colour::Blue}) {
    EXPECT_EQ(parse_enum(kColours, name_of(kColours, c)), c);
  }
  static_assert(name_of(kColours, Colour::Green) == "green");
  EXPECT_EQ(parse_enum(kColours, "BLUE"), Colour::Blue);
  EXPECT_EQ(parse_enum(kColours, "Red"), Colour::Red);
}

TEST(EnumNames, UnknownNamesTheLabelAndEveryChoice) {
  EXPECT_EQ(error_of("teal"), "colour 'teal' is not known: use red, green or blue");
  EXPECT_EQ(error_of("redd", "--colour"), "--colour 'redd' is not known: use red, green or blue");
  EXPECT_EQ(error_of(""), "colour '' is not known: use red, green or blue");
  // Terminal escapes in the value are not echoed.
  EXPECT_EQ(error_of("\x1b[2J"), "colour '\\x1b[2J' is not known: use red, green or blue");
}

TEST(EnumNames, ChoicesForHelp) {
  EXPECT_EQ(enum_choices(kColours), "red, green or blue");
  EXPECT_EQ(enum_choices(kColours, " | ", " | "), "red | green | blue");
}

}  // namespace
}  // namespace deltacast
