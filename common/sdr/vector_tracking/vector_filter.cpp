#include "common/sdr/vector_tracking/vector_filter.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "common/gnss/constants.hpp"
#include "common/nav/atmosphere.hpp"

namespace ldrn::sdr::vector_tracking {

namespace {
constexpr double kC = gnss::kSpeedOfLight_mps;
constexpr int kR = 0, kV = 3, kA = 6, kB = 9, kD = 10, kBase = 11;
constexpr double kNewBiasVariance_m2 = 1e6;
constexpr double kUnknownVelocityVariance_m2ps2 = 1e4;

double cn0_of(const gnss::SignalObs& o) { return o.cn0_dbhz.value_or(35.0); }
}  // namespace

const char* to_string(Rejection r) {
  switch (r) {
    case Rejection::kInnovation: return "innovation";
    case Rejection::kLowElevation: return "low elevation";
  }
  return "?";
}
const char* to_string(MeasurementKind k) {
  switch (k) {
    case MeasurementKind::kPseudorange: return "pseudorange";
    case MeasurementKind::kDoppler: return "doppler";
  }
  return "?";
}

SatStateFn sat_states_from(const nav::NavStore& nav) {
  return [&nav](const gnss::SatId& s, const gnss::GpsTime& t) { return nav.sat_state(s, t); };
}

struct VectorFilter::Row {
  gnss::SatId sat;
  gnss::Signal sig;
  MeasurementKind kind = MeasurementKind::kPseudorange;
  double z = 0, h = 0, r = 0;  // measured, predicted, variance
  Eigen::RowVectorXd H;
  double cn0_dbhz = 0;
};

namespace {

struct Geo {
  gnss::Vec3 r_sat{0, 0, 0}, v_sat{0, 0, 0}, los{0, 0, 1};
  double range_m = 0, sat_clock_m = 0, sat_drift_mps = 0, el_rad = 0, tropo_m = 0;
};

std::optional<Geo> geometry(const SatStateFn& states, const gnss::SatId& sat, const gnss::GpsTime& t_rx,
                            const gnss::Vec3& r, double b_m, bool troposphere) {
  const gnss::GpsTime t_gps = t_rx - b_m / kC;
  double tau = 0.075;
  Geo g;
  for (int it = 0; it < 3; ++it) {
    const auto st = states(sat, t_gps - tau);
    if (!st) return std::nullopt;
    g.r_sat = gnss::rotate_earth(st->r_ecef_m, tau);
    g.v_sat = gnss::rotate_earth(st->v_ecef_mps, tau);
    g.sat_clock_m = kC * st->clock_s;
    g.sat_drift_mps = kC * st->clock_drift_sps;
    const gnss::Vec3 d = g.r_sat - r;
    g.range_m = d.norm();
    g.los = d / g.range_m;
    tau = g.range_m / kC;
  }
  g.el_rad = 0.5 * gnss::kPi;
  if (r.norm() > 6.0e6) {
    const auto ae = gnss::az_el(r, g.r_sat);
    g.el_rad = ae.el_rad;
    if (troposphere) g.tropo_m = nav::troposphere_delay_m(gnss::geodetic_from_ecef(r), std::max(ae.el_rad, 0.01), t_gps);
  }
  return g;
}

}  // namespace

VectorFilter::VectorFilter(const VectorFilterOptions& opt, SatStateFn sat_states)
    : opt_(opt), sat_states_(std::move(sat_states)) {}

void VectorFilter::reset() {
  initialised_ = false;
  last_update_.reset();
  bias_.clear();
  reference_signal_.reset();
  x_.resize(0);
  P_.resize(0, 0);
}

std::optional<VectorState> VectorFilter::state() const {
  if (!initialised_) return std::nullopt;
  VectorState s;
  s.t = t_;
  s.r_ecef_m = x_.segment<3>(kR);
  s.v_ecef_mps = x_.segment<3>(kV);
  s.a_ecef_mps2 = x_.segment<3>(kA);
  s.clock_bias_m = x_(kB);
  s.clock_drift_mps = x_(kD);
  for (const auto& [sig, i] : bias_) s.inter_signal_bias_m[sig] = x_(i);
  s.covariance = P_;
  return s;
}

VectorFilter::AccelCoeffs VectorFilter::accel_coeffs(double dt) const {
  if (opt_.dynamics == Dynamics::kConstantVelocity) return {0.0, 0.0, 1.0};
  if (opt_.dynamics == Dynamics::kConstantAcceleration) return {0.5 * dt * dt, dt, 1.0};
  // Singer: ȧ = −a/τ + w. a(Δt) = e^{−Δt/τ} a, v gains a τ (1 − e^{−Δt/τ}), r a τ² (Δt/τ − 1 + e^{−Δt/τ}).
  const double tau = opt_.accel_time_constant_s, x = dt / tau, e = std::exp(-x);
  // For small Δt/τ the closed forms cancel: their series (to x³) instead.
  if (std::abs(x) < 1e-4) return {dt * dt * (0.5 - x / 6.0), dt * (1.0 - 0.5 * x), e};
  return {tau * tau * (x - 1.0 + e), tau * (1.0 - e), e};
}

double VectorFilter::singer_variance_scale(double dt) const {
  const double y = 2.0 * std::abs(dt) / opt_.accel_time_constant_s;
  return y < 1e-6 ? 1.0 : (1.0 - std::exp(-y)) / y;
}

Eigen::MatrixXd VectorFilter::transition(double dt) const {
  const auto n = x_.size();
  Eigen::MatrixXd F = Eigen::MatrixXd::Identity(n, n);
  F.block<3, 3>(kR, kV) = dt * Eigen::Matrix3d::Identity();
  if (opt_.dynamics != Dynamics::kConstantVelocity) {
    const AccelCoeffs c = accel_coeffs(dt);
    F.block<3, 3>(kR, kA) = c.r * Eigen::Matrix3d::Identity();
    F.block<3, 3>(kV, kA) = c.v * Eigen::Matrix3d::Identity();
    F.block<3, 3>(kA, kA) = c.a * Eigen::Matrix3d::Identity();
  }
  F(kB, kD) = dt;
  return F;
}

Eigen::MatrixXd VectorFilter::process_noise(double dt) const {
  const auto n = x_.size();
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n, n);
  const double qa = opt_.accel_psd_m2ps3, qb = opt_.clock_bias_psd_m2ps, qd = opt_.clock_drift_psd_m2ps3;
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt, dt5 = dt4 * dt;
  if (opt_.dynamics != Dynamics::kConstantVelocity) {
    const double qj = opt_.jerk_psd_m2ps5;
    // Singer: the white-jerk Q with the acceleration's row and column scaled by √s, s = (1 −
    // e^{−2Δt/τ})/(2Δt/τ) (1 for Δt ≪ τ; the acceleration variance then saturates at q_j τ/2,
    // its stationary value, instead of growing as q_j Δt through a coast). D Q D stays PSD.
    const double s = opt_.dynamics == Dynamics::kSinger ? singer_variance_scale(dt) : 1.0;
    const double rs = std::sqrt(s);
    for (int k = 0; k < 3; ++k) {
      Q(kR + k, kR + k) = qj * dt5 / 20.0;
      Q(kR + k, kV + k) = Q(kV + k, kR + k) = qj * dt4 / 8.0;
      Q(kR + k, kA + k) = Q(kA + k, kR + k) = rs * qj * dt3 / 6.0;
      Q(kV + k, kV + k) = qj * dt3 / 3.0;
      Q(kV + k, kA + k) = Q(kA + k, kV + k) = rs * qj * dt2 / 2.0;
      Q(kA + k, kA + k) = s * qj * dt;
    }
  } else {
    for (int k = 0; k < 3; ++k) {
      Q(kR + k, kR + k) = qa * dt3 / 3.0;
      Q(kR + k, kV + k) = Q(kV + k, kR + k) = qa * dt2 / 2.0;
      Q(kV + k, kV + k) = qa * dt;
    }
  }
  Q(kB, kB) = qb * dt + qd * dt3 / 3.0;
  Q(kB, kD) = Q(kD, kB) = qd * dt2 / 2.0;
  Q(kD, kD) = qd * dt;
  for (const auto& [sig, i] : bias_) Q(i, i) = opt_.isb_psd_m2ps * dt;
  return Q;
}

