#include "common/metrics/scorer.hpp"

#include <gtest/gtest.h>

#include "common/gnss/constants.hpp"

namespace ldrn::metrics {
namespace {

using gnss::GpsTime;
using gnss::Vec3;
using solution::PosRecord;
using solution::Quality;

const Vec3 kTruth = gnss::ecef_from_geodetic({35.0 * gnss::kDegToRad, 137.0 * gnss::kDegToRad, 100.0});
const GpsTime kT0 = GpsTime::from_week_tow(2320, 116400.0);

PosRecord rec_at(const GpsTime& t, const Vec3& enu_m, Quality q, const Vec3& truth = kTruth) {
  PosRecord r;
  r.t = t;
  r.r_ecef_m = truth + gnss::R_enu_from_ecef(gnss::geodetic_from_ecef(truth)).transpose() * enu_m;
  r.q = q;
  return r;
}

std::vector<GpsTime> schedule(int n, double dt_s) {
  std::vector<GpsTime> s;
  for (int i = 0; i < n; ++i) s.push_back(kT0 + dt_s * i);
  return s;
}

// 10 epochs at 1 Hz: epochs 3, 4 have no record, 7 is a wrong fix (1 m east), 8 is float,
// the other fixed epochs have up errors of 0.01 (i + 1) m.
TEST(Scorer, TenEpochsKnownNumbers) {
  std::vector<PosRecord> sol;
  for (int i = 0; i < 10; ++i) {
    const GpsTime t = kT0 + static_cast<double>(i) + (i == 5 ? 4e-4 : 0.0);  // 0.4 ms jitter
    if (i == 3 || i == 4) continue;
    if (i == 7) sol.push_back(rec_at(t, {1.0, 0, 0}, Quality::kFix));
    else if (i == 8) sol.push_back(rec_at(t, {0.5, 0, 0}, Quality::kFloat));
    else sol.push_back(rec_at(t, {0, 0, 0.01 * (i + 1)}, Quality::kFix));
  }
  sol.push_back(rec_at(kT0 + 20.0, {0, 0, 0}, Quality::kFix));   // outside the schedule
  sol.push_back(rec_at(kT0 + 0.5, {0, 0, 0}, Quality::kFix));    // between epochs
  sol.push_back(rec_at(kT0 + 2.0, {9, 9, 9}, Quality::kFix));    // duplicate of epoch 2
  const Score s = score_solution(schedule(10, 1.0), StaticTruth{kTruth}, sol);

  EXPECT_EQ(s.epochs, 10u);
  EXPECT_EQ(s.fixed, 7u);
  EXPECT_EQ(s.successes, 6u);
  EXPECT_EQ(s.failures, 1u);
  EXPECT_EQ(s.floats, 1u);
  EXPECT_EQ(s.no_solution, 2u);
  EXPECT_EQ(s.records_matched, 8u);
  EXPECT_EQ(s.records_duplicate, 1u);
  EXPECT_EQ(s.records_outside_schedule, 2u);
  EXPECT_DOUBLE_EQ(*s.p_v, 0.7);
  EXPECT_DOUBLE_EQ(*s.p_s, 0.6);
  EXPECT_DOUBLE_EQ(*s.p_f, 0.1);
  EXPECT_NEAR(*s.p_u, 0.3, 1e-15);
  EXPECT_NEAR(*s.p_v, *s.p_s + *s.p_f, 1e-15);

  // Fixed 3D errors sorted: .01 .02 .03 .06 .07 .10 1.0 -> d95 = rank 7, d50 = rank 4.
  EXPECT_NEAR(*s.fixed_error.d95_3d_m, 1.0, 1e-6);
  EXPECT_NEAR(*s.fixed_error.d50_3d_m, 0.06, 1e-6);
  EXPECT_NEAR(*s.fixed_error.d95_h_m, 1.0, 1e-6);
  EXPECT_NEAR(*s.fixed_error.d50_h_m, 0.0, 1e-6);
  EXPECT_NEAR(*s.fixed_error.d95_v_m, 0.10, 1e-6);
  EXPECT_NEAR(*s.fixed_error.d50_v_m, 0.03, 1e-6);
  EXPECT_EQ(s.float_error.count, 1u);
  EXPECT_NEAR(*s.float_error.d95_3d_m, 0.5, 1e-6);

  // Unfixed runs: {3,4} and {8}.
  EXPECT_EQ(s.epoch_interval_s, 1.0);
  EXPECT_EQ(s.gaps.lengths_epochs, (std::vector<std::size_t>{2, 1}));
  EXPECT_EQ(s.gaps.p50_s, 1.0);
  EXPECT_EQ(s.gaps.p99_s, 2.0);
  EXPECT_EQ(s.gaps.max_s, 2.0);
  EXPECT_EQ(s.wrong_fix_runs.lengths_epochs, (std::vector<std::size_t>{1}));
  EXPECT_EQ(s.wrong_fix_runs.max_s, 1.0);

  ASSERT_EQ(s.per_epoch.size(), 10u);
  EXPECT_EQ(s.per_epoch[3].state, EpochState::kNoSolution);
  EXPECT_EQ(s.per_epoch[7].state, EpochState::kFailure);
  EXPECT_EQ(s.per_epoch[8].state, EpochState::kFloat);
  EXPECT_EQ(s.per_epoch[5].state, EpochState::kSuccess);
}

TEST(Scorer, ThresholdSplitsSuccessFromFailure) {
  const auto sched = schedule(2, 0.2);
  const std::vector<PosRecord> sol = {rec_at(sched[0], {0.29999, 0, 0}, Quality::kFix),
                                      rec_at(sched[1], {0.30001, 0, 0}, Quality::kFix)};
  const Score a = score_solution(sched, StaticTruth{kTruth}, sol);
  EXPECT_EQ(a.successes, 1u);
  EXPECT_EQ(a.failures, 1u);
  ScoreOptions o;
  o.fix_threshold_m = 0.5;
  EXPECT_EQ(score_solution(sched, StaticTruth{kTruth}, sol, o).failures, 0u);
}

TEST(Scorer, EnuSplitAtTruth) {
  const auto sched = schedule(1, 0.2);
  const Score s = score_solution(sched, StaticTruth{kTruth}, {rec_at(sched[0], {3, 4, -12}, Quality::kFix)});
  EXPECT_NEAR(*s.fixed_error.d95_3d_m, 13.0, 1e-6);
  EXPECT_NEAR(*s.fixed_error.d95_h_m, 5.0, 1e-6);
  EXPECT_NEAR(*s.fixed_error.d95_v_m, 12.0, 1e-6);
  EXPECT_NEAR(s.per_epoch[0].err_enu_m->z(), -12.0, 1e-6);
  EXPECT_FALSE(s.epoch_interval_s.has_value());  // one epoch: no spacing
  EXPECT_FALSE(s.gaps.max_s.has_value());
}

TEST(Scorer, NothingProducedIsAllUnfixed) {
  const Score s = score_solution(schedule(25, 0.2), StaticTruth{kTruth}, {});
  EXPECT_EQ(s.epochs, 25u);
  EXPECT_DOUBLE_EQ(*s.p_v, 0.0);
  EXPECT_DOUBLE_EQ(*s.p_u, 1.0);
  EXPECT_FALSE(s.fixed_error.d95_3d_m.has_value());
  EXPECT_NEAR(*s.gaps.max_s, 5.0, 1e-9);
  EXPECT_EQ(s.gaps.lengths_epochs, (std::vector<std::size_t>{25}));
}

TEST(Scorer, AllFixedHasZeroGaps) {
  const auto sched = schedule(5, 0.2);
  std::vector<PosRecord> sol;
  for (const auto& t : sched) sol.push_back(rec_at(t, {0, 0, 0}, Quality::kFix));
  const Score s = score_solution(sched, StaticTruth{kTruth}, sol);
  EXPECT_DOUBLE_EQ(*s.p_v, 1.0);
  EXPECT_EQ(s.gaps.max_s, 0.0);
  EXPECT_EQ(s.gaps.p99_s, 0.0);
  EXPECT_NEAR(*s.epoch_interval_s, 0.2, 1e-12);
}

TEST(Scorer, EmptyScheduleHasNoProbabilities) {
  const Score s = score_solution(std::vector<GpsTime>{}, StaticTruth{kTruth}, {});
  EXPECT_EQ(s.epochs, 0u);
  EXPECT_FALSE(s.p_v.has_value());
  EXPECT_FALSE(s.gaps.max_s.has_value());
}

TEST(Truth, KinematicLinearInterpolation) {
  TrajectoryTruth tr;
  tr.max_gap_s = 1.0;
  tr.samples = {{kT0, Vec3(0, 0, 0)}, {kT0 + 1.0, Vec3(4, 8, -12)}, {kT0 + 3.0, Vec3(0, 0, 0)}};
  const Truth truth = tr;
  const auto a = truth_at(truth, kT0 + 0.25, 1e-3);
  ASSERT_TRUE(a.has_value());
  EXPECT_NEAR((*a - Vec3(1, 2, -3)).norm(), 0.0, 1e-12);
  EXPECT_EQ(truth_at(truth, kT0 + 1.0005, 1e-3), Vec3(4, 8, -12));  // sample within tolerance
  EXPECT_FALSE(truth_at(truth, kT0 + 2.0, 1e-3).has_value());         // gap of 2 s > 1 s
  EXPECT_FALSE(truth_at(truth, kT0 - 0.5, 1e-3).has_value());         // before the first sample
  EXPECT_FALSE(truth_at(truth, kT0 + 3.5, 1e-3).has_value());         // after the last
  EXPECT_EQ(truth_at(truth, kT0 - 0.0005, 1e-3), Vec3(0, 0, 0));
}

TEST(Scorer, KinematicTruthAndEpochsWithoutTruth) {
  // Truth moves 1 m/s east; samples at 1 Hz with a hole between 4 and 8 s.
  const gnss::Mat3 R = gnss::R_enu_from_ecef(gnss::geodetic_from_ecef(kTruth));
  TrajectoryTruth tr;
  for (const int i : {0, 1, 2, 3, 4, 8, 9})
    tr.samples.push_back({kT0 + static_cast<double>(i), kTruth + R.transpose() * Vec3(i, 0, 0)});
  const auto sched = schedule(19, 0.5);  // 0 .. 9 s
  std::vector<PosRecord> sol;
  for (const auto& t : sched) {
    const double x = t - kT0;
    // Fixed and exactly on the track, except unfixed at 3.5 .. 4.0 and 8.0 s.
    PosRecord r = rec_at(t, {x, 0, 0}, Quality::kFix);
    if ((x > 3.4 && x < 4.1) || std::abs(x - 8.0) < 0.1) r.q = Quality::kFloat;
    sol.push_back(r);
  }
  const Score s = score_solution(sched, tr, sol);
  EXPECT_EQ(s.epochs_without_truth, 7u);  // 4.5, 5.0, ..., 7.5
  EXPECT_EQ(s.epochs, 12u);
  EXPECT_EQ(s.fixed, 9u);
  EXPECT_NEAR(*s.fixed_error.d95_3d_m, 0.0, 1e-6);  // interpolation reproduces the track
  // Unfixed 3.5, 4.0 | no truth 4.5..7.5 | unfixed 8.0: two runs, not one of 3.
  EXPECT_EQ(s.gaps.lengths_epochs, (std::vector<std::size_t>{2, 1}));
  EXPECT_NEAR(*s.gaps.max_s, 1.0, 1e-12);
}

TEST(Scorer, EpochsOfTruthRoundsAndDeduplicates) {
  const std::vector<solution::TruthSample> tr = {{kT0 + 0.2002, Vec3::Zero()}, {kT0, Vec3::Zero()}, {kT0 + 0.2, Vec3::Zero()}};
  const auto e = epochs_of(tr);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0], kT0);
  EXPECT_NEAR(e[1] - kT0, 0.2, 1e-9);
}

