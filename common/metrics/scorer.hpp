#pragma once
// The scorer behind ldrn_eval: one solution against truth over an epoch schedule
// (DESIGN.md section 5; paper, "Performance Metrics": d95, P_V, P_S, P_F, P_U).
//
// Schedule: the epochs the rover had to solve (the rover RINEX file's epochs, including the
// malformed ones whose time the reader could read), sorted, epochs closer than the time
// tolerance merged, plus EpochSchedule::untimed_epochs malformed epochs whose time is unknown.
// Per scheduled epoch t_i:
//  * truth r_T: a static point, or a trajectory interpolated linearly in time between the
//    two samples bracketing the time if they are at most TrajectoryTruth::max_gap_s apart (a
//    sample within kTruthSampleTolerance_s is used as is). An epoch with no truth at t_i is NOT
//    scored: it is counted in Score::epochs_without_truth, left out of every denominator, and
//    it ends any running gap or wrong-fix run.
//  * solution: every record is assigned to the nearest scheduled epoch if it is within
//    ScoreOptions::time_tolerance_s of it (records_outside_schedule otherwise); an epoch takes
//    the nearest of its records (the earliest on a tie), the others count as
//    records_duplicate. The tolerance absorbs receiver-clock-corrected time tags (rnx2rtkp
//    tags solutions at t_rx - dt_rx: a u-blox F9P's epochs sit 5 ms off the whole second) and
//    must be below half the epoch interval (check_time_tolerance), so that a record within
//    the tolerance of one epoch is within it of no other. At 5 Hz (0.2 s) the default 0.02 s
//    is a tenth of the interval; anything >= 0.1 s is refused. The error is taken against the truth at
//    the record's own time tag (the time its position refers to), or at t_i when the truth
//    cannot be interpolated there (the last few ms of a trajectory).
//  * state: fixed (Q = 1) -> success if |r - r_T| <= fix_threshold_m else failure;
//    Q = 2 -> float; any other Q -> other solution; no record -> no solution.
//    Float, other and no solution are all "unfixed": an epoch where the rover produced
//    nothing counts as unfixed, never as missing.
//  * error: e = R_enu_from_ecef(truth) (r - r_T); 3D = |e|, horizontal = hypot(e_E, e_N),
//    vertical = |e_U| (local ENU at the truth position).
//  * untimed epochs (a malformed epoch line: the epoch existed, its time is unreadable) are
//    scored as no solution: they are in N and in no_solution, but in no gap run (their place
//    in time is unknown). Without a time they cannot be checked against truth: they are
//    scored whatever the truth (conservative: P_V can only go down).
//
// Over the N scored epochs: P_V = fixed / N, P_S = successes / N, P_F = failures / N,
// P_U = 1 - P_V (so P_V = P_S + P_F). d50/d95 are nearest-rank percentiles (percentile.hpp) of
// the errors of all fixed epochs (successes and failures), and of float epochs separately.
// Availability gaps are maximal runs of consecutive unfixed scored epochs; their length in
// seconds is count x epoch interval (the median spacing of the schedule unless
// ScoreOptions::epoch_interval_s is given). Gap p50/p99/max are nearest-rank over the runs and
// are 0 when there is no gap. Wrong-fix runs are maximal runs of consecutive failures.
// All probabilities and statistics are std::nullopt when N = 0 (or no fixed epochs for d95).
// Pure functions: no I/O.
#include <cstddef>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/result.hpp"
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

// A truth sample this close to the wanted time is used as is (no interpolation).
inline constexpr double kTruthSampleTolerance_s = 1e-3;

struct ScoreOptions {
  double fix_threshold_m = 0.30;           // success/failure split of fixed epochs (3D error)
  double time_tolerance_s = 0.02;          // record <-> schedule epoch; < half the epoch interval
  std::optional<double> epoch_interval_s;  // gap length unit; default: median schedule spacing
};

// The epochs the rover had to solve.
struct EpochSchedule {
  std::vector<gnss::GpsTime> epochs;  // any order; epochs within the tolerance are merged
  std::size_t malformed_timed = 0;    // of epochs: malformed in the source, time known
  std::size_t untimed_epochs = 0;     // malformed, time unknown (not in epochs): scored unfixed
};

// Error unless 0 < time_tolerance_s < interval / 2, interval = opt.epoch_interval_s or the
// median spacing of the schedule (no check for a schedule of fewer than two epochs).
// field names the tolerance in the error (e.g. "--time-tolerance-s").
gnss::Status check_time_tolerance(const std::vector<gnss::GpsTime>& schedule, const ScoreOptions& opt,
                                  const std::string& field);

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
  std::size_t schedule_epochs = 0;       // unique scheduled epochs, untimed ones included
  std::size_t epochs = 0;                // scored epochs (N): schedule minus epochs without truth
  std::size_t epochs_without_truth = 0;
  std::size_t schedule_malformed = 0;    // malformed source epochs in the schedule (timed + untimed)
  std::size_t schedule_untimed = 0;      // of which time unknown (scored as no solution)
  std::size_t fixed = 0, successes = 0, failures = 0;
  std::size_t floats = 0, other_solutions = 0, no_solution = 0;
  std::size_t records_matched = 0, records_duplicate = 0, records_outside_schedule = 0;
  std::optional<double> p_v, p_s, p_f, p_u;
  ErrorStats fixed_error, float_error;
  std::optional<double> epoch_interval_s;
  RunStats gaps;            // runs of unfixed epochs
  RunStats wrong_fix_runs;  // runs of failures
  std::vector<EpochResult> per_epoch;  // one per unique timed scheduled epoch, in time order
};

// Precondition: check_time_tolerance(schedule.epochs, opt) holds.
Score score_solution(const EpochSchedule& schedule, const Truth& truth,
                     const std::vector<solution::PosRecord>& solution, const ScoreOptions& opt = {});
Score score_solution(std::vector<gnss::GpsTime> schedule, const Truth& truth,
                     const std::vector<solution::PosRecord>& solution, const ScoreOptions& opt = {});

// Unique sample times (rounded to kTruthSampleTolerance_s), sorted: the schedule of a
// trajectory truth when no RINEX schedule is given.
std::vector<gnss::GpsTime> epochs_of(const std::vector<solution::TruthSample>& samples);

}  // namespace ldrn::metrics