void VectorFilter::propagate(const gnss::GpsTime& t) {
  const double dt = t - t_;
  if (dt == 0.0) return;
  const Eigen::MatrixXd F = transition(dt);
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + process_noise(std::abs(dt));
  t_ = t;
}

int VectorFilter::bias_index(const gnss::Signal& sig, bool create) {
  if (!reference_signal_) reference_signal_ = sig;
  if (sig == *reference_signal_) return -1;
  if (const auto it = bias_.find(sig); it != bias_.end()) return it->second;
  if (!create) return -2;
  const int i = static_cast<int>(x_.size());
  bias_[sig] = i;
  x_.conservativeResize(i + 1);
  x_(i) = 0.0;
  P_.conservativeResize(i + 1, i + 1);
  P_.row(i).setZero();
  P_.col(i).setZero();
  P_(i, i) = kNewBiasVariance_m2;
  return i;
}

// Measurement rows of an epoch linearised at x (bias indices must exist).
std::vector<VectorFilter::Row> VectorFilter::rows(const gnss::ObsEpoch& e, const Eigen::VectorXd& x, bool with_doppler,
                                                  UpdateDiagnostics* d) const {
  std::vector<Row> out;
  const gnss::Vec3 r = x.segment<3>(kR), v = x.segment<3>(kV);
  const double el_min = opt_.elevation_min_deg * gnss::kPi / 180.0;
  for (const auto& so : e.sats) {
    const auto g = geometry(sat_states_, so.sat, e.time, r, x(kB), opt_.troposphere);
    if (!g) continue;
    const bool low = r.norm() > 6.0e6 && g->el_rad < el_min;
    for (const auto& o : so.signals) {
      int bi = -1;
      if (reference_signal_ && o.sig != *reference_signal_) {
        const auto it = bias_.find(o.sig);
        if (it == bias_.end()) continue;
        bi = it->second;
      }
      const double cn0 = cn0_of(o);
      if (!(cn0 >= opt_.cn0_min_dbhz)) continue;  // (a non-finite C/N0 too)
      if ((o.pseudorange_m && !std::isfinite(*o.pseudorange_m)) || (o.doppler_hz && !std::isfinite(*o.doppler_hz))) continue;
      if (o.pseudorange_m) {
        if (low) {
          if (d) d->rejected.push_back({so.sat, o.sig, MeasurementKind::kPseudorange, Rejection::kLowElevation, 0.0});
        } else {
          Row w{so.sat, o.sig, MeasurementKind::kPseudorange, *o.pseudorange_m, 0, 0, Eigen::RowVectorXd::Zero(x.size())};
          w.h = g->range_m + x(kB) + (bi >= 0 ? x(bi) : 0.0) - g->sat_clock_m + g->tropo_m;
          w.H.segment<3>(kR) = -g->los.transpose();
          w.H(kB) = 1.0;
          if (bi >= 0) w.H(bi) = 1.0;
          const double s = opt_.pseudorange_sigma_ref_m;
          w.r = s * s * std::pow(10.0, (opt_.cn0_ref_dbhz - cn0) / 10.0) +
                opt_.pseudorange_sigma_floor_m * opt_.pseudorange_sigma_floor_m;
          w.cn0_dbhz = cn0;
          out.push_back(std::move(w));
        }
      }
      const double lock = o.lock_stat.value_or(0.0);
      if (with_doppler && o.doppler_hz && lock >= opt_.doppler_lock_min && !low) {
        const double k = -o.sig.carrier_hz() / kC;  // Hz per m/s of range rate
        Row w{so.sat, o.sig, MeasurementKind::kDoppler, *o.doppler_hz, 0, 0, Eigen::RowVectorXd::Zero(x.size())};
        w.h = k * (g->los.dot(g->v_sat - v) + x(kD) - g->sat_drift_mps);
        w.H.segment<3>(kV) = -k * g->los.transpose();
        w.H(kD) = k;
        const double s = opt_.doppler_sigma_ref_hz * std::pow(10.0, (opt_.cn0_ref_dbhz - cn0) / 20.0) / lock;
        w.r = s * s;
        w.cn0_dbhz = cn0;
        out.push_back(std::move(w));
      }
    }
  }
  return out;
}

