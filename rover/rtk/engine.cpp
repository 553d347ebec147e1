#include "rover/rtk/engine.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "common/gnss/constants.hpp"
#include "rover/rtk/numerics/distributions.hpp"
#include "rover/rtk/numerics/lambda.hpp"
#include "rover/rtk/numerics/srif.hpp"
#include "rover/rtk/partial_fix.hpp"
#include "rover/rtk/phase_continuity.hpp"

namespace ldrn::rtk {

std::string to_string(FixStatus s) {
  switch (s) {
    case FixStatus::kNone: return "none";
    case FixStatus::kSingle: return "single";
    case FixStatus::kFloat: return "float";
    case FixStatus::kFixed: return "fixed";
  }
  return "?";
}

struct RtkEngine::FloatSolve {
  DdSystem sys;
  MixedSolve ms;
  double nis_per_dof = 0;
  int dof = 0;
  double nis_threshold = 0;  // per dof, for this solve's dof
  double w_max = 0;   // largest |w| of the code rows (w-test on only)
  std::vector<double> w;  // every tested w (signed), in candidate order
  int w_groups_skipped = 0;  // DD groups the w-test could not whiten (CodeWTest::groups_skipped)
  int w_flagged = -1; // candidate whose |w| exceeds the w-test threshold, else -1
  bool passed = false;
  std::vector<int> prior_from;  // persistent mode: per ambiguity column, PriorRows::from
  int n_carried = 0;
};

std::string to_string(TestThresholds t) {
  switch (t) {
    case TestThresholds::kConstant: return "constant";
    case TestThresholds::kRates: return "rates";
    case TestThresholds::kBMethod: return "b_method";
  }
  return "?";
}

std::string to_string(AmbiguityMode m) {
  switch (m) {
    case AmbiguityMode::kEpoch: return "epoch";
    case AmbiguityMode::kPersistent: return "persistent";
    case AmbiguityMode::kConfirmed: return "confirmed";
  }
  return "?";
}

// The code w-test's outlier directions when the code DD rows share one covariance (DdSystem::
// code_chol_m, the ionosphere-weighted model): an outlier on a satellite-signal's code is a unit
// DD vector on its row (−1 on every row of its group when it is the reference), whitened by the
// same factor as the rows.
template <class Test>
void code_wtest_joint(const DdSystem& sys, long nx, long rows, Test& test) {
  const long m_dd = sys.n_code;
  const auto L = sys.code_chol_m.triangularView<Eigen::Lower>();
  auto whitened = [&](const Eigen::VectorXd& dd) {
    Eigen::VectorXd ct = Eigen::VectorXd::Zero(rows);
    ct.segment(nx, m_dd) = L.solve(dd);
    return ct;
  };
  for (long k0 = 0; k0 < m_dd;) {
    const int ref = sys.code_ids[static_cast<size_t>(k0)].ref_cand;
    long k1 = k0;
    while (k1 < m_dd && sys.code_ids[static_cast<size_t>(k1)].ref_cand == ref) ++k1;
    for (long k = k0; k < k1; ++k) test(sys.code_ids[static_cast<size_t>(k)].cand, whitened(Eigen::VectorXd::Unit(m_dd, k)));
    Eigen::VectorXd r = Eigen::VectorXd::Zero(m_dd);
    r.segment(k0, k1 - k0).setConstant(-1.0);
    test(ref, whitened(r));
    k0 = k1;
  }
}

CodeWTest code_wtest(const Eigen::MatrixXd& R_prior, const DdSystem& sys, const DdCandidates& c) {
  CodeWTest out;
  out.w.assign(c.list.size(), 0.0);
  const long nx = R_prior.rows();
  const long m = sys.y.size();
  const long nn = sys.H_amb.cols();
  const long m_dd = sys.n_code;
  if (nx < 3 || R_prior.cols() != nx || m == 0 || sys.H_pos.rows() != m || sys.H_amb.rows() != m ||
      static_cast<long>(sys.code_ids.size()) != m_dd)
    return out;
  // When the ambiguities enter only the carrier rows, one per row (the usual case: m - m_dd ==
  // nn), they absorb those rows completely (zero redundancy), so the projection P⊥ is that of the
  // prior + code rows alone: a (nx + m_dd) x nx system instead of (nx + m) x (nx + nn).
  const bool reduced = m - m_dd == nn && sys.H_amb.topRows(m_dd).isZero(0.0);
  const long used = reduced ? m_dd : m;
  const long rows = nx + used, cols = reduced ? nx : nx + nn;
  if (rows <= cols) return out;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, cols);
  A.topLeftCorner(nx, nx) = R_prior;
  A.block(nx, 0, used, 3) = sys.H_pos.topRows(used);
  if (!reduced) A.block(nx, nx, m, nn) = sys.H_amb;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
  b.segment(nx, used) = sys.y.head(used);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd Q1 = qr.householderQ() * Eigen::MatrixXd::Identity(rows, cols);
  const Eigen::VectorXd e = b - Q1 * (Q1.transpose() * b);  // ẽ = P⊥ b

  auto test = [&](int cand, const Eigen::VectorXd& ct) {
    const double cc = ct.squaredNorm();
    const double red = cc - (Q1.transpose() * ct).squaredNorm();  // c̃ᵀ P⊥ c̃
    if (!(cc > 0) || red < 1e-6 * cc) return;
    const double w = ct.dot(e) / std::sqrt(red);
    out.w[static_cast<size_t>(cand)] = w;
    const double aw = std::abs(w);
    const bool tie = out.cand >= 0 && std::abs(aw - out.w_max) <= 1e-9 * std::max(1.0, aw);
    if ((out.cand < 0 || aw > out.w_max) && !tie) {
      out.w_max = aw;
      out.cand = cand;
    } else if (tie && c.list[static_cast<size_t>(cand)].score < c.list[static_cast<size_t>(out.cand)].score) {
      out.cand = cand;
    }
  };
  // Code rows correlated across groups (the ionosphere-weighted model): whitened by the factor
  // of all code rows (code_wtest_joint below).
  if (sys.code_chol_m.rows() == m_dd && m_dd > 0) {
    code_wtest_joint(sys, nx, rows, test);
    return out;
  }
  // Groups are consecutive code rows sharing a reference (build_dd_system's order).
  for (long k0 = 0; k0 < m_dd;) {
    const int ref = sys.code_ids[static_cast<size_t>(k0)].ref_cand;
    long k1 = k0;
    while (k1 < m_dd && sys.code_ids[static_cast<size_t>(k1)].ref_cand == ref) ++k1;
    const long n = k1 - k0;
    Eigen::MatrixXd C = Eigen::MatrixXd::Constant(n, n, c.list[static_cast<size_t>(ref)].var_code_sd_m2);
    for (long k = 0; k < n; ++k)
      C(k, k) += c.list[static_cast<size_t>(sys.code_ids[static_cast<size_t>(k0 + k)].cand)].var_code_sd_m2;
    const Eigen::LLT<Eigen::MatrixXd> llt(C);
    if (llt.info() != Eigen::Success || !C.allFinite()) {
      ++out.groups_skipped;
      k0 = k1;
      continue;
    }
    auto whitened = [&](const Eigen::VectorXd& dd) {
      Eigen::VectorXd ct = Eigen::VectorXd::Zero(rows);
      ct.segment(nx + k0, n) = llt.matrixL().solve(dd);
      return ct;
    };
    for (long k = 0; k < n; ++k) test(sys.code_ids[static_cast<size_t>(k0 + k)].cand, whitened(Eigen::VectorXd::Unit(n, k)));
    test(ref, whitened(-Eigen::VectorXd::Ones(n)));
    k0 = k1;
  }
  return out;
}

