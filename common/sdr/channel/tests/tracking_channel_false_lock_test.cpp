// Costas false frequency lock on a synthetic IF (tracking/false_lock.hpp, ChannelOptions::
// false_lock): a channel put onto its alias by a carrier frequency step of 1/(2 T_a) — which the
// Costas loop cannot see — is stepped back onto the signal within the derived delay, counted, and
// its half cycle made unresolved; a channel without the detector stays on the alias (so the
// scenario is one); a locked channel at 30-45 dB-Hz never triggers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/gnss/ids.hpp"
#include "common/sdr/channel/tests/wipeoff_harness.hpp"

namespace ldrn::sdr::test {
namespace {

SignalSpec sbas_spec() { return signal_spec(gnss::SatId{gnss::System::Sbas, 129}, gnss::signals::kSbasL1).value(); }
SignalSpec ca_spec() { return signal_spec(gnss::SatId{gnss::System::Gps, 7}, gnss::signals::kGpsL1CA).value(); }

SyntheticIfOptions if_options(double cn0_dbhz, uint64_t seed) {
  SyntheticIfOptions io;
  io.sample_rate_hz = 2.2e6;
  io.t0_s = 100.3 / io.sample_rate_hz;
  io.cn0_dbhz = cn0_dbhz;
  io.seed = seed;
  return io;
}

HarnessOptions harness(double duration_s, double polarity_period_s) {
  HarnessOptions ho;
  ho.duration_s = duration_s;
  ho.polarity_period_s = polarity_period_s;
  ho.sample_every_s = 0.02;
  return ho;
}

Lane lane(bool detector) {
  Lane l;
  l.opt.false_lock.enabled = detector;
  return l;
}

// The largest |Doppler error| over [from, to) of tracking samples.
double max_doppler_error_hz(const LaneResult& r, double from_s, double to_s) {
  double m = 0;
  for (const auto& x : r.samples)
    if (x.t_s >= from_s && x.t_s < to_s && x.state == ChannelState::kTracking) m = std::max(m, std::abs(x.doppler_err_hz));
  return m;
}

struct AliasCase {
  SignalSpec spec;
  double cn0_dbhz;
  double step_hz;       // ±1/(2 T_a)
  double delay_s;       // detection bound: windows (z-score ≥ κ + 3 at this C/N0) + one window's start
  double polarity_period_s;
};

void expect_alias_corrected(const AliasCase& c, uint64_t seed) {
  SCOPED_TRACE(::testing::Message() << c.spec.sat.to_string() << " " << c.cn0_dbhz << " dB-Hz, step " << c.step_hz << " Hz");
  SyntheticIfOptions io = if_options(c.cn0_dbhz, seed);
  const double t_step = 3.0;
  io.doppler_step_at_s = t_step;
  io.doppler_step_hz = c.step_hz;
  const double dur = t_step + c.delay_s + 2.5;
  const auto r = run_lanes(c.spec, io, {lane(true), lane(false)}, harness(dur, c.polarity_period_s));
  const LaneResult& on = r[0];
  const LaneResult& off = r[1];
  // Locked before the step, on both lanes.
  EXPECT_LT(max_doppler_error_hz(on, 1.5, t_step), 15.0);
  EXPECT_LT(max_doppler_error_hz(off, 1.5, t_step), 15.0);
  // Without the detector the loop stays on the alias to the end: −step off the signal, tracking.
  EXPECT_EQ(off.state, ChannelState::kTracking);
  EXPECT_EQ(off.diag.false_locks, 0);
  ASSERT_FALSE(off.samples.empty());
  EXPECT_NEAR(off.samples.back().doppler_err_hz, -c.step_hz, 15.0);
  // With it: one correction, of +step, within the delay; back on the signal after it.
  EXPECT_EQ(on.state, ChannelState::kTracking);
  ASSERT_EQ(on.diag.false_locks, 1);
  ASSERT_TRUE(on.diag.last_false_lock_step_hz && on.diag.last_false_lock_sample);
  EXPECT_DOUBLE_EQ(*on.diag.last_false_lock_step_hz, c.step_hz);
  const double t_fix = static_cast<double>(*on.diag.last_false_lock_sample) / io.sample_rate_hz;
  std::printf("%s %.0f dB-Hz step %+.0f Hz: corrected %.2f s after it (bound %.2f s)\n", c.spec.sat.to_string().c_str(),
              c.cn0_dbhz, c.step_hz, t_fix - t_step, c.delay_s);
  EXPECT_GT(t_fix, t_step);
  EXPECT_LT(t_fix, t_step + c.delay_s);
  EXPECT_LT(max_doppler_error_hz(on, t_fix + 0.3, dur), 15.0);
  EXPECT_GT(on.diag.false_lock_looks, 0);
}

// SBAS L1 (T_a = one 2 ms symbol): the 250 Hz alias, both signs. z-score √N ρ/√(2ρ+1): 10.4
// after 100 intervals (0.2 s) at 35 dB-Hz, 25 after 50 (0.1 s) at 45 (κ = 8).
TEST(TrackingChannelFalseLock, SbasOnItsAliasIsSteppedBackOntoTheSignal) {
  const SignalSpec spec = sbas_spec();
  uint64_t seed = 41;
  for (const double cn0 : {35.0, 45.0})
    for (const double step : {250.0, -250.0}) expect_alias_corrected({spec, cn0, step, cn0 >= 45.0 ? 0.15 : 0.3, 1.0}, seed++);
}

// GPS L1 C/A (T_a 10 ms): the 50 Hz alias. The shortest window is 50 intervals (0.5 s).
TEST(TrackingChannelFalseLock, CaOnItsAliasIsSteppedBackOntoTheSignal) {
  expect_alias_corrected({ca_spec(), 40.0, 50.0, 0.6, 6.0}, 7);
}

// The corrected channel's half cycle is unresolved until telemetry (the harness's frame vote)
// resolves it again, and its full-cycle carrier error is then back to the jitter.
TEST(TrackingChannelFalseLock, CorrectionUnresolvesTheHalfCycle) {
  SyntheticIfOptions io = if_options(40.0, 5);
  io.doppler_step_at_s = 3.0;
  io.doppler_step_hz = 250.0;
  const SignalSpec spec = sbas_spec();
  SyntheticIf sif(spec, io, 8.0);
  ChannelOptions o;
  o.sample_rate_hz = io.sample_rate_hz;
  auto ch = TrackingChannel::create(spec, Handover{sif.code_epoch_sample(0), sif.doppler_hz(0) + 20.0}, o).value();
  SampleWindow w(static_cast<int64_t>(0.1 * io.sample_rate_hz));
  std::vector<std::complex<int16_t>> block;
  const auto per_block = static_cast<int64_t>(std::lround(1e-3 * io.sample_rate_hz));
  bool resolved_before = false, unresolved_after = false;
  for (int64_t idx = 0; static_cast<double>(idx) / io.sample_rate_hz < 5.0; idx += per_block) {
    sif.next(per_block, block);
    w.append(idx, block);
    ch->advance(w);
    const double t = static_cast<double>(idx) / io.sample_rate_hz;
    if (t > 2.0 && !ch->polarity() && ch->diagnostics().false_locks == 0) ch->set_polarity(false);  // "telemetry"
    const auto snap = ch->snapshot_at(static_cast<double>(ch->next_sample() - 1));
    if (!snap) continue;
    if (t > 2.5 && t < 3.0) resolved_before = resolved_before || snap->half_cycle_resolved;
    if (ch->diagnostics().false_locks > 0) unresolved_after = unresolved_after || !snap->half_cycle_resolved;
  }
  EXPECT_TRUE(resolved_before);
  EXPECT_EQ(ch->diagnostics().false_locks, 1);
  EXPECT_TRUE(unresolved_after);
  EXPECT_FALSE(ch->polarity().has_value());
}

// A locked SBAS channel at 30-45 dB-Hz over 12 s each (about 4000 looks in tracking): no
// correction; and a locked C/A channel at 30 dB-Hz. Pulled in at 42 dB-Hz, the C/N0 steps down at
// 2 s (a 1 ms pull-in from a hand-over 30 Hz off does not hold at 30 dB-Hz).
SyntheticIfOptions stepped_down(double cn0_dbhz, uint64_t seed) {
  SyntheticIfOptions io = if_options(42.0, seed);
  io.step_s = 2.0;
  io.cn0_after_dbhz = cn0_dbhz;
  return io;
}

TEST(TrackingChannelFalseLock, LockedChannelsNeverTrigger) {
  uint64_t seed = 100;
  for (const double cn0 : {30.0, 35.0, 40.0, 45.0}) {
    const auto r = run_lanes(sbas_spec(), stepped_down(cn0, seed++), {lane(true)}, harness(12.0, 1.0));
    std::printf("SBAS %.0f dB-Hz: %lld looks, %lld corrections\n", cn0, static_cast<long long>(r[0].diag.false_lock_looks),
                static_cast<long long>(r[0].diag.false_locks));
    EXPECT_EQ(r[0].state, ChannelState::kTracking) << cn0;
    EXPECT_GE(r[0].diag.false_lock_looks, 400) << cn0;
    EXPECT_EQ(r[0].diag.false_locks, 0) << cn0;
  }
  const auto r = run_lanes(ca_spec(), stepped_down(30.0, 9), {lane(true)}, harness(12.0, 6.0));
  EXPECT_EQ(r[0].state, ChannelState::kTracking);
  EXPECT_GE(r[0].diag.false_lock_looks, 400);
  EXPECT_EQ(r[0].diag.false_locks, 0);
}

}  // namespace
}  // namespace ldrn::sdr::test
