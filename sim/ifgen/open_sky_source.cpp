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
constexpr double kRecordBlend_s = 10.0;  // half-width of the blend between two records (open_sky_source.hpp)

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

namespace {
// The record the store selects at t (SBAS: "do not use" records included, the GEOs keep sending).
const nav::Ephemeris* record_at(const nav::NavStore& nav, const gnss::SatId& sat, const gnss::GpsTime& t) {
  return nav.select(sat, t, sat.sys == gnss::System::Sbas);
}

// The switch from record a to the next: the instant (to 1 ms) at which the selection changes in (lo, hi).
gnss::GpsTime switch_time(const nav::NavStore& nav, const gnss::SatId& sat, const nav::Ephemeris* a, gnss::GpsTime lo,
                          gnss::GpsTime hi) {
  while (hi - lo > 1e-3) {
    const gnss::GpsTime mid = lo + 0.5 * (hi - lo);
    if (record_at(nav, sat, mid) == a)
      lo = mid;
    else
      hi = mid;
  }
  return lo + 0.5 * (hi - lo);
}

struct Propagation {
  Geometry g;
  double delay_s = 0;
  double doppler_hz = 0;
};
Propagation propagate(const nav::Ephemeris& eph, const gnss::Vec3& rx, const gnss::GpsTime& t_true, const gnss::Signal& sig,
                      double rx_clock_bias_s) {
  Propagation p;
  p.g = *geometry(eph, rx, t_true);
  const double f = sig.carrier_hz();
  p.delay_s = p.g.tau_s - (p.g.st.clock_s - nav::group_delay_s(eph, sig)) + rx_clock_bias_s;
  p.doppler_hz = -(p.g.range_rate_mps / gnss::kSpeedOfLight_mps - p.g.st.clock_drift_sps) * f;
  return p;
}
}  // namespace

std::vector<ChannelState> OpenSkySource::channels_at(const gnss::GpsTime& t_rx) const {
  std::vector<ChannelState> out;
  const gnss::GpsTime t_true = t_rx - opt_.rx_clock_bias_s;
  for (const auto& sat : sats_) {
    bool wanted = false;
    for (const auto& s : opt_.signals) wanted |= s.sys == sat.sys;
    if (!wanted) continue;
    // SBAS GEOs broadcast "do not use" (health 63) records and keep transmitting: include them.
    const bool sbas = sat.sys == gnss::System::Sbas;
    const nav::Ephemeris* eph = record_at(nav_, sat, t_true);
    if (!eph) continue;
    auto g = geometry(*eph, opt_.r_rx_ecef_m, t_true);
    if (!g || (!sbas && !g->st.healthy) || g->el_rad < opt_.elevation_mask_deg * gnss::kDegToRad) continue;
    // Near a change of the selected record the two records' orbits and clocks disagree (metres
    // for SBAS GEOs, decimetres for GPS/Galileo): blended over ±kRecordBlend_s with a smoothstep,
    // so the rendered signal stays continuous (phase, Doppler) as a satellite's signal is.
    const nav::Ephemeris* before = record_at(nav_, sat, t_true - kRecordBlend_s);
    const nav::Ephemeris* after = record_at(nav_, sat, t_true + kRecordBlend_s);
    const nav::Ephemeris* other = nullptr;
    double h = 0, dh_dt = 0;  // weight of the newer record and its rate
    if (before && after && before != after) {
      const gnss::GpsTime s = switch_time(nav_, sat, before, t_true - kRecordBlend_s, t_true + kRecordBlend_s);
      const double u = std::clamp((t_true - (s - kRecordBlend_s)) / (2 * kRecordBlend_s), 0.0, 1.0);
      h = u * u * (3 - 2 * u);
      dh_dt = 6 * u * (1 - u) / (2 * kRecordBlend_s);
      other = eph == before ? after : before;
      if (eph == after) {  // keep eph the older one, h the newer's weight
        std::swap(eph, other);
      }
    }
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
      const Propagation p0 = propagate(*eph, opt_.r_rx_ecef_m, t_true, sig, opt_.rx_clock_bias_s);
      double delay = p0.delay_s, doppler = p0.doppler_hz;
      if (other) {
        const Propagation p1 = propagate(*other, opt_.r_rx_ecef_m, t_true, sig, opt_.rx_clock_bias_s);
        delay = (1 - h) * p0.delay_s + h * p1.delay_s;
        doppler = (1 - h) * p0.doppler_hz + h * p1.doppler_hz - dh_dt * (p1.delay_s - p0.delay_s) * f;
      }
      cs.t_tx = t_rx - delay;
      cs.cn0_dbhz = opt_.cn0_horizon_dbhz + (opt_.cn0_zenith_dbhz - opt_.cn0_horizon_dbhz) * std::sin(g->el_rad);
      if (const auto fixed = opt_.cn0_dbhz_of.find(sat);
          fixed != opt_.cn0_dbhz_of.end() && (!opt_.cn0_of_from || !(t_rx < *opt_.cn0_of_from)))
        cs.cn0_dbhz = fixed->second;
      for (const auto& fd : opt_.fades)
        if (!(t_rx < fd.from) && t_rx < fd.to &&
            (fd.sats.empty() || std::find(fd.sats.begin(), fd.sats.end(), sat) != fd.sats.end()))
          cs.cn0_dbhz -= fd.attenuation_db;
      cs.state = PathState::kLineOfSight;
      SignalPath p;
      p.delay_s = delay;
      p.carrier_phase_cyc = delay * f;
      p.doppler_hz = doppler;
      p.amplitude = 1.0;
      cs.paths.push_back(p);
      out.push_back(std::move(cs));
    }
  }
  return out;
}

}  // namespace ldrn::sim