double phase_geometry_strength(const Eigen::MatrixXd& H_pos) {
  if (H_pos.rows() < 3 || H_pos.cols() != 3 || !H_pos.allFinite()) return 0.0;
  return Eigen::JacobiSVD<Eigen::MatrixXd>(H_pos).singularValues()(2);
}

EpochFit epoch_fit_chi2(const DdSystem& sys, const Eigen::VectorXd& n_cyc) {
  EpochFit f;
  const long m = sys.y.size();
  if (n_cyc.size() != sys.H_amb.cols() || sys.H_pos.rows() != m || m <= 3) return f;
  const Eigen::VectorXd r = sys.y - sys.H_amb * n_cyc;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(sys.H_pos);
  if (qr.rank() < 3) return f;
  const Eigen::VectorXd e = r - sys.H_pos * qr.solve(r);
  f.chi2 = e.squaredNorm();
  f.dof = static_cast<int>(m) - 3;
  return f;
}

double position_sigma_max_m(const Eigen::Matrix3d& C) {
  if (!C.allFinite()) return 0.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (C + C.transpose()), Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) return 0.0;
  const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(2);
  if (lmin < -1e-12 * std::max(1.0, std::abs(lmax))) return std::numeric_limits<double>::infinity();
  return std::sqrt(std::max(0.0, lmax));
}

RtkEngine::RtkEngine(RtkOptions opt, const nav::NavStore& nav, const gnss::Vec3& base_ecef_m, AntennaModels antennas,
                     DifferenceTestTable table)
    : opt_(std::move(opt)),
      nav_(nav),
      base_ecef_m_(base_ecef_m),
      ant_(std::move(antennas)),
      table_(std::move(table)),
      rover_cn0_({opt_.cn0_rel_quantile, opt_.cn0_rel_bin_deg, opt_.cn0_rel_min_samples}),
      base_cn0_({opt_.cn0_rel_quantile, opt_.cn0_rel_bin_deg, opt_.cn0_rel_min_samples}),
      track_({opt_.vel_noise_h_mps, opt_.vel_noise_v_mps, opt_.fix_dynamics_alpha, opt_.fix_dynamics_max_gap_s}),
      vf_({opt_.variance_factor_tau_s, opt_.variance_factor_min_dof, opt_.variance_factor_code_min, opt_.variance_factor_max},
          {opt_.variance_factor_tau_s, opt_.variance_factor_min_dof, opt_.variance_factor_phase_min, opt_.variance_factor_max}) {
  if (opt_.test_thresholds == TestThresholds::kConstant) wtest_threshold_ = opt_.float_wtest_max;
  else wtest_threshold_ = opt_.wtest_alpha > 0 ? normal_two_sided_z(opt_.wtest_alpha) : 0.0;
  if (opt_.fix_radius_m > 0 && opt_.fix_radius_alpha > 0)
    fix_sigma_max_m_ = opt_.fix_radius_m / normal_two_sided_z(opt_.fix_radius_alpha);
  if (opt_.ambiguity_mode == AmbiguityMode::kConfirmed) {
    // This engine runs as the epoch mode (only kPersistent changes its path); beside it the same
    // options in persistent mode.
    RtkOptions p = opt_;
    p.ambiguity_mode = AmbiguityMode::kPersistent;
    carried_engine_ = std::make_unique<RtkEngine>(std::move(p), nav_, base_ecef_m_, ant_, table_);
    confirm_.emplace(FixConfirmationOptions{opt_.confirm_tolerance_m, opt_.confirm_window_s, opt_.confirm_window_single_s});
  }
}

EpochSolution RtkEngine::process(const gnss::ObsEpoch& rover, const gnss::ObsEpoch* base) {
  EpochSolution e = process_own(rover, base);
  if (!carried_engine_) return e;
  EpochSolution c = carried_engine_->process(rover, base);
  const bool take = confirm_->take_carried(rover.time, e.status == FixStatus::kFixed, e.r_ecef_m,
                                           c.status == FixStatus::kFixed, c.r_ecef_m);
  EpochSolution& out = take ? c : e;
  out.diag.carried_confirmed = take;
  out.diag.confirm_strength = confirm_->strength();
  return std::move(out);
}

double RtkEngine::nis_threshold_per_dof(int dof) const {
  if (opt_.test_thresholds == TestThresholds::kConstant) return opt_.nis_threshold;
  if (dof <= 0) return 0.0;
  const auto k = static_cast<size_t>(dof);
  if (nis_thr_cache_.size() <= k) nis_thr_cache_.resize(k + 1, 0.0);
  double& t = nis_thr_cache_[k];
  if (t == 0.0) {
    const double a = opt_.test_thresholds == TestThresholds::kRates
                         ? opt_.float_nis_alpha
                         : b_method_alpha(opt_.wtest_alpha, opt_.test_md_beta, dof);
    t = chi2_upper_quantile(a, dof) / dof;
  }
  return t;
}

double RtkEngine::fit_threshold(int n) const {
  if (n <= 0) return 0.0;
  if (opt_.test_thresholds == TestThresholds::kConstant) return opt_.fix_q1_per_dim_max * n;
  if (!(opt_.fix_fit_alpha > 0)) return 0.0;
  const auto k = static_cast<size_t>(n);
  if (fit_thr_cache_.size() <= k) fit_thr_cache_.resize(k + 1, 0.0);
  double& t = fit_thr_cache_[k];
  if (t == 0.0) t = chi2_upper_quantile(opt_.fix_fit_alpha, n);
  return t;
}

Cn0Thresholds RtkEngine::cn0_thresholds() const {
  if (opt_.cn0_mask != Cn0Mask::kRelative) return {};
  auto thr = [this](const Cn0Reference& ref) {
    return [this, &ref](const gnss::Signal& sig, double el_rad) {
      const auto r = ref.reference_dbhz(sig, el_rad);
      return r ? *r - opt_.cn0_rel_margin_db : opt_.cn0_min_dbhz;
    };
  };
  return {thr(rover_cn0_), thr(base_cn0_)};
}

bool RtkEngine::dynamics_check(const gnss::GpsTime& t, const SrifState& c, const Vec6& base_x, EpochDiagnostics& d) {
  const auto dx = c.estimate();
  const auto P = c.covariance();
  if (!dx || !P || dx->size() < 6) return false;
  const Vec6 x = base_x + dx->head<6>();
  const Mat6 P6 = P->topLeftCorner<6, 6>();
  const Eigen::Matrix3d C = P6.topLeftCorner<3, 3>();
  if (track_.recent(t)) {
    const FixTrackTest r = track_.test(t, x.head<3>(), C);
    d.dynamics_tested = true;
    d.dynamics_d2 = r.d2;
    if (!r.passed) {
      d.dynamics_rejected = true;
      return false;
    }
    track_.update(t, x.head<3>(), C);
    return true;
  }
  if (opt_.fix_start_pf_ils_max > 0 && !(d.pf_ils <= opt_.fix_start_pf_ils_max)) {
    d.start_rejected = true;
    return false;
  }
  track_.start(t, x, P6);
  return true;
}

bool RtkEngine::reset_from_code(const gnss::ObsEpoch& rover, EpochDiagnostics& d) {
  const gnss::Vec3 start = initialized_ ? gnss::Vec3(x_.head<3>()) : base_ecef_m_;
  const nav::SppResult spp = nav::single_point(rover, nav_, start, opt_.elevation_min_deg * gnss::kDegToRad);
  if (!spp.ok) return false;
  x_.head<3>() = spp.r_ecef_m;
  x_.tail<3>().setZero();
  R_.setZero();
  R_.diagonal().head<3>().setConstant(1.0 / opt_.reset_pos_sigma_m);
  R_.diagonal().tail<3>().setConstant(1.0 / opt_.reset_vel_sigma_mps);
  initialized_ = true;
  d.reset = true;
  xe_ = x_;
  Re_ = R_;
  have_e_ = opt_.ambiguity_mode == AmbiguityMode::kPersistent && opt_.persist_epoch_fallback;
  carried_.reset();
  validated_.clear();
  return true;
}

