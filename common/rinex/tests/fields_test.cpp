// Fixed-column number parsing used on every RINEX field.
#include <gtest/gtest.h>

#include "common/rinex/fields.hpp"

namespace ldrn::rinex::detail {
namespace {

TEST(RinexFields, FixedPoint) {
  double v = 0.0;
  EXPECT_EQ(parse_fixed("  20590792.555", v), Parsed::kOk);
  EXPECT_DOUBLE_EQ(v, 20590792.555);
  EXPECT_EQ(parse_fixed("-108205345.409", v), Parsed::kOk);
  EXPECT_DOUBLE_EQ(v, -108205345.409);
  EXPECT_EQ(parse_fixed("     -.5 ", v), Parsed::kOk);
  EXPECT_DOUBLE_EQ(v, -0.5);
  EXPECT_EQ(parse_fixed("    12", v), Parsed::kOk);
  EXPECT_DOUBLE_EQ(v, 12.0);
  EXPECT_EQ(parse_fixed("  1.5E+03", v), Parsed::kOk);
  EXPECT_DOUBLE_EQ(v, 1500.0);
  EXPECT_EQ(parse_fixed("1234567890123456789.5", v), Parsed::kOk);  // > 18 digits: general path
  EXPECT_NEAR(v, 1.2345678901234568e18, 1e3);
  EXPECT_EQ(parse_fixed("              ", v), Parsed::kBlank);
  EXPECT_EQ(parse_fixed("", v), Parsed::kBlank);
  for (const char* bad : {"1.2.3", "-", ".", "12a", "1 2", "1e999", "nan", "inf", "+-1", "1e"})
    EXPECT_EQ(parse_fixed(bad, v), Parsed::kBad) << bad;
}

TEST(RinexFields, IntegersAndColumns) {
  int i = 0;
  EXPECT_EQ(parse_int("  57", i), Parsed::kOk);
  EXPECT_EQ(i, 57);
  EXPECT_EQ(parse_int(" -4 ", i), Parsed::kOk);
  EXPECT_EQ(i, -4);
  EXPECT_EQ(parse_int("   ", i), Parsed::kBlank);
  EXPECT_EQ(parse_int("1234567890", i), Parsed::kBad);  // would overflow
  EXPECT_EQ(parse_int("4x", i), Parsed::kBad);
  EXPECT_EQ(field("abcdef", 2, 3), "cde");
  EXPECT_EQ(field("abcdef", 4, 10), "ef");
  EXPECT_EQ(field("abc", 7, 2), "");
  EXPECT_EQ(trim("  x y \r"), "x y");
}

}  // namespace
}  // namespace ldrn::rinex::detail
