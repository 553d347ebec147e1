#include "sim/obs/observer.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "common/gnss/constants.hpp"
#include "common/nav/atmosphere.hpp"

namespace ldrn::sim {
namespace {

using gnss::Vec3;
constexpr double kC = gnss::kSpeedOfLight_mps;
constexpr double kChipCA_m = kC / 1.023e6;
constexpr double kTwoPi = 2.0 * gnss::kPi;

uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
double hash01(uint64_t a, uint64_t b, uint64_t c) {
  return static_cast<double>(splitmix(splitmix(splitmix(a) ^ b) ^ c) >> 11) * 0x1.0p-53;
}

double cn0_offset_db(const AntennaOptions& a, const gnss::Signal& s) {
  if (s.sys == gnss::System::Gps && s.band == '2') return a.cn0_offset_gps_l2c_db;
  if (s.sys == gnss::System::Galileo) return a.cn0_offset_gal_e1_db;
  if (s.sys == gnss::System::Sbas) return a.cn0_offset_sbas_db;
  return 0;
}

int slot_of(const gnss::Signal& s) { return s.band == '2' ? 1 : 0; }

// Narrow-correlator code error of one extra wave (amplitude a, phase phi rad, excess m).
double multipath_code_m(double a, double phi, double excess_m, double spacing_chips) {
  const double knee = 0.5 * spacing_chips * kChipCA_m, end = kChipCA_m * (1 + 0.5 * spacing_chips);
  double env = std::min(excess_m, knee);
  if (excess_m > knee) env = knee * std::max(0.0, (end - excess_m) / (end - knee));
  return a * std::cos(phi) / (1 + a * std::cos(phi)) * env;
}

// Fresnel integrals C(x), S(x) = int_0^x cos, sin(pi t^2 / 2) dt by composite Simpson (64
// panels: below 1e-7 for |x| <= 3, the range where an edge is not blocking).
void fresnel(double x, double& c, double& s) {
  const int n = 64;
  const double h = x / n;
  c = s = 0;
  for (int i = 0; i <= n; ++i) {
    const double t = i * h, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2), a = 0.5 * gnss::kPi * t * t;
    c += w * std::cos(a);
    s += w * std::sin(a);
  }
  c *= h / 3;
  s *= h / 3;
}

// Knife-edge code and carrier errors (m) at nu for wavelength lambda (observer.hpp).
void diffraction_errors(double nu, double lambda_m, double spacing_chips, double& code_m, double& phase_m) {
  code_m = phase_m = 0;
  if (!(nu > -3.0)) return;
  double C, S;
  fresnel(nu, C, S);
  const std::complex<double> F = std::complex<double>(0.5, 0.5) * std::complex<double>(0.5 - C, -(0.5 - S));
  const double excess_m = 0.25 * nu * nu * lambda_m;
  if (nu > 0) {
    // unwrapped: the path over the edge plus the bounded phase of F exp(j pi nu^2 / 2)
    const double rest = std::arg(F * std::polar(1.0, 0.5 * gnss::kPi * nu * nu));
    phase_m = excess_m - rest / kTwoPi * lambda_m;
    code_m = excess_m;
  } else {
    phase_m = -std::arg(F) / kTwoPi * lambda_m;
    const std::complex<double> D = F - 1.0;
    code_m = multipath_code_m(std::abs(D), std::arg(D), excess_m, spacing_chips);
  }
}

}  // namespace

