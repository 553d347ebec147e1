// phase_recovery.hpp on hand-made series: a 10 ms grid, a true phase ramp, a receiver that
// follows it with a constant offset (the family constant) and a chosen behaviour after a blockage.
#include "tools/receiver_truth/phase_recovery.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace ldrn::receiver_truth {
namespace {

constexpr double kDt = 0.01, kOffset = 0.3;

// 20 s, visible except [12, 12.5) s; the receiver tracks with L = Φ + 7 + kOffset + rx_extra(t).
std::vector<RecoveryInstant> series(const std::function<void(double, RecoveryInstant&)>& rx_change) {
  std::vector<RecoveryInstant> s;
  for (int i = 0; i < 2000; ++i) {
    RecoveryInstant x;
    x.t_s = i * kDt;
    x.visible = !(x.t_s >= 12.0 - 1e-9 && x.t_s < 12.5 - 1e-9);
    x.true_phase_cyc = 1234.5 - 500.0 * x.t_s;
    RecoveryRx r;
    r.tracking = true;
    r.phase_cyc = x.true_phase_cyc + 7 + kOffset;
    r.lock_stat = 0.95;
    r.half_cycle_resolved = true;
    r.serial = 3;
    x.rx = r;
    rx_change(x.t_s, x);
    s.push_back(x);
  }
  return s;
}

TEST(PhaseRecovery, OffsetIsTheCircularMeanAndWrapsToHalfACycle) {
  const auto s = series([](double, RecoveryInstant&) {});
  const auto c = phase_offset_cyc({&s}, RecoveryOptions{});
  ASSERT_TRUE(c);
  EXPECT_NEAR(*c, kOffset, 1e-9);
  EXPECT_NEAR(wrap_half(0.75), -0.25, 1e-12);
  EXPECT_NEAR(wrap_half(-0.5), -0.5, 1e-12);
}

// The lock statistic climbs back 80 ms after the return: recovery 80 ms, the channel kept, no slip.
TEST(PhaseRecovery, RecoveryIsTheFirstInstantOfAHeldGoodLock) {
  const auto s = series([](double t, RecoveryInstant& x) {
    if (t >= 12.0 - 1e-9 && t < 12.58 - 1e-9) x.rx->lock_stat = 0.1;
  });
  const auto ev = recovery_events(s, kOffset, RecoveryOptions{});
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_NEAR(ev[0].t_return_s, 12.5, 1e-9);
  EXPECT_NEAR(ev[0].blocked_s, 0.5, 1e-9);
  EXPECT_TRUE(ev[0].kept);
  ASSERT_TRUE(ev[0].recovery_s);
  EXPECT_NEAR(*ev[0].recovery_s, 0.08, 1e-9);
  const auto sl = slip_counts(s, kOffset, RecoveryOptions{});
  EXPECT_EQ(sl.cycle_slips + sl.half_cycle_slips + sl.quarter_jumps, 0);
  EXPECT_EQ(sl.half_cycle_errors, 0);
  EXPECT_NEAR(sl.exposure_s, 19.5 - 0.08, 0.02);
}

// A claimed lock on the wrong half cycle is not a recovery; it is a half-cycle error. Jumps of N
// against the reference: across the outage (0 -> +0.5), in lock +0.5 (a half-cycle slip), a
// 0.02-cycle-per-instant drift summing to a whole cycle (one cycle slip, not many steps), and
// +0.3 (a quarter jump; 0.3 off is nearer the other half: a half-cycle error). A one-instant
// spike of 0.5 is no jump.
TEST(PhaseRecovery, WrongHalfCycleIsAnErrorNotALockAndJumpsAreClassified) {
  const auto s = series([](double t, RecoveryInstant& x) {
    if (t >= 12.5 - 1e-9 && t < 13.0 - 1e-9) x.rx->phase_cyc += 0.5;  // wrong half for 0.5 s
    if (t >= 13.0 - 1e-9) x.rx->phase_cyc += 1.0;                      // then a whole cycle off
    if (t >= 14.0 - 1e-9) x.rx->phase_cyc += std::min(1.0, 4.0 * (t - 14.0));  // a slip over 0.25 s
    if (t >= 15.0 - 1e-9) x.rx->phase_cyc += 0.3;                      // a quarter jump
    if (std::abs(t - 16.5) < 1e-6) x.rx->phase_cyc += 0.5;             // a spike
  });
  const auto ev = recovery_events(s, kOffset, RecoveryOptions{});
  ASSERT_EQ(ev.size(), 1u);
  ASSERT_TRUE(ev[0].recovery_s);
  EXPECT_NEAR(*ev[0].recovery_s, 0.5, 1e-9);  // full-cycle lock (any integer) from 13.0 s
  const auto sl = slip_counts(s, kOffset, RecoveryOptions{});
  // Entries into the wrong half: 12.5 s, the slow slip passing it (14.07-14.18 s), 15.0 s (+0.3), and
  // again after the spike (which put the replica on the right half for one instant).
  EXPECT_EQ(sl.half_cycle_errors, 4);
  ASSERT_EQ(sl.wrong_entries.size(), 4u);  // half_cycle_errors.csv: one row per entry
  EXPECT_NEAR(sl.wrong_entries[0].t_s, 12.5, 1e-6);
  EXPECT_NEAR(std::abs(sl.wrong_entries[0].error_cyc), 0.5, 1e-6);
  EXPECT_NEAR(sl.wrong_entries[2].t_s, 15.0, 1e-6);
  EXPECT_NEAR(sl.wrong_entries[2].error_cyc, 0.3, 1e-6);
  EXPECT_EQ(sl.outage_jumps, 1);
  EXPECT_EQ(sl.half_cycle_slips, 1);
  EXPECT_EQ(sl.cycle_slips, 1);
  EXPECT_EQ(sl.quarter_jumps, 1);
  ASSERT_EQ(sl.jumps.size(), 4u);
  EXPECT_TRUE(sl.jumps[0].after_gap);
  EXPECT_NEAR(sl.jumps[0].delta_cyc, 0.5, 1e-9);
  EXPECT_FALSE(sl.jumps[1].after_gap);
  EXPECT_NEAR(sl.jumps[2].delta_cyc, 1.0, 0.15);
}

// A re-acquired channel (a new serial) is not kept; its phase is a new arc (no slip), and a
// visibility run that ends before the lock holds is censored.
TEST(PhaseRecovery, NewChannelIsANewArcAndShortRunsAreCensored) {
  auto s = series([](double t, RecoveryInstant& x) {
    if (t >= 12.0 - 1e-9) x.rx->serial = 4, x.rx->phase_cyc += 3.0;
    if (t >= 12.5 - 1e-9 && t < 14.0 - 1e-9) x.rx->half_cycle_resolved = false;
  });
  // A second blockage at 13.0-13.5 s: the run 12.5-13.0 s ends unlocked (censored).
  for (auto& x : s)
    if (x.t_s >= 13.0 - 1e-9 && x.t_s < 13.5 - 1e-9) x.visible = false;
  const auto ev = recovery_events(s, kOffset, RecoveryOptions{});
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_FALSE(ev[0].kept);
  EXPECT_FALSE(ev[0].recovery_s);
  EXPECT_NEAR(ev[0].present_s, 0.49, 1e-9);
  ASSERT_TRUE(ev[1].recovery_s);
  EXPECT_NEAR(*ev[1].recovery_s, 0.5, 1e-9);
  const auto sl = slip_counts(s, kOffset, RecoveryOptions{});
  EXPECT_EQ(sl.cycle_slips, 0);
}

TEST(PhaseRecovery, Quantile) {
  EXPECT_FALSE(quantile({}, 0.5));
  EXPECT_DOUBLE_EQ(*quantile({3, 1, 2}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(*quantile({1, 2}, 0.5), 1.5);
  EXPECT_DOUBLE_EQ(*quantile({1, 2, 5}, 1.0), 5.0);
}

}  // namespace
}  // namespace ldrn::receiver_truth
