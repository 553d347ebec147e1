#include "common/gnss/frames.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <random>

#include "common/gnss/constants.hpp"

using namespace ldrn::gnss;

namespace {
unsigned test_seed() {
  const unsigned s = std::random_device{}();
  std::printf("seed %u\n", s);
  return s;
}
constexpr double kB_m = kWgs84A_m * (1.0 - kWgs84F);
}  // namespace

TEST(Frames, KnownGeodeticPoints) {
  EXPECT_LT((ecef_from_geodetic({0, 0, 0}) - Vec3(kWgs84A_m, 0, 0)).norm(), 1e-9);
  EXPECT_LT((ecef_from_geodetic({kPi / 2, 0, 0}) - Vec3(0, 0, kB_m)).norm(), 1e-6);
  EXPECT_LT((ecef_from_geodetic({0, kPi / 2, 100.0}) - Vec3(0, kWgs84A_m + 100.0, 0)).norm(), 1e-6);
  const Geodetic p = geodetic_from_ecef({0, 0, -kB_m - 50.0});
  EXPECT_NEAR(p.lat_rad, -kPi / 2, 1e-12);
  EXPECT_NEAR(p.h_m, 50.0, 1e-6);
  // Nagoya (matrtklib_static base): 35.1347 N, 136.9776 E, 104.853 m.
  const Geodetic g{35.134707705 * kDegToRad, 136.977577939 * kDegToRad, 104.853};
  const Vec3 r = ecef_from_geodetic(g);
  EXPECT_NEAR(r.norm(), 6371.8e3, 5e3);
  const Geodetic back = geodetic_from_ecef(r);
  EXPECT_NEAR(back.lat_rad, g.lat_rad, 1e-12);
  EXPECT_NEAR(back.lon_rad, g.lon_rad, 1e-12);
  EXPECT_NEAR(back.h_m, g.h_m, 1e-6);
}

TEST(Frames, PropertyGeodeticEcefRoundTrip) {
  const unsigned seed = test_seed();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> lat(-kPi / 2, kPi / 2), lon(-kPi, kPi);
  std::uniform_real_distribution<double> h_low(-1000.0, 20000.0), h_high(20000.0, 4.3e7);
  for (int i = 0; i < 20000; ++i) {
    const Geodetic g{lat(rng), lon(rng), i % 2 ? h_low(rng) : h_high(rng)};
    const Vec3 r = ecef_from_geodetic(g);
    const Geodetic b = geodetic_from_ecef(r);
    ASSERT_LT((ecef_from_geodetic(b) - r).norm(), 1e-6) << "seed " << seed << " i " << i;
    ASSERT_NEAR(b.h_m, g.h_m, 1e-6) << "seed " << seed;
  }
}

TEST(Frames, PropertyEnuRotationIsOrthonormal) {
  const unsigned seed = test_seed();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> lat(-kPi / 2, kPi / 2), lon(-kPi, kPi);
  for (int i = 0; i < 2000; ++i) {
    const Geodetic g{lat(rng), lon(rng), 0.0};
    const Mat3 R = R_enu_from_ecef(g);
    ASSERT_LT((R * R.transpose() - Mat3::Identity()).norm(), 1e-12) << "seed " << seed;
    ASSERT_NEAR(R.determinant(), 1.0, 1e-12);
    // Up is the ellipsoid normal: moving up by 1 m in ECEF along R.row(2) raises h by 1 m.
    const Vec3 r = ecef_from_geodetic(g) + R.row(2).transpose();
    ASSERT_NEAR(geodetic_from_ecef(r).h_m, 1.0, 1e-6);
    // North points to increasing latitude.
    const Vec3 rn = ecef_from_geodetic(g) + 10.0 * R.row(1).transpose();
    if (std::abs(g.lat_rad) < 1.5) {
      ASSERT_GT(geodetic_from_ecef(rn).lat_rad, g.lat_rad);
    }
  }
}

TEST(Frames, AzimuthElevationKnownCases) {
  const Geodetic g{45.0 * kDegToRad, 10.0 * kDegToRad, 0.0};
  const Vec3 rx = ecef_from_geodetic(g);
  const Mat3 R = R_enu_from_ecef(g);
  const Vec3 e = R.row(0).transpose(), n = R.row(1).transpose(), u = R.row(2).transpose();
  AzEl a = az_el(rx, rx + 2e7 * u);
  EXPECT_NEAR(a.el_rad, kPi / 2, 1e-9);
  a = az_el(rx, rx + 1e6 * n);
  EXPECT_NEAR(a.az_rad, 0.0, 1e-9);  // [0, 2pi): due north is 0, never 2pi
  EXPECT_LT(a.az_rad, 2.0 * kPi);
  EXPECT_NEAR(a.el_rad, 0.0, 1e-9);
  a = az_el(rx, rx + 1e6 * e);
  EXPECT_NEAR(a.az_rad, kPi / 2, 1e-9);
  a = az_el(rx, rx + 1e6 * (-n - e) + 1e6 * std::sqrt(2.0) * u);
  EXPECT_NEAR(a.az_rad, 225.0 * kDegToRad, 1e-9);
  EXPECT_NEAR(a.el_rad, 45.0 * kDegToRad, 1e-9);
  a = az_el(rx, rx - 1e6 * u + 1e5 * e);
  EXPECT_LT(a.el_rad, 0.0);
  EXPECT_LT((enu_from_ecef(rx + 3.0 * e - 2.0 * u, rx) - Vec3(3.0, 0.0, -2.0)).norm(), 1e-6);
}

TEST(Frames, PropertySagnacCorrection) {
  const unsigned seed = test_seed();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> lat(-kPi / 2, kPi / 2), lon(-kPi, kPi);
  double worst = 0.0;
  for (int i = 0; i < 5000; ++i) {
    const Vec3 rx = ecef_from_geodetic({lat(rng), lon(rng), 0.0});
    const Vec3 sat = ecef_from_geodetic({lat(rng), lon(rng), 20.2e6});
    if (az_el(rx, sat).el_rad < 0.0) continue;
    const double rho = (sat - rx).norm();
    const double corr = range_sagnac_m(rx, sat) - rho;
    // |omega (x_s y_r - y_s x_r)| / c <= omega |r_s| |r_r| / c ~ 41 m.
    ASSERT_LT(std::abs(corr), kOmegaEarth_radps * sat.norm() * rx.norm() / kSpeedOfLight_mps) << "seed " << seed;
    worst = std::max(worst, std::abs(corr));
    // Same as the range to the satellite rotated by the Earth during the flight time.
    const double tau = rho / kSpeedOfLight_mps;
    ASSERT_NEAR((rotate_earth(sat, tau) - rx).norm(), range_sagnac_m(rx, sat), 1e-3) << "seed " << seed;
  }
  EXPECT_GT(worst, 10.0);
  EXPECT_LT(worst, 42.0);
  // Sign: for a satellite east of a receiver on the equator the receiver moves towards it
  // during the flight, so the range shortens (by omega * a * y_s / c ~ 15.5 m here).
  const Vec3 rx(kWgs84A_m, 0, 0), sat(kWgs84A_m + 2e7, 1e7, 0);
  EXPECT_NEAR(range_sagnac_m(rx, sat) - (sat - rx).norm(), -kOmegaEarth_radps * kWgs84A_m * 1e7 / kSpeedOfLight_mps,
              1e-6);
  EXPECT_LT(range_sagnac_m(rx, sat), (sat - rx).norm());
}