// rnx2rtkp tags solutions at receiver-clock-corrected time: every record 5 ms off its epoch.
TEST(Scorer, RecordsFiveMillisecondsOffMatchWithinTheTolerance) {
  const auto sched = schedule(10, 0.2);
  std::vector<PosRecord> sol;
  for (const auto& t : sched) sol.push_back(rec_at(t + 0.005, {0, 0, 0.01}, Quality::kFix));
  const Score s = score_solution(sched, StaticTruth{kTruth}, sol);  // default 0.02 s
  EXPECT_EQ(s.records_matched, 10u);
  EXPECT_EQ(s.records_outside_schedule, 0u);
  EXPECT_DOUBLE_EQ(*s.p_v, 1.0);
  ScoreOptions strict;
  strict.time_tolerance_s = 1e-3;  // the old tolerance: all ten records fall outside
  const Score t = score_solution(sched, StaticTruth{kTruth}, sol, strict);
  EXPECT_EQ(t.records_matched, 0u);
  EXPECT_EQ(t.records_outside_schedule, 10u);
  EXPECT_DOUBLE_EQ(*t.p_v, 0.0);
}

TEST(Scorer, NearestRecordWinsAndOthersAreDuplicates) {
  const auto sched = schedule(2, 0.2);
  // Epoch 0: a float 15 ms late and a fix 4 ms early -> the fix. Epoch 1: a record 30 ms off.
  const std::vector<PosRecord> sol = {rec_at(sched[0] + 0.015, {0, 0, 0}, Quality::kFloat),
                                      rec_at(sched[0] - 0.004, {0, 0, 0}, Quality::kFix),
                                      rec_at(sched[1] + 0.030, {0, 0, 0}, Quality::kFix)};
  const Score s = score_solution(sched, StaticTruth{kTruth}, sol);
  EXPECT_EQ(s.per_epoch[0].state, EpochState::kSuccess);
  EXPECT_EQ(s.per_epoch[1].state, EpochState::kNoSolution);
  EXPECT_EQ(s.records_matched, 1u);
  EXPECT_EQ(s.records_duplicate, 1u);
  EXPECT_EQ(s.records_outside_schedule, 1u);
}

