#include "rover/live/solution_msg.hpp"

#include <algorithm>
#include <cmath>

namespace ldrn::rover {

proto::FixKind fix_kind(rtk::FixStatus s) {
  switch (s) {
    case rtk::FixStatus::kFixed: return proto::FixKind::kFixed;
    case rtk::FixStatus::kFloat: return proto::FixKind::kFloat;
    case rtk::FixStatus::kSingle: return proto::FixKind::kSingle;
    case rtk::FixStatus::kNone: return proto::FixKind::kNone;
  }
  return proto::FixKind::kNone;
}

proto::SolutionMsg solution_msg(const rtk::EpochSolution& s, const gnss::Vec3& reported_r_ecef_m,
                                const std::string& rover_id, const std::string& reference_station) {
  proto::SolutionMsg m;
  m.rover_id = rover_id;
  m.time = s.time;
  m.r_ecef_m = reported_r_ecef_m;
  m.v_ecef_mps = s.v_ecef_mps;
  m.cov_r_m2 = 0.5 * (s.cov_r_m2 + s.cov_r_m2.transpose());
  m.fix = fix_kind(s.status);
  m.n_dd = s.diag.n_dd;
  m.n_sats = s.n_sats;
  m.test_statistic = std::isfinite(s.diag.nis_per_dof) ? s.diag.nis_per_dof : 0.0;
  m.ratio = std::isfinite(s.ratio) ? std::min(s.ratio, 1e6) : 0.0;
  m.age_of_data_s = s.diag.age_s;
  m.reference_station = reference_station;
  return m;
}

}  // namespace ldrn::rover