GeometryModel::GeometryModel(const Scenario& sc, const Sky& sky, const City& city, uint64_t seed)
    : sc_(sc), sky_(sky), city_(city), seed_(seed) {
  origin_ = {sc.site.origin_lat_deg * gnss::kDegToRad, sc.site.origin_lon_deg * gnss::kDegToRad, sc.site.origin_h_m};
  origin_ecef_ = gnss::ecef_from_geodetic(origin_);
  R_enu_from_ecef_ = gnss::R_enu_from_ecef(origin_);
  std::mt19937_64 rng(splitmix(seed ^ 0x10a0));
  iono_ = WaveField::random(sc.iono.residual_wave_count, sc.iono.residual_amplitude_m, sc.iono.residual_wavelength_min_m,
                            sc.iono.residual_wavelength_max_m, sc.iono.residual_speed_mps, rng);
  tropo_ = WaveField::random(sc.tropo.residual_wave_count, sc.tropo.residual_zenith_m, 0.5 * sc.tropo.residual_wavelength_m,
                             1.5 * sc.tropo.residual_wavelength_m, 5.0, rng);
  const auto want = [&](SignalKind k) {
    return std::find(sc.sky.signals.begin(), sc.sky.signals.end(), k) != sc.sky.signals.end();
  };
  if (want(SignalKind::kGpsL1CA)) {
    gps_l1_.push_back(gnss::signals::kGpsL1CA);
    gps_l1l2_.push_back(gnss::signals::kGpsL1CA);
  }
  if (want(SignalKind::kGpsL2C)) gps_l1l2_.push_back(gnss::signals::kGpsL2CML);
  if (want(SignalKind::kGalE1)) gal_.push_back(gnss::signals::kGalE1BC);
  if (want(SignalKind::kSbasL1)) sbas_.push_back(gnss::signals::kSbasL1);
}

Vec3 GeometryModel::ecef_from_enu(const Vec3& enu) const { return origin_ecef_ + R_enu_from_ecef_.transpose() * enu; }
Vec3 GeometryModel::ecef_vel_from_enu(const Vec3& v) const { return R_enu_from_ecef_.transpose() * v; }
Vec3 GeometryModel::enu_from_ecef(const Vec3& ecef) const { return R_enu_from_ecef_ * (ecef - origin_ecef_); }

const std::vector<gnss::Signal>& GeometryModel::signals_of(const gnss::SatId& s) const {
  switch (s.sys) {
    case gnss::System::Gps: return sky_.has_l2c(s) ? gps_l1l2_ : gps_l1_;
    case gnss::System::Galileo: return gal_;
    case gnss::System::Sbas: return sbas_;
    default: return none_;
  }
}

