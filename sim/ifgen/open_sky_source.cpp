#include "sim/ifgen/open_sky_source.hpp"

#include <algorithm>
#include <cmath>

#include "common/gnss/constants.hpp"

namespace ldrn::sim {

OpenSkySource::OpenSkySource(const nav::NavStore& nav, OpenSkyOptions opt) : nav_(nav), opt_(std::move(opt)) {
  for (const auto& s : nav_.satellites())
    if (std::find(opt_.exclude.begin(), opt_.exclude.end(), s) == opt_.exclude.end()) sats_.push_back(s);
}

namespace {
struct Geometry {
  double tau_s = 0, el_rad = 0, range_rate_mps = 0;
  nav::SatState st;
};
std::optional<Geometry> geometry(const nav::Ephemeris& eph, const gnss::Vec3& rx, const gnss::GpsTime& t_true) {
  Geometry g;
  g.tau_s = 0.075;
  gnss::Vec3 r{0, 0, 0};
  for (int it = 0; it < 3; ++it) {
    g.st = nav::ephemeris_state(eph, t_true - g.tau_s);
    r = gnss::rotate_earth(g.st.r_ecef_m, g.tau_s);
    g.tau_s = (r - rx).norm() / gnss::kSpeedOfLight_mps;
  }
  const gnss::Vec3 los = (r - rx).normalized();
  // satellite velocity in the ECEF frame at receive time (rotation of the velocity; the
  // omega x r term of the rotating frame is already in the ECEF velocity)
  const gnss::Vec3 v = gnss::rotate_earth(g.st.v_ecef_mps, g.tau_s);
  g.range_rate_mps = los.dot(v);
  g.el_rad = gnss::az_el(rx, r).el_rad;
  return g;
}
}  // namespace

std::optional<double> OpenSkySource::elevation_rad(const gnss::SatId& sat, const gnss::GpsTime& t_rx) const {
  const nav::Ephemeris* eph = nav_.select(sat, t_rx, sat.sys == gnss::System::Sbas);
  if (!eph) return std::nullopt;
  auto g = geometry(*eph, opt_.r_rx_ecef_m, t_rx - opt_.rx_clock_bias_s);
  if (!g) return std::nullopt;
  return g->el_rad;
}

std::vector<ChannelState> OpenSkySource::channels_at(const gnss::GpsTime& t_rx) const {
  std::vector<ChannelState> out;
  const gnss::GpsTime t_true = t_rx - opt_.rx_clock_bias_s;
  for (const auto& sat : sats_) {
    bool wanted = false;
    for (const auto& s : opt_.signals) wanted |= s.sys == sat.sys;
    if (!wanted) continue;
    // SBAS GEOs broadcast "do not use" (health 63) records and keep transmitting: include them.
    const bool sbas = sat.sys == gnss::System::Sbas;
    const nav::Ephemeris* eph = nav_.select(sat, t_true, sbas);
    if (!eph) continue;
    auto g = geometry(*eph, opt_.r_rx_ecef_m, t_true);
    if (!g || (!sbas && !g->st.healthy) || g->el_rad < opt_.elevation_mask_deg * gnss::kDegToRad) continue;
    for (const auto& sig : opt_.signals) {
      if (sig.sys != sat.sys) continue;
      if (sat.sys == gnss::System::Gps && sig.band == '2' &&
          std::find(opt_.no_l2c_prns.begin(), opt_.no_l2c_prns.end(), sat.prn) != opt_.no_l2c_prns.end())
        continue;
      const double f = sig.carrier_hz();
      ChannelState cs;
      cs.sat = sat;
      cs.sig = sig;
      cs.t_rx = t_rx;
      const double delay = g->tau_s - (g->st.clock_s - nav::group_delay_s(*eph, sig)) + opt_.rx_clock_bias_s;
      cs.t_tx = t_rx - delay;
      cs.cn0_dbhz = opt_.cn0_horizon_dbhz + (opt_.cn0_zenith_dbhz - opt_.cn0_horizon_dbhz) * std::sin(g->el_rad);
      if (const auto fixed = opt_.cn0_dbhz_of.find(sat);
          fixed != opt_.cn0_dbhz_of.end() && (!opt_.cn0_of_from || !(t_rx < *opt_.cn0_of_from)))
        cs.cn0_dbhz = fixed->second;
      cs.state = PathState::kLineOfSight;
      SignalPath p;
      p.delay_s = delay;
      p.carrier_phase_cyc = delay * f;
      p.doppler_hz = -(g->range_rate_mps / gnss::kSpeedOfLight_mps - g->st.clock_drift_sps) * f;
      p.amplitude = 1.0;
      cs.paths.push_back(p);
      out.push_back(std::move(cs));
    }
  }
  return out;
}

}  // namespace ldrn::sim
