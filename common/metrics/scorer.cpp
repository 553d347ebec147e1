#include "common/metrics/scorer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/metrics/percentile.hpp"

namespace ldrn::metrics {

using gnss::GpsTime;
using gnss::Vec3;
using solution::PosRecord;
using solution::Quality;

std::string to_string(EpochState s) {
  switch (s) {
    case EpochState::kSuccess: return "success";
    case EpochState::kFailure: return "failure";
    case EpochState::kFloat: return "float";
    case EpochState::kOtherSolution: return "other";
    case EpochState::kNoSolution: return "none";
    case EpochState::kNoTruth: return "no_truth";
  }
  return "unknown";
}

namespace {

std::optional<Vec3> trajectory_at(const TrajectoryTruth& tr, const GpsTime& t, double tol_s) {
  const auto& s = tr.samples;
  const auto by_time = [](const solution::TruthSample& a, const GpsTime& b) { return a.t < b; };
  auto it = std::lower_bound(s.begin(), s.end(), t - tol_s, by_time);
  if (it != s.end() && std::abs(it->t - t) <= tol_s) return it->r_ecef_m;
  // it: first sample at or after t - tol; since it is not within tol, it->t > t + tol.
  if (it == s.end() || it == s.begin()) return std::nullopt;
  const auto lo = std::prev(it);
  const double span = it->t - lo->t;
  if (span > tr.max_gap_s || span <= 0.0) return std::nullopt;
  const double f = (t - lo->t) / span;
  return lo->r_ecef_m + f * (it->r_ecef_m - lo->r_ecef_m);
}

std::vector<GpsTime> unique_sorted(std::vector<GpsTime> v, double tol_s) {
  std::sort(v.begin(), v.end());
  std::vector<GpsTime> out;
  for (const auto& t : v)
    if (out.empty() || t - out.back() > tol_s) out.push_back(t);
  return out;
}

std::optional<double> median_spacing(const std::vector<GpsTime>& sched) {
  std::vector<double> d;
  for (std::size_t i = 1; i < sched.size(); ++i) d.push_back(sched[i] - sched[i - 1]);
  if (d.empty()) return std::nullopt;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return std::round(d[d.size() / 2] * 1e3) / 1e3;  // schedules are whole milliseconds
}

ErrorStats error_stats(const std::vector<Vec3>& enu) {
  ErrorStats s;
  s.count = enu.size();
  std::vector<double> d3, dh, dv;
  for (const auto& e : enu) {
    d3.push_back(e.norm());
    dh.push_back(std::hypot(e.x(), e.y()));
    dv.push_back(std::abs(e.z()));
  }
  s.d50_3d_m = percentile_nearest_rank(d3, 50);
  s.d50_h_m = percentile_nearest_rank(dh, 50);
  s.d50_v_m = percentile_nearest_rank(dv, 50);
  s.d95_3d_m = percentile_nearest_rank(d3, 95);
  s.d95_h_m = percentile_nearest_rank(dh, 95);
  s.d95_v_m = percentile_nearest_rank(dv, 95);
  return s;
}

RunStats run_stats(const std::vector<bool>& flags, std::size_t scored, std::optional<double> dt_s) {
  RunStats r;
  r.lengths_epochs = run_lengths(flags);
  for (const auto n : r.lengths_epochs) r.max_epochs = std::max(r.max_epochs, n);
  if (scored == 0 || !dt_s) return r;
  if (r.lengths_epochs.empty()) {
    r.p50_s = r.p99_s = r.max_s = 0.0;
    return r;
  }
  std::vector<double> sec;
  for (const auto n : r.lengths_epochs) sec.push_back(static_cast<double>(n) * *dt_s);
  r.p50_s = percentile_nearest_rank(sec, 50);
  r.p99_s = percentile_nearest_rank(sec, 99);
  r.max_s = static_cast<double>(r.max_epochs) * *dt_s;
  return r;
}

EpochState classify(const PosRecord& rec, double err_3d_m, double threshold_m) {
  if (rec.q == Quality::kFix) return err_3d_m <= threshold_m ? EpochState::kSuccess : EpochState::kFailure;
  if (rec.q == Quality::kFloat) return EpochState::kFloat;
  return EpochState::kOtherSolution;
}

}  // namespace

std::optional<Vec3> truth_at(const Truth& truth, const GpsTime& t, double tolerance_s) {
  if (const auto* st = std::get_if<StaticTruth>(&truth)) return st->r_ecef_m;
  return trajectory_at(std::get<TrajectoryTruth>(truth), t, tolerance_s);
}

std::vector<GpsTime> epochs_of(const std::vector<solution::TruthSample>& samples) {
  std::vector<GpsTime> t;
  for (const auto& s : samples) t.push_back(s.t.rounded(kTruthSampleTolerance_s));
  return unique_sorted(std::move(t), kTruthSampleTolerance_s / 2);
}

gnss::Status check_time_tolerance(const std::vector<GpsTime>& schedule, const ScoreOptions& opt,
                                  const std::string& field) {
  const double tol = opt.time_tolerance_s;
  if (!(tol > 0.0)) return gnss::Error{field, "the time tolerance must be positive"};
  const auto interval = opt.epoch_interval_s ? opt.epoch_interval_s : median_spacing(unique_sorted(schedule, 1e-6));
  if (!interval || tol < *interval / 2) return gnss::Status::success();
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "%.4g s is not below half the epoch interval (%.4g s): a record could match two epochs",
                tol, *interval);
  return gnss::Error{field, buf};
}

