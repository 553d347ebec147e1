// Hot re-acquisition's prediction and narrow search (receiver.hpp ReacquisitionOptions:
// predicted_code_phase_samples, code_phase_offset_samples, narrow_periods; the Acquirer's code
// window): the code phase predicted from a transmit time is where an FFT search of a synthetic
// signal with that transmit time finds the code (a wrong sign or a T/2 wrap fails it), and a
// window around it finds a signal too weak for the whole grid's threshold.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/gnss/constants.hpp"
#include "common/sdr/acquisition.hpp"
#include "common/sdr/codes.hpp"
#include "common/sdr/receiver/receiver.hpp"

namespace ldrn::sdr {
namespace {
using cf = std::complex<float>;

constexpr double kFs = 2.1e6;
constexpr double kT = 1e-3;

// GPS L1 C/A of PRN 7 at C/N0 cn0_dbhz whose code epochs (transmit time a multiple of 1 ms)
// arrive at samples delay + k · 2100; unit-variance noise per component.
std::vector<cf> ca_signal(int delay, double fd_hz, double cn0_dbhz, size_t n, uint32_t seed) {
  const auto c = *gps_ca_code(7);
  std::mt19937 rng(seed);
  std::normal_distribution<float> nd(0, 1);
  const double a = std::sqrt(2.0 / kFs * std::pow(10.0, cn0_dbhz / 10));
  std::vector<cf> x(n);
  for (size_t k = 0; k < n; ++k) {
    const double t = (static_cast<double>(k) - delay) / kFs;
    const auto chip = static_cast<long>(std::floor(t * 1.023e6));
    const double v = c[static_cast<size_t>(((chip % 1023) + 1023) % 1023)];
    const double ph = 2 * gnss::kPi * fd_hz * static_cast<double>(k) / kFs;
    x[k] = cf(static_cast<float>(a * v * std::cos(ph)) + nd(rng), static_cast<float>(a * v * std::sin(ph)) + nd(rng));
  }
  return x;
}

// The transmit time of the signal arriving at sample 0 when a code epoch arrives at `delay`.
gnss::GpsTime t_tx_at_sample0(int delay) { return gnss::GpsTime::from_week_tow(2300, 345600.0 - delay / kFs); }

TEST(ReacquisitionWindow, ThePredictedCodePhaseIsWhereTheSearchFindsTheCode) {
  for (const int delay : {0, 1, 630, 1049, 1050, 1051, 1470, 2099}) {
    const double p = predicted_code_phase_samples(t_tx_at_sample0(delay), kT, kFs, 2100.0);
    EXPECT_NEAR(code_phase_offset_samples(p, delay, 2100.0), 0.0, 1e-3) << delay;  // 0.5 ns
    EXPECT_GE(p, 0.0);
    EXPECT_LT(p, 2100.0);
  }
  // Against the acquisition's own convention (code_phase_samples: where the code starts).
  const int delay = 1470;
  const auto x = ca_signal(delay, 1234.0, 45.0, 21000, 3);
  AcqOptions o;
  o.sample_rate_hz = kFs;
  o.doppler_center_hz = 1234.0;
  o.doppler_max_hz = 0.0;
  auto acq = Acquirer::create({gnss::System::Gps, 7}, gnss::signals::kGpsL1CA, o);
  ASSERT_TRUE(acq);
  const auto r = acq->search(x);
  ASSERT_TRUE(r);
  const double p = predicted_code_phase_samples(t_tx_at_sample0(delay), kT, kFs, acq->period_samples());
  EXPECT_LE(code_phase_offset_samples(r->code_phase_samples, p, acq->period_samples()), 1.0);
  // Half a period off (the wrong rounding of t_tx) is far outside a 5-chip window.
  const double wrong = predicted_code_phase_samples(t_tx_at_sample0(delay) + 0.5e-3, kT, kFs, 2100.0);
  EXPECT_GT(code_phase_offset_samples(r->code_phase_samples, wrong, 2100.0), 1000.0);
}

TEST(ReacquisitionWindow, OffsetsWrapTheShortWayRound) {
  EXPECT_DOUBLE_EQ(code_phase_offset_samples(2.0, 2098.0, 2100.0), 4.0);
  EXPECT_DOUBLE_EQ(code_phase_offset_samples(2098.0, 2.0, 2100.0), 4.0);
  EXPECT_DOUBLE_EQ(code_phase_offset_samples(1000.0, 1010.0, 2100.0), 10.0);
  EXPECT_DOUBLE_EQ(code_phase_offset_samples(0.0, 1050.0, 2100.0), 1050.0);
}

TEST(ReacquisitionWindow, NarrowPeriodsFollowTheIntegrationTimeWithinTheRetention) {
  ReacquisitionOptions ro;
  ro.narrow_integration_s = 0.04;
  ro.narrow_max_periods = 40;
  EXPECT_EQ(narrow_periods(ro, 10, 1e-3), 40);   // C/A, SBAS
  EXPECT_EQ(narrow_periods(ro, 10, 4e-3), 10);   // E1: 40 ms
  EXPECT_EQ(narrow_periods(ro, 10, 20e-3), 10);  // L2 CM: the policy's 10, 0.2 s
  EXPECT_EQ(narrow_periods(ro, 20, 20e-3), 10);  // ... never beyond 0.2 s of samples
  ro.narrow_integration_s = 0.1;
  EXPECT_EQ(narrow_periods(ro, 10, 1e-3), 40);   // narrow_max_periods
  ro.narrow_max_periods = 200;
  EXPECT_EQ(narrow_periods(ro, 10, 1e-3), 100);
  ro.narrow_integration_s = 0.001;
  EXPECT_EQ(narrow_periods(ro, 10, 1e-3), 10);   // at least the policy's count
}

// 34 dB-Hz: the whole grid's peak (10 periods, 2100 cells) stays below the hot threshold 7, the
// window's (40 periods, ±5 chips) passes 2.5 in every seed; the same window where there is no
// signal stays below 2.5, and a window covering the whole period is the whole-grid search.
TEST(ReacquisitionWindow, AWindowFindsAWeakSignalTheWholeGridMisses) {
  const int delay = 777;
  const double half = 5.0 / 1.023e6 * kFs;
  int found = 0, whole_found = 0, empty_passed = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    const auto x = ca_signal(delay, -2500.0, 34.0, 84000, seed);
    AcqOptions o;
    o.sample_rate_hz = kFs;
    o.doppler_center_hz = -2500.0 + 40.0;  // a prediction 40 Hz off
    o.doppler_max_hz = 0.0;
    auto acq = Acquirer::create({gnss::System::Gps, 7}, gnss::signals::kGpsL1CA, o);
    ASSERT_TRUE(acq);
    const auto whole = acq->search(x);  // 10 periods
    ASSERT_TRUE(whole);
    whole_found += whole->peak_metric >= 7.0;
    EXPECT_DOUBLE_EQ(whole->grid_peak_metric, whole->peak_metric);
    ASSERT_TRUE(acq->set_noncoherent(40).ok());
    ASSERT_TRUE(acq->set_code_window(CodeWindow{delay + 3.0, half}).ok());
    const auto w = acq->search(x);
    ASSERT_TRUE(w);
    if (w->peak_metric >= 2.5) {
      ++found;
      EXPECT_LE(code_phase_offset_samples(w->code_phase_samples, delay, 2100.0), 1.0);
    }
    EXPECT_LE(w->peak_metric, w->grid_peak_metric);
    ASSERT_TRUE(acq->set_code_window(CodeWindow{delay + 1050.0, half}).ok());
    const auto e = acq->search(x);
    ASSERT_TRUE(e);
    empty_passed += e->peak_metric >= 2.5;
    ASSERT_TRUE(acq->set_code_window(CodeWindow{0.0, 1050.0}).ok());
    const auto all = acq->search(x);
    ASSERT_TRUE(acq->set_code_window(std::nullopt).ok());
    const auto none = acq->search(x);
    ASSERT_TRUE(all && none);
    EXPECT_DOUBLE_EQ(all->peak_metric, none->peak_metric);
    EXPECT_DOUBLE_EQ(all->code_phase_samples, none->code_phase_samples);
  }
  std::printf("34 dB-Hz, 8 seeds: whole grid >= 7: %d, window >= 2.5: %d, empty window >= 2.5: %d\n", whole_found, found,
              empty_passed);
  EXPECT_EQ(whole_found, 0);
  EXPECT_EQ(found, 8);
  EXPECT_EQ(empty_passed, 0);
}

TEST(ReacquisitionWindow, BadWindowsAreErrors) {
  AcqOptions o;
  o.sample_rate_hz = kFs;
  auto acq = Acquirer::create({gnss::System::Gps, 7}, gnss::signals::kGpsL1CA, o);
  ASSERT_TRUE(acq);
  EXPECT_FALSE(acq->set_code_window(CodeWindow{0.0, -1.0}).ok());
  EXPECT_FALSE(acq->set_code_window(CodeWindow{std::nan(""), 1.0}).ok());
  EXPECT_FALSE(acq->set_noncoherent(0).ok());
}

}  // namespace
}  // namespace ldrn::sdr
