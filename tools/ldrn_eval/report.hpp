#pragma once
// ldrn_eval output: the console table and the JSON report of scored solutions.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/metrics/integer_check.hpp"
#include "common/metrics/scorer.hpp"

namespace ldrn::eval {

struct ScoredSolution {
  std::string label;
  std::string file;
  metrics::Score score;
  std::optional<metrics::IntegerScore> integers;  // with --true-ambiguities and --fixed-integers
};

// One row per solution: label, epochs (scored, N), no_truth (scheduled epochs without truth,
// outside N), P_V/P_S/P_F/P_U in %, d95 3D/H/V in cm, gap p99/max
// in s; "-" for values that do not exist (no fixed epoch, no epoch spacing). When any row has an
// integer check, a P_Fi% column (P_F by the true integers) follows P_F%.
std::string format_table(const std::vector<ScoredSolution>& rows);

// One object per solution. Probabilities are fractions, distances metres, times seconds,
// absent values null. Keys: label, file, epochs, schedule_epochs, epochs_without_truth,
// schedule_malformed (malformed RINEX epochs kept in the schedule), schedule_untimed (of which
// without a readable time, scored as no solution), fixed,
// successes, failures, float, other, no_solution, records_matched, records_duplicate,
// records_outside_schedule, P_V, P_S, P_F, P_U, d95_3d_m, d95_h_m, d95_v_m, d50_3d_m,
// d50_h_m, d50_v_m, float_d95_3d_m, epoch_interval_s, gap_count, gap_p50_s, gap_p99_s,
// gap_max_s, gap_lengths_epochs, wrong_fix_runs, wrong_fix_run_max_s,
// wrong_fix_run_lengths_epochs, fix_threshold_m, time_tolerance_s, percentile_method; with an
// integer check also P_F_integer, integer_failures, integer_failures_within_threshold,
// integer_fixed_checked, integer_fixed_unchecked, integer_dd_judged, integer_dd_wrong,
// integer_dd_unknown (common/metrics/integer_check.hpp).
nlohmann::json to_json(const std::vector<ScoredSolution>& rows, const metrics::ScoreOptions& opt);

}  // namespace ldrn::eval
