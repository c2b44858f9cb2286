// The one number and list parser (text_fields.h): the same rules for options, headers and files.
#include "deltacast/text_fields.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <string>

namespace deltacast::detail {
namespace {

TEST(TextFields, IntegersAreWholeDecimalFieldsWithinRange) {
  EXPECT_EQ(parse_int(" +42 "), 42);
  EXPECT_EQ(parse_int("-7"), -7);
  EXPECT_FALSE(parse_int("4 2"));
  EXPECT_FALSE(parse_int("0x10"));
  EXPECT_FALSE(parse_int("1e3"));
  EXPECT_FALSE(parse_int(""));
  EXPECT_FALSE(parse_int("++1"));
  EXPECT_FALSE(parse_int("99999999999999999999"));
  int v = 5;
  EXPECT_TRUE(parse_int("2147483647", &v));
  EXPECT_EQ(v, 2147483647);
  EXPECT_FALSE(parse_int("2147483648", &v));  // beyond int, though within int64
  EXPECT_EQ(v, 2147483647);                   // left as it was
}

TEST(TextFields, FloatsAreFiniteAndOfNormalSize) {
  float v = 0.0f;
  EXPECT_TRUE(parse_float(" 0.5", &v));
  EXPECT_EQ(v, 0.5f);
  EXPECT_TRUE(parse_float("-0", &v));
  EXPECT_TRUE(parse_float("3.4e38", &v));
  EXPECT_TRUE(parse_float("1.2e-38", &v));  // just above FLT_MIN
  EXPECT_EQ(v, 1.2e-38f);
  for (const char* bad : {"nan", "inf", "-inf", "1e39", "1e-40", "1e-50", "0x1p3", "1,5", ""}) {
    EXPECT_FALSE(parse_float(bad, &v)) << bad;
  }
  EXPECT_EQ(parse_number("nan").has_value(), true);  // the header reader's own check refuses it
  EXPECT_DOUBLE_EQ(*parse_number("+2.5e3"), 2500.0);
}

TEST(TextFields, ListsKeepTheirEmptyFieldsAndBlanksRunTogether) {
  const auto commas = split("a,,b,", ',');
  ASSERT_EQ(commas.size(), 4u);
  EXPECT_EQ(commas[1], "");
  EXPECT_EQ(commas[3], "");
  const auto blanks = split("  1 \t 2  3 ", ' ');
  ASSERT_EQ(blanks.size(), 3u);
  EXPECT_EQ(blanks[2], "3");
  EXPECT_EQ(trimmed("\t x y \r\n"), "x y");
}

}  // namespace
}  // namespace deltacast::detail