std::vector<SignalGeom> GeometryModel::evaluate(const ReceiverModel& rx, const gnss::GpsTime& t_true, const Vec3& p_enu,
                                                const Vec3& v_enu, const ClockState& clk) const {
  std::vector<SignalGeom> out;
  const Vec3 r_rx = ecef_from_enu(p_enu);
  const Vec3 v_rx = ecef_vel_from_enu(v_enu);
  const gnss::Geodetic g_rx = gnss::geodetic_from_ecef(r_rx);
  const double el_min = sc_.sky.elevation_min_deg * gnss::kDegToRad;
  const bool urban = rx.rover && !city_.empty();
  std::vector<WallHit> walls;
  if (urban) walls = city_.walls_near(p_enu, sc_.channel.wall_search_range_m);
  const double t_rel = t_true - sc_.start_time;
  const double zenith_cn0 = rx.rover ? sc_.antenna.rover_cn0_zenith_dbhz : sc_.antenna.station_cn0_zenith_dbhz;
  const double rolloff = rx.rover ? sc_.antenna.rover_gain_rolloff_db : sc_.antenna.station_gain_rolloff_db;
  for (const auto& sat : sky_.sats()) {
    const auto& sigs = signals_of(sat);
    if (sigs.empty()) continue;
    // transmit-time iteration, Sagnac by rotating the satellite into the receive-time frame
    double tau = 0.075;
    std::optional<nav::SatState> st;
    Vec3 r_s;
    double rho = 0;
    for (int it = 0; it < 3; ++it) {
      st = sky_.true_state(sat, t_true - tau);
      if (!st) break;
      r_s = gnss::rotate_earth(st->r_ecef_m, tau);
      rho = (r_s - r_rx).norm();
      tau = rho / kC;
    }
    if (!st) continue;
    const gnss::AzEl ae = gnss::az_el(r_rx, r_s);
    if (ae.el_rad < el_min) continue;
    const Vec3 u_ecef = (r_s - r_rx) / rho;
    const Vec3 u_enu = R_enu_from_ecef_ * u_ecef;
    const Vec3 v_s = gnss::rotate_earth(st->v_ecef_mps, tau);
    const double rho_rate = u_ecef.dot(v_s - v_rx);
    // atmosphere (L1 iono, slant)
    double ipp_e, ipp_n;
    pierce_point_en(p_enu, ae, sc_.iono.shell_height_m, ipp_e, ipp_n);
    const double iono_l1 = sc_.iono.klobuchar_scale * nav::klobuchar_delay_m(sky_.klobuchar(), g_rx, ae, t_true) +
                           iono_obliquity(ae.el_rad, sc_.iono.shell_height_m) * iono_.at(ipp_e, ipp_n, t_rel);
    const double tropo = nav::troposphere_delay_m(g_rx, ae.el_rad, t_true, sc_.tropo.rel_humidity) +
                         tropo_.at(p_enu.x(), p_enu.y(), t_rel) / std::sin(std::max(ae.el_rad, 0.05));
    // channel: line of sight and reflections (rover in the city)
    RayResult ray;
    struct Refl {
      double excess_m, loss_db, rate_mps;
      bool clear;
    };
    std::vector<Refl> refl;
    if (urban) {
      ray = city_.trace(p_enu, u_enu);
      for (const auto& w : walls) {
        const double un = u_enu.dot(w.normal);
        if (un <= 0.02) continue;
        const Vec3 um = u_enu - 2 * un * w.normal;  // receiver -> reflection point
        const double s = w.distance_m / un;
        const Vec3 q = p_enu + s * um;
        const int tg = std::abs(w.normal.x()) > 0.5 ? 1 : 0;
        if (q.z() >= w.top_m || q[tg] < w.tangent_lo_m || q[tg] > w.tangent_hi_m) continue;
        Refl r;
        r.excess_m = 2 * w.distance_m * un;
        r.loss_db = sc_.channel.reflection_loss_min_db +
                    hash01(seed_, w.box, static_cast<uint64_t>(sat.index())) *
                        (sc_.channel.reflection_loss_max_db - sc_.channel.reflection_loss_min_db);
        r.rate_mps = 2 * un * v_enu.dot(w.normal);
        r.clear = false;
        refl.push_back(r);
        // keep the upper-leg test for when it matters (direct path blocked)
        if (ray.opaque || ray.edge_metric > 0) {
          const RayResult up = city_.trace(q + 0.05 * w.normal, u_enu);
          refl.back().clear = !up.opaque && up.edge_metric < 0;
        }
      }
      std::sort(refl.begin(), refl.end(), [](const Refl& a, const Refl& b) { return a.loss_db < b.loss_db; });
    }
    const double gain = antenna_gain_db(ae.el_rad, rolloff);
    for (const auto& sig : sigs) {
      SignalGeom sg;
      sg.sat = sat;
      sg.sig = sig;
      sg.lambda_m = sig.wavelength_m();
      sg.el_rad = ae.el_rad;
      sg.az_rad = ae.az_rad;
      sg.t_tx = t_true - tau;
      const double f_ratio = gnss::kFreqL1_hz / sig.carrier_hz();
      const double iono = iono_l1 * f_ratio * f_ratio;
      double pcv = 0;
      if (rx.rover) {
        pcv = rover_pcv_m(ae.el_rad, sig.band == '2' ? sc_.antenna.rover_pcv_l2_m : sc_.antenna.rover_pcv_l1_m);
      } else if (rx.antex && rx.antenna_model != "none") {
        const auto pl = antex::find_pattern(*rx.antex, sig);
        if (pl.pattern) {
          if (rx.antenna_model == "pco_pcv") {
            pcv = antex::los_correction_m(*pl.pattern, ae, antex::PcvMode::Noazi);
          } else {
            pcv = antex::pcv_m(*pl.pattern, gnss::kPi / 2 - ae.el_rad, std::nullopt);
          }
        }
      }
      const double clk_m = kC * (clk.bias_s - (st->clock_s - sky_.group_delay_s(sat, sig, t_true)));
      const double common = rho + clk_m + tropo + pcv;
      sg.direct_m = common + iono;
      sg.direct_phase_m = common - iono;
      sg.rate_mps = rho_rate + kC * (clk.drift_sps - st->clock_drift_sps);
      const double cn0_nom = zenith_cn0 + gain + cn0_offset_db(sc_.antenna, sig);
      const double nu = ray.edge_metric / std::sqrt(sg.lambda_m);
      const bool los = !ray.opaque && nu <= sc_.channel.diffraction_block_nu;
      double mp_code = 0, mp_phase = 0;
      if (los) {
        sg.state = PathState::kLineOfSight;
        const double foliage = std::min(sc_.city.tree_attenuation_max_db, ray.foliage_db * sc_.city.tree_attenuation_db_per_m);
        sg.cn0_dbhz = cn0_nom - knife_edge_loss_db(nu) - foliage - ray.gantry_db * sc_.city.gantry_attenuation_db;
        const double D = sc_.noise.correlator_spacing_chips;
        if (!refl.empty() && sc_.channel.los_multipath_enabled) {
          const Refl& r = refl.front();
          const double a = std::pow(10.0, -r.loss_db / 20.0);
          const double phi = kTwoPi * r.excess_m / sg.lambda_m + gnss::kPi;
          mp_phase = std::atan2(a * std::sin(phi), 1 + a * std::cos(phi)) * sg.lambda_m / kTwoPi;
          mp_code = multipath_code_m(a, phi, r.excess_m, D);
          ReflectionPath rp{r.excess_m, a, phi / kTwoPi, r.rate_mps};
          sg.reflections.push_back(rp);
        }
        if (sc_.channel.diffraction_errors) {
          double dc = 0, dp = 0;
          diffraction_errors(nu, sg.lambda_m, D, dc, dp);
          mp_code += dc;
          mp_phase += dp;
        }
        if (foliage > 0 && sc_.channel.foliage_scatter_amplitude > 0) {
          const double d_m = ray.foliage_db;  // metres of canopy along the ray (city.hpp)
          const double a = std::min(0.9, sc_.channel.foliage_scatter_amplitude * std::sqrt(std::pow(10.0, foliage / 10.0) - 1.0));
          const double phi = kTwoPi * d_m / sg.lambda_m;
          mp_phase += std::atan2(a * std::sin(phi), 1 + a * std::cos(phi)) * sg.lambda_m / kTwoPi;
          mp_code += multipath_code_m(a, phi, d_m, D);
        }
        sg.code_m = common + iono + mp_code;
        sg.phase_m = common - iono + mp_phase;
      } else {
        const Refl* best = nullptr;
        if (sc_.channel.nlos_enabled)
          for (const auto& r : refl)
            if (r.clear) {
              best = &r;
              break;
            }
        if (best) {
          sg.state = PathState::kReflectedOnly;
          sg.cn0_dbhz = cn0_nom - best->loss_db;
          sg.code_m = common + iono + best->excess_m;
          sg.phase_m = common - iono + best->excess_m + 0.5 * sg.lambda_m;
          sg.rate_mps += best->rate_mps;
          sg.reflections.push_back({best->excess_m, std::pow(10.0, -best->loss_db / 20.0), 0.5 + best->excess_m / sg.lambda_m,
                                    best->rate_mps});
        } else {
          sg.state = PathState::kBlocked;
          sg.cn0_dbhz = 0;
        }
      }
      out.push_back(std::move(sg));
    }
  }
  return out;
}