TEST(Scorer, ToleranceMustBeBelowHalfTheInterval) {
  const auto sched5hz = schedule(20, 0.2);
  ScoreOptions o;
  EXPECT_TRUE(check_time_tolerance(sched5hz, o, "tol").ok());  // 0.02 s at 5 Hz
  o.time_tolerance_s = 0.099;
  EXPECT_TRUE(check_time_tolerance(sched5hz, o, "tol").ok());
  o.time_tolerance_s = 0.1;  // a record half-way would match both neighbours
  const auto st = check_time_tolerance(sched5hz, o, "--time-tolerance-s");
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().where, "--time-tolerance-s");
  EXPECT_TRUE(check_time_tolerance(schedule(20, 1.0), o, "tol").ok());  // 1 Hz: up to 0.5 s
  o.epoch_interval_s = 0.1;  // an explicit interval is what is checked
  EXPECT_FALSE(check_time_tolerance(schedule(20, 1.0), o, "tol").ok());
  o.time_tolerance_s = 0.0;
  EXPECT_FALSE(check_time_tolerance(sched5hz, o, "tol").ok());
  EXPECT_TRUE(check_time_tolerance(schedule(1, 0.2), ScoreOptions{}, "tol").ok());  // no spacing
}

// Malformed source epochs stay in the schedule: with a time as ordinary (unsolved) epochs,
// without one as no-solution epochs in N.
TEST(Scorer, MalformedScheduleEpochsCountAsUnfixed) {
  EpochSchedule sched;
  sched.epochs = schedule(8, 0.2);  // epochs 6 and 7 stand for malformed ones with a time
  sched.malformed_timed = 2;
  sched.untimed_epochs = 2;
  std::vector<PosRecord> sol;
  for (int i = 0; i < 6; ++i) sol.push_back(rec_at(sched.epochs[static_cast<std::size_t>(i)], {0, 0, 0}, Quality::kFix));
  const Score s = score_solution(sched, StaticTruth{kTruth}, sol);
  EXPECT_EQ(s.schedule_epochs, 10u);
  EXPECT_EQ(s.schedule_malformed, 4u);
  EXPECT_EQ(s.schedule_untimed, 2u);
  EXPECT_EQ(s.epochs, 10u);
  EXPECT_EQ(s.no_solution, 4u);
  EXPECT_DOUBLE_EQ(*s.p_v, 0.6);
  EXPECT_EQ(s.per_epoch.size(), 8u);                                 // untimed: no per-epoch row
  EXPECT_EQ(s.gaps.lengths_epochs, (std::vector<std::size_t>{2}));  // and in no gap run
}

// Kinematic truth is taken at the record's own time tag: a record 5 ms late on a track moving
// 20 m/s east has no error, although the truth at the epoch is 10 cm away.
TEST(Scorer, KinematicErrorAtTheRecordTime) {
  const gnss::Mat3 R = gnss::R_enu_from_ecef(gnss::geodetic_from_ecef(kTruth));
  TrajectoryTruth tr;
  for (int i = 0; i <= 10; ++i)
    tr.samples.push_back({kT0 + 0.1 * i, kTruth + R.transpose() * Vec3(2.0 * i, 0, 0)});
  const auto sched = schedule(5, 0.2);
  std::vector<PosRecord> sol;
  for (const auto& t : sched) {
    const double x = 20.0 * (t + 0.005 - kT0);
    sol.push_back(rec_at(t + 0.005, {x, 0, 0}, Quality::kFix));
  }
  const Score s = score_solution(sched, tr, sol);
  EXPECT_EQ(s.fixed, 5u);
  EXPECT_NEAR(*s.fixed_error.d95_3d_m, 0.0, 1e-6);
}

}  // namespace
}  // namespace ldrn::metrics
