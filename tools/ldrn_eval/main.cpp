// ldrn_eval: scores RTK solutions (.pos) against truth over an epoch schedule
// (DESIGN.md section 5). See common/metrics/scorer.hpp for the definitions.
//
//   ldrn_eval (--truth FILE | --truth-ecef X,Y,Z | --truth-llh LAT,LON,H)
//             --solution S.pos [--label L] [--solution S2.pos --label L2 ...]
//             [--schedule R.obs] [--json out.json] [--plots DIR] [--fix-threshold-m 0.30]
//             [--time-tolerance-s 0.02]
//             [--true-ambiguities ambiguities.csv --ambiguity-base ID [--ambiguity-rover ROVR]
//              --fixed-integers S.pos.fixed_dd.csv ...]
//
// Schedule: --schedule R.obs (RINEX epochs, malformed ones included: see schedule.hpp); else
// the epochs of a truth file. Static truth needs --schedule: without it only the epochs some
// solution produced could be scored, and an epoch no solution produced would vanish.
// Exit codes: 0 success, 1 bad input or output failure, CLI11's codes for usage errors.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/constants.hpp"
#include "common/metrics/scorer.hpp"
#include "common/solution/pos_file.hpp"
#include "common/solution/truth_file.hpp"
#include "tools/ldrn_eval/integers.hpp"
#include "tools/ldrn_eval/plots.hpp"
#include "tools/ldrn_eval/report.hpp"
#include "tools/ldrn_eval/schedule.hpp"

