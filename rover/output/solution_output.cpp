#include "rover/output/solution_output.hpp"

#include <algorithm>
#include <fmt/format.h>

#include "common/rinex/antenna_delta.hpp"
#include "common/solution/nmea.hpp"

namespace ldrn::rover {

std::optional<solution::Quality> pos_quality(rtk::FixStatus s) {
  switch (s) {
    case rtk::FixStatus::kFixed: return solution::Quality::kFix;
    case rtk::FixStatus::kFloat: return solution::Quality::kFloat;
    case rtk::FixStatus::kSingle: return solution::Quality::kSingle;
    case rtk::FixStatus::kNone: return std::nullopt;
  }
  return std::nullopt;
}

gnss::Vec3 reported_position(const rtk::EpochSolution& s, const gnss::Vec3& rover_delta_hen_m) {
  return rinex::marker_from_arp(s.r_ecef_m, rover_delta_hen_m);
}

std::optional<solution::PosRecord> pos_record(const rtk::EpochSolution& s, const gnss::Vec3& rover_delta_hen_m) {
  const auto q = pos_quality(s.status);
  if (!q) return std::nullopt;
  solution::PosRecord rec;
  rec.t = s.time;
  rec.r_ecef_m = reported_position(s, rover_delta_hen_m);
  rec.q = *q;
  rec.ns = s.n_sats;
  if (s.status != rtk::FixStatus::kSingle) rec.cov_ecef_m2 = s.cov_r_m2;
  rec.age_s = s.diag.age_s;
  rec.ratio = s.status == rtk::FixStatus::kFixed ? std::min(s.ratio, 999.9) : 0.0;
  return rec;
}

std::string diag_csv_header() {
  return "gps_week,gps_tow_s,status,n_candidates,n_screened,n_dd,nis_per_dof,nis_threshold,float_trials,"
         "aperture_trials,ils_dim,q1,q2,mu,pf_ils,reset,float_test_failed,fit_rejected,age_s,time_update_failed,"
         "wtest_groups_skipped,nis_dof,wtest_max,wtest_threshold,fit_threshold,n_amb_carried,n_phase_breaks,carried_dropped,"
         "fix_inconsistent,geometry_rejected,phase_geometry_min,precision_rejected,fix_sigma_m,partial_trials,n_amb_fixed,variance_factor_code,variance_factor_phase,fit_stat,carried_confirmed,excluded,screened\n";
}

std::string diag_csv_row(const rtk::EpochSolution& s) {
  const auto& d = s.diag;
  std::string excl, scr;
  for (const auto& e : d.excluded)
    excl += fmt::format("{}{}:{}:{}", excl.empty() ? "" : " ", e.sat.to_string(), e.freq.to_string(), e.stage);
  for (const auto& x : d.screened)
    scr += fmt::format("{}{}:{}:{}", scr.empty() ? "" : " ", x.sat.to_string(), x.sig.code(), x.reason);
  return fmt::format(
      "{},{:.3f},{},{},{},{},{:.4f},{:.2f},{},{},{},{:.4f},{:.4f},{:.4f},{:.3e},{},{},{},{:.3f},{},{},{},{:.3f},{:.3f},{:.3f},{},{},"
      "{},{},{},{:.3f},{},{:.4f},{},{},{:.5f},{:.5f},{:.4f},{},{},{}\n",
      s.time.week(), s.time.tow_s(), rtk::to_string(s.status), d.n_candidates, d.n_screened, d.n_dd, d.nis_per_dof,
      d.nis_threshold, d.float_trials, d.aperture_trials, d.ils_dim, d.q1, d.q2, d.mu, d.pf_ils, d.reset ? 1 : 0,
      d.float_test_failed ? 1 : 0, d.fit_rejected ? 1 : 0, d.age_s, d.time_update_failed ? 1 : 0,
      d.wtest_groups_skipped, d.nis_dof, d.wtest_max, d.wtest_threshold, d.fit_threshold, d.n_amb_carried,
      d.n_phase_breaks, d.carried_dropped ? 1 : 0, d.fix_inconsistent ? 1 : 0, d.geometry_rejected ? 1 : 0,
      d.phase_geometry_min, d.precision_rejected ? 1 : 0, d.fix_sigma_m, d.partial_trials, d.n_amb_fixed,
      d.variance_factor_code, d.variance_factor_phase, d.fit_stat, d.carried_confirmed ? d.confirm_strength : 0, excl, scr);
}

std::string fixed_dd_csv_header() { return "gps_week,gps_tow_s,sat,ref,band,n_cyc\n"; }

std::string fixed_dd_csv_rows(const rtk::EpochSolution& s) {
  std::string out;
  if (s.status != rtk::FixStatus::kFixed) return out;
  for (const auto& r : s.diag.residuals)
    out += fmt::format("{},{:.3f},{},{},{},{}\n", s.time.week(), s.time.tow_s(), r.sat.to_string(), r.ref.to_string(),
                       r.freq.band, r.n_fixed_cyc);
  return out;
}

gnss::Result<SolutionOutput> SolutionOutput::open(const SolutionOutputOptions& o,
                                                  const solution::PosHeaderInfo& header) {
  auto pos = solution::PosWriter::open(o.pos_path, o.pos_format);
  if (!pos) return pos.error();
  if (auto st = pos->write_header(header); !st) return st.error();
  const std::string diag_path = o.diag_path.empty() ? o.pos_path + ".diag.csv" : o.diag_path;
  const std::string nmea_path = o.nmea_path.empty() ? o.pos_path + ".nmea" : o.nmea_path;
  File diag(std::fopen(diag_path.c_str(), "w"));
  if (!diag) return gnss::Error{diag_path, "cannot open for writing"};
  File nmea(std::fopen(nmea_path.c_str(), "w"));
  if (!nmea) return gnss::Error{nmea_path, "cannot open for writing"};
  const std::string fixed_dd_path = o.fixed_dd_path.empty() ? o.pos_path + ".fixed_dd.csv" : o.fixed_dd_path;
  File fixed_dd(std::fopen(fixed_dd_path.c_str(), "w"));
  if (!fixed_dd) return gnss::Error{fixed_dd_path, "cannot open for writing"};
  if (std::fputs(diag_csv_header().c_str(), diag.get()) < 0) return gnss::Error{diag_path, "write failed"};
  if (std::fputs(fixed_dd_csv_header().c_str(), fixed_dd.get()) < 0) return gnss::Error{fixed_dd_path, "write failed"};
  return SolutionOutput(std::move(*pos), std::move(diag), std::move(nmea), std::move(fixed_dd), diag_path, nmea_path,
                        fixed_dd_path, o.rover_delta_hen_m);
}

gnss::Result<std::optional<solution::PosRecord>> SolutionOutput::write(const rtk::EpochSolution& s) {
  ++counts_.epochs;
  switch (s.status) {
    case rtk::FixStatus::kFixed: ++counts_.fixed; break;
    case rtk::FixStatus::kFloat: ++counts_.floats; break;
    case rtk::FixStatus::kSingle: ++counts_.single; break;
    case rtk::FixStatus::kNone: ++counts_.none; break;
  }
  if (std::fputs(diag_csv_row(s).c_str(), diag_.get()) < 0) return gnss::Error{diag_path_, "write failed"};
  if (const std::string dd = fixed_dd_csv_rows(s); !dd.empty() && std::fputs(dd.c_str(), fixed_dd_.get()) < 0)
    return gnss::Error{fixed_dd_path_, "write failed"};
  auto rec = pos_record(s, delta_hen_m_);
  if (!rec) return rec;
  if (auto st = pos_.write(*rec); !st) return st.error();
  const std::string gga = solution::nmea_gga(*rec, s.n_sats, 1.0) + "\r\n";
  if (std::fputs(gga.c_str(), nmea_.get()) < 0) return gnss::Error{nmea_path_, "write failed"};
  return rec;
}

gnss::Status SolutionOutput::flush() {
  if (auto st = pos_.flush(); !st) return st;
  if (std::fflush(diag_.get()) != 0) return gnss::Error{diag_path_, "write failed"};
  if (std::fflush(nmea_.get()) != 0) return gnss::Error{nmea_path_, "write failed"};
  if (std::fflush(fixed_dd_.get()) != 0) return gnss::Error{fixed_dd_path_, "write failed"};
  return {};
}

}  // namespace ldrn::rover
