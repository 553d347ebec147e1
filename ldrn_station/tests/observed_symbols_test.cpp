#include "ldrn_station/pipeline/observed_symbols.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace ldrn::station {
namespace {

const gnss::GpsTime kT0 = gnss::GpsTime::from_week_tow(2269, 534600);

nav::SymbolStream line(const char* sat, double tow_off, const gnss::Signal& sig, double period) {
  nav::SymbolStreamFields l;
  l.t_first = kT0 + tow_off;
  l.sat = *gnss::SatId::parse(sat);
  l.sig = sig;
  l.symbol_period_ns = std::llround(period * 1e9);
  l.symbols.resize(static_cast<size_t>(std::lround(1 / period)));
  for (size_t i = 0; i < l.symbols.size(); ++i) l.symbols[i] = static_cast<uint8_t>((i * 7 + static_cast<size_t>(tow_off)) % 3 == 0);
  return *nav::SymbolStream::make(std::move(l));
}

// A log with seconds 0..9 of S23 (SBAS) and G05 (LNAV).
std::string write_log() {
  const std::string p = (std::filesystem::temp_directory_path() / ("ldrn_obs_sym_" + std::to_string(::getpid()))).string();
  std::ofstream f(p);
  f << "# test\n";
  for (int k = 0; k < 10; ++k) {
    f << *nav::codecs::format_symbol_log_line(line("G05", k, gnss::signals::kGpsL1CA, 0.02)) << "\n";
    f << *nav::codecs::format_symbol_log_line(line("S23", k, gnss::signals::kSbasL1, 0.002)) << "\n";
  }
  return p;
}

gnss::ObsEpoch epoch(double t_off, std::optional<double> sbas_cn0, bool track_sbas = true) {
  gnss::ObsEpoch e;
  e.time = kT0 + t_off;
  gnss::SatObs g{*gnss::SatId::parse("G05"), {}};
  g.signals.push_back({gnss::signals::kGpsL1CA, 2.1e7, 1.1e8, std::nullopt, 45.0, std::nullopt, 0, std::nullopt});
  e.sats.push_back(g);
  if (track_sbas) {
    gnss::SatObs s{*gnss::SatId::parse("S23"), {}};
    s.signals.push_back({gnss::signals::kSbasL1, 3.7e7, 1.9e8, std::nullopt, sbas_cn0, std::nullopt, 0, std::nullopt});
    e.sats.push_back(s);
  }
  return e;
}

ObservedSymbols make(const std::string& path, ObservedSymbolOptions o = {}) {
  auto r = nav::codecs::SymbolLogReader::open(path);
  EXPECT_TRUE(r.ok());
  return ObservedSymbols(std::move(*r), o, "base1");
}

TEST(ObservedSymbols, SecondPublishedOnceReceivedAndOnlyIfTracked) {
  const std::string p = write_log();
  auto o = make(p);
  // Epochs at 5 Hz from t0 + 0.6: second [0,1) is received at 1.14 -> published at epoch 1.2.
  std::vector<std::pair<double, nav::SymbolStream>> got;
  for (int k = 3; k <= 30; ++k) {
    const double t = k * 0.2;
    const bool track = !(t > 4.1 && t < 5.3);  // S23 lost around the epochs that receive second 3
    for (auto& m : o.on_epoch(epoch(t, 47.0, track))) got.emplace_back(t, std::move(m));
  }
  // Seconds 0..4 received at 1.14..5.14 (epochs 1.2..5.2); second 3 (epoch 4.2) and 4 (epoch 5.2)
  // fall in the outage; 5 at epoch 6.2 is beyond the last epoch (6.0).
  ASSERT_EQ(got.size(), 3u);
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].second.kind(), nav::SymbolKind::kObserved);
    EXPECT_EQ(got[i].second.sig(), gnss::signals::kSbasL1);
    EXPECT_EQ(got[i].second.symbol_period_ns(), 2'000'000);
    EXPECT_EQ(got[i].second.t_first(), kT0 + static_cast<double>(i));
    EXPECT_EQ(got[i].second.validity(), (nav::GpsInterval{kT0 + static_cast<double>(i), kT0 + static_cast<double>(i) + 1.0}));
    EXPECT_NEAR(got[i].first, static_cast<double>(i) + 1.2, 1e-9);
    // 47 dB-Hz: no symbol errors expected (p ~ 1e-44): the stream is the log's.
    EXPECT_EQ(got[i].second, line("S23", static_cast<double>(i), gnss::signals::kSbasL1, 0.002));
  }
  EXPECT_EQ(o.counts().not_tracked, 2u);
  EXPECT_EQ(o.counts().symbols_flipped, 0u);
  std::filesystem::remove(p);
}