namespace {

using ldrn::gnss::Error;
using ldrn::gnss::Result;
using ldrn::gnss::Vec3;
namespace metrics = ldrn::metrics;
namespace solution = ldrn::solution;

constexpr std::size_t kErrorsShown = 5;

Result<Vec3> parse_triplet(const std::string& s, const std::string& opt) {
  std::vector<double> v;
  std::size_t b = 0;
  while (b <= s.size()) {
    const auto e = std::min(s.find(',', b), s.size());
    const std::string tok = s.substr(b, e - b);
    try {
      std::size_t used = 0;
      const double x = std::stod(tok, &used);
      if (used != tok.size() || !std::isfinite(x)) throw std::invalid_argument(tok);
      v.push_back(x);
    } catch (const std::exception&) {
      return Error{opt, fmt::format("'{}' is not a number", tok)};
    }
    b = e + 1;
  }
  if (v.size() != 3) return Error{opt, fmt::format("expected three comma-separated numbers, got '{}'", s)};
  return Vec3(v[0], v[1], v[2]);
}

void warn_errors(const std::vector<Error>& errors, std::size_t total, const std::string& what) {
  if (total == 0) return;
  std::fprintf(stderr, "ldrn_eval: warning: %zu %s skipped\n", total, what.c_str());
  for (std::size_t i = 0; i < errors.size() && i < kErrorsShown; ++i)
    std::fprintf(stderr, "  %s\n", errors[i].message().c_str());
}

int fail(const Error& e) {
  std::fprintf(stderr, "ldrn_eval: error: %s\n", e.message().c_str());
  return 1;
}

struct Args {
  std::string truth_file, truth_ecef, truth_llh, schedule, json, plots;
  std::vector<std::string> solutions, labels, fixed_integers;
  std::string true_ambiguities, ambiguity_base, ambiguity_rover = "ROVR";
  double truth_max_gap_s = 1.0;
  metrics::ScoreOptions score;
  std::optional<double> epoch_interval_s;
  bool strict = false;
};

Result<metrics::Truth> load_truth(const Args& a) {
  if (!a.truth_ecef.empty()) {
    auto v = parse_triplet(a.truth_ecef, "--truth-ecef");
    if (!v) return v.error();
    if (v->norm() < 6.0e6 || v->norm() > 7.0e6)
      return Error{"--truth-ecef", "point is not near the Earth's surface (|r| outside 6000-7000 km)"};
    return metrics::Truth{metrics::StaticTruth{*v}};
  }
  if (!a.truth_llh.empty()) {
    auto v = parse_triplet(a.truth_llh, "--truth-llh");
    if (!v) return v.error();
    if (std::abs(v->x()) > 90.0 || std::abs(v->y()) > 360.0)
      return Error{"--truth-llh", "latitude must be in [-90, 90] and longitude in [-360, 360] degrees"};
    return metrics::Truth{metrics::StaticTruth{ldrn::gnss::ecef_from_geodetic(
        {v->x() * ldrn::gnss::kDegToRad, v->y() * ldrn::gnss::kDegToRad, v->z()})}};
  }
  auto tr = solution::read_truth_file(a.truth_file);
  if (!tr) return tr.error();
  warn_errors(tr->errors, tr->bad_rows, "bad truth rows in " + a.truth_file);
  if (a.strict && tr->bad_rows > 0) return tr->errors.front();
  metrics::TrajectoryTruth t;
  t.samples = std::move(tr->samples);
  t.max_gap_s = a.truth_max_gap_s;
  return metrics::Truth{std::move(t)};
}

int run(const Args& a) {
  if (a.labels.size() > a.solutions.size())
    return fail({"--label", fmt::format("{} labels for {} solutions", a.labels.size(), a.solutions.size())});
  auto truth = load_truth(a);
  if (!truth) return fail(truth.error());
  if (a.fixed_integers.size() > a.solutions.size())
    return fail({"--fixed-integers", fmt::format("{} files for {} solutions", a.fixed_integers.size(), a.solutions.size())});
  if (!a.fixed_integers.empty() && a.true_ambiguities.empty())
    return fail({"--fixed-integers", "needs --true-ambiguities (the simulator's ambiguities.csv)"});
  if (!a.true_ambiguities.empty() && a.ambiguity_base.empty())
    return fail({"--ambiguity-base", "the base station id the solutions were computed against (e.g. MAST)"});
  std::optional<metrics::AmbiguityTruth> amb;
  if (!a.true_ambiguities.empty()) {
    auto rows = ldrn::eval::read_ambiguities(a.true_ambiguities);
    if (!rows) return fail(rows.error());
    amb.emplace(std::move(*rows));
  }

  std::vector<ldrn::eval::ScoredSolution> rows;
  std::vector<std::vector<solution::PosRecord>> sols;
  for (std::size_t i = 0; i < a.solutions.size(); ++i) {
    auto f = solution::read_pos(a.solutions[i]);
    if (!f) return fail(f.error());
    warn_errors(f->errors, f->bad_rows, "bad rows in " + a.solutions[i]);
    if (f->records.empty() && f->bad_rows > 0)
      return fail({a.solutions[i], "no valid solution rows; first error: " + f->errors.front().message()});
    if (a.strict && f->bad_rows > 0) return fail(f->errors.front());
    ldrn::eval::ScoredSolution row;
    row.file = a.solutions[i];
    row.label = i < a.labels.size() ? a.labels[i] : std::filesystem::path(a.solutions[i]).stem().string();
    rows.push_back(row);
    sols.push_back(std::move(f->records));
  }

  metrics::EpochSchedule sched;
  if (!a.schedule.empty()) {
    auto s = ldrn::eval::read_schedule(a.schedule);
    if (!s) return fail(s.error());
    warn_errors(s->errors, s->skipped_epochs, "malformed epochs in " + a.schedule);
    if (s->skipped_epochs > 0)
      std::fprintf(stderr,
                   "ldrn_eval: the %zu malformed epochs stay in the schedule as epochs to solve (%zu with a "
                   "readable time, %zu without: scored as no solution)\n",
                   s->skipped_epochs, s->epochs.malformed_timed, s->epochs.untimed_epochs);
    sched = std::move(s->epochs);
  } else if (const auto* tr = std::get_if<metrics::TrajectoryTruth>(&*truth)) {
    sched.epochs = metrics::epochs_of(tr->samples);
    std::fprintf(stderr, "ldrn_eval: no --schedule: using the %zu epochs of the truth file\n", sched.epochs.size());
  } else {
    return fail({"--schedule",
                 "static truth (--truth-ecef/--truth-llh) needs the rover's observation file as the schedule: "
                 "without it, epochs no solution produced would not be counted"});
  }

  metrics::ScoreOptions opt = a.score;
  opt.epoch_interval_s = a.epoch_interval_s;
  if (auto st = metrics::check_time_tolerance(sched.epochs, opt, "--time-tolerance-s"); !st) return fail(st.error());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].score = metrics::score_solution(sched, *truth, sols[i], opt);
    if (amb && i < a.fixed_integers.size()) {
      auto fixed = ldrn::eval::read_fixed_integers(a.fixed_integers[i]);
      if (!fixed) return fail(fixed.error());
      rows[i].integers = metrics::score_integers(rows[i].score, *fixed, *amb, a.ambiguity_rover, a.ambiguity_base,
                                                 opt.time_tolerance_s);
    }
    const auto& c = rows[i].score;
    if (c.records_outside_schedule > 0 || c.records_duplicate > 0)
      std::fprintf(stderr, "ldrn_eval: %s: %zu records outside the schedule, %zu duplicates ignored\n",
                   rows[i].label.c_str(), c.records_outside_schedule, c.records_duplicate);
    if (c.epochs_without_truth > 0)
      std::fprintf(stderr, "ldrn_eval: %s: %zu scheduled epochs without truth not scored\n",
                   rows[i].label.c_str(), c.epochs_without_truth);
  }

  std::fputs(ldrn::eval::format_table(rows).c_str(), stdout);

  if (!a.json.empty()) {
    std::ofstream out(a.json);
    out << ldrn::eval::to_json(rows, opt).dump(2) << "\n";
    if (!out) return fail({a.json, "cannot write JSON report"});
  }
  if (!a.plots.empty()) {
    if (!ldrn::eval::gnuplot_available()) {
      std::fprintf(stderr, "ldrn_eval: gnuplot not found on PATH: skipping plots (apt install gnuplot-nox)\n");
    } else if (auto st = ldrn::eval::write_plots(a.plots, rows); !st) {
      return fail(st.error());
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ldrn_eval: score RTK solutions (P_V, P_S, P_F, P_U, d95, availability gaps)"};
  Args a;
  auto* g = app.add_option_group("truth", "exactly one truth source");
  g->add_option("--truth", a.truth_file, "truth file: RTKLIB .pos or CSV (gps_week,gps_tow_s,x/y/z_ecef_m or lat_deg,lon_deg,h_m)");
  g->add_option("--truth-ecef", a.truth_ecef, "static truth X,Y,Z (m, WGS-84 ECEF)");
  g->add_option("--truth-llh", a.truth_llh, "static truth LAT,LON,H (deg, deg, m ellipsoidal)");
  g->require_option(1);
  app.add_option("--solution", a.solutions, "solution .pos file (repeatable)")->required()->check(CLI::ExistingFile);
  app.add_option("--label", a.labels, "label of the corresponding --solution (default: file stem)");
  app.add_option("--schedule", a.schedule, "RINEX observation file whose epochs are the schedule")->check(CLI::ExistingFile);
  app.add_option("--json", a.json, "write the scores as a JSON array");
  app.add_option("--plots", a.plots, "write PNG figures (gnuplot) into this directory");
  app.add_option("--fix-threshold-m", a.score.fix_threshold_m, "3D error above which a fix is wrong")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--time-tolerance-s", a.score.time_tolerance_s,
                 "a record matches the nearest schedule epoch within this (below half the epoch interval)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--truth-max-gap-s", a.truth_max_gap_s, "no truth interpolation across wider sample gaps")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--epoch-interval-s", a.epoch_interval_s, "gap length unit (default: median schedule spacing)")
      ->check(CLI::PositiveNumber);
  app.add_option("--true-ambiguities", a.true_ambiguities,
                 "simulator ambiguities.csv: also score fixes by the true DD integers (P_F_integer)")
      ->check(CLI::ExistingFile);
  app.add_option("--ambiguity-base", a.ambiguity_base, "receiver id of the base in ambiguities.csv (e.g. MAST)");
  app.add_option("--ambiguity-rover", a.ambiguity_rover, "receiver id of the rover in ambiguities.csv")
      ->capture_default_str();
  app.add_option("--fixed-integers", a.fixed_integers,
                 "the rover's <pos>.fixed_dd.csv of the corresponding --solution (repeatable, in order)")
      ->check(CLI::ExistingFile);
  app.add_flag("--strict", a.strict, "any bad row in a solution or truth file is an error");
  CLI11_PARSE(app, argc, argv);
  return run(a);
}