Observer::Observer(const GeometryModel& geo, const Scenario& sc, ReceiverModel rx, uint64_t seed)
    : geo_(geo),
      sc_(sc),
      rx_(std::move(rx)),
      ideal_(ReceiverBehaviour::ideal(sc.noise, sc.channel.reacquisition_s)),
      beh_(rx_.behaviour ? rx_.behaviour : &ideal_),
      rng_(splitmix(seed)),
      rng_rx_(splitmix(seed ^ 0x7ece17e5ULL)) {
  const ClockOptions& c = rx_.rover ? sc.rover_clock : sc.station_clock;
  std::normal_distribution<double> N(0, 1);
  clk_.drift_sps = c.drift_init_sps * (1.0 + 0.2 * N(rng_));
  clk_.bias_s = c.steering_time_constant_s > 0 ? 20e-9 * N(rng_) : 1e-4 * N(rng_);
  tracks_.assign(static_cast<size_t>(gnss::kMaxSatIndex) * 2, Track{});
}

gnss::ObsEpoch Observer::step(const gnss::GpsTime& t_tag, const Vec3& p_enu_in, const Vec3& v_enu_in,
                              std::vector<VisibilityRow>* vis) {
  const double dt = last_t_ ? (t_tag - *last_t_) : 0.0;
  if (dt > 0) step_clock(clk_, rx_.rover ? sc_.rover_clock : sc_.station_clock, dt, rng_);
  const bool first = !last_t_;
  last_t_ = t_tag;
  const Vec3 p = rx_.rover ? p_enu_in : rx_.fixed_enu_m;
  const Vec3 v = rx_.rover ? v_enu_in : Vec3::Zero();
  const gnss::GpsTime t_true = t_tag - clk_.bias_s;
  // the receiver moves during the clock offset: first-order correction of the position
  const std::vector<SignalGeom> geoms = geo_.evaluate(rx_, t_true, p - v * clk_.bias_s, v, clk_);
  std::normal_distribution<double> N(0, 1);
  gnss::ObsEpoch ep;
  ep.time = t_tag;
  std::vector<bool> seen(tracks_.size(), false);
  const double cn0_fluct = sc_.antenna.cn0_fluct_db;
  const double phase_min = sc_.receiver.rover_phase_min_cn0_dbhz;
  const bool phase_gate = rx_.rover && phase_min > 0;
  for (const auto& g : geoms) {
    const size_t key = static_cast<size_t>(g.sat.index()) * 2 + static_cast<size_t>(slot_of(g.sig));
    seen[key] = true;
    Track& tr = tracks_[key];
    // draw every random number for every signal so the stream does not depend on visibility
    const double n_cn0 = N(rng_), n_code = N(rng_), n_phase = N(rng_), n_dop = N(rng_);
    const double amb_u = std::uniform_real_distribution<double>(0, 1)(rng_);
    const double cn0 = g.cn0_dbhz + cn0_fluct * n_cn0;
    const bool present = g.state != PathState::kBlocked && cn0 >= sc_.channel.track_threshold_dbhz;
    const SignalKind fam = family_of(g.sig);
    const bool ideal = beh_->is_ideal();
    double u_rx[7] = {0, 0, 0, 0, 0, 0, 0};  // the calibrated receiver's draws, every signal every epoch
    if (!ideal)
      for (double& u : u_rx) u = std::uniform_real_distribution<double>(0, 1)(rng_rx_);
    bool output = false;
    uint8_t lli = 0;
    if (!present) {
      tr.locked = false;
      tr.present_s = 0;
      if (tr.drawn) tr.absent_s = 0;  // it just went away
      tr.absent_s += dt;
      tr.drawn = false;
    } else if (!tr.locked) {
      bool lock_now = false;
      if (ideal) {
        tr.present_s += dt;
        lock_now = first || tr.present_s >= sc_.channel.reacquisition_s - 1e-9;
      } else {
        if (!tr.drawn) {  // the return: this epoch is the first the signal is present
          tr.drawn = true;
          tr.since_return_s = 0;
          tr.draw = beh_->draw_reacquisition(fam, tr.seen ? tr.absent_s : std::numeric_limits<double>::infinity(), u_rx[6],
                                             u_rx[0], u_rx[1], u_rx[2]);
          tr.seen = true;
        } else {
          tr.since_return_s += dt;
        }
        lock_now = first || tr.since_return_s >= tr.draw.code_lock_s - 1e-9;
      }
      if (lock_now) {
        tr.locked = true;
        tr.mode = g.state;
        tr.ambiguity_cyc = std::floor(-2e5 + 4e5 * amb_u);
        tr.half_cycle_left_s = first || ideal ? 0.0 : tr.draw.half_cycle_s;
        tr.half_inverted = u_rx[3] < 0.5;
        tr.slip_flag_left_s.reset();
        tr.phase_valid = !phase_gate || cn0 >= phase_min;
        tr.phase_above_s = 0;
        lli = 1;
        output = true;
      }
    } else {
      output = true;
      if (tr.mode != g.state) {  // LOS <-> reflected-only: the loop slips
        tr.mode = g.state;
        tr.ambiguity_cyc = std::floor(-2e5 + 4e5 * amb_u);
        tr.slip_flag_left_s.reset();
        lli = 1;
      } else if (tr.slip_flag_left_s && (*tr.slip_flag_left_s -= dt) <= 1e-9) {
        // the receiver flags its earlier slip (its half-cycle check, telemetry's polarity): a loss
        // of lock, and a half cycle corrected back onto a whole one
        tr.slip_flag_left_s.reset();
        if (std::abs(tr.ambiguity_cyc - std::round(tr.ambiguity_cyc)) > 0.25) tr.ambiguity_cyc += 0.5;
        lli = 1;
      } else if (!ideal && u_rx[4] < beh_->slip_probability(fam, cn0, dt)) {
        // an unflagged slip: whole cycles keep an integer, a half cycle leaves none (path
        // "reflected" in ambiguities.csv: no true integer)
        const bool half = u_rx[5] < beh_->half_cycle_slip_share(fam);
        tr.ambiguity_cyc += half ? 0.5 : (u_rx[5] < 0.5 * (1 + beh_->half_cycle_slip_share(fam)) ? 1.0 : -1.0);
        const bool integer = std::abs(tr.ambiguity_cyc - std::round(tr.ambiguity_cyc)) < 0.25;
        lock_events_.push_back({t_tag, g.sat, g.sig, std::floor(tr.ambiguity_cyc), integer ? tr.mode : PathState::kReflectedOnly});
        // u_rx[3] is the lock's draw (the half-cycle sense), unused on a tracked epoch: the flag's
        // delay takes it, so files without slip_flag_* draw the same stream as before.
        if (!tr.slip_flag_left_s) tr.slip_flag_left_s = beh_->slip_flag_delay_s(fam, u_rx[3]);
        // a half cycle inverts the data: the next whole frame's polarity flags it (no draw)
        if (half)
          if (const auto polarity_s = beh_->polarity_flag_delay_s(fam, t_tag.tow_s()))
            tr.slip_flag_left_s = tr.slip_flag_left_s ? std::min(*tr.slip_flag_left_s, *polarity_s) : *polarity_s;
      }
      if (tr.half_cycle_left_s > 0) tr.half_cycle_left_s -= dt;
      if (phase_gate && cn0 < phase_min) {  // the carrier loop loses the phase: code and Doppler stay
        tr.phase_valid = false;
        tr.phase_above_s = 0;
      } else if (phase_gate && !tr.phase_valid && (tr.phase_above_s += dt) >= sc_.receiver.rover_phase_relock_s - 1e-9) {
        // the carrier re-locked: a new ambiguity (the epoch's own draw), loss of lock
        tr.phase_valid = true;
        tr.ambiguity_cyc = std::floor(-2e5 + 4e5 * amb_u);
        tr.half_cycle_left_s = 0;
        tr.slip_flag_left_s.reset();
        lli = 1;
      }
    }
    const bool half_unresolved = output && tr.half_cycle_left_s > 1e-9;
    if (half_unresolved) lli |= 2;
    if (lli & 1) lock_events_.push_back({t_tag, g.sat, g.sig, tr.ambiguity_cyc, tr.mode});
    if (vis) vis->push_back({t_tag, g.sat, g.sig, g.state, present ? cn0 : 0.0, g.el_rad, g.az_rad, output});
    if (!output) continue;
    const double half_off_cyc = half_unresolved && tr.half_inverted ? 0.5 : 0.0;
    gnss::SignalObs o;
    o.sig = g.sig;
    o.pseudorange_m = g.code_m + beh_->code_sigma_m(g.sig, cn0) * n_code;
    if (tr.phase_valid)
      o.carrier_cyc = g.phase_m / g.lambda_m + tr.ambiguity_cyc + half_off_cyc + beh_->phase_sigma_cyc(g.sig, cn0) * n_phase;
    else
      lli = 0;  // no phase, no phase flags
    o.doppler_hz = -g.rate_mps / g.lambda_m + fll_sigma_hz(cn0, sc_.noise) * n_dop;
    o.cn0_dbhz = std::round(cn0 * 1000.0) / 1000.0;
    o.lli = lli;
    gnss::SatObs* so = nullptr;
    for (auto& s : ep.sats)
      if (s.sat == g.sat) so = &s;
    if (!so) {
      ep.sats.push_back({g.sat, {}});
      so = &ep.sats.back();
    }
    so->signals.push_back(o);
  }
  for (size_t k = 0; k < tracks_.size(); ++k)
    if (!seen[k]) tracks_[k] = Track{};
  std::sort(ep.sats.begin(), ep.sats.end(), [](const auto& a, const auto& b) { return a.sat < b.sat; });
  return ep;
}

