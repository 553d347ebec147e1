// Broadcast orbit and clock evaluation: GPS LNAV / Galileo Keplerian elements
// (IS-GPS-200 Table 20-IV, Galileo OS SIS ICD 5.1.1) and SBAS GEO state vectors.
#include <cmath>

#include "common/gnss/constants.hpp"
#include "common/nav/nav_store.hpp"

namespace ldrn::nav {

using gnss::kOmegaEarth_radps;

namespace {

// Kepler's equation M = E - e sin E by Newton iteration (converges in < 10 steps for e < 0.1).
double eccentric_anomaly(double m_rad, double e) {
  double ek = e < 0.8 ? m_rad : gnss::kPi;
  for (int i = 0; i < 30; ++i) {
    const double d = (ek - e * std::sin(ek) - m_rad) / (1.0 - e * std::cos(ek));
    ek -= d;
    if (std::abs(d) < 1e-14) break;
  }
  return ek;
}

bool kepler_healthy(const KeplerEph& k) {
  if (k.sat.sys != gnss::System::Galileo) return k.health == 0;
  if (k.accuracy_m < 0.0) return false;  // SISA "NAPA"
  const int mask = is_inav(k) ? 0x1C7 : 0x038;
  return (k.health & mask) == 0;
}

bool sbas_healthy(const SbasGeoEph& s) { return (s.health & 0x0F) == 0 && (s.health & 0x20) == 0; }

}  // namespace

SatState kepler_state(const KeplerEph& e, const GpsTime& t_tx) {
  const bool gal = e.sat.sys == gnss::System::Galileo;
  const double mu = gal ? gnss::kMuGal_m3ps2 : gnss::kMuGps_m3ps2;
  const double rel_f = gal ? gnss::kRelFGal_spsqrtm : gnss::kRelF_spsqrtm;

  const double a = e.sqrt_a_sqrtm * e.sqrt_a_sqrtm;
  const double n0 = std::sqrt(mu / (a * a * a));
  const double tk = gnss::wrap_half_week(t_tx - e.toe);
  const double n = n0 + e.delta_n_radps;
  const double mk = e.m0_rad + n * tk;
  const double ek = eccentric_anomaly(mk, e.e);
  const double sin_e = std::sin(ek), cos_e = std::cos(ek);
  const double one_m_ecos = 1.0 - e.e * cos_e;
  const double sq1me2 = std::sqrt(1.0 - e.e * e.e);
  const double vk = std::atan2(sq1me2 * sin_e, cos_e - e.e);
  const double phi = vk + e.omega_rad;
  const double s2 = std::sin(2.0 * phi), c2 = std::cos(2.0 * phi);
  const double du = e.cus_rad * s2 + e.cuc_rad * c2;
  const double dr = e.crs_m * s2 + e.crc_m * c2;
  const double di = e.cis_rad * s2 + e.cic_rad * c2;
  const double uk = phi + du;
  const double rk = a * one_m_ecos + dr;
  const double ik = e.i0_rad + di + e.idot_radps * tk;
  const double xp = rk * std::cos(uk), yp = rk * std::sin(uk);
  const double omega_dot_k = e.omega_dot_radps - kOmegaEarth_radps;
  const double om = e.omega0_rad + omega_dot_k * tk - kOmegaEarth_radps * e.toe.tow_s();
  const double so = std::sin(om), co = std::cos(om), si = std::sin(ik), ci = std::cos(ik);

  SatState s;
  s.r_ecef_m = {xp * co - yp * ci * so, xp * so + yp * ci * co, yp * si};

  // Rates (derivatives of the equations above).
  const double edot = n / one_m_ecos;
  const double vdot = edot * sq1me2 / one_m_ecos;
  const double udot = vdot * (1.0 + 2.0 * (e.cus_rad * c2 - e.cuc_rad * s2));
  const double rdot = a * e.e * sin_e * edot + 2.0 * vdot * (e.crs_m * c2 - e.crc_m * s2);
  const double idot = e.idot_radps + 2.0 * vdot * (e.cis_rad * c2 - e.cic_rad * s2);
  const double xpdot = rdot * std::cos(uk) - yp * udot;
  const double ypdot = rdot * std::sin(uk) + xp * udot;
  s.v_ecef_mps = {xpdot * co - ypdot * ci * so + yp * si * so * idot - s.r_ecef_m.y() * omega_dot_k,
                  xpdot * so + ypdot * ci * co - yp * si * co * idot + s.r_ecef_m.x() * omega_dot_k,
                  ypdot * si + yp * ci * idot};

  const double dt = gnss::wrap_half_week(t_tx - e.toc);
  const double rel_s = rel_f * e.e * e.sqrt_a_sqrtm * sin_e;
  s.clock_s = e.af0_s + dt * (e.af1_sps + dt * e.af2_sps2) + rel_s;
  s.clock_drift_sps = e.af1_sps + 2.0 * e.af2_sps2 * dt + rel_f * e.e * e.sqrt_a_sqrtm * cos_e * edot;
  s.variance_m2 = e.accuracy_m * e.accuracy_m;
  s.healthy = kepler_healthy(e);
  return s;
}

SatState sbas_state(const SbasGeoEph& e, const GpsTime& t_tx) {
  const double dt = gnss::wrap_half_week(t_tx - e.t0);
  SatState s;
  s.r_ecef_m = e.r_ecef_m + e.v_ecef_mps * dt + 0.5 * dt * dt * e.a_ecef_mps2;
  s.v_ecef_mps = e.v_ecef_mps + e.a_ecef_mps2 * dt;
  s.clock_s = e.agf0_s + e.agf1_sps * dt;
  s.clock_drift_sps = e.agf1_sps;
  s.variance_m2 = e.ura_m * e.ura_m;
  s.healthy = sbas_healthy(e);
  return s;
}

SatState ephemeris_state(const Ephemeris& e, const GpsTime& t_tx) {
  if (const auto* k = std::get_if<KeplerEph>(&e)) return kepler_state(*k, t_tx);
  return sbas_state(std::get<SbasGeoEph>(e), t_tx);
}

double group_delay_s(const Ephemeris& eph, const gnss::Signal& sig) {
  const auto* k = std::get_if<KeplerEph>(&eph);
  if (k == nullptr) return 0.0;  // SBAS
  if (k->sat.sys == gnss::System::Gps) {
    constexpr double kGamma = (77.0 / 60.0) * (77.0 / 60.0);
    if (sig.band == '1') return k->tgd_s;
    if (sig.band == '2') return kGamma * k->tgd_s;
    return 0.0;
  }
  if (k->sat.sys == gnss::System::Galileo) {
    if (is_inav(*k)) {
      if (sig.band == '1') return k->bgd_e5b_s;
      if (sig.band == '7') {
        const double r = gnss::kFreqL1_hz / gnss::kFreqE5b_hz;
        return r * r * k->bgd_e5b_s;
      }
      return 0.0;
    }
    if (sig.band == '1') return k->tgd_s;
    if (sig.band == '5') {
      const double r = gnss::kFreqL1_hz / gnss::kFreqL5_hz;
      return r * r * k->tgd_s;
    }
  }
  return 0.0;
}

SatId sat_of(const Ephemeris& e) {
  return std::visit([](const auto& x) { return x.sat; }, e);
}

GpsTime reference_time(const Ephemeris& e) {
  if (const auto* k = std::get_if<KeplerEph>(&e)) return k->toe;
  return std::get<SbasGeoEph>(e).t0;
}

double validity_window_s(const Ephemeris& e) {
  if (const auto* k = std::get_if<KeplerEph>(&e)) {
    if (k->sat.sys == gnss::System::Galileo) return kGalWindow_s;
    const double half_fit = 1800.0 * k->fit_interval_h;
    return half_fit > kGpsMinWindow_s ? half_fit : kGpsMinWindow_s;
  }
  return kSbasWindow_s;
}

bool is_healthy(const Ephemeris& eph) {
  if (const auto* k = std::get_if<KeplerEph>(&eph)) return kepler_healthy(*k);
  return sbas_healthy(std::get<SbasGeoEph>(eph));
}

}  // namespace ldrn::nav
