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
// right half cycle throughout; wipeoff resumes with the right symbols. The flipped symbols are
// isolated (every other one over 0.5 s): a run of wrong symbols is a half-cycle slip to the
// half-cycle check (LongRunOfWrongSymbolsIsTakenForAHalfCycleSlipBothWays), an isolated one
// adds at most 2 (c − k) = 4 < h to its CUSUM.
TEST(ChannelWipeoff, WrongSymbolsAreContradictedFallBackToCostasAndAreFlagged) {
  const auto spec = ca_spec();
  auto io = stepped_if(5, 40.0);
  const test::SyntheticIf truth(spec, io, 10.0);
  std::set<int64_t> flipped;
  const int pps = truth.periods_per_symbol();
  SymbolFeed feed = [&](int64_t k, double t) -> std::optional<int> {
    const int lv = truth.level_of_period(k);
    if (t >= 6.0 && t < 6.5 && (k / pps) % 2 == 0) {
      flipped.insert(k);
      return -lv;
    }
    return lv;
  };
  test::HarnessOptions ho;
  ho.duration_s = 9.0;
  const auto r = test::run_lanes(spec, io, {Lane{wiped_options(), feed}}, ho);
  const auto& d = r[0].diag;
  std::printf("flipped %zu symbols: contradicted pieces %lld, intervals %lld; wiped intervals %lld, fallback %lld; "
              "half-cycle detections %lld\n",
              flipped.size(), static_cast<long long>(d.symbols_contradicted), static_cast<long long>(d.contradicted_intervals),
              static_cast<long long>(d.wiped_intervals), static_cast<long long>(d.fallback_intervals),
              static_cast<long long>(d.half_cycle_detections));
  ASSERT_GE(flipped.size(), 12u);  // every other of 0.5 s of 20 ms symbols
  ASSERT_LE(flipped.size(), 13u);
  // A C/A symbol is two 10 ms intervals, one piece each.
  EXPECT_EQ(d.symbols_contradicted, 2 * static_cast<int64_t>(flipped.size()));
  EXPECT_EQ(d.contradicted_intervals, 2 * static_cast<int64_t>(flipped.size()));
  EXPECT_EQ(d.fallback_intervals, d.contradicted_intervals);
  EXPECT_EQ(d.half_cycle_detections, 0);
  EXPECT_GT(d.half_cycle_checked_intervals, 700);
  EXPECT_EQ(test::phase_stats(r[0], 5.0).wrong_half, 0.0);
  int flagged = 0, wiped_after = 0, n_after = 0;
  for (const auto& x : r[0].samples) {
    if (x.t_s > 6.02 && x.t_s < 6.48) flagged += x.wipeoff == WipeoffMode::kNone ? 1 : 0;
    if (x.t_s > 7.0) ++n_after, wiped_after += x.wipeoff == WipeoffMode::kPredicted ? 1 : 0;
  }
  EXPECT_GE(flagged, 20);  // the 10 ms samples inside the flipped symbols (about half of 46)
  EXPECT_LE(flagged, 28);
  EXPECT_EQ(wiped_after, n_after);
}

// --- Half-cycle check (tracking_channel.hpp "Half-cycle check") ------------------------------
// The signal's carrier steps by half a cycle at 6 s (tests/synthetic_if.hpp phase_steps): a wiped
// loop is then at π, which its contradiction fallback (Costas on own decisions) holds, and
// telemetry (the harness's, once: polarity_period_s 100 s) never re-resolves it. With the check
// the CUSUM fires within the derived delay — ⌊h/(c − k)⌋ + 1 = 5 intervals when a = √(2·C/N0·T) ≥ c
// (40 dB-Hz: a = 14), ≈ (h + 1.166)/(E min(a + N, c) − k) ≈ 5-6 intervals at 30 dB-Hz (a = 4.5),
// plus the interval the step falls in — and the NCO moves back: the replica is on the right half
// cycle from then on. Without it the lane stays half a cycle off.
struct SlipRun {
  double delay_s = 0;
  int64_t detections = 0;
  double wrong_half_on = 0, wrong_half_off = 0;
};
SlipRun run_half_cycle_step(double cn0, uint64_t seed, double bound_s) {
  const auto spec = ca_spec();
  auto io = stepped_if(seed, cn0);
  io.phase_steps = {{6.0, 0.5}};
  const test::SyntheticIf truth(spec, io, 10.0);
  ChannelOptions off = wiped_options();
  off.wipeoff.half_cycle_check = false;
  test::HarnessOptions ho;
  ho.duration_s = 9.0;
  ho.polarity_period_s = 100.0;
  const auto r = test::run_lanes(spec, io, {Lane{wiped_options(), truth_feed(truth)}, Lane{off, truth_feed(truth)}}, ho);
  SlipRun out;
  out.detections = r[0].diag.half_cycle_detections;
  if (r[0].diag.last_half_cycle_sample) out.delay_s = static_cast<double>(*r[0].diag.last_half_cycle_sample) / io.sample_rate_hz - 6.0;
  out.wrong_half_on = test::phase_stats(r[0], 6.0 + bound_s).wrong_half;
  out.wrong_half_off = test::phase_stats(r[1], 6.0 + bound_s).wrong_half;
  std::printf("%.0f dB-Hz: detections %lld, delay %.0f ms (bound %.0f ms); wrong half after the bound: check %.3f, no check %.3f; "
              "before the step: %lld detections would be false alarms (checked %lld intervals)\n",
              cn0, static_cast<long long>(out.detections), out.delay_s * 1e3, bound_s * 1e3, out.wrong_half_on, out.wrong_half_off,
              static_cast<long long>(out.delay_s < 0 ? out.detections : 0),
              static_cast<long long>(r[0].diag.half_cycle_checked_intervals));
  EXPECT_EQ(test::phase_stats(r[0], 5.0, 6.0).wrong_half, 0.0);  // both lanes right before the step
  EXPECT_EQ(test::phase_stats(r[1], 5.0, 6.0).wrong_half, 0.0);
  return out;
}

