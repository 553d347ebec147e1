#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include <nlohmann/json.hpp>

#include "common/nav/codecs/lnav.hpp"
#include "common/nav/rinex_nav.hpp"
#include "common/sdr/acquisition.hpp"
#include "common/sdr/codes.hpp"
#include "sim/ifgen/ifgen.hpp"
#include "sim/ifgen/linear_source.hpp"
#include "sim/ifgen/open_sky_source.hpp"

namespace ldrn::sim {
namespace {
using gnss::GpsTime;
using cf = std::complex<float>;
namespace sig = gnss::signals;

std::vector<cf> run(IfGenerator& g, int blocks) {
  std::vector<cf> x;
  std::vector<int8_t> b;
  for (int k = 0; k < blocks; ++k) {
    g.next_block(b);
    auto c = sdr::from_ci8(b);
    x.insert(x.end(), c.begin(), c.end());
  }
  return x;
}

// Code start within the period (samples) expected from a channel state at the first sample.
double expected_code_phase_samples(const ChannelState& cs, double period_s, double fs) {
  const double tau = cs.t_tx.tow_s();  // code epochs are aligned to whole periods of GPS time
  const double into = std::fmod(tau, period_s);
  double lag = (period_s - into);      // the next code start is this far after t_rx
  return std::fmod(lag, period_s) * fs;
}

double circ_diff(double a, double b, double n) {
  double d = std::fmod(a - b, n);
  if (d > n / 2) d -= n;
  if (d < -n / 2) d += n;
  return d;
}

TEST(IfGen, LinearSourceAcquiresWithRightDopplerAndDelay) {
  const GpsTime t0 = GpsTime::from_week_tow(2269, 534600.0);
  std::vector<LinearSignal> s{{{gnss::System::Gps, 5}, sig::kGpsL1CA, 0.0712345, 2100, 45},
                              {{gnss::System::Gps, 12}, sig::kGpsL1CA, 0.0801111, -3050, 42},
                              {{gnss::System::Galileo, 11}, sig::kGalE1BC, 0.0903, 1200, 45},
                              {{gnss::System::Sbas, 137}, sig::kSbasL1, 0.1201, 150, 43}};
  LinearSource src(t0, s);
  nav::NavStore empty;
  IfOptions o;
  o.sample_rate_hz = 4e6;
  o.filter_bandwidth_hz = 2.5e6;
  IfGenerator g(src, empty, o, t0, 0.05);
  auto x = run(g, 40);
  const auto states = src.channels_at(t0);
  for (const auto& cs : states) {
    sdr::AcqOptions ao;
    ao.sample_rate_hz = 4e6;
    ao.noncoherent = cs.sig == sig::kGalE1BC ? 5 : 20;
    auto acq = sdr::Acquirer::create(cs.sat, cs.sig, ao);
    auto r = *acq->search(x);
    const double period = acq->code_period_s();
    const double exp_cp = expected_code_phase_samples(cs, period, 4e6);
    std::printf("%s %s: peak/mean %.1f doppler %+.0f (true %+.0f) code phase %.1f (true %.1f) samples\n",
                cs.sat.to_string().c_str(), cs.sig.code().c_str(), r.peak_metric, r.doppler_hz, cs.paths[0].doppler_hz,
                r.code_phase_samples, exp_cp);
    EXPECT_NEAR(r.doppler_hz, cs.paths[0].doppler_hz, 250) << cs.sat.to_string();
    EXPECT_NEAR(circ_diff(r.code_phase_samples, exp_cp, period * 4e6), 0.0, 2.0) << cs.sat.to_string();
    EXPECT_GT(r.peak_metric, cs.cn0_dbhz >= 45 ? 15 : 8) << cs.sat.to_string();
  }
  EXPECT_EQ(g.report().max_signals, 4);
  EXPECT_EQ(g.report().clipped_samples, 0);
}

TEST(IfGen, L2cBandCmAcquires) {
  const GpsTime t0 = GpsTime::from_week_tow(2269, 534600.0);
  LinearSource src(t0, {{{gnss::System::Gps, 26}, sig::kGpsL2CML, 0.0755, -600, 44}});
  nav::NavStore empty;
  IfOptions o;
  o.sample_rate_hz = 4e6;
  o.center_frequency_hz = gnss::kFreqL2_hz;
  o.filter_bandwidth_hz = 2.5e6;
  IfGenerator g(src, empty, o, t0, 0.1);
  auto x = run(g, 80);
  sdr::AcqOptions ao;
  ao.sample_rate_hz = 4e6;
  ao.noncoherent = 4;
  ao.doppler_step_hz = 25;
  ao.doppler_max_hz = 1000;
  auto r = *sdr::Acquirer::create({gnss::System::Gps, 26}, sig::kGpsL2CM, ao)->search(x);
  const auto cs = src.channels_at(t0)[0];
  const double exp_cp = expected_code_phase_samples(cs, 0.02, 4e6);
  std::printf("L2C CM G26: peak/mean %.1f doppler %+.0f code phase %.1f (true %.1f)\n", r.peak_metric, r.doppler_hz,
              r.code_phase_samples, exp_cp);
  EXPECT_NEAR(r.doppler_hz, -600, 25);
  EXPECT_NEAR(circ_diff(r.code_phase_samples, exp_cp, 80000), 0.0, 2.0);
  EXPECT_GT(r.peak_metric, 30);
}

TEST(IfGen, NoiseOnlyHasTargetRmsAndNoPeak) {
  const GpsTime t0 = GpsTime::from_week_tow(2269, 0.0);
  LinearSource src(t0, {});
  nav::NavStore empty;
  IfOptions o;
  IfGenerator g(src, empty, o, t0, 0.02);
  auto x = run(g, 20);
  double p = 0;
  for (auto v : x) p += std::norm(v);
  const double rms = std::sqrt(p / (2.0 * static_cast<double>(x.size())));
  EXPECT_NEAR(rms, 24.0, 1.5);
  sdr::AcqOptions ao;
  ao.sample_rate_hz = 5e6;
  auto r = *sdr::Acquirer::create({gnss::System::Gps, 3}, sig::kGpsL1CA, ao)->search(x);
  EXPECT_LT(r.peak_metric, 6);
}

// Demodulates the LNAV symbols of a noise-free simulated C/A signal with a replica built from
// the channel state, and compares them with the symbol stream (timing and polarity of data).
TEST(IfGen, TransmittedLnavSymbolsDemodulate) {
  auto path = std::string("sim/data/SEPT1890.23P");  // bundled
  if (path.empty()) GTEST_SKIP() << "shared data nav_antex absent";
  auto nf = nav::read_nav(path);
  ASSERT_TRUE(nf);
  nav::NavStore store;
  nav::load_into(store, *nf);
  const GpsTime t0 = GpsTime::from_week_tow(2269, 534600.0);
  const gnss::SatId sat{gnss::System::Gps, 5};
  LinearSource src(t0, {{sat, sig::kGpsL1CA, 0.0723, 0.0, 50}});
  IfOptions o;
  o.noise = false;
  o.filter_bandwidth_hz = 0;
  o.format = SampleFormat::kCi16;
  const double fs = o.sample_rate_hz;
  IfGenerator g(src, store, o, t0, 1.0);
  std::vector<int16_t> b;
  auto ca = *sdr::gps_ca_code(5);
  const auto cs = src.channels_at(t0)[0];
  const double phase0 = cs.paths[0].carrier_phase_cyc;
  // prompt correlation per 1 ms of receive time, summed per transmitted 20 ms symbol
  std::map<int64_t, double> sym_sum;
  for (int blk = 0; blk < 600; ++blk) {
    g.next_block(b);
    for (int i = 0; i < g.samples_per_block(); ++i) {
      const double t = (blk * g.samples_per_block() + i) / fs;
      const GpsTime ttx = cs.t_tx + t;  // Doppler 0: t_tx advances with t_rx
      const double tow = ttx.tow_s();
      const auto chip = static_cast<long>(std::floor(std::fmod(tow, 1e-3) * 1.023e6));
      const double ph = -2 * gnss::kPi * (phase0 - std::floor(phase0));
      const double re = b[2 * static_cast<size_t>(i)] * std::cos(ph) + b[2 * static_cast<size_t>(i) + 1] * std::sin(ph);
      sym_sum[static_cast<int64_t>(std::floor(tow / 0.02 + 1e-9))] += re * ca[static_cast<size_t>(chip)];
    }
  }
  auto streams = g.symbol_streams();
  ASSERT_EQ(streams.size(), 1u);
  int checked = 0, wrong = 0;
  for (auto [k, v] : sym_sum) {
    const GpsTime ts = GpsTime::from_seconds(0, 0.0) + static_cast<double>(k) * 0.02;  // symbol start
    (void)ts;
    const GpsTime tsym = GpsTime::from_week_tow(2269, (static_cast<double>(k) + 0.5) * 0.02);
    const auto bit = streams[0]->symbol_at(tsym);
    if (std::abs(v) < 1e3) continue;  // partial symbols at the edges
    ASSERT_TRUE(bit) << tsym.to_string();
    ++checked;
    if ((v < 0) != (*bit == 1)) ++wrong;
  }
  EXPECT_GE(checked, 25);
  EXPECT_EQ(wrong, 0);
}

TEST(IfGen, OpenSkySigmfFilesAndSymbolsDecodeToEphemeris) {
  auto path = std::string("sim/data/SEPT1890.23P");  // bundled
  if (path.empty()) GTEST_SKIP() << "shared data nav_antex absent";
  auto nf = nav::read_nav(path);
  ASSERT_TRUE(nf);
  nav::NavStore store;
  nav::load_into(store, *nf);
  OpenSkyOptions so;
  so.r_rx_ecef_m = gnss::ecef_from_geodetic({35.68 * gnss::kDegToRad, 139.77 * gnss::kDegToRad, 40});
  OpenSkySource src(store, so);
  const GpsTime t0 = GpsTime::from_week_tow(2269, 534600.0);  // 2023-07-08 04:30 GPST
  const auto dir = std::filesystem::temp_directory_path() / ("ldrn_ifgen_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string base = (dir / "sky").string();
  IfOptions o;
  auto r = generate_if(src, store, o, t0, 0.2, base);
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_GE(r->max_signals, 10);
  EXPECT_TRUE(r->warnings.empty()) << r->warnings.front();
  EXPECT_EQ(std::filesystem::file_size(base + ".sigmf-data"), static_cast<uintmax_t>(0.2 * 5e6 * 2));
  std::ifstream mf(base + ".sigmf-meta");
  auto j = nlohmann::json::parse(mf);
  EXPECT_EQ(j["global"]["core:datatype"], "ci8");
  EXPECT_EQ(j["global"]["core:sample_rate"], 5e6);
  EXPECT_EQ(j["captures"][0]["core:frequency"], gnss::kFreqL1_hz);
  EXPECT_EQ(j["captures"][0]["core:datetime"], "2023-07-08T04:29:42.000Z");  // GPST - 18 s
  // symbol log: one line per signal-second; LNAV lines of 13 hex digits
  std::ifstream sf(base + ".navsym.txt");
  std::string line;
  int lines = 0;
  while (std::getline(sf, line))
    if (line[0] != '#') ++lines;
  EXPECT_EQ(lines, r->max_signals);  // 0.2 s -> only second 534600
  // LNAV subframes 1-3 of a visible satellite decode back to its RINEX ephemeris
  const gnss::SatId g05{gnss::System::Gps, 5};
  auto st = make_symbol_stream(store, g05, sig::kGpsL1CA, t0, t0 + 30.0);
  ASSERT_TRUE(st);
  std::vector<nav::codecs::LnavSubframe> sfs(6);
  for (size_t off = 0; off + 300 <= st->stream.size(); off += 300) {
    auto d = nav::codecs::decode_lnav_subframe(st->stream.symbols(), off);
    ASSERT_TRUE(d) << d.error().message();
    sfs[static_cast<size_t>(d->subframe_id)] = *d;
  }
  auto e = nav::codecs::lnav_ephemeris(sfs[1], sfs[2], sfs[3], t0, 5);
  ASSERT_TRUE(e) << e.error().message();
  const auto& ref = std::get<nav::KeplerEph>(*store.select(g05, t0));
  EXPECT_EQ(e->toe, ref.toe);
  EXPECT_NEAR(e->sqrt_a_sqrtm, ref.sqrt_a_sqrtm, 1e-6);
  EXPECT_NEAR(e->m0_rad, ref.m0_rad, 1e-8);
  EXPECT_NEAR(e->af0_s, ref.af0_s, 1e-9);
  const auto sa = nav::kepler_state(*e, t0), sb = nav::kepler_state(ref, t0);
  EXPECT_LT((sa.r_ecef_m - sb.r_ecef_m).norm(), 0.01);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ldrn::sim

namespace ldrn::sim {
namespace {
// Peak/mean of the simulated satellites maps to C/N0 like a real search: C/N0 from the peak
// (10 log10((peak/mean - 1)/T)) sits 0.5-4 dB below the simulated C/N0 for C/A and SBAS (Doppler
// bin, code-phase sampling and 2.5 MHz front-end losses), as for the real recordings
// (ldrn_acq_compare prints both side by side).
TEST(IfGen, AcquisitionPeakConsistentWithCn0) {
  const GpsTime t0 = GpsTime::from_week_tow(2269, 534600.0);
  std::vector<LinearSignal> s;
  for (int i = 0; i < 6; ++i)
    s.push_back({{gnss::System::Gps, 2 + 4 * i}, gnss::signals::kGpsL1CA, 0.07 + 0.0031 * i, -3000.0 + 1130 * i, 40.0 + 2 * i});
  s.push_back({{gnss::System::Sbas, 129}, gnss::signals::kSbasL1, 0.12, 80, 44});
  LinearSource src(t0, s);
  nav::NavStore empty;
  IfOptions o;
  o.sample_rate_hz = 4e6;
  o.filter_bandwidth_hz = 2.5e6;
  IfGenerator g(src, empty, o, t0, 0.05);
  auto x = run(g, 12);
  for (const auto& cs : src.channels_at(t0)) {
    sdr::AcqOptions ao;
    ao.sample_rate_hz = 4e6;
    auto r = *sdr::Acquirer::create(cs.sat, cs.sig, ao)->search(x);
    const double est = 10 * std::log10((r.peak_metric - 1) / 1e-3);
    std::printf("%s C/N0 %.1f: peak/mean %.1f -> C/N0 from peak %.1f (loss %.1f dB)\n", cs.sat.to_string().c_str(),
                cs.cn0_dbhz, r.peak_metric, est, cs.cn0_dbhz - est);
    EXPECT_GT(cs.cn0_dbhz - est, 0.0) << cs.sat.to_string();
    EXPECT_LT(cs.cn0_dbhz - est, 4.5) << cs.sat.to_string();
  }
}
}  // namespace
}  // namespace ldrn::sim


namespace ldrn::sim {
namespace {
using gnss::GpsTime;
namespace sig = gnss::signals;

// Across a change of the selected broadcast record (SBAS S37: records at 04:30:24 and 04:31:28,
// the selection changes at 04:30:56 = TOW 534656, where the two orbits differ by about 2 m) the
// rendered carrier phase follows its Doppler: no step (before the blend: 11.7 cycles).
TEST(OpenSkySource, CarrierContinuousAcrossEphemerisRecordChange) {
  auto nf = nav::read_nav("sim/data/SEPT1890.23P");
  ASSERT_TRUE(nf.ok());
  nav::NavStore store;
  nav::load_into(store, *nf);
  OpenSkyOptions so;
  so.r_rx_ecef_m = gnss::ecef_from_geodetic({35.68 * gnss::kDegToRad, 139.77 * gnss::kDegToRad, 40.0});
  OpenSkySource src(store, so);
  const gnss::SatId s37{gnss::System::Sbas, 137};
  const GpsTime t_switch = GpsTime::from_week_tow(2269, 534656.0);
  ASSERT_NE(store.select(s37, t_switch - 1.0, true), store.select(s37, t_switch + 1.0, true));
  auto states = [&](const GpsTime& t) {
    std::map<std::pair<gnss::SatId, gnss::Signal>, SignalPath> m;
    for (const auto& c : src.channels_at(t)) m[{c.sat, c.sig}] = c.paths.at(0);
    return m;
  };
  const double dt = 0.01;
  auto prev = states(t_switch - 12.0);
  ASSERT_TRUE(prev.count({s37, sig::kSbasL1}));
  double worst_cyc = 0;
  for (double x = -12.0 + dt; x <= 12.0; x += dt) {
    const auto cur = states(t_switch + x);
    for (const auto& [key, p] : cur) {
      const auto it = prev.find(key);
      if (it == prev.end()) continue;
      // RINEX sign: dφ/dt = −f_D (trapezoid over dt).
      const double predicted = it->second.carrier_phase_cyc - 0.5 * (it->second.doppler_hz + p.doppler_hz) * dt;
      worst_cyc = std::max(worst_cyc, std::abs(p.carrier_phase_cyc - predicted));
    }
    prev = cur;
  }
  EXPECT_LT(worst_cyc, 2e-3);
}

}  // namespace
}  // namespace ldrn::sim
