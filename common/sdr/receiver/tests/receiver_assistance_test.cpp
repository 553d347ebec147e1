// Receiver::add_assistance: assistance without an ionosphere model (a rover's network store
// before any arrived) keeps the model the receiver has; one with a model replaces it. A rover
// without a known position (ReceiverOptions::approx_position_ecef_m, AcquisitionPolicy::
// assist_from_own_fix) searches only the satellites its ephemerides put above its horizon.
#include <gtest/gtest.h>

#include <random>

#include "common/gnss/constants.hpp"
#include "common/nav/rinex_nav.hpp"
#include "common/sdr/receiver/receiver.hpp"

namespace ldrn::sdr {
namespace {

nav::KlobucharCoeffs klobuchar(double a0) {
  nav::KlobucharCoeffs k;
  k.alpha[0] = a0;
  k.beta[0] = 1e5;
  k.valid = true;
  return k;
}

TEST(ReceiverAssistance, AStoreWithoutAnIonosphereModelKeepsTheReceiversOne) {
  auto rx = Receiver::create({BandConfig{}}, ReceiverOptions{});
  ASSERT_TRUE(rx.ok()) << rx.error().message();
  nav::NavStore with;
  with.set_klobuchar(klobuchar(1e-8));
  (*rx)->add_assistance(with);
  ASSERT_TRUE((*rx)->nav().klobuchar().valid);
  const nav::NavStore without;  // no model: valid = false
  (*rx)->add_assistance(without);
  EXPECT_TRUE((*rx)->nav().klobuchar().valid);
  EXPECT_DOUBLE_EQ((*rx)->nav().klobuchar().alpha[0], 1e-8);
  nav::NavStore newer;
  newer.set_klobuchar(klobuchar(2e-8));
  (*rx)->add_assistance(newer);
  EXPECT_DOUBLE_EQ((*rx)->nav().klobuchar().alpha[0], 2e-8);
}

// Noise only (nothing is found: every search fails), 0.5 s of 4 Msps in 20 ms blocks: enough
// for every GPS PRN to be searched once (2 searches per block). Returns the searches made.
gnss::Vec3 ecef_from_geodetic_deg(double lat_deg, double lon_deg) {
  return gnss::ecef_from_geodetic({lat_deg * gnss::kDegToRad, lon_deg * gnss::kDegToRad, 0.0});
}

int64_t searches_on_noise(const ReceiverOptions& opt) {
  nav::NavStore store;
  const auto nf = nav::read_nav(std::string(LDRN_SOURCE_DIR) + "/sim/data/SEPT1890.23P");
  EXPECT_TRUE(nf.ok());
  if (nf) nav::load_into(store, *nf);
  BandConfig band;
  band.start_time = gnss::GpsTime::from_week_tow(2269, 534600.0);  // inside the file's ephemerides
  auto rx = Receiver::create({band}, opt);
  EXPECT_TRUE(rx.ok()) << rx.error().message();
  if (!rx) return -1;
  (*rx)->add_assistance(store);
  std::mt19937 gen(7);
  std::normal_distribution<double> noise(0.0, 20.0);
  const int64_t block = 80000;  // 20 ms
  std::vector<std::complex<int16_t>> x(static_cast<size_t>(block));
  for (int64_t k = 0; k < 25; ++k) {
    for (auto& v : x) v = {static_cast<int16_t>(std::lround(noise(gen))), static_cast<int16_t>(std::lround(noise(gen)))};
    EXPECT_TRUE((*rx)->push(0, k * block, x).ok());
  }
  EXPECT_EQ((*rx)->diagnostics().acquisitions, 0);
  return (*rx)->diagnostics().searches;
}

TEST(ReceiverAssistance, ARoverWithARoughPositionSearchesOnlyTheSatellitesAboveItsHorizon) {
  ReceiverOptions opt;
  opt.max_channels_per_band = 12;
  const int64_t cold = searches_on_noise(opt);
  EXPECT_EQ(cold, 32);  // every GPS PRN once, cold
  // 0 N 170 E, tens of km off (the bench's rover: 11 of the file's 17 GPS satellites below it).
  opt.approx_position_ecef_m = ecef_from_geodetic_deg(0.9, 170.1);
  const int64_t assisted = searches_on_noise(opt);
  EXPECT_GT(assisted, 0);
  EXPECT_LT(assisted, 17);  // at most the listed satellites; the unlisted PRNs wait, the ones below are not searched
  opt.acquisition.assist_from_own_fix = true;  // no fix on noise: the rough position still assists
  EXPECT_EQ(searches_on_noise(opt), assisted);
  opt.approx_position_ecef_m.reset();  // neither fix nor rough position: cold
  EXPECT_EQ(searches_on_noise(opt), cold);
  opt.position_ecef_m = ecef_from_geodetic_deg(0.9, 170.1);  // a known position assists as the rough one
  EXPECT_EQ(searches_on_noise(opt), assisted);
}

}  // namespace
}  // namespace ldrn::sdr
