#include "common/nav/atmosphere.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "common/gnss/constants.hpp"

using namespace ldrn;
using namespace ldrn::nav;
using gnss::kDegToRad;

namespace {

KlobucharCoeffs brdc1820_coeffs() {  // ION ALPHA / ION BETA of brdc1820.10n
  KlobucharCoeffs k;
  const double a[4] = {0.4657e-08, 0.1490e-07, -0.5960e-07, -0.1192e-06};
  const double b[4] = {0.8192e+05, 0.8192e+05, -0.6554e+05, -0.5243e+06};
  for (int i = 0; i < 4; ++i) {
    k.alpha[i] = a[i];
    k.beta[i] = b[i];
  }
  k.valid = true;
  return k;
}

gnss::Geodetic deg(double lat, double lon, double h = 0.0) { return {lat * kDegToRad, lon * kDegToRad, h}; }

}  // namespace

// Reference values computed independently (step by step in the ICD's semicircle units with a
// separate script): 40N 100W, az 210, el 20, GPS TOW 345600 + 20 h (local time ~13:20).
TEST(Klobuchar, MatchesIndependentComputation) {
  const auto k = brdc1820_coeffs();
  const gnss::GpsTime t = gnss::GpsTime::from_week_tow(1590, 345600.0 + 20 * 3600.0);
  const double d = klobuchar_delay_m(k, deg(40.0, -100.0), {210.0 * kDegToRad, 20.0 * kDegToRad}, t);
  EXPECT_NEAR(d, 5.264417187, 1e-6);
  // Night (|x| >= 1.57): only the 5 ns floor times the obliquity factor F(el = 90 deg).
  const gnss::GpsTime night = gnss::GpsTime::from_week_tow(1590, 345600.0 + 8 * 3600.0);
  const double dn = klobuchar_delay_m(k, deg(40.0, -100.0), {0.0, 90.0 * kDegToRad}, night);
  EXPECT_NEAR(dn, gnss::kSpeedOfLight_mps * 5e-9 * (1.0 + 16.0 * std::pow(0.53 - 0.5, 3)), 1e-9);
  EXPECT_NEAR(dn, 1.49960984, 1e-6);
  // Southern hemisphere case where the amplitude clamps at 0.
  const gnss::GpsTime t2 = gnss::GpsTime::from_week_tow(1590, 345600.0 + 3 * 3600.0);
  EXPECT_NEAR(klobuchar_delay_m(k, deg(-33.87, 151.21), {45.0 * kDegToRad, 60.0 * kDegToRad}, t2), 1.681395106,
              1e-6);
}

TEST(Klobuchar, LowerElevationGivesLargerDelay) {
  const auto k = brdc1820_coeffs();
  const gnss::GpsTime t = gnss::GpsTime::from_week_tow(1590, 345600.0 + 20 * 3600.0);
  double prev = 1e9;
  for (double el = 5.0; el <= 60.0; el += 5.0) {  // above, the pierce point shift dominates
    const double d = klobuchar_delay_m(k, deg(40.0, -100.0), {0.0, el * kDegToRad}, t);
    EXPECT_LT(d, prev) << el;
    EXPECT_GT(d, 1.0);
    EXPECT_LT(d, 50.0);
    prev = d;
  }
}

TEST(Saastamoinen, ZenithDelayAtSeaLevelAndAltitude) {
  double zhd = 0.0;
  const double ztd = saastamoinen_zenith_m(deg(45.0, 0.0, 0.0), 0.0, &zhd);
  // Dry standard atmosphere, 1013.25 hPa at 45 deg: 0.0022768 * 1013.25 = 2.3070 m.
  EXPECT_NEAR(zhd, 2.3070, 0.001);
  EXPECT_NEAR(ztd, zhd, 1e-12);  // no humidity, no wet delay
  const double wet = saastamoinen_zenith_m(deg(45.0, 0.0, 0.0), 0.7) - zhd;
  EXPECT_GT(wet, 0.05);
  EXPECT_LT(wet, 0.2);
  // Pressure falls ~12 % per km: at 2000 m ZHD ~ 1.83 m.
  double zhd2 = 0.0;
  saastamoinen_zenith_m(deg(45.0, 0.0, 2000.0), 0.5, &zhd2);
  EXPECT_NEAR(zhd2, 2.3070 * std::pow(1.0 - 2.2557e-5 * 2000.0, 5.2568) / (1.0 - 0.00028 * 2.0), 0.001);
  // Extreme heights are clamped, never NaN.
  EXPECT_TRUE(std::isfinite(saastamoinen_zenith_m(deg(0.0, 0.0, 1e6), 0.7)));
}

TEST(Niell, MappingLimits) {
  const auto rx = deg(45.0, 10.0, 100.0);
  for (double doy : {1.0, 100.0, 200.0}) {
    const NiellMapping z = niell_mapping(rx, 90.0 * kDegToRad, doy);
    EXPECT_NEAR(z.hydro, 1.0, 1e-4);
    EXPECT_NEAR(z.wet, 1.0, 1e-4);
    for (double el_deg : {30.0, 60.0, 75.0}) {
      const NiellMapping m = niell_mapping(rx, el_deg * kDegToRad, doy);
      const double inv = 1.0 / std::sin(el_deg * kDegToRad);
      EXPECT_NEAR(m.hydro, inv, 0.01 * inv) << el_deg;
      EXPECT_NEAR(m.wet, inv, 0.01 * inv) << el_deg;
    }
    const NiellMapping m5 = niell_mapping(rx, 5.0 * kDegToRad, doy);
    EXPECT_NEAR(m5.hydro, 10.15, 0.1);
    EXPECT_NEAR(m5.wet, 10.7, 0.15);
  }
  EXPECT_TRUE(std::isfinite(niell_mapping(rx, -0.1, 10.0).hydro));
}

TEST(Troposphere, SlantDelay) {
  const auto rx = deg(35.0, 137.0, 100.0);
  const gnss::GpsTime t = gnss::GpsTime::from_calendar({2024, 6, 24, 8, 20, 0.0});
  const double z = troposphere_delay_m(rx, 90.0 * kDegToRad, t);
  EXPECT_NEAR(z, saastamoinen_zenith_m(rx, 0.7), 1e-3);
  const double s10 = troposphere_delay_m(rx, 10.0 * kDegToRad, t);
  EXPECT_GT(s10, 5.0 * z);
  EXPECT_LT(s10, 6.0 * z);
}
