#pragma once
// The scorer behind ldrn_eval: one solution against truth over an epoch schedule
// (DESIGN.md section 5; paper, "Performance Metrics": d95, P_V, P_S, P_F, P_U).
//
// Per scheduled epoch t_i (the rover's 5 Hz schedule, sorted, duplicates removed):
//  * truth r_T(t_i): a static point, or a trajectory interpolated linearly in time between the
//    two samples bracketing t_i if they are at most TrajectoryTruth::max_gap_s apart (a sample
//    within match_tolerance_s of t_i is used as is). An epoch with no truth is NOT scored: it
//    is counted in Score::epochs_without_truth, left out of every denominator, and it ends any
//    running gap or wrong-fix run.
//  * solution: the record whose time is within match_tolerance_s of t_i (the earliest if
//    several; the others count as records_duplicate). Records matching no epoch are ignored
//    and counted (records_outside_schedule).
//  * state: fixed (Q = 1) -> success if |r - r_T| <= fix_threshold_m else failure;
//    Q = 2 -> float; any other Q -> other solution; no record -> no solution.
//    Float, other and no solution are all "unfixed": an epoch where the rover produced
//    nothing counts as unfixed, never as missing.
//  * error: e = R_enu_from_ecef(truth) (r - r_T); 3D = |e|, horizontal = hypot(e_E, e_N),
//    vertical = |e_U| (local ENU at the truth position).
//
// Over the N scored epochs: P_V = fixed / N, P_S = successes / N, P_F = failures / N,
// P_U = 1 - P_V (so P_V = P_S + P_F). d50/d95 are nearest-rank percentiles (percentile.hpp) of
// the errors of all fixed epochs (successes and failures), and of float epochs separately.
// Availability gaps are maximal runs of consecutive unfixed scored epochs; their length in
// seconds is count x epoch interval (the median spacing of the schedule unless
// ScoreOptions::epoch_interval_s is given). Gap p50/p99/max are nearest-rank over the runs and
// are 0 when there is no gap. Wrong-fix runs are maximal runs of consecutive failures.
// All probabilities and statistics are std::nullopt when N = 0 (or no fixed epochs for d95).
// Pure function: no I/O.
#include <cstddef>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/time.hpp"
#include "common/solution/pos_file.hpp"
#include "common/solution/truth_file.hpp"

namespace ldrn::metrics {

struct StaticTruth {
  gnss::Vec3 r_ecef_m{0, 0, 0};
};

struct TrajectoryTruth {
  std::vector<solution::TruthSample> samples;  // sorted by time
  double max_gap_s = 1.0;                      // no interpolation across wider sample gaps
};

using Truth = std::variant<StaticTruth, TrajectoryTruth>;

// Truth position at t (see the header comment), or nullopt when it cannot be interpolated.
std::optional<gnss::Vec3> truth_at(const Truth& truth, const gnss::GpsTime& t, double tolerance_s);

enum class EpochState { kSuccess, kFailure, kFloat, kOtherSolution, kNoSolution, kNoTruth };
std::string to_string(EpochState s);
inline bool is_fixed(EpochState s) { return s == EpochState::kSuccess || s == EpochState::kFailure; }

struct EpochResult {
  gnss::GpsTime t;                          // scheduled epoch
  EpochState state = EpochState::kNoSolution;
  std::optional<solution::Quality> q;       // of the matched record
  std::optional<gnss::Vec3> err_enu_m;      // solution - truth, ENU at truth (needs both)
};

struct ScoreOptions {
  double fix_threshold_m = 0.30;           // success/failure split of fixed epochs (3D error)
  double match_tolerance_s = 1e-3;         // schedule <-> record (and truth sample) matching
  std::optional<double> epoch_interval_s;  // gap length unit; default: median schedule spacing
};

struct ErrorStats {
  std::size_t count = 0;
  std::optional<double> d50_3d_m, d50_h_m, d50_v_m;
  std::optional<double> d95_3d_m, d95_h_m, d95_v_m;
};

struct RunStats {
  std::vector<std::size_t> lengths_epochs;  // in order of occurrence
  std::size_t max_epochs = 0;
  std::optional<double> p50_s, p99_s, max_s;  // nullopt when no scored epochs or no interval
};

struct Score {
  std::size_t schedule_epochs = 0;       // unique scheduled epochs
  std::size_t epochs = 0;                // scored epochs (N): schedule minus epochs without truth
  std::size_t epochs_without_truth = 0;
  std::size_t fixed = 0, successes = 0, failures = 0;
  std::size_t floats = 0, other_solutions = 0, no_solution = 0;
  std::size_t records_matched = 0, records_duplicate = 0, records_outside_schedule = 0;
  std::optional<double> p_v, p_s, p_f, p_u;
  ErrorStats fixed_error, float_error;
  std::optional<double> epoch_interval_s;
  RunStats gaps;            // runs of unfixed epochs
  RunStats wrong_fix_runs;  // runs of failures
  std::vector<EpochResult> per_epoch;  // one per unique scheduled epoch, in time order
};

Score score_solution(std::vector<gnss::GpsTime> schedule, const Truth& truth,
                     const std::vector<solution::PosRecord>& solution, const ScoreOptions& opt = {});

// Unique record times (rounded to tolerance_s), sorted: the schedule to use when there is none.
std::vector<gnss::GpsTime> epochs_of(const std::vector<solution::PosRecord>& records, double tolerance_s);
std::vector<gnss::GpsTime> epochs_of(const std::vector<solution::TruthSample>& samples, double tolerance_s);

}  // namespace ldrn::metrics
