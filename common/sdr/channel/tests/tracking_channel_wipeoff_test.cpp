// Data wipeoff in the tracking channel (ChannelOptions::wipeoff; issue 10) on a synthetic IF with
// known symbols (tests/synthetic_if.hpp), lanes of channels on the same samples
// (tests/wipeoff_harness.hpp): known symbols against Costas at low C/N0, wrong and missing
// symbols falling back to Costas, and wipeoff without symbols being Costas exactly.
// The IF noise seed of each test is printed.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "common/sdr/channel/tests/wipeoff_harness.hpp"
#include "common/sdr/tracking/thermal_noise.hpp"

namespace ldrn::sdr {
namespace {

using test::Lane;
using test::SymbolFeed;

SignalSpec ca_spec() { return signal_spec(gnss::SatId{gnss::System::Gps, 7}, gnss::signals::kGpsL1CA).value(); }
SignalSpec sbas_spec() { return signal_spec(gnss::SatId{gnss::System::Sbas, 129}, gnss::signals::kSbasL1).value(); }

// Loss of lock off: the lanes are compared on their loops, not on the loss policy.
ChannelOptions costas_options() {
  ChannelOptions o;
  o.loss_cn0_dbhz = 10.0;
  o.loss_lock_min = -1.0;
  return o;
}
ChannelOptions wiped_options() {
  ChannelOptions o = costas_options();
  o.wipeoff.enabled = true;
  return o;
}

// Pulled in at 40 dB-Hz, stepped to cn0 at 4 s; statistics from 5 s (the loops' transient after
// pull-in is over by then).
test::SyntheticIfOptions stepped_if(uint64_t seed, double cn0) {
  test::SyntheticIfOptions io;
  io.seed = seed;
  io.step_s = 4.0;
  io.cn0_after_dbhz = cn0;
  std::printf("IF noise seed %llu, C/N0 40 -> %.1f dB-Hz at 4 s\n", static_cast<unsigned long long>(seed), cn0);
  return io;
}

SymbolFeed truth_feed(const test::SyntheticIf& truth) {
  return [&truth](int64_t k, double) { return std::optional<int>(truth.level_of_period(k)); };
}

TEST(ChannelWipeoff, EnabledWithoutKnownSymbolsTracksExactlyAsCostas) {
  const auto spec = ca_spec();
  const auto io = stepped_if(3, 30.0);
  test::HarnessOptions ho;
  ho.duration_s = 7.0;
  const auto r = test::run_lanes(spec, io, {Lane{costas_options(), std::nullopt}, Lane{wiped_options(), std::nullopt}}, ho);
  ASSERT_EQ(r[0].samples.size(), r[1].samples.size());
  ASSERT_GT(r[0].samples.size(), 500u);
  for (size_t i = 0; i < r[0].samples.size(); ++i) {
    ASSERT_EQ(r[0].samples[i].err_cyc, r[1].samples[i].err_cyc) << i;
    ASSERT_EQ(r[0].samples[i].lock_stat, r[1].samples[i].lock_stat) << i;
    ASSERT_EQ(r[1].samples[i].wipeoff, WipeoffMode::kNone);
  }
  EXPECT_EQ(r[1].diag.wiped_intervals, 0);
  EXPECT_GT(r[1].diag.symbols_missing, 100);  // every symbol after the polarity was known
  // Two Costas intervals per missing symbol (the last one may be unfinished at the end of the run).
  EXPECT_LE(r[1].diag.fallback_intervals, 2 * r[1].diag.symbols_missing);
  EXPECT_GE(r[1].diag.fallback_intervals, 2 * r[1].diag.symbols_missing - 1);
}

// SBAS at 28 dB-Hz: wiped, the 10 ms intervals span five 2 ms symbols; Costas is bound to one
// symbol. Theory (noise only): s_θ of a coherent sum with SNR ρ = 2·(C/N0)·N_L·T has
// E[s_θ] ≈ ρ / (ρ + 2) (I² ≈ A² + σ², Q² ≈ σ²): N_L·T = 20 ms Costas, 100 ms wiped; the PLL
// jitter ratio Costas / wiped is √(1 + 1/(2·T·C/N0)) at T = 2 ms (thermal_noise.hpp). Asserted:
// at least half of each theoretical gain (measured over seeds 1-3: s_θ 0.899-0.912 against
// 0.982-0.986, jitter ratio 1.25-1.30 for a theory of 1.18), and never the wrong half cycle.
TEST(ChannelWipeoff, SbasWipedAcrossSymbolEdgesBeatsCostasAt28DbHz) {
  const auto spec = sbas_spec();
  const double cn0 = 28.0;
  const auto io = stepped_if(11, cn0);
  const test::SyntheticIf truth(spec, io, 14.0);
  test::HarnessOptions ho;
  ho.duration_s = 13.0;
  ho.polarity_period_s = 1.0;  // an SBAS message a second
  const auto r = test::run_lanes(spec, io, {Lane{costas_options(), std::nullopt}, Lane{wiped_options(), truth_feed(truth)}}, ho);
  const auto c = test::phase_stats(r[0], 5.0), w = test::phase_stats(r[1], 5.0);
  std::printf("Costas: rms %.2f deg, s_theta %.4f, wrong half %.4f; wiped: rms %.2f deg, s_theta %.4f, wrong half %.4f\n",
              c.sd_full_cyc * 360, c.mean_lock, c.wrong_half, w.sd_full_cyc * 360, w.mean_lock, w.wrong_half);
  ASSERT_GT(w.n, 700u);
  ASSERT_EQ(c.n, w.n);
  const double cn0_hz = tracking::cn0_ratio_hz(cn0);
  const int nl = costas_options().lock_intervals;
  const auto s_theta = [](double rho) { return rho / (rho + 2.0); };
  const double gap = s_theta(2 * cn0_hz * nl * 0.010) - s_theta(2 * cn0_hz * nl * 0.002);
  EXPECT_GT(w.mean_lock - c.mean_lock, 0.5 * gap);
  const double ratio = std::sqrt(1.0 + 1.0 / (2.0 * 0.002 * cn0_hz));
  EXPECT_GT(c.sd_full_cyc / w.sd_full_cyc, 1.0 + 0.5 * (ratio - 1.0));
  EXPECT_EQ(w.wrong_half, 0.0);
  // Every interval after the polarity was known wiped: 10 ms each.
  EXPECT_GT(r[1].diag.wiped_intervals, 950);
  EXPECT_EQ(r[1].diag.fallback_intervals, 0);
  EXPECT_EQ(r[1].diag.symbols_contradicted, 0);
}

// Wrong symbols at 40 dB-Hz (a 10 ms piece of a wrong C/A symbol: A/σ ≈ 14, so the 3σ test
// catches it with certainty, and a right one fails it with Q(17) ≈ 0): every interval holding a
// flipped symbol falls back to Costas, is counted and flagged kNone, and the loop stays on the
// right half cycle throughout; wipeoff resumes with the right symbols.
TEST(ChannelWipeoff, WrongSymbolsAreContradictedFallBackToCostasAndAreFlagged) {
  const auto spec = ca_spec();
  auto io = stepped_if(5, 40.0);
  const test::SyntheticIf truth(spec, io, 10.0);
  std::set<int64_t> flipped;
  SymbolFeed feed = [&](int64_t k, double t) -> std::optional<int> {
    const int lv = truth.level_of_period(k);
    if (t >= 6.0 && t < 6.5) {
      flipped.insert(k);
      return -lv;
    }
    return lv;
  };
  test::HarnessOptions ho;
  ho.duration_s = 9.0;
  const auto r = test::run_lanes(spec, io, {Lane{wiped_options(), feed}}, ho);
  const auto& d = r[0].diag;
  std::printf("flipped %zu symbols: contradicted pieces %lld, intervals %lld; wiped intervals %lld, fallback %lld\n",
              flipped.size(), static_cast<long long>(d.symbols_contradicted), static_cast<long long>(d.contradicted_intervals),
              static_cast<long long>(d.wiped_intervals), static_cast<long long>(d.fallback_intervals));
  ASSERT_EQ(flipped.size(), 25u);  // 0.5 s of 20 ms symbols
  // A C/A symbol is two 10 ms intervals, one piece each.
  EXPECT_EQ(d.symbols_contradicted, 2 * static_cast<int64_t>(flipped.size()));
  EXPECT_EQ(d.contradicted_intervals, 2 * static_cast<int64_t>(flipped.size()));
  EXPECT_EQ(d.fallback_intervals, d.contradicted_intervals);
  EXPECT_EQ(test::phase_stats(r[0], 5.0).wrong_half, 0.0);
  int flagged = 0, wiped_after = 0, n_after = 0;
  for (const auto& x : r[0].samples) {
    if (x.t_s > 6.02 && x.t_s < 6.48) flagged += x.wipeoff == WipeoffMode::kNone ? 1 : 0;
    if (x.t_s > 7.0) ++n_after, wiped_after += x.wipeoff == WipeoffMode::kPredicted ? 1 : 0;
  }
  EXPECT_GE(flagged, 44);  // every 10 ms sample inside the window (46, less the edges)
  EXPECT_EQ(wiped_after, n_after);
}

// Missing symbols (the source has none, e.g. late): Costas for those symbols, counted, then wiped again.
TEST(ChannelWipeoff, MissingSymbolsFallBackToCostasAndAreCounted) {
  const auto spec = ca_spec();
  auto io = stepped_if(6, 35.0);
  const test::SyntheticIf truth(spec, io, 10.0);
  std::set<int64_t> missing;
  SymbolFeed feed = [&](int64_t k, double t) -> std::optional<int> {
    if (t >= 6.0 && t < 6.5) {
      missing.insert(k);
      return std::nullopt;
    }
    return truth.level_of_period(k);
  };
  test::HarnessOptions ho;
  ho.duration_s = 9.0;
  const auto r = test::run_lanes(spec, io, {Lane{wiped_options(), feed}}, ho);
  const auto& d = r[0].diag;
  ASSERT_EQ(missing.size(), 25u);
  EXPECT_EQ(d.symbols_missing, static_cast<int64_t>(missing.size()));
  EXPECT_EQ(d.fallback_intervals, 2 * static_cast<int64_t>(missing.size()));
  EXPECT_EQ(d.symbols_contradicted, 0);
  EXPECT_EQ(test::phase_stats(r[0], 5.0).wrong_half, 0.0);
  for (const auto& x : r[0].samples) {
    if (x.t_s > 7.0) {
      ASSERT_EQ(x.wipeoff, WipeoffMode::kPredicted) << x.t_s;
    }
  }
}

}  // namespace
}  // namespace ldrn::sdr

