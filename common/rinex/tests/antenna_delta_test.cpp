#include "common/rinex/antenna_delta.hpp"

#include <gtest/gtest.h>

#include "common/gnss/constants.hpp"

namespace ldrn::rinex {
namespace {

const gnss::Vec3 kMarker{-3817680.727, 3562839.5216, 3650159.2407};

TEST(AntennaDelta, HeightEastNorthInTheLocalFrame) {
  const gnss::Vec3 d_hen{1.5, 0.25, -0.125};
  const gnss::Vec3 arp = arp_from_marker(kMarker, d_hen);
  const gnss::Vec3 enu = gnss::enu_from_ecef(arp, kMarker);
  EXPECT_NEAR(enu.x(), 0.25, 1e-9);    // east
  EXPECT_NEAR(enu.y(), -0.125, 1e-9);  // north
  EXPECT_NEAR(enu.z(), 1.5, 1e-9);     // up
}

TEST(AntennaDelta, MarkerFromArpInvertsIt) {
  const gnss::Vec3 d_hen{2.0, -0.5, 0.75};
  const gnss::Vec3 arp = arp_from_marker(kMarker, d_hen);
  EXPECT_LT((marker_from_arp(arp, d_hen) - kMarker).norm(), 1e-9);
  EXPECT_EQ(marker_from_arp(arp, gnss::Vec3::Zero()), arp);
}

TEST(AntennaDelta, HeaderArpNeedsAPlausibleApproxPosition) {
  ObsHeader h;
  EXPECT_FALSE(header_arp_ecef_m(h));
  h.approx_position_ecef_m = gnss::Vec3::Zero();
  EXPECT_FALSE(header_arp_ecef_m(h));
  h.approx_position_ecef_m = kMarker;
  h.antenna_delta_hen_m = {1.0, 0, 0};
  const auto arp = header_arp_ecef_m(h);
  ASSERT_TRUE(arp);
  EXPECT_NEAR(gnss::enu_from_ecef(*arp, kMarker).z(), 1.0, 1e-9);
}

}  // namespace
}  // namespace ldrn::rinex