bool RtkEngine::time_update(double dt) {
  if (dt == 0.0) return true;
  if (!(dt > 0.0)) return false;
  Mat6 F = Mat6::Identity();
  F.block<3, 3>(0, 3) = dt * Eigen::Matrix3d::Identity();
  // Velocity random walk in ENU, rotated into ECEF: Q = q [dt^3/3 dt^2/2; dt^2/2 dt] per axis.
  const gnss::Mat3 Renu = gnss::R_enu_from_ecef(gnss::geodetic_from_ecef(x_.head<3>()));
  const Eigen::Vector3d q_enu(opt_.vel_noise_h_mps * opt_.vel_noise_h_mps, opt_.vel_noise_h_mps * opt_.vel_noise_h_mps,
                              opt_.vel_noise_v_mps * opt_.vel_noise_v_mps);
  const Eigen::Matrix3d Qa = Renu.transpose() * q_enu.asDiagonal() * Renu;
  Mat6 Q;
  Q << Qa * (dt * dt * dt / 3.0), Qa * (dt * dt / 2.0), Qa * (dt * dt / 2.0), Qa * dt;
  SrifState s{R_, Eigen::VectorXd::Zero(6)};
  const auto up = rtk::time_update(s, F, Q);
  if (!up || !up->R.allFinite()) return false;
  x_ = F * x_;
  R_ = up->R;  // centred: z stays ~0 because the prior is expressed about x_
  if (have_e_) {  // persistent mode's epoch-engine prior, same dynamics
    const auto ue = rtk::time_update(SrifState{Re_, Eigen::VectorXd::Zero(6)}, F, Q);
    have_e_ = ue && ue->R.allFinite();
    if (have_e_) {
      xe_ = F * xe_;
      Re_ = ue->R;
    }
  }
  if (carried_) {  // [x; N]: F_j = diag(F, I), Q_j = diag(Q, 0)
    Eigen::MatrixXd& P = carried_->P;
    carried_->memo.clear();
    const long k = P.rows() - 6;
    P.topLeftCorner<6, 6>() = F * P.topLeftCorner<6, 6>() * F.transpose() + Q;
    if (k > 0) {
      P.topRightCorner(6, k) = F * P.topRightCorner(6, k);
      P.bottomLeftCorner(k, 6) = P.topRightCorner(6, k).transpose();
      // Per update, at most persist_amb_noise_dt_max_s of it (options.hpp): the noise stands in for
      // the correlation of consecutive updates' phase errors, not for a drift of the integer.
      const double dt_n = opt_.persist_amb_noise_dt_max_s > 0 ? std::min(dt, opt_.persist_amb_noise_dt_max_s) : dt;
      P.bottomRightCorner(k, k).diagonal().array() += opt_.persist_amb_noise_cyc * opt_.persist_amb_noise_cyc * dt_n;
    }
  }
  return true;
}

RtkEngine::FloatSolve RtkEngine::solve_float(const DdCandidates& c, const std::vector<nav::SatGeometry>& geo,
                                             const std::vector<bool>& active) const {
  FloatSolve f;
  f.sys = build_dd_system(c, geo, active, opt_);
  const long m = f.sys.y.size();
  Eigen::MatrixXd Hx = Eigen::MatrixXd::Zero(m, 6);
  Hx.leftCols<3>() = f.sys.H_pos;
  if (epoch_prior_) {
    // The epoch engine's own prior (persistent mode's fallback, engine header): centred at xe_,
    // so the DD system, linearised about x_, is moved to xe_ (δ = xe_ − x_, linear in δ).
    const Eigen::Vector3d delta = (xe_ - x_).head<3>();
    f.sys.y -= f.sys.H_pos * delta;
    f.sys.phase_y_m -= f.sys.phase_H_pos_m * delta;
  }
  const Eigen::MatrixXd& R_prior = epoch_prior_ ? Re_ : R_;
  const PriorRows pr = epoch_prior_ ? PriorRows{Eigen::MatrixXd(), Eigen::VectorXd(), std::vector<int>(static_cast<size_t>(f.sys.n_phase), 0), 0}
                                    : carried_prior(f.sys, c);
  f.prior_from = pr.from;
  f.n_carried = pr.n_carried;
  if (pr.n_carried > 0) {
    // The joint prior rows replace the prior on x (they contain its marginal).
    const long r = pr.A.rows(), nn = f.sys.n_phase;
    Eigen::MatrixXd Ax(r + m, 6), An(r + m, nn);
    Eigen::VectorXd b(r + m);
    Ax << pr.A.leftCols(6), Hx;
    An << pr.A.rightCols(nn), f.sys.H_amb;
    b << pr.b, f.sys.y;
    f.ms = solve_mixed(srif_diffuse(6), Ax, An, b);
  } else {
    f.ms = solve_mixed(SrifState{R_prior, Eigen::VectorXd::Zero(6)}, Hx, f.sys.H_amb, f.sys.y);
  }
  const int dof = static_cast<int>(m) + pr.n_carried - f.sys.n_phase;
  f.dof = dof;
  f.nis_per_dof = dof > 0 ? f.ms.chi2 / dof : 0.0;
  f.nis_threshold = nis_threshold_per_dof(dof);
  f.passed = f.ms.ok && (dof <= 0 || f.nis_per_dof <= f.nis_threshold);
  if (wtest_threshold_ > 0 && f.ms.ok) {
    const CodeWTest w = code_wtest(R_prior, f.sys, c);
    f.w_max = w.w_max;
    f.w_groups_skipped = w.groups_skipped;
    f.w.clear();
    for (size_t i = 0; i < w.w.size(); ++i)
      if (w.w[i] != 0.0) f.w.push_back(w.w[i]);
    if (w.cand >= 0 && w.w_max > wtest_threshold_) {
      f.w_flagged = w.cand;
      f.passed = false;
    }
  }
  return f;
}

namespace {
// Candidate exclusion order: lowest quality score first. A DD combination's score is the lower of
// its satellites'; the reference is shared by all, so the order is by the satellite's own score.
std::vector<int> exclusion_order(const DdCandidates& c, const DdSystem& sys) {
  std::vector<int> order;
  for (const auto& id : sys.code_ids) order.push_back(id.cand);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return c.list[a].score < c.list[b].score; });
  return order;
}

// The square-root information of the state (covariance P, factor R) with white noise added to
// the position block so that each axis' standard deviation is at least sigma_min_m
// (options.hpp fix_probation_pos_sigma_m): R' upper triangular, R'ᵀR' = (P + D)⁻¹. R when
// nothing is added or the inflated covariance cannot be factored (not positive definite).
Eigen::MatrixXd floor_position_sigma(const Eigen::MatrixXd& R, const Eigen::MatrixXd& P, double sigma_min_m) {
  Eigen::MatrixXd Pp = P;
  bool added = false;
  for (int k = 0; k < 3 && k < Pp.rows(); ++k) {
    const double add = sigma_min_m * sigma_min_m - Pp(k, k);
    if (add > 0) {
      Pp(k, k) += add;
      added = true;
    }
  }
  if (!added) return R;
  const Eigen::LLT<Eigen::MatrixXd> llt(Pp.inverse());
  if (llt.info() != Eigen::Success) return R;
  return llt.matrixU();
}

