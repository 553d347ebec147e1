#include <gtest/gtest.h>

#include <cstdlib>

#include "common/antex/elevation_pcv.hpp"
#include "common/gnss/constants.hpp"

namespace ldrn::antex {
namespace {

using gnss::kDegToRad;

std::string fixture_path() {
  const char* d = std::getenv("LDRN_SOURCE_DIR");
  return std::string(d ? d : ".") + "/common/antex/tests/data/patch_pcv.csv";
}

TEST(ElevationPcv, ReadsFixture) {
  const auto r = read_elevation_pcv_csv(fixture_path());
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(r->size(), 2u);
  const ElevationPcv& l1 = r->at('1');
  const ElevationPcv& l2 = r->at('2');
  ASSERT_EQ(l1.el_deg.size(), 4u);
  EXPECT_DOUBLE_EQ(l1.el_deg[1], 30.0);
  EXPECT_DOUBLE_EQ(l1.pcv_m[0], 0.0060);
  EXPECT_DOUBLE_EQ(l2.pcv_m[3], 0.0010);
  // nodes exact, midway linear, edges held
  EXPECT_DOUBLE_EQ(l1.at(30.0 * kDegToRad), 0.0020);
  EXPECT_NEAR(l1.at(15.0 * kDegToRad), 0.0040, 1e-15);
  EXPECT_NEAR(l2.at(75.0 * kDegToRad), 0.0005, 1e-15);
  EXPECT_NEAR(l1.at(45.0 * kDegToRad), 0.0005, 1e-15);
  EXPECT_DOUBLE_EQ(l1.at(-5.0 * kDegToRad), 0.0060);
  EXPECT_DOUBLE_EQ(l1.at(90.0 * kDegToRad), 0.0);
  EXPECT_DOUBLE_EQ(l1.at(95.0 * kDegToRad), 0.0);
}

TEST(ElevationPcv, ErrorsNameFileLineColumn) {
  struct Case {
    const char* text;
    const char* where;
  };
  const Case cases[] = {
      {"el_deg,l1_m,l2_m\n0,0.001,0.002\n30,0.001,abc\n", "p.csv:3:l2_m"},
      {"el_deg,l1_m,l2_m\n0,0.001,0.002\n30,0.001\n", "p.csv:3:row"},
      {"el_deg,l1_m\n10,0.001\n5,0.002\n", "p.csv:3:el_deg"},
      {"el_deg,l1_m\n10,0.001\n95,0.002\n", "p.csv:3:el_deg"},
      {"el_deg,l1_m\n10,0.001\n", "p.csv:2:el_deg"},
      {"elevation,l1_m\n", "p.csv:1:header"},
      {"el_deg,L1\n", "p.csv:1:L1"},
      {"el_deg,l1_m,l1_m\n", "p.csv:1:l1_m"},
      {"", "p.csv:1:header"},
      {"el_deg,l1_m\n0,\x01\x02\n", "p.csv:2:text"},
  };
  for (const auto& c : cases) {
    const auto r = parse_elevation_pcv_csv(c.text, "p.csv");
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.error().where, c.where) << c.text << " -> " << r.error().message();
  }
  const auto missing = read_elevation_pcv_csv("/nonexistent/p.csv");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().where, "/nonexistent/p.csv");
}

TEST(ElevationPcv, CommentsBlankLinesAndCrlf) {
  const auto r = parse_elevation_pcv_csv("# c\r\n\r\nel_deg, l1_m\r\n0, 0.004\r\n90, 0.000\r\n", "p.csv");
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_NEAR(r->at('1').at(45.0 * kDegToRad), 0.002, 1e-15);
}

}  // namespace
}  // namespace ldrn::antex
