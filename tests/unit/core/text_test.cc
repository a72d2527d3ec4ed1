#include "gaitlift/core/text.h"

#include <gtest/gtest.h>

#include <array>
#include <charconv>
#include <cmath>
#include <random>
#include <string>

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

// std::to_chars's correctly rounded digits, with "-0.000" written "0.000".
std::string ReferenceFixed(double v, int decimals) {
  std::array<char, 400> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed, decimals);
  std::string s(buf.data(), r.ptr);
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

TEST(FormatFixed, MatchesToCharsDigitForDigit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mag(-9.0, 7.0);
  std::uniform_int_distribution<int> dec(0, 12);
  for (int i = 0; i < 200000; ++i) {
    const double v = std::pow(10.0, mag(rng)) * (i % 2 ? -1.0 : 1.0);
    const int d = dec(rng);
    ASSERT_EQ(FormatFixed(v, d), ReferenceFixed(v, d)) << v << " with " << d << " decimals";
  }
  // Halves and near-halves, where multiplying by 10^d can round the wrong way.
  for (double v : {0.5, 1.5, 2.5, -0.5, 0.125, 0.375, 1.0005, 2.675, 1.0000005, 0.0000005, 123.4565, -7.9995,
                   4503599627370495.5, 1e15, 1e20, -1e22, 0.0, -0.0, 1e-320}) {
    for (int d = 0; d <= 12; ++d) {
      EXPECT_EQ(FormatFixed(v, d), ReferenceFixed(v, d)) << v << " with " << d << " decimals";
      EXPECT_EQ(FormatFixed(std::nextafter(v, 1e300), d), ReferenceFixed(std::nextafter(v, 1e300), d));
      EXPECT_EQ(FormatFixed(std::nextafter(v, -1e300), d), ReferenceFixed(std::nextafter(v, -1e300), d));
    }
  }
  EXPECT_EQ(FormatFixed(std::nan(""), 3), "nan");
  std::string out = "x ";
  AppendFixed(&out, -12.34567, 3);
  EXPECT_EQ(out, "x -12.346");
}

TEST(Count, OneIsSingular) {
  EXPECT_EQ(Count(1, "frame"), "1 frame");
  EXPECT_EQ(Count(0, "frame"), "0 frames");
  EXPECT_EQ(Count(2, "segment"), "2 segments");
}

}  // namespace
}  // namespace gaitlift