// How many carrier bands (GPS L1 and Galileo E1 one, L2 another, ...) the determined DD
// ambiguities of sys span (options.hpp fix_probation_min_bands).
int determined_bands(const DdSystem& sys, const std::vector<bool>& determined) {
  std::vector<char> bands;
  for (size_t j = 0; j < sys.ids.size() && j < determined.size(); ++j) {
    const char b = sys.ids[j].freq.band;
    if (determined[j] && std::find(bands.begin(), bands.end(), b) == bands.end()) bands.push_back(b);
  }
  return static_cast<int>(bands.size());
}

// The aperture exclusion's fit-guided candidates (options.hpp aperture_fit_guided): for the
// failed trial's ILS best integers `best` of the float solve (ms over sys.ids), the candidates
// with the largest |w_c|, w_c = uᵀ R_nᵀ (z_n − R_n ň) / ‖R_n u‖, u = +1 on c's DDs and −1 on the
// DDs c is the reference of (Q⁻¹ = R_nᵀ R_n), those above w_min (the code w-test's z), at most k
// of them, largest first.
std::vector<int> fit_guided_candidates(const MixedSolve& ms, const DdSystem& sys, const Eigen::VectorXd& best, int k,
                                       double w_min) {
  std::vector<int> out;
  const int n = ms.n_n;
  if (k <= 0 || !ms.ok || best.size() != n || static_cast<int>(sys.ids.size()) != n) return out;
  const Eigen::VectorXd g = ms.R_n.transpose() * (ms.z_n - ms.R_n * best);
  std::vector<int> cands;
  for (const auto& id : sys.ids) {
    for (int c : {id.cand, id.ref_cand})
      if (c >= 0 && std::find(cands.begin(), cands.end(), c) == cands.end()) cands.push_back(c);
  }
  std::vector<std::pair<double, int>> w;
  for (int c : cands) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < n; ++j) {
      if (sys.ids[static_cast<size_t>(j)].cand == c) u[j] = 1.0;
      if (sys.ids[static_cast<size_t>(j)].ref_cand == c) u[j] = -1.0;
    }
    const double den = (ms.R_n * u).norm();
    if (den > 0 && std::abs(u.dot(g)) / den > w_min) w.emplace_back(std::abs(u.dot(g)) / den, c);
  }
  std::stable_sort(w.begin(), w.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (size_t i = 0; i < w.size() && static_cast<int>(i) < k; ++i) out.push_back(w[i].second);
  return out;
}
}  // namespace

bool RtkEngine::float_search(const DdCandidates& c, const std::vector<nav::SatGeometry>& geo, std::vector<bool>& active,
                             FloatSolve& out, EpochDiagnostics& d) const {
  out = solve_float(c, geo, active);
  ++d.float_trials;
  if (out.passed || opt_.exclusion_depth <= 0) return out.passed;
  FloatSolve best = out;
  // Beyond the paper (w-test on): data snooping. While the code w-test flags a
  // satellite-signal, exclude it (cumulatively) and re-test, spending the exclusion depth; the
  // score-ordered search below then starts from what is left.
  std::vector<bool> base = active;
  std::vector<int> snooped;
  const FloatSolve first = out;
  const int snoop_max = std::min(opt_.exclusion_depth, opt_.float_wtest_exclusion_max);
  while (out.w_flagged >= 0 && static_cast<int>(snooped.size()) < snoop_max) {
    snooped.push_back(out.w_flagged);
    base[static_cast<size_t>(out.w_flagged)] = false;
    out = solve_float(c, geo, base);
    ++d.float_trials;
    if (out.passed) {
      active = base;
      for (int k : snooped) d.excluded.push_back({c.list[static_cast<size_t>(k)].sat, c.list[static_cast<size_t>(k)].freq, "float_w"});
      return true;
    }
    if (out.ms.ok && out.nis_per_dof < best.nis_per_dof) best = out;
  }
  if (out.w_flagged >= 0 && !snooped.empty()) {
    // Still flagging after snoop_max exclusions: suspect the prior, not the data. Undo.
    base = active;
    snooped.clear();
    out = first;
  }
  auto accept = [&](std::vector<bool>& a, FloatSolve& t) {
    active = a;
    out = std::move(t);
    for (int k : snooped) d.excluded.push_back({c.list[static_cast<size_t>(k)].sat, c.list[static_cast<size_t>(k)].freq, "float_w"});
  };
  const std::vector<int> order = exclusion_order(c, out.sys);
  const int depth = std::min<int>(opt_.exclusion_depth - static_cast<int>(snooped.size()), static_cast<int>(order.size()));
  // N-choose-1 in score order, with replacement.
  for (int i = 0; i < depth; ++i) {
    std::vector<bool> a = base;
    a[static_cast<size_t>(order[static_cast<size_t>(i)])] = false;
    FloatSolve t = solve_float(c, geo, a);
    ++d.float_trials;
    if (t.passed) {
      accept(a, t);
      d.excluded.push_back({c.list[order[i]].sat, c.list[order[i]].freq, "float"});
      return true;
    }
    if (t.ms.ok && t.nis_per_dof < best.nis_per_dof) best = std::move(t);
  }
  // N-choose-m beyond, among the `depth` lowest-scored combinations.
  for (int m = 2; m <= opt_.float_exclusion_max_m && m <= depth; ++m) {
    std::vector<int> idx(static_cast<size_t>(m));
    std::iota(idx.begin(), idx.end(), 0);
    while (true) {
      std::vector<bool> a = base;
      for (int k : idx) a[static_cast<size_t>(order[static_cast<size_t>(k)])] = false;
      FloatSolve t = solve_float(c, geo, a);
      ++d.float_trials;
      if (t.passed) {
        accept(a, t);
        for (int k : idx) d.excluded.push_back({c.list[order[k]].sat, c.list[order[k]].freq, "float"});
        return true;
      }
      // next combination (lexicographic)
      int j = m - 1;
      while (j >= 0 && idx[static_cast<size_t>(j)] == depth - m + j) --j;
      if (j < 0) break;
      ++idx[static_cast<size_t>(j)];
      for (int k = j + 1; k < m; ++k) idx[static_cast<size_t>(k)] = idx[static_cast<size_t>(k - 1)] + 1;
    }
  }
  out = std::move(best);
  return false;
}


namespace {
bool same_key(const DdId& a, gnss::FreqId f, gnss::SatId sat, gnss::SatId ref) {
  return a.freq == f && a.sat == sat && a.ref == ref;
}
}  // namespace

std::vector<bool> RtkEngine::continuity(const DdCandidates& c, const gnss::ObsEpoch& rover,
                                        const gnss::ObsEpoch& base, std::vector<bool>& verified) const {
  std::vector<bool> ok(c.list.size(), false);
  verified.assign(c.list.size(), false);
  if (!prev_rover_ || !prev_base_) return ok;
  ContinuityOptions co;
  co.doppler_sigma_hz = opt_.slip_doppler_sigma_hz;
  co.sigma_phase_m = opt_.sigma_phase_m;
  co.gf_rate_mps = opt_.slip_gf_rate_mps;
  co.alpha = opt_.slip_test_alpha;
  co.max_gap_s = opt_.persist_max_gap_s;
  co.unverified_lli_only = opt_.slip_innovation_test;
  std::vector<ContinuityTrack> tr, tb;
  for (const auto& k : c.list) {
    tr.push_back({k.sat, k.rover_sig});
    tb.push_back({k.sat, k.base_sig});
  }
  const auto vr = check_phase_continuity(*prev_rover_, rover, tr, co);
  const auto vb = check_phase_continuity(*prev_base_, base, tb, co);
  for (size_t i = 0; i < ok.size(); ++i) {
    ok[i] = vr[i].continuous && vb[i].continuous;
    verified[i] = ok[i] && vr[i].verified && vb[i].verified;
  }
  return ok;
}