bool VectorFilter::initialise(const gnss::ObsEpoch& e, UpdateDiagnostics& d) {
  reset();
  // The reference signal: GPS L1 C/A when present, else the most common signal.
  std::map<gnss::Signal, int> count;
  int n_sats = 0;
  for (const auto& so : e.sats) {
    bool any = false;
    for (const auto& o : so.signals)
      if (o.pseudorange_m) ++count[o.sig], any = true;
    n_sats += any;
  }
  if (n_sats < opt_.min_sats_init || count.empty()) return false;
  gnss::Signal ref = std::max_element(count.begin(), count.end(), [](auto& a, auto& b) { return a.second < b.second; })->first;
  if (count.count(gnss::signals::kGpsL1CA)) ref = gnss::signals::kGpsL1CA;
  reference_signal_ = ref;
  x_ = Eigen::VectorXd::Zero(kBase);
  P_ = Eigen::MatrixXd::Zero(kBase, kBase);
  if (opt_.initial_position_ecef_m) x_.segment<3>(kR) = *opt_.initial_position_ecef_m;
  for (const auto& [sig, n] : count) bias_index(sig, true);
  const auto n = x_.size();
  // Position, clock and biases: Gauss-Newton on the pseudoranges, dropping the worst residual
  // while it fails the gate and the fix stays overdetermined.
  std::vector<std::pair<gnss::SatId, gnss::Signal>> excluded;
  auto is_excluded = [&](const Row& w) {
    return std::find(excluded.begin(), excluded.end(), std::make_pair(w.sat, w.sig)) != excluded.end();
  };
  Eigen::MatrixXd info;
  for (int round = 0; round < 4; ++round) {
    std::vector<Row> rs;
    for (int it = 0; it < 12; ++it) {
      rs.clear();
      for (auto& w : rows(e, x_, false, nullptr))
        if (!is_excluded(w)) rs.push_back(std::move(w));
      const int m = static_cast<int>(rs.size());
      if (m < 4 + static_cast<int>(bias_.size()) + 1) return false;
      Eigen::MatrixXd H(m, n);
      Eigen::VectorXd y(m), wts(m);
      for (int i = 0; i < m; ++i) {
        H.row(i) = rs[i].H;
        y(i) = rs[i].z - rs[i].h;
        wts(i) = 1.0 / rs[i].r;
      }
      // Keep only the unknowns of this fix: r, b and the biases (velocity/drift columns are zero).
      std::vector<int> cols = {kR, kR + 1, kR + 2, kB};
      for (const auto& [sig, i] : bias_) cols.push_back(i);
      Eigen::MatrixXd Hc(m, static_cast<int>(cols.size()));
      for (int j = 0; j < static_cast<int>(cols.size()); ++j) Hc.col(j) = H.col(cols[static_cast<size_t>(j)]);
      info = Hc.transpose() * wts.asDiagonal() * Hc;
      const Eigen::VectorXd dx = info.ldlt().solve(Hc.transpose() * wts.asDiagonal() * y);
      if (!dx.allFinite()) return false;
      for (int j = 0; j < static_cast<int>(cols.size()); ++j) x_(cols[static_cast<size_t>(j)]) += dx(j);
      if (dx.norm() < 1e-3) break;
    }
    // Residual screen.
    double worst = 0;
    int iw = -1;
    for (int i = 0; i < static_cast<int>(rs.size()); ++i) {
      const double z = std::abs(rs[i].z - rs[i].h) / std::sqrt(rs[i].r);
      if (z > worst) worst = z, iw = i;
    }
    if (worst <= opt_.innovation_gate || static_cast<int>(rs.size()) <= 4 + static_cast<int>(bias_.size()) + 2) break;
    excluded.emplace_back(rs[static_cast<size_t>(iw)].sat, rs[static_cast<size_t>(iw)].sig);
    d.rejected.push_back({rs[static_cast<size_t>(iw)].sat, rs[static_cast<size_t>(iw)].sig, MeasurementKind::kPseudorange,
                          Rejection::kInnovation, worst});
  }
  {
    std::vector<int> cols = {kR, kR + 1, kR + 2, kB};
    for (const auto& [sig, i] : bias_) cols.push_back(i);
    const Eigen::MatrixXd cov = info.inverse();
    if (!cov.allFinite() || !x_.allFinite()) return false;
    for (std::size_t a = 0; a < cols.size(); ++a)
      for (std::size_t b = 0; b < cols.size(); ++b) P_(cols[a], cols[b]) = cov(static_cast<int>(a), static_cast<int>(b));
  }
  // Velocity and drift from the Dopplers (linear given the position).
  std::vector<Row> rd;
  for (auto& w : rows(e, x_, true, nullptr))
    if (w.kind == MeasurementKind::kDoppler) rd.push_back(std::move(w));
  if (rd.size() >= 5) {
    const int m = static_cast<int>(rd.size());
    Eigen::MatrixXd Hc(m, 4);
    Eigen::VectorXd y(m), wts(m);
    for (int i = 0; i < m; ++i) {
      Hc.block<1, 3>(i, 0) = rd[static_cast<size_t>(i)].H.segment<3>(kV);
      Hc(i, 3) = rd[static_cast<size_t>(i)].H(kD);
      y(i) = rd[static_cast<size_t>(i)].z - rd[static_cast<size_t>(i)].h;
      wts(i) = 1.0 / rd[static_cast<size_t>(i)].r;
    }
    const Eigen::Matrix4d iv = Hc.transpose() * wts.asDiagonal() * Hc;
    const Eigen::Vector4d dv = iv.ldlt().solve(Hc.transpose() * wts.asDiagonal() * y);
    x_.segment<3>(kV) += dv.head<3>();
    x_(kD) += dv(3);
    const Eigen::Matrix4d cv = iv.inverse();
    if (!cv.allFinite() || !dv.allFinite()) return false;
    P_.block<3, 3>(kV, kV) = cv.block<3, 3>(0, 0);
    P_.block<3, 1>(kV, kD) = cv.block<3, 1>(0, 3);
    P_.block<1, 3>(kD, kV) = cv.block<1, 3>(3, 0);
    P_(kD, kD) = cv(3, 3);
  } else {
    for (int k : {kV, kV + 1, kV + 2, kD}) P_(k, k) = kUnknownVelocityVariance_m2ps2;
  }
  // Acceleration (constant-acceleration model only; the NCV model keeps it at 0 with no
  // variance, decoupled): unknown within the vehicle's range.
  if (opt_.dynamics != Dynamics::kConstantVelocity)
    for (int k = 0; k < 3; ++k) P_(kA + k, kA + k) = opt_.initial_accel_sigma_mps2 * opt_.initial_accel_sigma_mps2;
  t_ = e.time;
  last_update_ = e.time;
  initialised_ = true;
  d.reinitialised = true;
  d.initialised = true;
  return true;
}