namespace ldrn::sdr {
namespace {

// Show 1's channel: wiped C/A at 38 dB-Hz through blockages of 0.4 s (noise only) every 2 s, the
// adaptive carrier loop holding its frequency in open loop, with the s_θ of non-overlapping N_L
// windows (default) and with lock_sliding + carrier_relock_jump on the same samples. Recovery: the
// first 10 ms sample after the return from which, to the next blockage, the replica stays within a
// quarter cycle of the true carrier and s_θ ≥ 0.5 (test::recovery with no window wait). A block
// window reports s_θ only once per 100 ms, and the windows spanning the return are mostly noise:
// its recovery is 7-117 ms by where the return falls in a window (seed 17: 17, 117, 7 ms); sliding
// reports at every interval (7-17 ms), and the relock jump puts the replica on the carrier at the
// first interval out of open loop.
TEST(ChannelWipeoff, SlidingLockStatisticAndRelockJumpRecoverWithinTwoIntervals) {
  const auto spec = ca_spec();
  test::SyntheticIfOptions io;
  io.seed = 17;
  io.cn0_dbhz = 38.0;
  io.doppler_rate_hzps = -3.0;
  std::printf("IF noise seed %llu, C/N0 38 dB-Hz, blockages 0.4 s every 2 s from 4 s\n", static_cast<unsigned long long>(io.seed));
  std::vector<double> returns;
  for (double t = 4.0; t < 9.0; t += 2.0) {
    io.blocked_s.emplace_back(t, t + 0.4);
    returns.push_back(t + 0.4);
  }
  test::SyntheticIf truth(spec, io, 11.0);
  ChannelOptions block = wiped_options();
  block.carrier_adaptive = true;
  ChannelOptions sliding = block;
  sliding.lock_sliding = true;
  sliding.carrier_relock_jump = true;
  test::HarnessOptions ho;
  ho.duration_s = 10.0;
  const auto r = test::run_lanes(spec, io, {Lane{block, truth_feed(truth)}, Lane{sliding, truth_feed(truth)}}, ho);
  std::vector<double> rec_block, rec_sliding;
  int never_block = 0, never_sliding = 0;
  for (size_t i = 0; i < returns.size(); ++i) {
    const double next = i + 1 < returns.size() ? returns[i + 1] - 0.4 : ho.duration_s;
    const auto a = test::recovery(r[0], returns[i], next, 0.5, 0.0);
    const auto b = test::recovery(r[1], returns[i], next, 0.5, 0.0);
    std::printf("return %.1f s: block %s ms, sliding + relock %s ms\n", returns[i],
                a.lock_s ? std::to_string(std::lround(*a.lock_s * 1e3)).c_str() : "never",
                b.lock_s ? std::to_string(std::lround(*b.lock_s * 1e3)).c_str() : "never");
    if (a.lock_s) rec_block.push_back(*a.lock_s); else ++never_block;
    if (b.lock_s) rec_sliding.push_back(*b.lock_s); else ++never_sliding;
  }
  EXPECT_EQ(never_sliding, 0);
  ASSERT_EQ(rec_sliding.size(), returns.size());
  std::sort(rec_sliding.begin(), rec_sliding.end());
  std::sort(rec_block.begin(), rec_block.end());
  const double p50_sliding = rec_sliding[rec_sliding.size() / 2];
  EXPECT_LE(p50_sliding, 0.025);
  for (double x : rec_sliding) EXPECT_LE(x, 0.06);
  ASSERT_FALSE(rec_block.empty());
  EXPECT_GE(rec_block.back(), 0.1);  // a return whose first block window ended just before it
  EXPECT_GE(r[1].diag.relock_jumps, static_cast<int64_t>(returns.size()));
  EXPECT_EQ(r[0].diag.relock_jumps, 0);
  EXPECT_GT(r[1].diag.wiped_intervals, 700);  // 10 s, polarity known after ~1 s
}

}  // namespace
}  // namespace ldrn::sdr