ScenarioChannelSource::ScenarioChannelSource(const GeometryModel& geo, const Scenario& sc, ReceiverModel rx, Trajectory traj)
    : geo_(geo), sc_(sc), rx_(std::move(rx)), traj_(std::move(traj)) {}

std::vector<ChannelState> ScenarioChannelSource::channels_at(const gnss::GpsTime& t_rx) const {
  Vec3 p = rx_.fixed_enu_m, v = Vec3::Zero();
  if (rx_.rover && traj_) traj_(t_rx, p, v);
  const ClockState clk;  // the IF generator adds its own receiver clock
  std::vector<ChannelState> out;
  for (const auto& g : geo_.evaluate(rx_, t_rx, p, v, clk)) {
    ChannelState c;
    c.sat = g.sat;
    c.sig = g.sig;
    c.t_rx = t_rx;
    c.t_tx = g.t_tx;
    c.cn0_dbhz = g.cn0_dbhz;
    c.state = g.state;
    if (g.state == PathState::kLineOfSight) {
      SignalPath d;
      d.delay_s = g.direct_m / kC;
      d.carrier_phase_cyc = g.direct_phase_m / g.lambda_m;
      d.doppler_hz = -g.rate_mps / g.lambda_m;
      d.amplitude = 1;
      c.paths.push_back(d);
      for (const auto& r : g.reflections) {
        SignalPath q;
        q.delay_s = (g.direct_m + r.excess_m) / kC;
        q.carrier_phase_cyc = (g.direct_phase_m + r.excess_m) / g.lambda_m + 0.5;
        q.doppler_hz = -(g.rate_mps + r.excess_rate_mps) / g.lambda_m;
        q.amplitude = r.amplitude;
        c.paths.push_back(q);
      }
    } else if (g.state == PathState::kReflectedOnly) {
      SignalPath q;  // the C/N0 given is the reflection's own
      q.delay_s = g.code_m / kC;
      q.carrier_phase_cyc = g.phase_m / g.lambda_m;
      q.doppler_hz = -g.rate_mps / g.lambda_m;
      q.amplitude = 1;
      c.paths.push_back(q);
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace ldrn::sim
