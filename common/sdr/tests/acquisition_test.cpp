#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <set>

#include "common/gnss/constants.hpp"
#include "common/sdr/acquisition.hpp"
#include "common/sdr/codes.hpp"

namespace sig = ldrn::gnss::signals;

namespace ldrn::sdr {
namespace {
using cf = std::complex<float>;

std::string shared(const std::string& rel) {
  const char* d = std::getenv("LDRN_SHARED_DATA");
  std::string p = std::string(d ? d : "../shared/data") + "/" + rel;
  return std::filesystem::exists(p) ? p : std::string();
}

// Synthetic C/A signal: known delay/Doppler, noise at C/N0 45 dB-Hz.
TEST(Acquisition, SyntheticCaKnownAnswer) {
  const double fs = 4e6, fd = 1234.0, cn0 = 45;
  const int delay = 1711;
  auto c = *gps_ca_code(7);
  std::mt19937 rng(5);
  std::normal_distribution<float> nd(0, 1);
  const double a = std::sqrt(2.0 / fs * std::pow(10.0, cn0 / 10));
  std::vector<cf> x(40000);
  for (size_t k = 0; k < x.size(); ++k) {
    const double t = (static_cast<double>(k) - delay) / fs;
    const auto chip = static_cast<long>(std::floor(t * 1.023e6));
    const double v = c[static_cast<size_t>(((chip % 1023) + 1023) % 1023)];
    const double ph = 2 * gnss::kPi * fd * static_cast<double>(k) / fs;
    x[k] = cf(static_cast<float>(a * v * std::cos(ph)) + nd(rng), static_cast<float>(a * v * std::sin(ph)) + nd(rng));
  }
  AcqOptions o;
  o.sample_rate_hz = fs;
  auto acq = Acquirer::create({gnss::System::Gps, 7}, sig::kGpsL1CA, o);
  ASSERT_TRUE(acq);
  auto r = acq->search(x);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->doppler_hz, fd, 250);
  EXPECT_NEAR(r->code_phase_samples, delay % 4000, 2);
  EXPECT_GT(r->peak_metric, 20);
  // wrong PRN: no peak
  auto wrong = Acquirer::create({gnss::System::Gps, 8}, sig::kGpsL1CA, o)->search(x);
  EXPECT_LT(wrong->peak_metric, 6);
}

TEST(Acquisition, UnknownPrnIsAnError) {
  EXPECT_FALSE(Acquirer::create({gnss::System::Gps, 99}, sig::kGpsL1CA, {}));
  EXPECT_FALSE(Acquirer::create({gnss::System::Galileo, 51}, sig::kGalE1B, {}));
  AcqOptions bad;
  bad.doppler_step_hz = 0;
  EXPECT_FALSE(Acquirer::create({gnss::System::Gps, 1}, sig::kGpsL1CA, bad));
  bad = {};
  bad.sample_rate_hz = 1e6;
  EXPECT_FALSE(Acquirer::create({gnss::System::Gps, 1}, sig::kGpsL1CA, bad));
  // CL alone has no 20 ms period to search; 2X searches CM
  auto cl = Acquirer::create({gnss::System::Gps, 1}, sig::kGpsL2CL, {});
  ASSERT_FALSE(cl);
  EXPECT_NE(cl.error().message().find("G01:2L"), std::string::npos) << cl.error().message();
  auto cml = Acquirer::create({gnss::System::Gps, 1}, sig::kGpsL2CML, {});
  ASSERT_TRUE(cml);
  EXPECT_DOUBLE_EQ(cml->code_period_s(), 20e-3);
  EXPECT_FALSE(Acquirer::create({gnss::System::Gps, 1}, sig::kGalE1B, {}));  // system mismatch
}

TEST(Acquisition, GnssSdrSyntheticGpsL1) {
  auto p = shared("if_gnss-sdr_signal_samples/GPS_L1_CA_ID_1_Fs_4Msps_2ms.dat");
  if (p.empty()) GTEST_SKIP() << "shared data if_gnss-sdr_signal_samples absent";
  auto x = *read_cf32(p);
  AcqOptions o;
  o.noncoherent = 2;
  auto r = *Acquirer::create({gnss::System::Gps, 1}, sig::kGpsL1CA, o)->search(x);
  EXPECT_NEAR(r.doppler_hz, 1680, 250);
  EXPECT_NEAR(r.code_phase_samples, 524, 3);  // analysis.txt: delay 131 us = 524 samples
  EXPECT_GT(r.peak_metric, 10);
}

TEST(Acquisition, GnssSdrSyntheticGalileoE1) {
  auto p = shared("if_gnss-sdr_signal_samples/Galileo_E1_ID_1_Fs_4Msps_8ms.dat");
  if (p.empty()) GTEST_SKIP() << "shared data if_gnss-sdr_signal_samples absent";
  auto x = *read_cf32(p);
  AcqOptions o;
  o.noncoherent = 2;
  o.doppler_step_hz = 125;
  auto r = *Acquirer::create({gnss::System::Galileo, 1}, sig::kGalE1BC, o)->search(x);
  // analysis.txt: Doppler 632 Hz, delay 0.73 ms = 2920 samples (sign of the Doppler per the
  // manifest's observation for the GPS file: the generator's convention is the opposite)
  EXPECT_NEAR(std::abs(r.doppler_hz), 632, 125);
  EXPECT_NEAR(r.code_phase_samples, 2920, 3);
  EXPECT_GT(r.peak_metric, 5);
}

TEST(Acquisition, PocketSdrRealL1GpsSatellites) {
  auto p = shared("if_pocketsdr_samples/L1_20211202_084700_4MHz_IQ.bin");
  if (p.empty()) GTEST_SKIP() << "shared data if_pocketsdr_samples absent";
  auto x = *read_ci8(p, 40000);
  // acq_L1_4MHz.txt: PRN 26 (-750 Hz), 31 (+250), 29 (+2250), 16 (-2500), 32 (+3250)
  const std::pair<int, double> expected[] = {{26, -750}, {31, 250}, {29, 2250}, {16, -2500}, {32, 3250}};
  AcqOptions o;
  for (auto [prn, fd] : expected) {
    auto r = *Acquirer::create({gnss::System::Gps, prn}, sig::kGpsL1CA, o)->search(x);
    EXPECT_NEAR(r.doppler_hz, fd, 250) << "PRN " << prn;
    EXPECT_GT(r.peak_metric, 10) << "PRN " << prn;
  }
  // an absent satellite stays low
  auto r = *Acquirer::create({gnss::System::Gps, 1}, sig::kGpsL1CA, o)->search(x);
  EXPECT_LT(r.peak_metric, 6);
}

TEST(Acquisition, PocketSdrRealL2cCm) {
  auto p = shared("if_pocketsdr_samples/L2_20211202_084700_4MHz_IQ.bin");
  if (p.empty()) GTEST_SKIP() << "shared data if_pocketsdr_samples absent";
  auto x = *read_ci8(p, 4 * 80000);
  // L2C satellites of the L1 set (IIR-M/IIF/III), Doppler scaled by 1227.6/1575.42 from L1
  const std::pair<int, double> cands[] = {{26, -750}, {31, 250}, {29, 2250}, {32, 3250}};
  AcqOptions o;
  o.noncoherent = 4;
  o.doppler_step_hz = 25;
  o.doppler_max_hz = 300;
  int found = 0;
  for (auto [prn, fd1] : cands) {
    o.doppler_center_hz = std::round(fd1 * 1227.6 / 1575.42 / 25) * 25;
    auto r = *Acquirer::create({gnss::System::Gps, prn}, sig::kGpsL2CM, o)->search(x);
    std::printf("L2C CM PRN %d: peak/mean %.1f doppler %+.0f Hz code phase %.1f chips\n", prn, r.peak_metric, r.doppler_hz,
                r.code_phase_chips);
    if (r.peak_metric > 8) ++found;
  }
  EXPECT_GE(found, 2);
}

// A search in slices of a few Doppler bins (a paced receiver's bounded work per block) gives the
// search()'s result exactly: real L1 C/A (present and absent PRNs, an off-grid assisted centre
// with an IF) and the gnss-sdr E1 B+C file.
TEST(Acquisition, SlicedSearchEqualsTheWholeSearch) {
  auto p = shared("if_pocketsdr_samples/L1_20211202_084700_4MHz_IQ.bin");
  if (p.empty()) GTEST_SKIP() << "shared data if_pocketsdr_samples absent";
  const auto x = *read_ci8(p, 40000);
  AcqOptions cold;
  AcqOptions assisted;
  assisted.doppler_center_hz = -733.0;
  assisted.doppler_max_hz = 800.0;
  assisted.if_hz = 1250.0;
  const auto same = [](const AcqResult& a, const AcqResult& b) {
    return a.peak_metric == b.peak_metric && a.doppler_hz == b.doppler_hz && a.code_phase_samples == b.code_phase_samples;
  };
  for (const auto& o : {cold, assisted})
    for (int prn : {26, 31, 1}) {
      auto acq = Acquirer::create({gnss::System::Gps, prn}, sig::kGpsL1CA, o);
      ASSERT_TRUE(acq.ok());
      const auto whole = *acq->search(x);
      for (int slice : {1, 3, 40}) {
        ASSERT_TRUE(acq->begin_search(x).ok());
        std::optional<AcqResult> r;
        int calls = 0;
        while (!(r = acq->step_search(slice))) {
          ASSERT_TRUE(acq->searching());
          ++calls;
        }
        EXPECT_FALSE(acq->searching());
        const int bins = 2 * static_cast<int>(o.doppler_max_hz / o.doppler_step_hz) + 1;
        EXPECT_EQ(calls + 1, (bins + slice - 1) / slice) << "slice " << slice;
        EXPECT_TRUE(same(*r, whole)) << "PRN " << prn << " slice " << slice << ": " << r->peak_metric << " vs " << whole.peak_metric;
      }
    }
  auto e1 = shared("if_gnss-sdr_signal_samples/Galileo_E1_ID_1_Fs_4Msps_8ms.dat");
  if (e1.empty()) return;
  const auto xe = *read_cf32(e1);
  AcqOptions o;
  o.noncoherent = 2;
  auto acq = Acquirer::create({gnss::System::Galileo, 1}, sig::kGalE1BC, o);
  ASSERT_TRUE(acq.ok());
  EXPECT_EQ(acq->points_per_bin(), 16000 * 2 * 2);  // 4 ms at 4 Msps, 2 periods, B and C
  const auto whole = *acq->search(xe);
  ASSERT_TRUE(acq->begin_search(xe).ok());
  std::optional<AcqResult> r;
  while (!(r = acq->step_search(2))) {
  }
  EXPECT_TRUE(same(*r, whole));
}

// One Acquirer whose window moves (the receiver's hot re-acquisition) gives what a new Acquirer
// with that window gives, bit for bit; a bad window or one during a sliced search is refused.
TEST(Acquisition, AMovedWindowEqualsANewAcquirer) {
  auto p = shared("if_pocketsdr_samples/L1_20211202_084700_4MHz_IQ.bin");
  if (p.empty()) GTEST_SKIP() << "shared data if_pocketsdr_samples absent";
  const auto x = *read_ci8(p, 40000);
  AcqOptions o;
  o.if_hz = 1250.0;
  auto moved = Acquirer::create({gnss::System::Gps, 26}, sig::kGpsL1CA, o);
  ASSERT_TRUE(moved.ok());
  // PRN 26 is at about -750 Hz of the file's centre (acq_L1_4MHz.txt), i.e. about -2000 Hz with
  // this IF of 1250 Hz: one bin on it, one bin off it, a narrow window around it.
  for (const auto& [centre, half] : {std::pair{-1983.0, 0.0}, std::pair{4000.0, 0.0}, std::pair{-1900.0, 500.0}}) {
    ASSERT_TRUE(moved->set_doppler_window(centre, half).ok());
    AcqOptions n = o;
    n.doppler_center_hz = centre;
    n.doppler_max_hz = half;
    const auto a = *moved->search(x);
    const auto b = *Acquirer::create({gnss::System::Gps, 26}, sig::kGpsL1CA, n)->search(x);
    EXPECT_EQ(a.peak_metric, b.peak_metric) << centre;
    EXPECT_EQ(a.doppler_hz, b.doppler_hz) << centre;
    EXPECT_EQ(a.code_phase_samples, b.code_phase_samples) << centre;
  }
  const auto on = *moved->search(x);  // the last window holds the signal
  EXPECT_GT(on.peak_metric, 10);
  EXPECT_NEAR(on.doppler_hz, -2000.0, 250.0);
  EXPECT_FALSE(moved->set_doppler_window(0.0, -1.0).ok());
  EXPECT_FALSE(moved->set_doppler_window(0.0, 250.0 * 2001).ok());
  ASSERT_TRUE(moved->begin_search(x).ok());
  EXPECT_FALSE(moved->set_doppler_window(0.0, 0.0).ok());
  while (!moved->step_search(1)) {
  }
  EXPECT_TRUE(moved->set_doppler_window(0.0, 0.0).ok());
}

TEST(Acquisition, ASlicedSearchNeedsOneCodePeriod) {
  auto acq = Acquirer::create({gnss::System::Gps, 1}, sig::kGpsL1CA, AcqOptions{});
  ASSERT_TRUE(acq.ok());
  std::vector<cf> few(100);
  EXPECT_FALSE(acq->begin_search(few).ok());
  EXPECT_FALSE(acq->searching());
  EXPECT_FALSE(acq->step_search(5));
}

}  // namespace
}  // namespace ldrn::sdr

