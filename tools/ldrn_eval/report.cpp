#include "tools/ldrn_eval/report.hpp"

#include <fmt/format.h>

#include <optional>

namespace ldrn::eval {

namespace {

std::string num(const std::optional<double>& v, double scale, int decimals, int width) {
  if (!v) return fmt::format("{:>{}}", "-", width);
  return fmt::format("{:>{}.{}f}", *v * scale, width, decimals);
}

nlohmann::json opt_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

std::string format_table(const std::vector<ScoredSolution>& rows) {
  std::size_t lw = 5;
  bool ints = false;
  for (const auto& r : rows) {
    lw = std::max(lw, r.label.size());
    ints = ints || r.integers.has_value();
  }
  std::string s = fmt::format("{:<{}} {:>7} {:>8} {:>7} {:>7} {:>7}", "label", lw, "epochs", "no_truth", "P_V%", "P_S%", "P_F%");
  if (ints) s += fmt::format(" {:>7}", "P_Fi%");
  s += fmt::format(" {:>7} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "P_U%", "d95_3d_cm", "d95_h_cm", "d95_v_cm", "gap_p99_s",
                   "gap_max_s");
  for (const auto& r : rows) {
    const auto& c = r.score;
    s += fmt::format("{:<{}} {:>7} {:>8} {} {} {}", r.label, lw, c.epochs, c.epochs_without_truth, num(c.p_v, 100, 2, 7),
                     num(c.p_s, 100, 2, 7), num(c.p_f, 100, 2, 7));
    if (ints) {  // appended piecewise: GCC 12 -O3 reports a false -Wrestrict on " " + string
      s += ' ';
      s += num(r.integers ? r.integers->p_f_integer : std::nullopt, 100, 2, 7);
    }
    s += fmt::format(" {} {} {} {} {} {}\n", num(c.p_u, 100, 2, 7), num(c.fixed_error.d95_3d_m, 100, 2, 9),
                     num(c.fixed_error.d95_h_m, 100, 2, 9), num(c.fixed_error.d95_v_m, 100, 2, 9),
                     num(c.gaps.p99_s, 1, 1, 9), num(c.gaps.max_s, 1, 1, 9));
  }
  return s;
}

nlohmann::json to_json(const std::vector<ScoredSolution>& rows, const metrics::ScoreOptions& opt) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& r : rows) {
    const auto& c = r.score;
    nlohmann::json j;
    j["label"] = r.label;
    j["file"] = r.file;
    j["epochs"] = c.epochs;
    j["schedule_epochs"] = c.schedule_epochs;
    j["epochs_without_truth"] = c.epochs_without_truth;
    j["schedule_malformed"] = c.schedule_malformed;
    j["schedule_untimed"] = c.schedule_untimed;
    j["fixed"] = c.fixed;
    j["successes"] = c.successes;
    j["failures"] = c.failures;
    j["float"] = c.floats;
    j["other"] = c.other_solutions;
    j["no_solution"] = c.no_solution;
    j["records_matched"] = c.records_matched;
    j["records_duplicate"] = c.records_duplicate;
    j["records_outside_schedule"] = c.records_outside_schedule;
    j["P_V"] = opt_json(c.p_v);
    j["P_S"] = opt_json(c.p_s);
    j["P_F"] = opt_json(c.p_f);
    j["P_U"] = opt_json(c.p_u);
    j["d95_3d_m"] = opt_json(c.fixed_error.d95_3d_m);
    j["d95_h_m"] = opt_json(c.fixed_error.d95_h_m);
    j["d95_v_m"] = opt_json(c.fixed_error.d95_v_m);
    j["d50_3d_m"] = opt_json(c.fixed_error.d50_3d_m);
    j["d50_h_m"] = opt_json(c.fixed_error.d50_h_m);
    j["d50_v_m"] = opt_json(c.fixed_error.d50_v_m);
    j["float_d95_3d_m"] = opt_json(c.float_error.d95_3d_m);
    j["epoch_interval_s"] = opt_json(c.epoch_interval_s);
    j["gap_count"] = c.gaps.lengths_epochs.size();
    j["gap_p50_s"] = opt_json(c.gaps.p50_s);
    j["gap_p99_s"] = opt_json(c.gaps.p99_s);
    j["gap_max_s"] = opt_json(c.gaps.max_s);
    j["gap_lengths_epochs"] = c.gaps.lengths_epochs;
    j["wrong_fix_runs"] = c.wrong_fix_runs.lengths_epochs.size();
    j["wrong_fix_run_max_s"] = opt_json(c.wrong_fix_runs.max_s);
    j["wrong_fix_run_lengths_epochs"] = c.wrong_fix_runs.lengths_epochs;
    j["fix_threshold_m"] = opt.fix_threshold_m;
    j["time_tolerance_s"] = opt.time_tolerance_s;
    j["percentile_method"] = "nearest-rank";
    if (r.integers) {
      const auto& n = *r.integers;
      j["P_F_integer"] = opt_json(n.p_f_integer);
      j["integer_failures"] = n.failures;
      j["integer_failures_within_threshold"] = n.failures_within_threshold;
      j["integer_fixed_checked"] = n.fixed_checked;
      j["integer_fixed_unchecked"] = n.fixed_unchecked;
      j["integer_dd_judged"] = n.dd_judged;
      j["integer_dd_wrong"] = n.dd_wrong;
      j["integer_dd_unknown"] = n.dd_unknown;
    }
    arr.push_back(std::move(j));
  }
  return arr;
}

}  // namespace ldrn::eval
