#include "rover/rtk/double_difference.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <map>

#include "common/gnss/constants.hpp"

namespace ldrn::rtk {

using gnss::FreqId;
using gnss::Signal;
using gnss::System;

std::string to_string(ElevationWeighting w) {
  switch (w) {
    case ElevationWeighting::kNone: return "none";
    case ElevationWeighting::kInvSin: return "inv_sin";
    case ElevationWeighting::kRtklib: return "rtklib";
  }
  return "?";
}

std::string to_string(Cn0Mask m) {
  switch (m) {
    case Cn0Mask::kAbsolute: return "absolute";
    case Cn0Mask::kRelative: return "relative";
  }
  return "?";
}

double elevation_sigma_m(double s0, double el, ElevationWeighting w) {
  const double se = std::max(std::sin(el), 0.05);
  switch (w) {
    case ElevationWeighting::kNone: return s0;
    case ElevationWeighting::kInvSin: return s0 / se;
    case ElevationWeighting::kRtklib: return s0 * std::sqrt((1.0 + 1.0 / (se * se)) / 2.0);
  }
  return s0;
}

namespace {

double clamp01(double v) { return std::min(1.0, std::max(0.0, v)); }

// Tracking-mode priority for a (system, band) group, empty when the group is off.
std::string_view priority(System sys, char band, const RtkOptions& o) {
  switch (sys) {
    case System::Gps:
      if (band == '1') return o.use_gps_l1 ? "C" : "";
      if (band == '2') {
        if (o.use_gps_l2c && o.use_gps_l2w) return o.gps_l2w_first ? "WLXS" : "LXSW";
        if (o.use_gps_l2c) return "LXS";
        if (o.use_gps_l2w) return "W";
        return "";
      }
      if (band == '5') return o.use_gps_l5 ? "QXI" : "";
      return "";
    case System::Galileo:
      if (band == '1') return o.use_galileo_e1 ? "CXB" : "";
      if (band == '5') return o.use_galileo_e5a ? "QXI" : "";
      if (band == '7') return o.use_galileo_e5b ? "QXI" : "";
      return "";
    case System::Sbas:
      if (band == '1') return o.use_sbas_l1 ? "C" : "";
      return "";
    default:
      return "";
  }
}

// The first signal in priority order with code and carrier phase; else, with code_only, the first
// with code (RtkOptions::code_without_phase).
const gnss::SignalObs* pick(const gnss::SatObs& s, char band, std::string_view prio, bool code_only) {
  for (char a : prio) {
    for (const auto& o : s.signals) {
      if (o.sig.band == band && o.sig.attr == a && o.pseudorange_m && o.carrier_cyc) return &o;
    }
  }
  if (!code_only) return nullptr;
  for (char a : prio) {
    for (const auto& o : s.signals) {
      if (o.sig.band == band && o.sig.attr == a && o.pseudorange_m) return &o;
    }
  }
  return nullptr;
}

const nav::SatGeometry* find_geo(const std::vector<nav::SatGeometry>& geo, const gnss::SatId& id, int* index) {
  for (size_t i = 0; i < geo.size(); ++i) {
    if (geo[i].sat == id) {
      if (index) *index = static_cast<int>(i);
      return &geo[i];
    }
  }
  return nullptr;
}

constexpr char kBands[] = {'1', '2', '5', '7'};

}  // namespace

double quality_score(double cn0, std::optional<double> lock, double el, const RtkOptions& o) {
  double s = 0, w = 0;
  if (o.score_weight_cn0 > 0) {
    s += o.score_weight_cn0 * clamp01((cn0 - o.score_cn0_lo_dbhz) / (o.score_cn0_hi_dbhz - o.score_cn0_lo_dbhz));
    w += o.score_weight_cn0;
  }
  if (o.score_weight_lock > 0 && lock) {
    s += o.score_weight_lock * clamp01(*lock);
    w += o.score_weight_lock;
  }
  if (o.score_weight_el > 0) {
    const double el_deg = el * gnss::kRadToDeg;
    s += o.score_weight_el * clamp01((el_deg - o.score_el_lo_deg) / (o.score_el_hi_deg - o.score_el_lo_deg));
    w += o.score_weight_el;
  }
  return w > 0 ? s / w : 0.0;
}

DdCandidates make_candidates(const gnss::ObsEpoch& rover, const std::vector<nav::SatGeometry>& rover_geo,
                             const gnss::ObsEpoch& base, const std::vector<nav::SatGeometry>& base_geo,
                             const RtkOptions& opt, const AntennaModels& ant, const Cn0Thresholds& cn0_thr) {
  DdCandidates out;
  out.list.reserve(rover.sats.size() * 2);
  const double el_min = opt.elevation_min_deg * gnss::kDegToRad;
  for (const auto& rs : rover.sats) {
    for (char band : kBands) {
      const auto prio = priority(rs.sat.sys, band, opt);
      if (prio.empty()) continue;
      const gnss::SignalObs* ro = pick(rs, band, prio, opt.code_without_phase);
      if (!ro) continue;
      int gi = -1;
      const nav::SatGeometry* gr = find_geo(rover_geo, rs.sat, &gi);
      if (!gr) {
        out.screened.push_back({rs.sat, ro->sig, "no_ephemeris"});
        continue;
      }
      const gnss::SatObs* bs = base.find(rs.sat);
      const gnss::SignalObs* bo = bs ? pick(*bs, band, prio, opt.code_without_phase) : nullptr;
      const nav::SatGeometry* gb = find_geo(base_geo, rs.sat, nullptr);
      if (!bo || !gb) {
        out.screened.push_back({rs.sat, ro->sig, "no_base"});
        continue;
      }
      const double cn0 = std::min(ro->cn0_dbhz.value_or(99.0), bo->cn0_dbhz.value_or(99.0));
      std::optional<double> lock = ro->lock_stat;
      if (bo->lock_stat) lock = lock ? std::min(*lock, *bo->lock_stat) : *bo->lock_stat;
      const char* reason = nullptr;
      const double thr_r = cn0_thr.rover ? cn0_thr.rover(ro->sig, gr->el_rad) : opt.cn0_min_dbhz;
      const double thr_b = cn0_thr.base ? cn0_thr.base(bo->sig, gb->el_rad) : opt.cn0_min_dbhz;
      if ((ro->cn0_dbhz && *ro->cn0_dbhz < thr_r) || (bo->cn0_dbhz && *bo->cn0_dbhz < thr_b))
        reason = "cn0";
      else if (lock && *lock < opt.lock_stat_min)
        reason = "lock";
      else if (gr->el_rad < el_min)
        reason = "elevation";
      bool has_phase = ro->carrier_cyc && bo->carrier_cyc;
      if (!reason && has_phase && opt.reject_half_cycle && !(ro->half_cycle_resolved() && bo->half_cycle_resolved())) {
        // No integer ambiguity on this carrier; its code still enters when code_with_half_cycle.
        if (!opt.code_with_half_cycle) reason = "half_cycle";
        else out.screened.push_back({rs.sat, ro->sig, "half_cycle"});
        has_phase = false;
      }
      if (reason) {
        out.screened.push_back({rs.sat, ro->sig, reason});
        continue;
      }
      DdCandidate c;
      c.sat = rs.sat;
      c.freq = {rs.sat.sys, band};
      c.rover_sig = ro->sig;
      c.base_sig = bo->sig;
      c.wavelength_m = ro->sig.wavelength_m();
      const double f = ro->sig.carrier_hz();
      const double iono_scale = (gnss::kFreqL1_hz / f) * (gnss::kFreqL1_hz / f);
      double ant_r = 0, ant_b = 0;
      if (opt.antenna_calibration) {
        if (ant.rover) ant_r = ant.rover(ro->sig, gr->el_rad, gr->az_rad);
        if (ant.base) ant_b = ant.base(bo->sig, gb->el_rad, gb->az_rad);
      }
      const double base_common = gb->range_m - gb->sat_clock_m + gb->tropo_m + ant_b;
      const double rover_nongeo = -gr->sat_clock_m + gr->tropo_m + ant_r;
      const double ib = gb->iono_l1_m * iono_scale, ir = gr->iono_l1_m * iono_scale;
      c.model_base_m = base_common;
      c.code_sd_m = *ro->pseudorange_m - (*bo->pseudorange_m - (base_common + ib)) - (rover_nongeo + ir);
      c.has_phase = has_phase;
      if (has_phase) c.phase_sd_m = c.wavelength_m * (*ro->carrier_cyc - *bo->carrier_cyc) + (base_common - ib) - (rover_nongeo - ir);
      c.el_rad = gr->el_rad;
      c.az_rad = gr->az_rad;
      const double sr = elevation_sigma_m(opt.sigma_code_m, gr->el_rad, opt.weighting);
      const double sb = elevation_sigma_m(opt.sigma_code_m, gb->el_rad, opt.weighting);
      const double pr_ = elevation_sigma_m(opt.sigma_phase_m, gr->el_rad, opt.weighting);
      const double pb_ = elevation_sigma_m(opt.sigma_phase_m, gb->el_rad, opt.weighting);
      c.var_code_sd_m2 = sr * sr + sb * sb;
      c.var_phase_sd_m2 = pr_ * pr_ + pb_ * pb_;
      // The data-derived model where it has the (frequency, kind) and a C/N0 is known (its thermal term
      // needs one); otherwise the configured sigmas above.
      if (ro->cn0_dbhz || bo->cn0_dbhz) {
        if (const auto* m = find_noise(opt.noise_model, c.freq, NoiseKind::kCode)) c.var_code_sd_m2 = m->variance_m2(gr->el_rad, cn0);
        if (const auto* m = find_noise(opt.noise_model, c.freq, NoiseKind::kPhase)) c.var_phase_sd_m2 = m->variance_m2(gr->el_rad, cn0);
      }
      c.cn0_dbhz = cn0;
      c.lock_stat = lock;
      if (ro->tracking && bo->tracking) c.coherent_code = ro->tracking->coherent_code && bo->tracking->coherent_code;
      c.score = quality_score(cn0, lock, gr->el_rad, opt);
      c.geo_index = gi;
      out.list.push_back(c);
    }
  }
  return out;
}

double ionosphere_weight_sigma_m(double ppm, double baseline_m, double el_rad) {
  constexpr double kRe_m = 6371e3, kShell_m = 350e3;
  const double s = kRe_m * std::cos(el_rad) / (kRe_m + kShell_m);
  return ppm * 1e-6 * baseline_m / std::sqrt(1.0 - s * s);
}

namespace {

// One DD row of the ionosphere-weighted model: DD = SD(cand) − SD(ref) on one frequency; its
// ionosphere is sign · μ · (I_cand − I_ref), I the satellites' SD slant L1 delays (code +1,
// carrier −1).
struct IonoRow {
  int cand = -1, ref = -1;
  double mu = 0, sign = 0;
};

double iono_mu(const DdCandidate& cj) {
  const double r = gnss::kFreqL1_hz / cj.rover_sig.carrier_hz();
  return r * r;
}

// Whiten the unwhitened DD system (H_pos, y, H_amb = λ on the carrier rows) by the Cholesky
// factor of C = C_noise + G Σ_I Gᵀ (options.hpp ionosphere_weight_ppm). Code rows come first, so
// the factor's leading n_code block is that of the code rows alone (kept for the code w-test).
void ionosphere_weighted_whiten(const DdCandidates& c, const RtkOptions& opt, const std::vector<IonoRow>& rows,
                                Eigen::MatrixXd C, DdSystem& sys) {
  const long m = static_cast<long>(rows.size());
  if (m == 0) return;
  // one ionosphere parameter per satellite (all its frequencies share it)
  std::map<gnss::SatId, long> col;
  std::vector<double> sigma;
  auto column = [&](int cand) {
    const auto& cd = c.list[static_cast<size_t>(cand)];
    auto [it, added] = col.try_emplace(cd.sat, static_cast<long>(sigma.size()));
    if (added) sigma.push_back(ionosphere_weight_sigma_m(opt.ionosphere_weight_ppm, c.baseline_m, cd.el_rad));
    return it->second;
  };
  std::vector<std::pair<long, long>> cols(static_cast<size_t>(m));
  for (long r = 0; r < m; ++r)
    cols[static_cast<size_t>(r)] = {column(rows[static_cast<size_t>(r)].cand), column(rows[static_cast<size_t>(r)].ref)};
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(m, static_cast<long>(sigma.size()));
  for (long r = 0; r < m; ++r) {
    const auto& ro = rows[static_cast<size_t>(r)];
    G(r, cols[static_cast<size_t>(r)].first) += ro.sign * ro.mu * sigma[static_cast<size_t>(cols[static_cast<size_t>(r)].first)];
    G(r, cols[static_cast<size_t>(r)].second) -= ro.sign * ro.mu * sigma[static_cast<size_t>(cols[static_cast<size_t>(r)].second)];
  }
  C.noalias() += G * G.transpose();
  const Eigen::LLT<Eigen::MatrixXd> llt(C);
  const Eigen::MatrixXd L = llt.matrixL();
  const auto Lv = L.triangularView<Eigen::Lower>();
  Lv.solveInPlace(sys.H_pos);
  Lv.solveInPlace(sys.y);
  Lv.solveInPlace(sys.H_amb);
  sys.code_chol_m = L.topLeftCorner(sys.n_code, sys.n_code);
}

}  // namespace

DdSystem build_dd_system(const DdCandidates& c, const std::vector<nav::SatGeometry>& geo,
                         const std::vector<bool>& active, const RtkOptions& opt) {
  // Group active candidates by frequency and tracking-mode pair (rover code, base code): signals
  // of different tracking modes (L2C vs L2 P(Y), E1 C vs B+C) may carry receiver-specific phase
  // offsets (e.g. a quarter cycle), which cancel only between satellites of the same pair.
  struct GroupKey {
    FreqId freq;
    char rover_attr, base_attr;
    auto operator<=>(const GroupKey&) const = default;
  };
  std::map<GroupKey, std::vector<int>> groups;
  for (size_t i = 0; i < c.list.size(); ++i) {
    if (!active[i]) continue;
    FreqId f = c.list[i].freq;
    if (opt.sbas_with_gps_l1 && f.sys == System::Sbas && f.band == '1') f = {System::Gps, '1'};
    groups[{f, c.list[i].rover_sig.attr, c.list[i].base_sig.attr}].push_back(static_cast<int>(i));
  }
  // Reference of a group: its best-scored candidate with phase (ties: highest elevation), else its
  // best-scored candidate. Code rows: every other member; carrier rows: every other member with
  // phase, when the reference has phase.
  auto reference = [&](const std::vector<int>& idx) {
    int ref = -1;
    for (int i : idx) {
      const auto& a = c.list[i];
      if (ref < 0) { ref = i; continue; }
      const auto& b = c.list[ref];
      if (a.has_phase != b.has_phase) {
        if (a.has_phase) ref = i;
        continue;
      }
      if (a.score > b.score + 1e-9 || (std::abs(a.score - b.score) <= 1e-9 && a.el_rad > b.el_rad)) ref = i;
    }
    return ref;
  };
  int m_code = 0, m_phase = 0;
  for (const auto& [f, idx] : groups) {
    if (idx.size() < 2) continue;
    const int ref = reference(idx);
    m_code += static_cast<int>(idx.size()) - 1;
    if (c.list[ref].has_phase)
      for (int i : idx) m_phase += i != ref && c.list[i].has_phase;
  }
  DdSystem sys;
  sys.H_pos.setZero(m_code + m_phase, 3);
  sys.H_amb.setZero(m_code + m_phase, m_phase);
  sys.y.setZero(m_code + m_phase);
  sys.ids.reserve(static_cast<size_t>(m_phase));
  sys.code_ids.reserve(static_cast<size_t>(m_code));
  sys.n_code = m_code;
  sys.n_phase = m_phase;
  sys.phase_H_pos_m.setZero(m_phase, 3);
  sys.phase_y_m.setZero(m_phase);
  sys.wavelength_m.setZero(m_phase);
  int rc = 0, rp = 0;  // code rows [0, m_code), carrier rows [m_code, m_code + m_phase)
  // Ionosphere-weighted model: the rows stay unwhitened in the loop, their noise covariance goes
  // into C_full (the same group blocks), and ionosphere_weighted_whiten below whitens all rows
  // at once.
  const bool iono_weighted = opt.ionosphere_weight_ppm > 0 && c.baseline_m > 0;
  Eigen::MatrixXd C_full;
  std::vector<IonoRow> iono_rows;
  if (iono_weighted) {
    C_full.setZero(m_code + m_phase, m_code + m_phase);
    iono_rows.resize(static_cast<size_t>(m_code + m_phase));
  }
  auto group_cov = [](const Eigen::VectorXd& v, double vref) {
    Eigen::MatrixXd C = Eigen::MatrixXd::Constant(v.size(), v.size(), vref);
    C.diagonal() += v;
    return C;
  };
  // DD covariance: diag(v_j) + v_ref (all ones); whiten with its Cholesky factor.
  auto whiten = [](const Eigen::VectorXd& v, double vref, Eigen::MatrixXd& H, Eigen::VectorXd& y, Eigen::MatrixXd* A) {
    const long n = v.size();
    Eigen::MatrixXd C = Eigen::MatrixXd::Constant(n, n, vref);
    C.diagonal() += v;
    const Eigen::LLT<Eigen::MatrixXd> llt(C);
    const auto L = llt.matrixL();
    L.solveInPlace(H);
    L.solveInPlace(y);
    if (A) L.solveInPlace(*A);
  };
  for (const auto& [f, idx] : groups) {
    if (idx.size() < 2) continue;
    // Reference: the best-scored signal of the group (score combines C/N0, s_theta and
    // elevation), ties broken by elevation. A low-C/N0 high satellite is a poor reference.
    const int ref = reference(idx);
    const auto& cr = c.list[ref];
    const auto& gref = geo[static_cast<size_t>(cr.geo_index)];
    const int n = static_cast<int>(idx.size()) - 1;
    int np = 0;
    if (cr.has_phase)
      for (int i : idx) np += i != ref && c.list[i].has_phase;
    Eigen::MatrixXd Hc(n, 3), Hg(np, 3);
    Eigen::VectorXd yc(n), yp(np), vc(n), vp(np), lam(np);
    int k = 0, kp = 0;
    for (int i : idx) {
      if (i == ref) continue;
      const auto& cj = c.list[i];
      const auto& gj = geo[static_cast<size_t>(cj.geo_index)];
      const Eigen::RowVector3d h = -(gj.los_ecef - gref.los_ecef).transpose();
      Hc.row(k) = h;
      yc(k) = (cj.code_sd_m - gj.range_m) - (cr.code_sd_m - gref.range_m);
      vc(k) = cj.var_code_sd_m2;
      sys.code_ids.push_back({cj.freq, cj.sat, cr.sat, i, ref});
      if (iono_weighted) iono_rows[static_cast<size_t>(rc + k)] = {i, ref, iono_mu(cj), +1.0};
      ++k;
      if (!cr.has_phase || !cj.has_phase) continue;
      Hg.row(kp) = h;
      yp(kp) = (cj.phase_sd_m - gj.range_m) - (cr.phase_sd_m - gref.range_m);
      vp(kp) = cj.var_phase_sd_m2;
      lam(kp) = cj.wavelength_m;
      sys.ids.push_back({cj.freq, cj.sat, cr.sat, i, ref});
      if (iono_weighted) iono_rows[static_cast<size_t>(m_code + rp + kp)] = {i, ref, iono_mu(cj), -1.0};
      ++kp;
    }
    if (iono_weighted) {
      C_full.block(rc, rc, n, n) = group_cov(vc, cr.var_code_sd_m2);
      sys.H_pos.block(rc, 0, n, 3) = Hc;
      sys.y.segment(rc, n) = yc;
      rc += n;
      if (np == 0) continue;
      C_full.block(m_code + rp, m_code + rp, np, np) = group_cov(vp, cr.var_phase_sd_m2);
      sys.phase_H_pos_m.block(rp, 0, np, 3) = Hg;
      sys.phase_y_m.segment(rp, np) = yp;
      sys.wavelength_m.segment(rp, np) = lam;
      sys.H_pos.block(m_code + rp, 0, np, 3) = Hg;
      sys.y.segment(m_code + rp, np) = yp;
      sys.H_amb.block(m_code + rp, rp, np, np) = lam.asDiagonal();
      rp += np;
      continue;
    }
    whiten(vc, cr.var_code_sd_m2, Hc, yc, nullptr);
    sys.H_pos.block(rc, 0, n, 3) = Hc;
    sys.y.segment(rc, n) = yc;
    rc += n;
    if (np == 0) continue;
    sys.phase_H_pos_m.block(rp, 0, np, 3) = Hg;
    sys.phase_y_m.segment(rp, np) = yp;
    sys.wavelength_m.segment(rp, np) = lam;
    Eigen::MatrixXd Hp = Hg;
    Eigen::MatrixXd Ap = lam.asDiagonal();
    whiten(vp, cr.var_phase_sd_m2, Hp, yp, &Ap);
    sys.H_pos.block(m_code + rp, 0, np, 3) = Hp;
    sys.y.segment(m_code + rp, np) = yp;
    sys.H_amb.block(m_code + rp, rp, np, np) = Ap;
    rp += np;
  }
  if (iono_weighted) ionosphere_weighted_whiten(c, opt, iono_rows, C_full, sys);
  return sys;
}

}  // namespace ldrn::rtk
