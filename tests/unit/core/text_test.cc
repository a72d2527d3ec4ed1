#include "gaitlift/core/text.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gaitlift {
namespace {

TEST(ParseDouble, AcceptsPlainNumbersAndRejectsCommaDecimals) {
  EXPECT_EQ(ParseDouble("0.033"), 0.033);
  EXPECT_EQ(ParseDouble(" -1.5e3 "), -1500.0);
  EXPECT_EQ(ParseDouble("+2"), 2.0);
  EXPECT_FALSE(ParseDouble("0,033"));
  EXPECT_FALSE(ParseDouble(""));
  EXPECT_FALSE(ParseDouble("1.0abc"));
  EXPECT_FALSE(ParseDouble("1e999"));
  ASSERT_TRUE(ParseDouble("nan"));
  EXPECT_TRUE(std::isnan(*ParseDouble("nan")));
}

TEST(ParseInt, RejectsFractions) {
  EXPECT_EQ(ParseInt("42"), 42);
  EXPECT_FALSE(ParseInt("4.2"));
  EXPECT_FALSE(ParseInt("x"));
}

TEST(SplitLines, AcceptsLfCrlfAndCr) {
  const auto lines = SplitLines("a\r\nb\nc\rd");
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "a");
  EXPECT_EQ(lines[1], "b");
  EXPECT_EQ(lines[2], "c");
  EXPECT_EQ(lines[3], "d");
  EXPECT_EQ(SplitLines("a\n").size(), 1u);
}

TEST(FormatDouble, RoundTripsExactly) {
  for (double v : {0.1, 1.0 / 3.0, 1e-300, -123456.789, 640.0}) {
    EXPECT_EQ(*ParseDouble(FormatDouble(v)), v);
  }
  EXPECT_EQ(FormatFixed(-0.0000001, 3), "0.000");
  EXPECT_EQ(FormatFixed(0.0333333333, 8), "0.03333333");
}

}  // namespace
}  // namespace gaitlift