int RtkEngine::screen_carried_slips(const DdCandidates& c, const std::vector<nav::SatGeometry>& geo) {
  const double z = normal_two_sided_z(opt_.slip_test_alpha);
  const std::vector<bool> all(c.list.size(), true);
  auto verified = [&](int cand) { return cand >= 0 && static_cast<size_t>(cand) < verified_.size() && verified_[static_cast<size_t>(cand)]; };
  // Only a DD whose satellite and reference are both continuous (by carried_prior's lookup of the
  // first candidate of their satellite and frequency) can take a prior, and it is tested when one of
  // its two candidates is unverified: with no unverified candidate whose key is continuous there is
  // nothing to test (the loop below would build the system and find the tested set empty).
  auto key_continuous = [&](size_t i) {
    for (size_t q = 0; q < c.list.size(); ++q)
      if (c.list[q].sat == c.list[i].sat && c.list[q].freq == c.list[i].freq) return q < continuous_.size() && continuous_[q];
    return false;
  };
  bool any_unverified = false;
  for (size_t i = 0; i < c.list.size() && !any_unverified; ++i)
    any_unverified = !verified(static_cast<int>(i)) && key_continuous(i);
  if (!any_unverified) return 0;
  int marked = 0;
  for (size_t iter = 0; iter < c.list.size(); ++iter) {
    const DdSystem sys = build_dd_system(c, geo, all, opt_);
    const PriorRows pr = carried_prior(sys, c);
    if (pr.n_carried == 0) break;
    const long nn = sys.n_phase;
    std::vector<long> tested;
    for (long j = 0; j < nn; ++j) {
      const DdId& id = sys.ids[static_cast<size_t>(j)];
      if (pr.from[static_cast<size_t>(j)] != 0 && !(verified(id.cand) && verified(id.ref_cand))) tested.push_back(j);
    }
    if (tested.empty()) break;
    const long m = sys.y.size(), r = pr.A.rows();
    // [A_x 0 | A_N; H_x 0 | H_N] over [δx (6), Δ (1) | N], b = [b_prior; y] (all whitened).
    Eigen::MatrixXd Ax = Eigen::MatrixXd::Zero(r + m, 7), An(r + m, nn);
    Eigen::VectorXd b(r + m);
    Ax.topLeftCorner(r, 6) = pr.A.leftCols(6);
    Ax.block(r, 0, m, 3) = sys.H_pos;
    An << pr.A.rightCols(nn), sys.H_amb;
    b << pr.b, sys.y;
    const MixedSolve m0 = solve_mixed(srif_diffuse(6), Ax.leftCols(6), An, b);
    if (!m0.ok) break;
    double w2_max = 0;
    long j_max = -1;
    for (long j : tested) {
      Ax.col(6).setZero();
      Ax.col(6).head(r) = -pr.A.col(6 + j);
      const MixedSolve mj = solve_mixed(srif_diffuse(7), Ax, An, b);
      if (!mj.ok) continue;
      const double w2 = m0.chi2 - mj.chi2;
      if (w2 > w2_max) {
        w2_max = w2;
        j_max = j;
      }
    }
    if (j_max < 0 || !(w2_max > z * z)) break;
    const DdId& id = sys.ids[static_cast<size_t>(j_max)];
    const int k = !verified(id.cand) ? id.cand : id.ref_cand;
    if (k < 0 || static_cast<size_t>(k) >= continuous_.size() || !continuous_[static_cast<size_t>(k)]) break;
    continuous_[static_cast<size_t>(k)] = false;
    ++marked;
  }
  return marked;
}

RtkEngine::PriorRows RtkEngine::carried_prior(const DdSystem& sys, const DdCandidates& c) const {
  PriorRows pr;
  const long nn = sys.n_phase;
  pr.from.assign(static_cast<size_t>(nn), 0);
  if (!carried_ || carried_->ids.empty()) return pr;
  const Carried& cs = *carried_;
  const long k = static_cast<long>(cs.ids.size());
  // A carried key is usable when its satellite and reference are continuous candidates now.
  auto continuous = [&](gnss::SatId sat, gnss::FreqId f) {
    for (size_t i = 0; i < c.list.size(); ++i)
      if (c.list[i].sat == sat && c.list[i].freq == f) return i < continuous_.size() && continuous_[i];
    return false;
  };
  std::vector<bool> usable(static_cast<size_t>(k));
  for (long i = 0; i < k; ++i)
    usable[static_cast<size_t>(i)] = continuous(cs.ids[static_cast<size_t>(i)].sat, cs.ids[static_cast<size_t>(i)].freq) &&
                                     continuous(cs.ids[static_cast<size_t>(i)].ref, cs.ids[static_cast<size_t>(i)].freq);
  auto find = [&](gnss::FreqId f, gnss::SatId sat, gnss::SatId ref) -> long {
    for (long i = 0; i < k; ++i)
      if (usable[static_cast<size_t>(i)] && same_key(cs.ids[static_cast<size_t>(i)], f, sat, ref)) return i;
    return -1;
  };
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<long> cols;
  for (long j = 0; j < nn; ++j) {
    const DdId& id = sys.ids[static_cast<size_t>(j)];
    Eigen::RowVectorXd t = Eigen::RowVectorXd::Zero(k);
    if (const long i = find(id.freq, id.sat, id.ref); i >= 0) {
      t(i) = 1.0;
      pr.from[static_cast<size_t>(j)] = 1;
    } else {
      // Change of reference r0 -> r: N(s, r) = N(s, r0) - N(r, r0), with N(r0, r0) = 0.
      for (long m = 0; m < k && pr.from[static_cast<size_t>(j)] == 0; ++m) {
        const DdId& o = cs.ids[static_cast<size_t>(m)];
        if (!usable[static_cast<size_t>(m)] || o.freq != id.freq || o.sat != id.ref) continue;
        const gnss::SatId r0 = o.ref;
        const long is = id.sat == r0 ? -2 : find(id.freq, id.sat, r0);
        if (is == -1) continue;
        t.setZero();
        t(m) = -1.0;
        if (is >= 0) t(is) += 1.0;
        pr.from[static_cast<size_t>(j)] = 2;
      }
    }
    if (pr.from[static_cast<size_t>(j)] != 0) {
      rows.push_back(t);
      cols.push_back(j);
    }
  }
  const long kc = static_cast<long>(rows.size());
  if (kc == 0) return pr;
  Eigen::MatrixXd T(kc, k);
  for (long r = 0; r < kc; ++r) T.row(r) = rows[static_cast<size_t>(r)];
  const Carried::PriorMemo* memo = nullptr;
  for (const auto& e : cs.memo)
    if (e.T.rows() == kc && e.T.cols() == k && (e.T.array() == T.array()).all()) memo = &e;
  if (!memo) {
    // C = [P_xx, P_xN Tᵀ; T P_Nx, (T P_NN) Tᵀ], mean = [0; T N̂_c]. Each row of T is e_p (same key),
    // −e_m or e_p − e_m (change of reference): the products are formed from those (at most two)
    // entries, x_p − x_m, which is what the dense products give bit for bit (the other terms are
    // exact zeros).
    std::vector<long> plus(static_cast<size_t>(kc), -1), minus(static_cast<size_t>(kc), -1);
    for (long r = 0; r < kc; ++r)
      for (long i = 0; i < k; ++i) {
        if (T(r, i) == 1.0) plus[static_cast<size_t>(r)] = i;
        else if (T(r, i) == -1.0) minus[static_cast<size_t>(r)] = i;
      }
    auto comb = [&](long r, auto&& at) {  // (T v)(r) for v(i) = at(i)
      const long p = plus[static_cast<size_t>(r)], q = minus[static_cast<size_t>(r)];
      if (p >= 0 && q >= 0) return at(p) - at(q);
      return p >= 0 ? at(p) : -at(q);
    };
    const Eigen::MatrixXd& P = cs.P;
    Eigen::MatrixXd C(6 + kc, 6 + kc);
    C.topLeftCorner(6, 6) = P.topLeftCorner(6, 6);
    for (long r = 0; r < kc; ++r)
      for (long a = 0; a < 6; ++a) C(a, 6 + r) = comb(r, [&](long i) { return P(a, 6 + i); });
    C.bottomLeftCorner(kc, 6) = C.topRightCorner(6, kc).transpose();
    Eigen::MatrixXd TP(kc, k);  // T P_NN
    for (long l = 0; l < k; ++l)
      for (long r = 0; r < kc; ++r) TP(r, l) = comb(r, [&](long i) { return P(6 + i, 6 + l); });
    for (long r2 = 0; r2 < kc; ++r2)
      for (long r1 = 0; r1 < kc; ++r1) C(6 + r1, 6 + r2) = comb(r2, [&](long i) { return TP(r1, i); });
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(6 + kc);
    for (long r = 0; r < kc; ++r) mean(6 + r) = comb(r, [&](long i) { return cs.n_cyc(i); });
    cs.memo.push_back({T, srif_from_moments(mean, 0.5 * (C + C.transpose()))});
    memo = &cs.memo.back();
  }
  const auto& s = memo->s;
  if (!s) {
    std::fill(pr.from.begin(), pr.from.end(), 0);
    return pr;
  }
  pr.A = Eigen::MatrixXd::Zero(6 + kc, 6 + nn);
  pr.A.leftCols(6) = s->R.leftCols(6);
  for (long r = 0; r < kc; ++r) pr.A.col(6 + cols[static_cast<size_t>(r)]) = s->R.col(6 + r);
  pr.b = s->z;
  pr.n_carried = static_cast<int>(kc);
  return pr;
}

