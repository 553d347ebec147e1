#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "common/antex/antex.hpp"
#include "common/antex/tests/antex_fixture.hpp"
#include "common/gnss/constants.hpp"

namespace ldrn::antex {
namespace {

using gnss::kDegToRad;

class AntennaModel : public ::testing::Test {
 protected:
  void SetUp() override {
    auto r = parse_antex(test::synthetic_antex(), "mem.atx");
    ASSERT_TRUE(r.ok()) << r.error().message();
    file_ = std::move(r).value();
    ant_ = file_.find("TST1000");
    ASSERT_NE(ant_, nullptr);
    g1_ = ant_->find("G01");
    ASSERT_NE(g1_, nullptr);
  }
  AntexFile file_;
  const Antenna* ant_ = nullptr;
  const FreqPattern* g1_ = nullptr;
};

// Grid of G01 (mm): zen 0/30/60/90; NOAZI {0,-1,-2,3};
// az 0 {0,-1,-2,3}, az 120 {0,-0.5,-1,4}, az 240 {0,-1.5,-3,2}, az 360 = az 0.

TEST_F(AntennaModel, NodesAreExact) {
  const FreqPattern& p = *g1_;
  for (int j = 0; j < 4; ++j) {
    const double zen_rad = 30.0 * j * kDegToRad;
    EXPECT_DOUBLE_EQ(pcv_m(p, zen_rad, std::nullopt), p.noazi_m[j]) << j;
    for (int k = 0; k < 4; ++k) {
      EXPECT_DOUBLE_EQ(pcv_m(p, zen_rad, 120.0 * k * kDegToRad), p.azi_m[k][j]) << j << "," << k;
    }
  }
  EXPECT_DOUBLE_EQ(pcv_m(p, 90.0 * kDegToRad, 120.0 * kDegToRad), 0.004);
}

TEST_F(AntennaModel, MidwayIsLinear) {
  const FreqPattern& p = *g1_;
  EXPECT_NEAR(pcv_m(p, 45.0 * kDegToRad, std::nullopt), -0.0015, 1e-15);
  EXPECT_NEAR(pcv_m(p, 75.0 * kDegToRad, std::nullopt), 0.0005, 1e-15);
  EXPECT_NEAR(pcv_m(p, 70.0 * kDegToRad, std::nullopt), -0.002 + (0.005 / 3.0), 1e-15);
  // azimuth midway at a zenith node
  EXPECT_NEAR(pcv_m(p, 90.0 * kDegToRad, 60.0 * kDegToRad), 0.0035, 1e-15);
  // cell centre: mean of the four corners (0.5 and 1.5 mm along zenith, then azimuth)
  EXPECT_NEAR(pcv_m(p, 75.0 * kDegToRad, 60.0 * kDegToRad), 0.0010, 1e-15);
}

TEST_F(AntennaModel, AzimuthWrapsAndZenithClamps) {
  const FreqPattern& p = *g1_;
  const double z90 = 90.0 * kDegToRad;
  EXPECT_NEAR(pcv_m(p, z90, -60.0 * kDegToRad), 0.0025, 1e-15);  // = az 300: rows 240 and 360
  EXPECT_NEAR(pcv_m(p, z90, 300.0 * kDegToRad), 0.0025, 1e-15);
  EXPECT_NEAR(pcv_m(p, z90, 420.0 * kDegToRad), 0.0035, 1e-15);  // = az 60
  EXPECT_DOUBLE_EQ(pcv_m(p, 100.0 * kDegToRad, std::nullopt), 0.003);  // beyond zen2: held
  EXPECT_DOUBLE_EQ(pcv_m(p, -5.0 * kDegToRad, std::nullopt), 0.0);
}

TEST_F(AntennaModel, NoaziWhenNoAzimuthRows) {
  const Antenna* ind = nullptr;
  for (const auto& a : file_.antennas) {
    if (a.serial == "12345") ind = &a;
  }
  ASSERT_NE(ind, nullptr);
  const FreqPattern& p = *ind->find("G01");
  EXPECT_TRUE(p.azi_m.empty());
  EXPECT_DOUBLE_EQ(pcv_m(p, 45.0 * kDegToRad, 1.0), 0.009);
  EXPECT_NEAR(pcv_m(p, 22.5 * kDegToRad, 1.0), 0.0045, 1e-15);
}

// Property: inside a cell the bilinear value lies between the corner values, and the
// surface is continuous across cell edges.
TEST_F(AntennaModel, PropertyBoundedAndContinuous) {
  const unsigned seed = std::random_device{}();
  std::cout << "PropertyBoundedAndContinuous seed=" << seed << "\n";
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> zen(0.0, 90.0), az(0.0, 360.0);
  const FreqPattern& p = *g1_;
  for (int i = 0; i < 1000; ++i) {
    const double z = zen(rng), a = az(rng);
    const std::size_t j = std::min<std::size_t>(static_cast<std::size_t>(z / 30.0), 2);
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(a / 120.0), 2);
    const double c[4] = {p.azi_m[k][j], p.azi_m[k][j + 1], p.azi_m[k + 1][j], p.azi_m[k + 1][j + 1]};
    const double v = pcv_m(p, z * kDegToRad, a * kDegToRad);
    EXPECT_GE(v, *std::min_element(c, c + 4) - 1e-15) << z << " " << a;
    EXPECT_LE(v, *std::max_element(c, c + 4) + 1e-15) << z << " " << a;
    const double eps = 1e-7;
    EXPECT_NEAR(pcv_m(p, z * kDegToRad, a * kDegToRad + eps * kDegToRad), v, 1e-9);
    EXPECT_NEAR(pcv_m(p, z * kDegToRad + eps * kDegToRad, a * kDegToRad), v, 1e-9);
  }
}

TEST_F(AntennaModel, LosCorrectionZenithHandCase) {
  FreqPattern p = *g1_;
  p.noazi_m[0] = 0.0007;
  for (auto& row : p.azi_m) row[0] = 0.0007;
  const gnss::Vec3 up(0.0, 0.0, 1.0);
  // zenith satellite: correction = -UP offset + pcv(zenith 0)
  EXPECT_NEAR(los_correction_m(p, up), -0.060 + 0.0007, 1e-15);
  EXPECT_NEAR(los_correction_m(p, up, PcvMode::Noazi), -0.060 + 0.0007, 1e-15);
  EXPECT_NEAR(los_correction_m(p, gnss::AzEl{1.0, 90.0 * kDegToRad}), -0.060 + 0.0007, 1e-15);
}

TEST_F(AntennaModel, LosCorrectionHorizonHandCases) {
  const FreqPattern& p = *g1_;  // PCO N=+1 mm, E=-2 mm, U=60 mm
  // due east on the horizon: -(E) + pcv(zen 90, az 90) = 2 mm + (3 + 0.75*(4-3)) mm
  EXPECT_NEAR(los_correction_m(p, gnss::Vec3(1.0, 0.0, 0.0)), 0.002 + 0.00375, 1e-15);
  // same with NOAZI: 2 mm + 3 mm
  EXPECT_NEAR(los_correction_m(p, gnss::Vec3(1.0, 0.0, 0.0), PcvMode::Noazi), 0.005, 1e-15);
  // due north on the horizon: -(N) + pcv(zen 90, az 0) = -1 mm + 3 mm
  EXPECT_NEAR(los_correction_m(p, gnss::Vec3(0.0, 1.0, 0.0)), 0.002, 1e-15);
  // non-unit input is normalised
  EXPECT_NEAR(los_correction_m(p, gnss::Vec3(0.0, 5.0, 0.0)), 0.002, 1e-15);
  // AzEl overload agrees
  EXPECT_NEAR(los_correction_m(p, gnss::AzEl{90.0 * kDegToRad, 0.0}), 0.002 + 0.00375, 1e-15);
}

// Property: the PCO part equals the actual range change from moving the phase centre by the
// offset, |sat - (arp + pco)| - |sat - arp|, for a far satellite (ANTEX 1.4 section 3).
TEST_F(AntennaModel, PropertyPcoPartIsRangeChange) {
  const unsigned seed = std::random_device{}();
  std::cout << "PropertyPcoPartIsRangeChange seed=" << seed << "\n";
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> az(0.0, 2.0 * gnss::kPi), el(0.0, 0.5 * gnss::kPi);
  const FreqPattern& p = *g1_;
  const gnss::Vec3 pco_enu(p.pco_neu_m.y(), p.pco_neu_m.x(), p.pco_neu_m.z());
  for (int i = 0; i < 200; ++i) {
    const gnss::AzEl ae{az(rng), el(rng)};
    const gnss::Vec3 e(std::cos(ae.el_rad) * std::sin(ae.az_rad), std::cos(ae.el_rad) * std::cos(ae.az_rad),
                       std::sin(ae.el_rad));
    const gnss::Vec3 sat = 2.0e7 * e;
    // |s - p| - |s| without cancellation: (p.p - 2 s.p) / (|s - p| + |s|)
    const double drange = (pco_enu.squaredNorm() - 2.0 * sat.dot(pco_enu)) / ((sat - pco_enu).norm() + sat.norm());
    const double pcv = pcv_m(p, 0.5 * gnss::kPi - ae.el_rad, ae.az_rad);
    EXPECT_NEAR(los_correction_m(p, e) - pcv, drange, 1e-9);
    EXPECT_NEAR(los_correction_m(p, ae), los_correction_m(p, e), 1e-12);
  }
}

TEST(AntexFreqCode, NativeCodes) {
  using namespace gnss::signals;
  EXPECT_EQ(antex_freq_code(kGpsL1CA), "G01");
  EXPECT_EQ(antex_freq_code(kGpsL2CL), "G02");
  EXPECT_EQ(antex_freq_code(kGpsL2CM), "G02");
  EXPECT_EQ(antex_freq_code(gnss::Signal{gnss::System::Gps, '5', 'Q'}), "G05");
  EXPECT_EQ(antex_freq_code(kGalE1B), "E01");
  EXPECT_EQ(antex_freq_code(kGalE1BC), "E01");
  EXPECT_EQ(antex_freq_code(kSbasL1), "S01");
  EXPECT_EQ(antex_freq_code(gnss::Signal{gnss::System::Glonass, '1', 'C'}), "R01");
  EXPECT_EQ(antex_freq_code(gnss::Signal{gnss::System::Qzss, '1', 'C'}), "J01");
}

TEST(AntexFreqCode, FallbackRule) {
  using namespace gnss::signals;
  EXPECT_EQ(antex_fallback_freq_code(kGalE1C), "G01");
  EXPECT_EQ(antex_fallback_freq_code(kSbasL1), "G01");
  EXPECT_EQ(antex_fallback_freq_code(gnss::Signal{gnss::System::Galileo, '5', 'Q'}), "G05");
  EXPECT_EQ(antex_fallback_freq_code(gnss::Signal{gnss::System::Glonass, '2', 'C'}), "G02");
  EXPECT_FALSE(antex_fallback_freq_code(kGpsL1CA).has_value());
  EXPECT_FALSE(antex_fallback_freq_code(gnss::Signal{gnss::System::Galileo, '6', 'C'}).has_value());
  EXPECT_FALSE(antex_fallback_freq_code(gnss::Signal{gnss::System::Galileo, '7', 'Q'}).has_value());
}

TEST_F(AntennaModel, FindPatternUsesFallbackAndSaysSo) {
  using namespace gnss::signals;
  const auto gps = find_pattern(*ant_, kGpsL1CA);
  EXPECT_EQ(gps.pattern, g1_);
  EXPECT_FALSE(gps.freq_fallback);
  const auto gal = find_pattern(*ant_, kGalE1B);
  EXPECT_EQ(gal.pattern, g1_);
  EXPECT_TRUE(gal.freq_fallback);
  const auto sbas = find_pattern(*ant_, kSbasL1);
  EXPECT_EQ(sbas.pattern, g1_);
  EXPECT_TRUE(sbas.freq_fallback);
  const auto l2 = find_pattern(*ant_, kGpsL2CL);
  ASSERT_NE(l2.pattern, nullptr);
  EXPECT_EQ(l2.pattern->freq_code, "G02");
  EXPECT_EQ(find_pattern(*ant_, gnss::Signal{gnss::System::Gps, '5', 'Q'}).pattern, nullptr);
  EXPECT_EQ(to_string(PcvMode::Noazi), "noazi");
}

}  // namespace
}  // namespace ldrn::antex