namespace {

// For each record (by index), the index of the scheduled epoch it is assigned to, if any.
std::vector<std::optional<std::size_t>> assign_records(const std::vector<GpsTime>& sched,
                                                       const std::vector<PosRecord>& sol, double tol) {
  std::vector<std::optional<std::size_t>> out(sol.size());
  for (std::size_t i = 0; i < sol.size(); ++i) {
    const auto it = std::lower_bound(sched.begin(), sched.end(), sol[i].t);
    std::optional<std::size_t> best;
    double best_dt = tol;
    if (it != sched.end() && std::abs(*it - sol[i].t) <= best_dt) {
      best = static_cast<std::size_t>(it - sched.begin());
      best_dt = std::abs(*it - sol[i].t);
    }
    if (it != sched.begin() && std::abs(*std::prev(it) - sol[i].t) <= best_dt)
      best = static_cast<std::size_t>(std::prev(it) - sched.begin());
    out[i] = best;
  }
  return out;
}

}  // namespace

Score score_solution(std::vector<GpsTime> schedule, const Truth& truth,
                     const std::vector<PosRecord>& solution, const ScoreOptions& opt) {
  EpochSchedule s;
  s.epochs = std::move(schedule);
  return score_solution(s, truth, solution, opt);
}

Score score_solution(const EpochSchedule& schedule_in, const Truth& truth,
                     const std::vector<PosRecord>& solution, const ScoreOptions& opt) {
  const double tol = opt.time_tolerance_s;
  const std::vector<GpsTime> schedule = unique_sorted(schedule_in.epochs, tol);
  Score sc;
  sc.schedule_epochs = schedule.size() + schedule_in.untimed_epochs;
  sc.schedule_malformed = schedule_in.malformed_timed + schedule_in.untimed_epochs;
  sc.schedule_untimed = schedule_in.untimed_epochs;
  sc.epoch_interval_s = opt.epoch_interval_s ? opt.epoch_interval_s : median_spacing(schedule);

  // Each epoch takes its nearest assigned record (the earliest in time, then in file order, on
  // a tie); the other assigned records are duplicates.
  const auto assigned = assign_records(schedule, solution, tol);
  std::vector<std::optional<std::size_t>> chosen(schedule.size());
  for (std::size_t i = 0; i < solution.size(); ++i) {
    if (!assigned[i]) {
      ++sc.records_outside_schedule;
      continue;
    }
    auto& c = chosen[*assigned[i]];
    const GpsTime& t = schedule[*assigned[i]];
    if (c) {
      ++sc.records_duplicate;
      const double d_new = std::abs(solution[i].t - t), d_old = std::abs(solution[*c].t - t);
      if (d_new < d_old || (d_new == d_old && solution[i].t < solution[*c].t)) c = i;
    } else {
      ++sc.records_matched;
      c = i;
    }
  }

  std::vector<Vec3> fixed_err, float_err;
  std::vector<bool> unfixed, failed;  // per scored epoch; no-truth epochs break runs
  for (std::size_t k = 0; k < schedule.size(); ++k) {
    EpochResult er;
    er.t = schedule[k];
    const PosRecord* rec = chosen[k] ? &solution[*chosen[k]] : nullptr;
    const auto r_truth = truth_at(truth, er.t, kTruthSampleTolerance_s);
    if (rec) er.q = rec->q;
    if (!r_truth) {
      er.state = EpochState::kNoTruth;
      ++sc.epochs_without_truth;
      unfixed.push_back(false);
      failed.push_back(false);
      sc.per_epoch.push_back(er);
      continue;
    }
    ++sc.epochs;
    if (!rec) {
      er.state = EpochState::kNoSolution;
      ++sc.no_solution;
    } else {
      const Vec3 r_t = truth_at(truth, rec->t, kTruthSampleTolerance_s).value_or(*r_truth);
      const Vec3 e = gnss::R_enu_from_ecef(gnss::geodetic_from_ecef(r_t)) * (rec->r_ecef_m - r_t);
      er.err_enu_m = e;
      er.state = classify(*rec, e.norm(), opt.fix_threshold_m);
    }
    switch (er.state) {
      case EpochState::kSuccess: ++sc.successes; ++sc.fixed; fixed_err.push_back(*er.err_enu_m); break;
      case EpochState::kFailure: ++sc.failures; ++sc.fixed; fixed_err.push_back(*er.err_enu_m); break;
      case EpochState::kFloat: ++sc.floats; float_err.push_back(*er.err_enu_m); break;
      case EpochState::kOtherSolution: ++sc.other_solutions; break;
      default: break;
    }
    unfixed.push_back(!is_fixed(er.state));
    failed.push_back(er.state == EpochState::kFailure);
    sc.per_epoch.push_back(er);
  }
  // Untimed malformed epochs: the rover had to solve them; nothing can match them.
  sc.epochs += schedule_in.untimed_epochs;
  sc.no_solution += schedule_in.untimed_epochs;

  if (sc.epochs > 0) {
    const double n = static_cast<double>(sc.epochs);
    sc.p_v = static_cast<double>(sc.fixed) / n;
    sc.p_s = static_cast<double>(sc.successes) / n;
    sc.p_f = static_cast<double>(sc.failures) / n;
    sc.p_u = 1.0 - *sc.p_v;
  }
  sc.fixed_error = error_stats(fixed_err);
  sc.float_error = error_stats(float_err);
  sc.gaps = run_stats(unfixed, sc.epochs, sc.epoch_interval_s);
  sc.wrong_fix_runs = run_stats(failed, sc.epochs, sc.epoch_interval_s);
  return sc;
}

}  // namespace ldrn::metrics
