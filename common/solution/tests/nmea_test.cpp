#include "common/solution/nmea.hpp"

#include <gtest/gtest.h>

#include "common/gnss/constants.hpp"

namespace ldrn::solution {
namespace {

TEST(Nmea, ChecksumOfKnownSentence) {
  // The textbook GGA example (NMEA 0183 references): checksum 0x47.
  EXPECT_EQ(nmea_checksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"), 0x47);
  EXPECT_EQ(nmea_checksum(""), 0);
}

PosRecord record_at(double lat_deg, double lon_deg, double h_m, Quality q) {
  PosRecord r;
  // 2024/06/24 08:20:00 GPST = 08:19:42 UTC (18 leap seconds).
  r.t = gnss::GpsTime::from_week_tow(2320, 116400.0);
  r.r_ecef_m = gnss::ecef_from_geodetic({lat_deg * gnss::kDegToRad, lon_deg * gnss::kDegToRad, h_m});
  r.q = q;
  r.age_s = 1.0;
  return r;
}

TEST(Nmea, GgaFieldsAndChecksum) {
  const std::string s = nmea_gga(record_at(35.5, 136.25, 104.8626, Quality::kFix), 15, 0.8);
  EXPECT_EQ(s.substr(0, s.find('*')),
            "$GPGGA,081942.00,3530.0000000,N,13615.0000000,E,4,15,0.8,104.863,M,0.000,M,1.0,0000");
  const auto star = s.find('*');
  ASSERT_EQ(s.size(), star + 3);
  char hex[3];
  std::snprintf(hex, sizeof hex, "%02X", nmea_checksum(s.substr(1, star - 1)));
  EXPECT_EQ(s.substr(star + 1), hex);
}

TEST(Nmea, HemispheresAndQuality) {
  const std::string s = nmea_gga(record_at(-33.25, -70.5, 500.0, Quality::kSingle), 7, 1.5);
  EXPECT_NE(s.find(",3315.0000000,S,07030.0000000,W,1,07,1.5,500.000,M,0.000,M,,*"), std::string::npos) << s;
  EXPECT_EQ(nmea_fix_quality(Quality::kFloat), 5);
  EXPECT_EQ(nmea_fix_quality(Quality::kFix), 4);
  EXPECT_EQ(nmea_fix_quality(Quality::kSingle), 1);
}

}  // namespace
}  // namespace ldrn::solution
