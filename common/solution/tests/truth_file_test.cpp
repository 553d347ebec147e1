#include "common/solution/truth_file.hpp"

#include <gtest/gtest.h>

#include "common/gnss/constants.hpp"

namespace ldrn::solution {
namespace {

TEST(TruthCsv, EcefWithExtraColumnsAnyOrder) {
  const std::string csv =
      "# truth\n"
      "gps_week,gps_tow_s,vx_mps,x_ecef_m,y_ecef_m,z_ecef_m\n"
      "2320,116400.2,9,1.0,2.0,3.0\n"
      "2320,116400.0,9,4.0,5.0,6.0\r\n"
      "2320,11640x,9,4.0,5.0,6.0\n"
      "2320,116400.4,9,7.0\n";
  const auto t = parse_truth_csv(csv, "t.csv");
  ASSERT_TRUE(t.ok()) << t.error().message();
  ASSERT_EQ(t->samples.size(), 2u);
  EXPECT_EQ(t->samples[0].t, gnss::GpsTime::from_week_tow(2320, 116400.0));  // sorted
  EXPECT_EQ(t->samples[0].r_ecef_m, gnss::Vec3(4, 5, 6));
  EXPECT_EQ(t->bad_rows, 2u);
  ASSERT_EQ(t->errors.size(), 2u);
  EXPECT_EQ(t->errors[0].where, "t.csv:5:gps_tow_s");
  EXPECT_EQ(t->errors[1].where, "t.csv:6:y_ecef_m");
}

TEST(TruthCsv, Geodetic) {
  const auto t = parse_truth_csv("gps_week,gps_tow_s,lat_deg,lon_deg,h_m\n2320,1.0,35,136,100\n", "g");
  ASSERT_TRUE(t.ok());
  const gnss::Vec3 r = gnss::ecef_from_geodetic({35 * gnss::kDegToRad, 136 * gnss::kDegToRad, 100});
  EXPECT_LT((t->samples[0].r_ecef_m - r).norm(), 1e-9);
}

TEST(TruthCsv, MissingColumnsIsError) {
  const auto t = parse_truth_csv("gps_week,gps_tow_s,lat_deg,lon_deg\n2320,1,2,3\n", "m.csv");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().where, "m.csv:1:header");
}

}  // namespace
}  // namespace ldrn::solution