namespace ldrn::sdr {
namespace {

// The hot re-acquisition's narrow threshold (receiver.hpp ReacquisitionOptions::narrow_threshold,
// narrow_integration_s 40 ms, ±5 chips) on real noise and real cross-correlations: the PocketSDR
// L1 file (4 Msps, 0.5 s). Every PRN not in view, searched over the whole grid (±5 kHz, 250-Hz
// bins, every code phase: 164000 cells, a superset of any window) at 40 periods, stays below
// 4.5 (measured 4.18: white noise alone would peak near 2.1, so the default threshold is 4, not
// 2.5); each satellite in view, windowed at its own code phase, is above 6 (the weakest, G18 at
// 33.7 dB-Hz in the receiver: 7.05).
TEST(Acquisition, PocketSdrRealNarrowWindowThreshold) {
  auto p = shared("if_pocketsdr_samples/L1_20211202_084700_4MHz_IQ.bin");
  if (p.empty()) GTEST_SKIP() << "shared data if_pocketsdr_samples absent";
  const auto x = *read_ci8(p, 4 * 40000);
  const double half = 5.0 / 1.023e6 * 4e6;
  AcqOptions o;
  o.noncoherent = 40;
  const std::set<int> in_view{16, 18, 26, 29, 31, 32};
  double noise_max = 0;
  int above_3 = 0;  // PRNs whose grid reaches 3 somewhere
  for (int prn = 1; prn <= 32; ++prn) {
    if (in_view.count(prn)) continue;
    const auto r = Acquirer::create({gnss::System::Gps, prn}, sig::kGpsL1CA, o)->search(x);
    ASSERT_TRUE(r);
    noise_max = std::max(noise_max, r->grid_peak_metric);
    above_3 += r->grid_peak_metric >= 3.0;
  }
  o.doppler_max_hz = 0.0;
  double weakest = 1e9;
  for (int prn : in_view) {
    AcqOptions full;
    full.sample_rate_hz = 4e6;
    const auto r = *Acquirer::create({gnss::System::Gps, prn}, sig::kGpsL1CA, full)->search(x);
    auto acq = Acquirer::create({gnss::System::Gps, prn}, sig::kGpsL1CA, o);
    ASSERT_TRUE(acq->set_doppler_window(r.doppler_hz, 0.0).ok());
    ASSERT_TRUE(acq->set_code_window(CodeWindow{r.code_phase_samples + 7.0, half}).ok());
    const auto w = *acq->search(x);
    EXPECT_LE(std::abs(w.code_phase_samples - r.code_phase_samples), 2.0) << prn;
    weakest = std::min(weakest, w.peak_metric);
  }
  std::printf("absent PRNs, whole grid at 40 periods: max %.2f, %d of 26 grids reach 3; in view: weakest %.2f\n", noise_max,
              above_3, weakest);
  EXPECT_LT(noise_max, 4.5);
  EXPECT_GT(weakest, 6.0);
}

}  // namespace
}  // namespace ldrn::sdr