void RtkEngine::carry(const FloatSolve& f) {
  const int nt = f.ms.n_x + f.ms.n_n;
  const Eigen::MatrixXd Rt = f.ms.T.topLeftCorner(nt, nt);
  const Eigen::MatrixXd Ri = Rt.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(nt, nt));
  Carried c;
  c.ids = f.sys.ids;
  c.n_cyc = f.ms.n_float;
  c.P = Ri * Ri.transpose();
  if (!c.P.allFinite() || !c.n_cyc.allFinite()) {
    carried_.reset();
    return;
  }
  carried_ = std::move(c);
}

EpochSolution RtkEngine::process_own(const gnss::ObsEpoch& rover, const gnss::ObsEpoch* base) {
  EpochSolution sol;
  sol.time = rover.time;
  EpochDiagnostics& d = sol.diag;
  d.wtest_threshold = wtest_threshold_;
  if (rover.flag > 1) return sol;

  if (!initialized_) {
    if (!reset_from_code(rover, d)) return sol;
  } else if (!time_update(rover.time - t_last_)) {
    // The prior cannot be carried to this epoch; keeping it unpropagated would claim the old
    // information at the new time (no process noise: overconfident for a moving rover). Start
    // again from the code solution, as after a failed float search.
    d.time_update_failed = true;
    if (!reset_from_code(rover, d)) {
      initialized_ = false;
      return sol;
    }
  }
  t_last_ = rover.time;

  const bool base_ok = base && (rover.time - base->time) <= opt_.max_age_s && (rover.time - base->time) >= -1e-3;
  if (!base_ok) {
    // No usable reference: a code solution only (and the filter keeps its propagated state).
    const nav::SppResult spp = nav::single_point(rover, nav_, x_.head<3>(), opt_.elevation_min_deg * gnss::kDegToRad);
    if (spp.ok) {
      sol.status = FixStatus::kSingle;
      sol.r_ecef_m = spp.r_ecef_m;
      sol.n_sats = spp.n_used;
    }
    return sol;
  }
  d.age_s = rover.time - base->time;

  // Geometry at both receivers; clocks from the code residuals at the known/predicted position.
  nav::GeometryOptions gopt{opt_.troposphere_model, opt_.ionosphere_model, opt_.troposphere_rel_humidity};
  auto geometry_at = [&](const gnss::ObsEpoch& e, const gnss::Vec3& r) {
    auto g = nav::compute_geometry(e, nav_, r, 0.0, gopt);
    if (const auto clk = nav::estimate_clock_s(e, g)) g = nav::compute_geometry(e, nav_, r, *clk, gopt);
    return g;
  };
  const auto base_geo = geometry_at(*base, base_ecef_m_);
  auto rover_geo = geometry_at(rover, x_.head<3>());
  if (opt_.cn0_mask == Cn0Mask::kRelative) {
    rover_cn0_.observe(rover, rover_geo);
    if (!base_cn0_time_ || std::abs(base->time - *base_cn0_time_) > 1e-6) {
      base_cn0_.observe(*base, base_geo);
      base_cn0_time_ = base->time;
    }
  }
  if (opt_.variance_factor) {
    vf_.begin_epoch();
    d.variance_factor_code = vf_.code_factor();
    d.variance_factor_phase = vf_.phase_factor();
  }
  DdCandidates cand = make_candidates(rover, rover_geo, *base, base_geo, opt_, ant_, cn0_thresholds());
  cand.baseline_m = (x_.head<3>() - base_ecef_m_).norm();
  if (opt_.variance_factor) vf_.scale(cand);
  d.n_candidates = static_cast<int>(cand.list.size());
  d.n_screened = static_cast<int>(cand.screened.size());
  d.screened = cand.screened;
  const bool persistent = opt_.ambiguity_mode == AmbiguityMode::kPersistent;
  if (persistent) {
    continuous_ = continuity(cand, rover, *base, verified_);
    if (opt_.slip_innovation_test && carried_) screen_carried_slips(cand, rover_geo);
    d.n_phase_breaks = static_cast<int>(std::count(continuous_.begin(), continuous_.end(), false));
    prev_rover_ = rover;
    prev_base_ = *base;
  }

  std::vector<bool> active(cand.list.size(), true);
  FloatSolve fs;
  bool passed = float_search(cand, rover_geo, active, fs, d);
  if (!passed && carried_) {
    // The carried ambiguities disagree with this epoch: drop them all, solve as one epoch.
    carried_.reset();
    validated_.clear();
    d.carried_dropped = true;
    active.assign(cand.list.size(), true);
    d.excluded.clear();
    passed = float_search(cand, rover_geo, active, fs, d);
  }
  if (!passed) {
    // Past the exclusion depth: reset the state about the code solution and try again.
    if (!reset_from_code(rover, d)) return sol;
    rover_geo = geometry_at(rover, x_.head<3>());
    cand = make_candidates(rover, rover_geo, *base, base_geo, opt_, ant_, cn0_thresholds());
    cand.baseline_m = (x_.head<3>() - base_ecef_m_).norm();
    if (opt_.variance_factor) vf_.scale(cand);
    active.assign(cand.list.size(), true);
    d.excluded.clear();
    passed = float_search(cand, rover_geo, active, fs, d);
    d.float_test_failed = !passed;
  }
  if (!fs.ms.ok) return sol;
  d.nis_per_dof = fs.nis_per_dof;
  d.nis_dof = fs.dof;
  d.nis_threshold = fs.nis_threshold;

  // Integer least squares and the difference test, with N-choose-1 exclusion on failure, then
  // (partial_fix on) a validated subset of the whole set's ambiguities.
  bool fixed = false;
  Eigen::VectorXd n_fix;                 // the fixed integers: of fs's ambiguities, or of the subset's b_fix
  std::optional<SubsetSolve> fix_sub;    // a partial fix: the subset solve its integers belong to
  FixTests tests;
  tests.table = &table_;
  tests.fit_threshold = [this](int n) { return fit_threshold(n); };
  tests.sigma_max_m = fix_sigma_max_m_;
  tests.min_dim = opt_.min_ambiguities_to_fix;
  tests.pf_bar = opt_.pf_bar;
  auto record = [&](const FixTrial& tr) {
    d.ils_dim = tr.dim;
    d.fit_rejected = tr.fit_rejected;
    if (tr.ils_ran) {
      d.q1 = tr.q1;
      d.q2 = tr.q2;
      d.pf_ils = tr.pf_ils;
      d.mu = tr.mu;
      d.fit_threshold = tr.fit_threshold;
      d.fit_stat = tr.fit_stat;
      sol.ratio = tr.q1 > 0 ? tr.q2 / tr.q1 : 0.0;
    }
    if (tr.precision_checked) d.fix_sigma_m = tr.sigma_m;
    if (tr.precision_rejected) d.precision_rejected = true;
  };
  Eigen::VectorXd last_best;  // the ILS best integers of the last trial (fit-guided exclusion)
  auto try_fix = [&](const FloatSolve& f) -> bool {
    if (!f.passed) {
      d.ils_dim = f.sys.n_phase;
      d.fit_rejected = false;
      return false;
    }
    auto geometry = [&]() {
      if (!(opt_.fix_phase_geometry_min > 0 && f.n_carried > 0)) return true;
      // A fix on carried ambiguities: the carrier must fix all three position directions
      // (options.hpp fix_phase_geometry_min).
      d.phase_geometry_min = phase_geometry_strength(f.sys.phase_H_pos_m);
      if (d.phase_geometry_min >= opt_.fix_phase_geometry_min) return true;
      d.geometry_rejected = true;
      return false;
    };
    FixTests t = tests;
    if (opt_.persist_epoch_fit_test && f.n_carried > 0 && tests.fit_threshold) {
      // A fix on carried ambiguities: the integers against this epoch's rows alone (options.hpp
      // persist_epoch_fit_test).
      t.fit_override = [&](const Eigen::VectorXd& n) {
        const EpochFit e = epoch_fit_chi2(f.sys, n);
        return std::pair<double, double>{e.chi2, e.dof > 0 ? fit_threshold(e.dof) : 0.0};
      };
    }
    const FixTrial tr = test_fix(f.ms, t, geometry);
    record(tr);
    last_best = tr.ils_ran ? tr.best : Eigen::VectorXd();
    if (!tr.accepted) return false;
    n_fix = tr.n;
    return true;
  };
  // The whole fix attempt on one float solve f (its active set a): the full set, the aperture
  // exclusion trials, then partial fixing on f as it came.
  auto attempt = [&](FloatSolve& f, std::vector<bool>& act) -> bool {
    bool ok = try_fix(f);
    ++d.aperture_trials;
    if (!ok && f.passed && opt_.aperture_exclusion && opt_.exclusion_depth > 0) {
      // The fit-guided candidates first (options.hpp aperture_fit_guided), then the score order.
      const std::vector<int> guided = fit_guided_candidates(f.ms, f.sys, last_best, opt_.aperture_fit_guided, wtest_threshold_);
      std::vector<int> order = guided;
      for (int c : exclusion_order(cand, f.sys))
        if (std::find(guided.begin(), guided.end(), c) == guided.end()) order.push_back(c);
      const int depth = std::min<int>(opt_.exclusion_depth, static_cast<int>(order.size()));
      for (int i = 0; i < depth && !ok; ++i) {
        std::vector<bool> a = act;
        a[static_cast<size_t>(order[static_cast<size_t>(i)])] = false;
        FloatSolve t = solve_float(cand, rover_geo, a);
        ++d.aperture_trials;
        if (!t.passed) continue;
        if (try_fix(t)) {
          ok = true;
          act = a;
          f = std::move(t);
          const bool by_fit = i < static_cast<int>(guided.size());
          d.excluded.push_back({cand.list[order[i]].sat, cand.list[order[i]].freq, by_fit ? "aperture_w" : "aperture"});
        }
      }
    }
    if (!ok && f.passed && opt_.partial_fix != PartialFix::kOff) {
      // Partial fixing on the whole accepted set's float solve (engine header "Partial fixing").
      std::vector<double> score(static_cast<size_t>(f.sys.n_phase));
      for (size_t j = 0; j < score.size(); ++j) {
        const DdId& id = f.sys.ids[j];
        score[j] = std::min(cand.list[static_cast<size_t>(id.cand)].score, cand.list[static_cast<size_t>(id.ref_cand)].score);
      }
      PartialFixResult pr = partial_fix(f.ms, opt_.partial_fix, score, tests);
      d.partial_trials += pr.trials;
      if (pr.trials > 0) record(pr.trial);
      if (pr.accepted) {
        ok = true;
        n_fix = pr.trial.n;
        fix_sub = std::move(pr.sub);
      }
    }
    return ok;
  };
  fixed = attempt(fs, active);
  // Persistent mode's epoch-engine fallback (engine header): no fix on the carried state, so the
  // same epoch is tried as the one-epoch engine would, from its own prior (x conditioned on the
  // last fix, diffuse ambiguities).
  FloatSolve fe;
  std::vector<bool> active_e;
  bool fe_passed = false, from_epoch = false;
  if (persistent && !fixed && have_e_ && !d.reset && fs.passed) {
    epoch_prior_ = true;
    active_e.assign(cand.list.size(), true);
    EpochDiagnostics de;  // the fallback's float trials are not this epoch's float search
    fe_passed = float_search(cand, rover_geo, active_e, fe, de);
    if (fe_passed) from_epoch = attempt(fe, active_e);
    epoch_prior_ = false;
    d.epoch_fallback = true;
    fixed = from_epoch;
  }
  FloatSolve& ff = from_epoch ? fe : fs;  // the solve the fix (if any) belongs to
  // Which DD ambiguities the fix determines (all of them, unless partial), and their integers.
  std::vector<bool> det(static_cast<size_t>(ff.sys.n_phase), fixed);
  Eigen::VectorXd n_dd = fixed && !fix_sub ? n_fix : Eigen::VectorXd::Zero(ff.sys.n_phase);
  if (fixed && fix_sub) {
    const DeterminedAmbiguities da = determined_ambiguities(*fix_sub, n_fix);
    det = da.determined;
    n_dd = da.n_cyc;
  }

  if (persistent && fixed) {
    // Re-validation against the last validated integers on keys carried directly since: every
    // fixed combination b_i = Σ_j A(i, j) N_j whose DDs all carry a validated integer must equal
    // Σ_j A(i, j) n_valid(j) (full fix: A = I, each DD against its own validated integer).
    auto carried_directly = [&](const DdId& id) {
      for (size_t j = 0; j < fs.prior_from.size(); ++j)
        if (fs.prior_from[j] == 1 && same_key(fs.sys.ids[j], id.freq, id.sat, id.ref)) return true;
      return false;
    };
    auto validated_of = [&](long j) -> std::optional<std::int64_t> {
      const DdId& id = ff.sys.ids[static_cast<size_t>(j)];
      if (!carried_directly(id)) return std::nullopt;
      for (const auto& [vid, nv] : validated_)
        if (same_key(vid, id.freq, id.sat, id.ref)) return nv;
      return std::nullopt;
    };
    const long nn = ff.sys.n_phase;
    const Eigen::MatrixXd A = fix_sub ? fix_sub->A_fix : Eigen::MatrixXd::Identity(nn, nn);
    for (long i = 0; i < A.rows() && !d.fix_inconsistent; ++i) {
      double sum = 0;
      bool all = true;
      for (long j = 0; j < nn && all; ++j) {
        if (A(i, j) == 0.0) continue;
        const auto v = validated_of(j);
        if (!v) all = false;
        else sum += A(i, j) * static_cast<double>(*v);
      }
      if (all && std::llround(sum) != std::llround(n_fix(i))) d.fix_inconsistent = true;
    }
    if (d.fix_inconsistent) fixed = false;
  }
  d.n_amb_fixed = fixed ? static_cast<int>(n_fix.size()) : 0;
  d.n_amb_carried = fs.n_carried;
  if (fixed && (opt_.fix_dynamics_alpha > 0 || opt_.fix_start_pf_ils_max > 0)) {
    // The publish decision (options.hpp fix_dynamics_alpha): the fix against the track of
    // published fixes, or the start-of-track test. A refused fix is published float and the state
    // is not conditioned on it.
    // (on the solve the fix belongs to: the fallback's or the subset's, about its own centre)
    const auto c = condition_on(fix_sub ? fix_sub->ms : ff.ms, n_fix);
    fixed = c && dynamics_check(rover.time, *c, from_epoch ? Vec6(xe_) : x_, d);
  }

  if (opt_.variance_factor) {
    // This epoch's samples of the variance factors (variance_factor.hpp): the accepted float
    // solve's code rows; a full fix's carrier rows with its integers.
    if (fs.passed) vf_.observe_float(rover.time, fs.sys);
    if (fixed && !fix_sub) vf_.observe_fixed(rover.time, ff.sys, n_fix);
  }
  // Carry the real states forward: conditioned on the integers, or with them marginalised.
  SrifState post;
  if (fixed) {
    const auto c = condition_on(fix_sub ? fix_sub->ms : ff.ms, n_fix);
    if (c) post = *c;
    else fixed = false;
  }
  if (!fixed) post = marginalize(fs.ms);
  // The point the solution's correction is about: the fallback's prior centre for its fix, else x_.
  const Eigen::VectorXd base_x = fixed && from_epoch ? Eigen::VectorXd(xe_) : Eigen::VectorXd(x_);
  const std::vector<bool>& active_out = fixed && from_epoch ? active_e : active;
  const auto dx = post.estimate();
  const auto P = post.covariance();
  if (!dx || !P) {
    initialized_ = false;  // lost observability: start again from the code solution next epoch
    return sol;
  }
  if (fixed) {
    // Residuals of the DDs whose integers the fix determines (all but on a partial fix).
    const Eigen::Vector3d dr = dx->head<3>();
    const Eigen::VectorXd res =
        ff.sys.phase_y_m - ff.sys.phase_H_pos_m * dr - ff.sys.wavelength_m.cwiseProduct(n_dd);
    d.residuals.reserve(ff.sys.ids.size());
    for (size_t k = 0; k < ff.sys.ids.size(); ++k) {
      if (!det[k]) continue;
      const auto& id = ff.sys.ids[k];
      d.residuals.push_back({id.freq, id.sat, id.ref, cand.list[static_cast<size_t>(id.cand)].el_rad,
                             cand.list[static_cast<size_t>(id.ref_cand)].el_rad, res(static_cast<long>(k)),
                             ff.sys.phase_H_pos_m.row(static_cast<long>(k)).transpose(),
                             std::llround(n_dd(static_cast<long>(k)))});
    }
  }
  if (persistent) {
    // Carry the float joint posterior (engine header, step e); publish the fix. (Not fixed: post
    // is that marginal already.)
    const SrifState marg = fixed ? marginalize(fs.ms) : post;
    const auto dxf = marg.estimate();
    if (!dxf || d.fix_inconsistent) {
      carried_.reset();
      validated_.clear();
      d.carried_dropped = d.carried_dropped || d.fix_inconsistent;
    } else {
      carry(fs);
    }
    if (fixed && !fix_sub) {
      validated_.clear();
      for (long j = 0; j < n_fix.size(); ++j) validated_.push_back({ff.sys.ids[static_cast<size_t>(j)], std::llround(n_fix(j))});
    } else if (!validated_.empty() || fixed) {
      // Keep only the validated keys carried directly into this epoch.
      std::vector<std::pair<DdId, std::int64_t>> keep;
      for (const auto& v : validated_)
        for (long j = 0; j < fs.sys.n_phase; ++j)
          if (fs.prior_from[static_cast<size_t>(j)] == 1 && same_key(v.first, fs.sys.ids[static_cast<size_t>(j)].freq,
                                                                      fs.sys.ids[static_cast<size_t>(j)].sat, fs.sys.ids[static_cast<size_t>(j)].ref))
            keep.push_back(v);
      validated_ = std::move(keep);
      // A partial fix validates the DDs it determines (replacing what was kept for them).
      for (long j = 0; fixed && j < ff.sys.n_phase; ++j) {
        if (!det[static_cast<size_t>(j)]) continue;
        const DdId& id = ff.sys.ids[static_cast<size_t>(j)];
        std::erase_if(validated_, [&](const auto& v) { return same_key(v.first, id.freq, id.sat, id.ref); });
        validated_.push_back({id, std::llround(n_dd(j))});
      }
    }
    const Eigen::VectorXd x_out = base_x + *dx;
    const Eigen::Matrix3d cov_out = P->topLeftCorner<3, 3>();
    if (have_e_) {
      // The epoch-engine prior for the next epoch: the fix's conditioned state (either path),
      // else the fallback's float, else the carried float's marginal.
      const SrifState me = fe_passed && !fixed ? marginalize(fe.ms) : SrifState{};
      const auto dme = fe_passed && !fixed ? me.estimate() : std::nullopt;
      if (fixed) {
        xe_ = x_out;
        Re_ = post.R;
      } else if (dme) {
        xe_ += *dme;
        Re_ = me.R;
      } else if (dxf) {
        xe_ = x_ + *dxf;
        Re_ = marg.R;
      } else {
        have_e_ = false;
      }
    }
    if (dxf) {
      x_ += *dxf;
      R_ = marg.R;
    } else {
      x_ += *dx;
      R_ = post.R;
    }
    sol.r_ecef_m = x_out.head<3>();
    sol.v_ecef_mps = x_out.tail<3>();
    sol.cov_r_m2 = cov_out;
  } else {
    const Vec6 x_sol = x_ + *dx;
    sol.r_ecef_m = x_sol.head<3>();
    sol.v_ecef_mps = x_sol.tail<3>();
    sol.cov_r_m2 = P->topLeftCorner<3, 3>();
    // Fix probation (options.hpp fix_probation_epochs): the first fixes of a run of consecutive
    // fixed epochs carry their position no tighter than fix_probation_pos_sigma_m, when the fix
    // determines integers on at least fix_probation_min_bands carrier bands.
    const bool probation = fixed && fixes_in_run_ < opt_.fix_probation_epochs && opt_.fix_probation_pos_sigma_m > 0 &&
                           determined_bands(ff.sys, det) >= opt_.fix_probation_min_bands;
    d.fix_probation = probation;
    fixes_in_run_ = fixed ? fixes_in_run_ + 1 : 0;
    x_ = x_sol;
    R_ = probation ? floor_position_sigma(post.R, *P, opt_.fix_probation_pos_sigma_m) : Eigen::MatrixXd(post.R);
  }
  d.n_dd = ff.sys.n_phase;
  d.wtest_max = fs.w_max;
  d.wtest_w = fs.w;
  d.wtest_groups_skipped = fs.w_groups_skipped;
  sol.status = fixed ? FixStatus::kFixed : FixStatus::kFloat;
  int n_sats = 0;
  std::vector<gnss::SatId> seen;
  for (size_t i = 0; i < cand.list.size(); ++i) {
    if (!active_out[i]) continue;
    if (std::find(seen.begin(), seen.end(), cand.list[i].sat) == seen.end()) {
      seen.push_back(cand.list[i].sat);
      ++n_sats;
    }
  }
  sol.n_sats = n_sats;
  return sol;
}

}  // namespace ldrn::rtk