TEST(ChannelHalfCycle, AWipedChannelForcedHalfACycleOffIsFlaggedAndCorrectedAt40DbHz) {
  const double bound_s = 0.01 * (5 + 1);  // 5 intervals + the one the step falls in
  const auto r = run_half_cycle_step(40.0, 21, bound_s);
  EXPECT_EQ(r.detections, 1);
  EXPECT_GT(r.delay_s, 0.0);
  EXPECT_LE(r.delay_s, bound_s + 0.001);
  EXPECT_EQ(r.wrong_half_on, 0.0);
  EXPECT_GT(r.wrong_half_off, 0.95);  // without the check: half a cycle off to the end
}

// At 30 dB-Hz (a = 4.5) the check fires within the derived delay (mean ≈ 5-6 intervals). Without
// it the lane of seed 22 left π by itself for a whole cycle (its atan2 intervals between the
// contradicted ones: a 10 ms piece at π passes the 3σ contradiction test 7 % of the time), so the
// half-cycle state held indefinitely is the 40 dB-Hz case above; at 25 dB-Hz no π state lasted
// long enough to detect (a piece at π passes 69 % of the time).
TEST(ChannelHalfCycle, AWipedChannelForcedHalfACycleOffIsFlaggedAndCorrectedAt30DbHz) {
  const double bound_s = 0.01 * (2 * 6 + 1);  // twice the mean delay + the interval of the step
  const auto r = run_half_cycle_step(30.0, 22, bound_s);
  EXPECT_EQ(r.detections, 1);
  EXPECT_GT(r.delay_s, 0.0);
  EXPECT_LE(r.delay_s, bound_s);
  EXPECT_EQ(r.wrong_half_on, 0.0);
}

// No false alarm on clean wiped channels at 35-45 dB-Hz over 15 s each (C/A and SBAS: about 1400
// checked 10 ms intervals per run; 2.1 Msps to keep the test short). Theory: under H0 the CUSUM's increments have mean −a − k ≤ −7
// (a ≥ 6 at 35 dB-Hz), so an alarm is beyond any run; even without signal ARL0 ≈ 3.4·10⁸ intervals.
TEST(ChannelHalfCycle, CleanWipedChannelsGiveNoFalseAlarmAt35To45DbHz) {
  struct Case {
    SignalSpec spec;
    double cn0;
    uint64_t seed;
    double polarity_period_s;
  };
  for (const Case& c : {Case{ca_spec(), 35.0, 31, 6.0}, Case{ca_spec(), 45.0, 32, 6.0}, Case{sbas_spec(), 35.0, 33, 1.0}}) {
    auto io = stepped_if(c.seed, c.cn0);
    io.sample_rate_hz = 2.1e6;
    const test::SyntheticIf truth(c.spec, io, 17.0);
    test::HarnessOptions ho;
    ho.duration_s = 16.0;
    ho.polarity_period_s = c.polarity_period_s;
    const auto r = test::run_lanes(c.spec, io, {Lane{wiped_options(), truth_feed(truth)}}, ho);
    const auto& d = r[0].diag;
    std::printf("%s %.0f dB-Hz: checked %lld intervals, detections %lld, wrong half %.4f\n", c.spec.signal.to_string().c_str(), c.cn0,
                static_cast<long long>(d.half_cycle_checked_intervals), static_cast<long long>(d.half_cycle_detections),
                test::phase_stats(r[0], 5.0).wrong_half);
    EXPECT_GT(d.half_cycle_checked_intervals, 1300);
    EXPECT_EQ(d.half_cycle_detections, 0);
    EXPECT_EQ(test::phase_stats(r[0], 5.0).wrong_half, 0.0);
  }
}

// A stale prediction wrong on every symbol for 0.5 s is, to the channel, a half-cycle slip (the
// header's trade-off): detected at its start (the NCO moves half a cycle: the replica is then off
// the true carrier by half a cycle, flagged) and again at its end (moved back, flagged): the
// phase is on the right half cycle again within the delay, and never silently on the wrong one.
TEST(ChannelHalfCycle, LongRunOfWrongSymbolsIsTakenForAHalfCycleSlipBothWays) {
  const auto spec = ca_spec();
  auto io = stepped_if(5, 40.0);
  const test::SyntheticIf truth(spec, io, 10.0);
  SymbolFeed feed = [&](int64_t k, double t) -> std::optional<int> {
    const int lv = truth.level_of_period(k);
    return t >= 6.0 && t < 6.5 ? -lv : lv;
  };
  test::HarnessOptions ho;
  ho.duration_s = 9.0;
  ho.polarity_period_s = 100.0;
  const auto r = test::run_lanes(spec, io, {Lane{wiped_options(), feed}}, ho);
  const auto& d = r[0].diag;
  ASSERT_TRUE(d.last_half_cycle_sample.has_value());
  const double last_s = static_cast<double>(*d.last_half_cycle_sample) / io.sample_rate_hz;
  std::printf("detections %lld, the last at %.3f s; contradicted intervals %lld\n", static_cast<long long>(d.half_cycle_detections),
              last_s, static_cast<long long>(d.contradicted_intervals));
  EXPECT_EQ(d.half_cycle_detections, 2);
  EXPECT_GT(last_s, 6.5);
  EXPECT_LE(last_s, 6.5 + 0.061);
  EXPECT_EQ(test::phase_stats(r[0], 6.6).wrong_half, 0.0);
  EXPECT_LE(d.contradicted_intervals, 2 * 6);  // until each detection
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