UpdateDiagnostics VectorFilter::update(const gnss::ObsEpoch& e) {
  UpdateDiagnostics d;
  if (initialised_ && last_update_ && e.time - *last_update_ > opt_.max_coast_s) initialised_ = false;
  if (!initialised_) {
    initialise(e, d);
    d.initialised = initialised_;
    return d;
  }
  propagate(e.time);
  for (const auto& so : e.sats)
    for (const auto& o : so.signals)
      if (o.pseudorange_m) bias_index(o.sig, true);
  std::vector<Row> rs = rows(e, x_, true, &d);
  // Pre-fit innovation test.
  std::vector<Row> kept;
  std::array<int, 2> rejected{}, offered{};  // by MeasurementKind
  for (auto& w : rs) {
    const double s = (w.H * P_ * w.H.transpose())(0, 0) + w.r;
    const double z = (w.z - w.h) / std::sqrt(s);
    const auto k = static_cast<std::size_t>(w.kind);
    const bool strong = w.cn0_dbhz >= opt_.reinit_cn0_min_dbhz;
    offered[k] += strong;
    if (std::abs(z) > opt_.innovation_gate) {
      d.rejected.push_back({w.sat, w.sig, w.kind, Rejection::kInnovation, z});
      rejected[k] += strong;
    } else {
      kept.push_back(std::move(w));
    }
  }
  bool filter_wrong = false;
  for (std::size_t k = 0; k < 2; ++k)
    filter_wrong |= rejected[k] >= opt_.reinit_min_rejected && 2 * rejected[k] > offered[k];
  if (filter_wrong) {
    UpdateDiagnostics di;
    initialise(e, di);
    di.initialised = initialised_;
    di.rejected.insert(di.rejected.begin(), d.rejected.begin(), d.rejected.end());
    return di;
  }
  // Too few satellites to observe the velocity: coast. After a coast the velocity's prior is
  // wide, and one or two channels returning first would swing it along their lines of sight,
  // mis-aiding every other channel (measured: a 2 m/s swing from one satellite after a 5 s fade).
  std::vector<gnss::SatId> sats;
  for (const auto& w : kept)
    if (std::find(sats.begin(), sats.end(), w.sat) == sats.end()) sats.push_back(w.sat);
  if (static_cast<int>(sats.size()) < opt_.min_sats_update) {
    d.initialised = true;
    d.coasted = true;
    return d;
  }
  const int m = static_cast<int>(kept.size());
  const auto n = x_.size();
  Eigen::MatrixXd H(m, n);
  Eigen::VectorXd y(m), rv(m);
  for (int i = 0; i < m; ++i) {
    H.row(i) = kept[static_cast<size_t>(i)].H;
    y(i) = kept[static_cast<size_t>(i)].z - kept[static_cast<size_t>(i)].h;
    rv(i) = kept[static_cast<size_t>(i)].r;
    (kept[static_cast<size_t>(i)].kind == MeasurementKind::kPseudorange ? d.pseudoranges_used : d.dopplers_used)++;
  }
  const Eigen::MatrixXd R = rv.asDiagonal();
  const Eigen::MatrixXd S = H * P_ * H.transpose() + R;
  const Eigen::MatrixXd K = P_ * H.transpose() * S.ldlt().solve(Eigen::MatrixXd::Identity(m, m));
  x_ += K * y;
  const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(n, n) - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();  // Joseph form
  if (!x_.allFinite() || !P_.allFinite()) {
    // A numerically failed update (measured once on the urban drive's IF): forget the state; the
    // next epoch starts from a least-squares fix, and no channel is aided meanwhile.
    reset();
    d.initialised = false;
    return d;
  }
  last_update_ = e.time;
  // Post-fit pseudorange rms.
  double ss = 0;
  int np = 0;
  for (const auto& w : rows(e, x_, false, nullptr))
    if (std::find_if(kept.begin(), kept.end(), [&](const Row& k) {
          return k.sat == w.sat && k.sig == w.sig && k.kind == w.kind;
        }) != kept.end())
      ss += (w.z - w.h) * (w.z - w.h), ++np;
  d.postfit_rms_m = np > 0 ? std::sqrt(ss / np) : 0.0;
  d.initialised = true;
  return d;
}

