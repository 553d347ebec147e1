#include "common/nav/geometry.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "common/gnss/constants.hpp"
#include "common/nav/atmosphere.hpp"

namespace ldrn::nav {

using gnss::kSpeedOfLight_mps;
using gnss::Vec3;

std::optional<double> first_pseudorange_m(const gnss::SatObs& s) {
  for (const auto& o : s.signals) {
    if (o.pseudorange_m && *o.pseudorange_m > 1.0e7 && *o.pseudorange_m < 1.0e8) return o.pseudorange_m;
  }
  return std::nullopt;
}

std::vector<SatGeometry> compute_geometry(const gnss::ObsEpoch& epoch, const nav::NavStore& nav,
                                          const Vec3& rx, double rx_clock_s, const GeometryOptions& opt) {
  std::vector<SatGeometry> out;
  out.reserve(epoch.sats.size());
  const gnss::GpsTime t_rx = epoch.time - rx_clock_s;
  const bool rx_valid = rx.norm() > 6.0e6;
  const gnss::Geodetic rx_geo = rx_valid ? gnss::geodetic_from_ecef(rx) : gnss::Geodetic{};
  for (const auto& s : epoch.sats) {
    const auto pr = first_pseudorange_m(s);
    if (!pr) continue;
    // Travel time from the pseudorange (receiver clock removed), then satellite clock. The orbit
    // is evaluated once, at t0 = t_rx - tau0; the later transmit times (the clock correction, the
    // geometric refinement) differ from t0 by at most a few ms, over which the state moves with its
    // velocity and clock drift: the neglected second-order term a dt^2 / 2 is below 1e-6 m for
    // dt <= 1 ms (a ~ 0.6 m/s^2 on a GNSS orbit), where evaluating the ephemeris again costs the
    // trigonometry of a Kepler solution each time.
    double tau = *pr / kSpeedOfLight_mps - rx_clock_s;
    const double tau0 = tau;
    const auto st0 = nav.sat_state(s.sat, t_rx - tau0);
    if (!st0) continue;
    auto at = [&](double tau_x, double clock_s) {  // the state at transmit time t_rx - tau_x - clock_s
      nav::SatState x = *st0;
      const double dt = (tau0 - tau_x) - clock_s;
      x.r_ecef_m += x.v_ecef_mps * dt;
      x.clock_s += x.clock_drift_sps * dt;
      return x;
    };
    nav::SatState st = at(tau, st0->clock_s);
    if (!st.healthy) continue;
    SatGeometry g;
    g.sat = s.sat;
    // Refine the travel time geometrically (two passes) and rotate for Earth rotation.
    Vec3 r_sat = st.r_ecef_m;
    for (int i = 0; i < 2 && rx_valid; ++i) {
      const double tau_geo = (gnss::rotate_earth(r_sat, tau) - rx).norm() / kSpeedOfLight_mps;
      if (std::abs(tau_geo - tau) < 1e-9) break;
      st = at(tau_geo, st.clock_s);
      tau = tau_geo;
      r_sat = st.r_ecef_m;
    }
    g.r_sat_ecef_m = gnss::rotate_earth(r_sat, tau);
    const Vec3 d = g.r_sat_ecef_m - rx;
    g.range_m = d.norm();
    g.los_ecef = d / g.range_m;
    g.sat_clock_m = st.clock_s * kSpeedOfLight_mps;
    g.variance_eph_m2 = st.variance_m2;
    if (rx_valid) {
      const auto ae = gnss::az_el(rx, g.r_sat_ecef_m);
      g.az_rad = ae.az_rad;
      g.el_rad = ae.el_rad;
      if (opt.troposphere && g.el_rad > 0.0) g.tropo_m = nav::troposphere_delay_m(rx_geo, g.el_rad, epoch.time, opt.troposphere_rel_humidity);
      if (opt.ionosphere && nav.klobuchar().valid)
        g.iono_l1_m = nav::klobuchar_delay_m(nav.klobuchar(), rx_geo, ae, epoch.time);
    }
    out.push_back(g);
  }
  return out;
}

std::optional<double> estimate_clock_s(const gnss::ObsEpoch& epoch, const std::vector<SatGeometry>& geo) {
  std::vector<double> v;
  v.reserve(geo.size());
  for (const auto& g : geo) {
    const auto* s = epoch.find(g.sat);
    if (!s) continue;
    const auto pr = first_pseudorange_m(*s);
    if (!pr || g.el_rad < 10.0 * gnss::kDegToRad) continue;
    v.push_back((*pr - g.range_m + g.sat_clock_m - g.tropo_m) / kSpeedOfLight_mps);
  }
  if (v.empty()) return std::nullopt;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

SppResult single_point(const gnss::ObsEpoch& epoch, const nav::NavStore& nav, const Vec3& r0,
                       double elevation_min_rad) {
  SppResult res;
  Vec3 r = r0;
  // One clock per system present; index map built from the epoch.
  std::array<int, gnss::kNumSystems> clk_index;
  clk_index.fill(-1);
  int n_clk = 0;
  for (const auto& s : epoch.sats) {
    auto& ci = clk_index[static_cast<size_t>(s.sat.sys)];
    if (ci < 0) ci = n_clk++;
  }
  Eigen::VectorXd clk = Eigen::VectorXd::Zero(n_clk);
  GeometryOptions gopt;
  gopt.ionosphere = true;
  for (int iter = 0; iter < 10; ++iter) {
    const bool have_pos = r.norm() > 6.0e6;
    const double clk_ref = n_clk > 0 ? clk(0) / kSpeedOfLight_mps : 0.0;
    gopt.troposphere = have_pos;
    const auto geo = compute_geometry(epoch, nav, r, clk_ref, gopt);
    std::vector<const SatGeometry*> used;
    for (const auto& g : geo)
      if (!have_pos || g.el_rad >= elevation_min_rad) used.push_back(&g);
    const int n_par = 3 + n_clk;
    if (static_cast<int>(used.size()) < n_par) return res;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(static_cast<long>(used.size()), n_par);
    Eigen::VectorXd y(static_cast<long>(used.size()));
    for (size_t i = 0; i < used.size(); ++i) {
      const auto& g = *used[i];
      const auto pr = first_pseudorange_m(*epoch.find(g.sat));
      const int ci = clk_index[static_cast<size_t>(g.sat.sys)];
      const long ii = static_cast<long>(i);
      H.block<1, 3>(ii, 0) = -g.los_ecef.transpose();
      H(ii, 3 + ci) = 1.0;
      y(ii) = *pr - (g.range_m + clk(ci) - g.sat_clock_m + g.tropo_m + g.iono_l1_m);
    }
    // Systems with no used satellite would make H rank deficient: pin their clock.
    for (int c = 0; c < n_clk; ++c) {
      if (H.col(3 + c).cwiseAbs().sum() == 0.0) {
        H.conservativeResize(H.rows() + 1, Eigen::NoChange);
        y.conservativeResize(y.size() + 1);
        H.row(H.rows() - 1).setZero();
        H(H.rows() - 1, 3 + c) = 1.0;
        y(y.size() - 1) = 0.0;
      }
    }
    const Eigen::VectorXd dx = H.colPivHouseholderQr().solve(y);
    r += dx.head<3>();
    clk += dx.tail(n_clk);
    if (dx.head<3>().norm() < 1e-3) {
      const Eigen::VectorXd resid = y - H * dx;
      res.r_ecef_m = r;
      res.clock_s = clk(0) / kSpeedOfLight_mps;
      res.n_used = static_cast<int>(used.size());
      res.rms_m = std::sqrt(resid.squaredNorm() / static_cast<double>(resid.size()));
      res.ok = res.rms_m < 100.0 && r.norm() > 6.0e6 && r.norm() < 7.0e6;
      return res;
    }
  }
  return res;
}

}  // namespace ldrn::nav
