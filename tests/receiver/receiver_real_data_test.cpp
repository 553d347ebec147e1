// The receiver on real recordings (../shared/data, skipped when absent): PocketSDR's L1 and L2
// captures (4 Msps int8, IF 0, 500 ms, same instant). Expected satellites and Dopplers from the
// data folder's own FFT acquisition (acq_L1_4MHz.txt: PRN 26 -750 Hz, 31 +250, 29 +2250,
// 16 -2500, 32 +3250, bins of 250 Hz); the recordings are too short for bit synchronisation, so
// "in lock" is the phase-lock statistic.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>

#include "common/sdr/io/sample_source.hpp"
#include "common/sdr/receiver/receiver.hpp"

namespace ldrn {
namespace {

std::string shared(const std::string& rel) {
  const char* d = std::getenv("LDRN_SHARED_DATA");
  std::string p = std::string(d ? d : "../shared/data") + "/" + rel;
  return std::filesystem::exists(p) ? p : std::string();
}

// slice_points: searches in slices (as on a paced source, Shedding::search_slice_points), pushed
// in 2 ms blocks; none: whole searches, 20 ms blocks.
std::map<int, sdr::ChannelStatus> run(const std::string& path, double centre_hz, const gnss::Signal& sig,
                                      std::optional<int64_t> slice_points = std::nullopt) {
  auto src = sdr::io::open_raw_file(path, {sdr::io::SampleType::kCi8, 4e6});
  EXPECT_TRUE(src.ok());
  sdr::ReceiverOptions o;
  o.signals = {sig};
  if (sig.band == '2') o.acquisition.noncoherent = 5;  // 100 ms of CM
  auto rx = sdr::Receiver::create({sdr::BandConfig{4e6, centre_hz, std::nullopt}}, o);
  EXPECT_TRUE(rx.ok());
  if (slice_points) (*rx)->set_shedding(sdr::Shedding{false, std::nullopt, slice_points});
  std::vector<std::complex<int16_t>> b;
  for (;;) {
    auto r = (*src)->next_block(slice_points ? 8000 : 80000, b);
    EXPECT_TRUE(r.ok());
    if (!r.ok() || !r->has_value()) break;
    EXPECT_TRUE((*rx)->push(0, (*r)->first_sample_index, b).ok());
  }
  std::map<int, sdr::ChannelStatus> m;
  for (const auto& c : (*rx)->channels()) m[c.sat.prn] = c;
  return m;
}

TEST(ReceiverRealData, PocketSdrL1CaSatellitesPhaseLockedToTheEnd) {
  const auto p = shared("if_pocketsdr_samples/L1_20211202_084700_4MHz_IQ.bin");
  if (p.empty()) GTEST_SKIP() << "shared data if_pocketsdr_samples absent";
  const auto ch = run(p, 1575.42e6, gnss::signals::kGpsL1CA);
  const std::map<int, double> expected{{26, -750}, {31, 250}, {29, 2250}, {16, -2500}, {32, 3250}};
  for (const auto& [prn, fd] : expected) {
    ASSERT_TRUE(ch.count(prn)) << "PRN " << prn << " not acquired";
    const auto& c = ch.at(prn);
    std::printf("G%02d: %s C/N0 %.1f dB-Hz s_theta %.3f Doppler %+.1f Hz\n", prn, sdr::to_string(c.state),
                c.cn0_dbhz.value_or(0), c.lock_stat.value_or(0), c.doppler_hz);
    EXPECT_TRUE(c.phase_locked) << "PRN " << prn;
    EXPECT_NEAR(c.doppler_hz, fd, 150.0) << "PRN " << prn;  // a bin of 250 Hz, refined by the loops
    ASSERT_TRUE(c.cn0_dbhz);
    EXPECT_GT(*c.cn0_dbhz, 33.0) << "PRN " << prn;
    EXPECT_LT(*c.cn0_dbhz, 55.0) << "PRN " << prn;
  }
}

// Searches in slices of 20 C/A bins per 2 ms block: the same satellites acquired, at their
// Dopplers and C/N0. (Not "locked at the end": one search per 3 blocks sweeps the 32 PRNs in
// 0.2 s, later than two whole searches per block, and 0.5 s of recording leaves the last ones
// mid pull-in.)
TEST(ReceiverRealData, PocketSdrL1CaSlicedSearchesFindTheSameSatellites) {
  const auto p = shared("if_pocketsdr_samples/L1_20211202_084700_4MHz_IQ.bin");
  if (p.empty()) GTEST_SKIP() << "shared data if_pocketsdr_samples absent";
  const auto ch = run(p, 1575.42e6, gnss::signals::kGpsL1CA, 20 * 40000);
  const std::map<int, double> expected{{26, -750}, {31, 250}, {29, 2250}, {16, -2500}, {32, 3250}};
  for (const auto& [prn, fd] : expected) {
    ASSERT_TRUE(ch.count(prn)) << "PRN " << prn << " not acquired";
    const auto& c = ch.at(prn);
    std::printf("G%02d: %s C/N0 %.1f dB-Hz s_theta %.3f Doppler %+.1f Hz\n", prn, sdr::to_string(c.state),
                c.cn0_dbhz.value_or(0), c.lock_stat.value_or(0), c.doppler_hz);
    EXPECT_NEAR(c.doppler_hz, fd, 150.0) << "PRN " << prn;
    ASSERT_TRUE(c.cn0_dbhz);
    EXPECT_GT(*c.cn0_dbhz, 30.0) << "PRN " << prn;
  }
}

TEST(ReceiverRealData, PocketSdrL2cmDopplersScaleFromL1) {
  const auto p1 = shared("if_pocketsdr_samples/L1_20211202_084700_4MHz_IQ.bin");
  const auto p2 = shared("if_pocketsdr_samples/L2_20211202_084700_4MHz_IQ.bin");
  if (p1.empty() || p2.empty()) GTEST_SKIP() << "shared data if_pocketsdr_samples absent";
  const auto l1 = run(p1, 1575.42e6, gnss::signals::kGpsL1CA);
  const auto l2 = run(p2, 1227.6e6, gnss::signals::kGpsL2CM);
  // A satellite locked on both bands: its L2 Doppler is its L1 Doppler x f_L2 / f_L1 (the same
  // line-of-sight velocity; the front end's clock error scales the same way).
  int both = 0;
  for (const auto& [prn, c2] : l2) {
    if (!c2.phase_locked || !l1.count(prn) || !l1.at(prn).phase_locked) continue;
    ++both;
    const double predicted = l1.at(prn).doppler_hz * 1227.6 / 1575.42;
    std::printf("G%02d L2 CM Doppler %+.1f Hz, from L1 %+.1f Hz\n", prn, c2.doppler_hz, predicted);
    EXPECT_NEAR(c2.doppler_hz, predicted, 30.0) << "PRN " << prn;
  }
  EXPECT_GE(both, 2);
}

}  // namespace
}  // namespace ldrn