std::optional<DopplerPrediction> VectorFilter::predict_doppler(const gnss::SatId& sat, const gnss::Signal& sig,
                                                               const gnss::GpsTime& t) const {
  if (!initialised_) return std::nullopt;
  const double k = -sig.carrier_hz() / kC;
  auto at = [&](double dt, Eigen::RowVectorXd* Hout) -> std::optional<double> {
    const gnss::Vec3 a = x_.segment<3>(kA);
    const AccelCoeffs c = accel_coeffs(dt);
    const gnss::Vec3 r = x_.segment<3>(kR) + dt * x_.segment<3>(kV) + c.r * a;
    const gnss::Vec3 v = x_.segment<3>(kV) + c.v * a;
    const double b = x_(kB) + dt * x_(kD);
    const auto g = geometry(sat_states_, sat, t_ + dt, r, b, false);
    if (!g) return std::nullopt;
    if (Hout) {
      *Hout = Eigen::RowVectorXd::Zero(x_.size());
      Hout->segment<3>(kV) = -k * g->los.transpose();
      (*Hout)(kD) = k;
    }
    return k * (g->los.dot(g->v_sat - v) + x_(kD) - g->sat_drift_mps);
  };
  const double dt = t - t_;
  Eigen::RowVectorXd H;
  const auto f = at(dt, &H);
  const auto f1 = at(dt + 0.05, nullptr), f0 = at(dt - 0.05, nullptr);
  if (!f || !f1 || !f0) return std::nullopt;
  const Eigen::MatrixXd F = transition(dt);
  const Eigen::MatrixXd Pt = F * P_ * F.transpose() + process_noise(std::abs(dt));
  DopplerPrediction p;
  p.doppler_hz = *f;
  p.sigma_hz = std::sqrt(std::max(0.0, (H * Pt * H.transpose())(0, 0)));
  p.rate_hzps = (*f1 - *f0) / 0.1;
  return p;
}

}  // namespace ldrn::sdr::vector_tracking