TEST(ObservedSymbols, SecondsBeforeTheStartAreNotObserved) {
  const std::string p = write_log();
  auto o = make(p);
  // Start at t0 + 5.0: seconds 0..2 were received before t0 + 4.0 (more than a second earlier).
  auto first = o.on_epoch(epoch(5.0, 47.0));
  ASSERT_EQ(first.size(), 1u);  // second 3 (received at 4.14, within the last second)
  EXPECT_EQ(first[0].t_first(), kT0 + 3.0);
  EXPECT_EQ(o.counts().before_start_or_gap, 3u);
  std::filesystem::remove(p);
}

TEST(ObservedSymbols, ErrorRatesFollowCn0AndExtraRate) {
  EXPECT_NEAR(bpsk_symbol_error_probability(30.0, 0.002), 0.5 * std::erfc(std::sqrt(2.0)), 1e-12);
  EXPECT_LT(bpsk_symbol_error_probability(45.0, 0.002), 1e-20);
  EXPECT_NEAR(bpsk_symbol_error_probability(-100.0, 0.002), 0.5, 1e-6);
  const std::string p = write_log();
  // Low C/N0: ~2.3 % of 500 symbols flipped per second.
  {
    auto o = make(p);
    size_t flipped = 0, n = 0;
    for (int k = 6; k <= 50; ++k)
      for (auto& m : o.on_epoch(epoch(k * 0.2, 30.0))) {
        const auto ref = line("S23", m.t_first() - kT0, gnss::signals::kSbasL1, 0.002).symbols();
        for (size_t i = 0; i < ref.size(); ++i) flipped += m.symbols()[i] != ref[i];
        n += ref.size();
      }
    ASSERT_GT(n, 3000u);
    EXPECT_EQ(flipped, o.counts().symbols_flipped);
    EXPECT_NEAR(static_cast<double>(flipped) / static_cast<double>(n), 0.0228, 0.008);
  }
  // Fault injection: 10 % extra, error model off; no C/N0 at all is fine then.
  {
    ObservedSymbolOptions opt;
    opt.error_model = SymbolErrorModel::kNone;
    opt.extra_error_rate = 0.1;
    auto o = make(p, opt);
    size_t n = 0;
    for (int k = 6; k <= 50; ++k)
      for (auto& m : o.on_epoch(epoch(k * 0.2, std::nullopt))) n += m.size();
    ASSERT_GT(n, 3000u);
    EXPECT_NEAR(static_cast<double>(o.counts().symbols_flipped) / static_cast<double>(n), 0.1, 0.02);
  }
  // The LNAV signal only when asked for.
  {
    ObservedSymbolOptions opt;
    opt.signals = {gnss::signals::kGpsL1CA};
    auto o = make(p, opt);
    auto m = o.on_epoch(epoch(1.2, 47.0));
    ASSERT_EQ(m.size(), 1u);
    EXPECT_EQ(m[0].sat(), *gnss::SatId::parse("G05"));
    EXPECT_EQ(m[0].size(), 50u);
  }
  std::filesystem::remove(p);
}

}  // namespace
}  // namespace ldrn::station
