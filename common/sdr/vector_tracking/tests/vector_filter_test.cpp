#include "common/sdr/vector_tracking/vector_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "common/gnss/constants.hpp"

namespace ldrn::sdr::vector_tracking {
namespace {

constexpr double kC = gnss::kSpeedOfLight_mps;
const gnss::Signal kG1C = gnss::signals::kGpsL1CA;
const gnss::Signal kE1X{gnss::System::Galileo, '1', 'X'};

// Synthetic constellation: circular orbits of radius 26 560 km, inclination 55°, in ECEF
// (Earth rotation included); satellite clocks with an offset and a drift.
struct Sky {
  struct Orbit {
    gnss::SatId sat;
    double raan_rad, phase_rad, clock_s, drift_sps;
  };
  std::vector<Orbit> orbits;
  gnss::GpsTime t0 = gnss::GpsTime::from_week_tow(2270, 345600.0);
  std::optional<nav::SatState> state(const gnss::SatId& s, const gnss::GpsTime& t) const {
    for (const auto& o : orbits) {
      if (!(o.sat == s)) continue;
      const double a = 26.56e6, n = std::sqrt(3.986004418e14 / (a * a * a)), inc = 55.0 * gnss::kPi / 180.0;
      const double dt = t - t0;
      const double u = o.phase_rad + n * dt;
      const double om = o.raan_rad - gnss::kOmegaEarth_radps * dt;
      auto pos = [&](double uu, double oo) {
        const double xp = a * std::cos(uu), yp = a * std::sin(uu);
        return gnss::Vec3{xp * std::cos(oo) - yp * std::cos(inc) * std::sin(oo),
                          xp * std::sin(oo) + yp * std::cos(inc) * std::cos(oo), yp * std::sin(inc)};
      };
      nav::SatState st;
      st.r_ecef_m = pos(u, om);
      const double h = 1e-3;
      st.v_ecef_mps = (pos(u + n * h, om - gnss::kOmegaEarth_radps * h) - pos(u - n * h, om + gnss::kOmegaEarth_radps * h)) / (2 * h);
      st.clock_s = o.clock_s + o.drift_sps * dt;
      st.clock_drift_sps = o.drift_sps;
      return st;
    }
    return std::nullopt;
  }
};

Sky make_sky() {
  Sky s;
  int prn = 1;
  for (int plane = 0; plane < 6; ++plane)
    for (int k = 0; k < 4; ++k, ++prn)
      s.orbits.push_back({gnss::SatId{prn % 2 ? gnss::System::Gps : gnss::System::Galileo, prn}, plane * gnss::kPi / 3.0,
                          k * gnss::kPi / 2.0 + plane * 0.4, 1e-5 * (prn % 7 - 3), 1e-11 * (prn % 5 - 2)});
  return s;
}

// A car in town, the dynamics of the urban-core drive (sim/scenarios/urban-core-drive.toml:
// cruise 10 m/s, turns at 4 m/s on a 7 m radius, 1.2 m/s²): every 20 s it accelerates from 4 to
// 10 m/s at 1.2 m/s² (5 s), cruises 5 s, brakes to 4 m/s (5 s), turns left by 90° on the 7 m
// radius (2.75 s at 2.29 m/s² centripetal) and goes straight to the end of the 20 s. The
// acceleration steps at every phase change (as the simulator's route does).
struct CityDrive {
  static constexpr double kPeriod_s = 20.0, kAccel_mps2 = 1.2, kSlow_mps = 4.0, kFast_mps = 10.0, kRadius_m = 7.0;
  static double turn_s() { return 0.5 * gnss::kPi * kRadius_m / kSlow_mps; }
  static double speed_mps(double t) {
    const double u = std::fmod(t, kPeriod_s);
    if (u < 5.0) return kSlow_mps + kAccel_mps2 * u;
    if (u < 10.0) return kFast_mps;
    if (u < 15.0) return kFast_mps - kAccel_mps2 * (u - 10.0);
    return kSlow_mps;
  }
  static double heading_rad(double t) {
    const double n = std::floor(t / kPeriod_s), u = t - n * kPeriod_s;
    const double turned = u < 15.0 ? 0.0 : std::min(u - 15.0, turn_s()) * kSlow_mps / kRadius_m;
    return n * 0.5 * gnss::kPi + turned;
  }
  // The largest acceleration of the drive (the turn's centripetal one).
  static double max_accel_mps2() { return kSlow_mps * kSlow_mps / kRadius_m; }
};

// The receiver's truth: a car driving at 12 m/s east-north with a slow turn (or, city = true,
// CityDrive), a clock with a bias and a drift; Galileo pseudoranges carry an inter-signal bias.
struct Truth {
  gnss::Vec3 r0 = gnss::ecef_from_geodetic({35.68 * gnss::kPi / 180.0, 139.77 * gnss::kPi / 180.0, 40.0});
  double b0_m = 3000.0, drift_mps = 15.0, isb_m = 12.0;
  bool city = false;
  std::vector<gnss::Vec3> city_track;  // CityDrive's position every kCityStep_s from 0 (make_city)
  static constexpr double kCityStep_s = 1e-3;
  gnss::Vec3 east() const { return {-std::sin(139.77 * gnss::kPi / 180.0), std::cos(139.77 * gnss::kPi / 180.0), 0.0}; }
  gnss::Vec3 north() const { return r0.normalized().cross(east()); }
  void make_city(double duration_s) {
    city = true;
    city_track.assign(1, r0);
    for (double t = 0; t < duration_s + 1.0; t += kCityStep_s)
      city_track.push_back(city_track.back() + 0.5 * kCityStep_s * (velocity(t) + velocity(t + kCityStep_s)));
  }
  gnss::Vec3 velocity(double t) const {
    const gnss::Vec3 east = this->east(), north = this->north();
    if (city) {
      const double h = CityDrive::heading_rad(t);
      return CityDrive::speed_mps(t) * (std::cos(h) * east + std::sin(h) * north);
    }
    const double w = 0.02;  // rad/s heading change
    return 12.0 * (std::cos(w * t) * east + std::sin(w * t) * north);
  }
  gnss::Vec3 position(double t) const {
    if (city) {
      const double x = t / kCityStep_s;
      const auto i = static_cast<std::size_t>(std::floor(x));
      const double f = x - static_cast<double>(i);
      return (1.0 - f) * city_track.at(i) + f * city_track.at(i + 1);
    }
    const double w = 0.02;
    const gnss::Vec3 east{-std::sin(139.77 * gnss::kPi / 180.0), std::cos(139.77 * gnss::kPi / 180.0), 0.0};
    const gnss::Vec3 north = r0.normalized().cross(east);
    return r0 + 12.0 / w * (std::sin(w * t) * east + (1.0 - std::cos(w * t)) * north);
  }
  double bias(double t) const { return b0_m + drift_mps * t; }
};

struct TrueGeo {
  double range_m = 0, range_rate_mps = 0, el_rad = 0;
  nav::SatState st;
};
TrueGeo true_geo(const Sky& sky, const gnss::SatId& sat, const Truth& tr, double t) {
  const gnss::Vec3 r = tr.position(t);
  const gnss::GpsTime t_gps = sky.t0 + t;
  double tau = 0.07;
  TrueGeo g;
  for (int it = 0; it < 6; ++it) {
    g.st = *sky.state(sat, t_gps - tau);
    const gnss::Vec3 rs = gnss::rotate_earth(g.st.r_ecef_m, tau);
    g.range_m = (rs - r).norm();
    tau = g.range_m / kC;
    const gnss::Vec3 u = (rs - r) / g.range_m;
    g.range_rate_mps = u.dot(gnss::rotate_earth(g.st.v_ecef_mps, tau) - tr.velocity(t));
    g.el_rad = gnss::az_el(r, rs).el_rad;
  }
  return g;
}

struct EpochGen {
  Sky sky = make_sky();
  Truth truth;
  double pr_sigma_m = 1.0, dopp_sigma_hz = 0.1;
  std::mt19937_64 rng;
  explicit EpochGen(uint64_t seed) : rng(seed) {}
  // Receiver time tag of true instant t: GPS + bias.
  gnss::GpsTime tag(double t) const { return sky.t0 + t + truth.bias(t) / kC; }
  gnss::ObsEpoch epoch(double t) {
    std::normal_distribution<double> n(0.0, 1.0);
    gnss::ObsEpoch e;
    e.time = tag(t);
    for (const auto& o : sky.orbits) {
      const auto g = true_geo(sky, o.sat, truth, t);
      if (g.el_rad < 10.0 * gnss::kPi / 180.0) continue;
      const gnss::Signal sig = o.sat.sys == gnss::System::Gps ? kG1C : kE1X;
      gnss::SignalObs so;
      so.sig = sig;
      so.pseudorange_m = g.range_m + truth.bias(t) - kC * g.st.clock_s + (sig == kE1X ? truth.isb_m : 0.0) + pr_sigma_m * n(rng);
      const double rr = g.range_rate_mps + truth.drift_mps - kC * g.st.clock_drift_sps;
      so.doppler_hz = -rr / sig.wavelength_m() + dopp_sigma_hz * n(rng);
      so.cn0_dbhz = 40.0;
      so.lock_stat = 0.95;
      e.sats.push_back({o.sat, {so}});
    }
    return e;
  }
  double true_doppler(const gnss::SatId& sat, const gnss::Signal& sig, double t) const {
    const auto g = true_geo(sky, sat, truth, t);
    return -(g.range_rate_mps + truth.drift_mps - kC * g.st.clock_drift_sps) / sig.wavelength_m();
  }
};

// The filter's machinery on the slow turn: the nearly-constant-velocity model (the acceleration
// model is tested on the city drive below).
VectorFilterOptions test_options() {
  VectorFilterOptions o;
  o.dynamics = Dynamics::kConstantVelocity;
  o.troposphere = false;
  o.pseudorange_sigma_floor_m = 1.0;
  o.pseudorange_sigma_ref_m = 0.1;
  o.doppler_sigma_ref_hz = 0.1;
  o.accel_psd_m2ps3 = 1.0;
  return o;
}

TEST(VectorFilter, ConvergesAndPredictsDopplerWithinItsCovariance) {
  const uint64_t seed = 21;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  EpochGen gen(seed);
  VectorFilter f(test_options(), [&](const gnss::SatId& s, const gnss::GpsTime& t) { return gen.sky.state(s, t); });
  const auto e0 = gen.epoch(0.0);
  ASSERT_GE(e0.sats.size(), 6u);
  std::printf("%zu satellites in view\n", e0.sats.size());
  int inside = 0, total = 0;
  double max_sigma = 0, sum_err2 = 0;
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.2 * k;
    const auto d = f.update(gen.epoch(t));
    ASSERT_TRUE(d.initialised) << k;
    EXPECT_EQ(d.reinitialised, k == 0) << k;
    EXPECT_TRUE(d.rejected.empty()) << k;
    if (k < 25) continue;  // 5 s of convergence
    // f̄_D 0.2 s ahead (the next epoch), every satellite in view.
    for (const auto& so : e0.sats) {
      const auto p = f.predict_doppler(so.sat, so.signals[0].sig, gen.tag(t + 0.2));
      ASSERT_TRUE(p.has_value());
      const double err = p->doppler_hz - gen.true_doppler(so.sat, so.signals[0].sig, t + 0.2);
      inside += std::abs(err) <= 3.0 * p->sigma_hz;
      ++total;
      if (k > 200) max_sigma = std::max(max_sigma, p->sigma_hz);
      sum_err2 += err * err;
    }
  }
  const auto s = f.state();
  ASSERT_TRUE(s.has_value());
  const double t_end = 60.0;
  const double dr = (s->r_ecef_m - gen.truth.position(t_end)).norm();
  const double dv = (s->v_ecef_mps - gen.truth.velocity(t_end)).norm();
  std::printf("after 60 s: position error %.2f m, velocity error %.3f m/s, clock %.2f m (truth %.2f), drift %.3f m/s, "
              "isb E1X %.2f m (truth %.1f); Doppler 0.2 s ahead: rms error %.3f Hz, within 3 sigma %d of %d, largest sigma "
              "%.3f Hz\n",
              dr, dv, s->clock_bias_m, gen.truth.bias(t_end), s->clock_drift_mps, s->inter_signal_bias_m.at(kE1X),
              gen.truth.isb_m, std::sqrt(sum_err2 / total), inside, total, max_sigma);
  EXPECT_LT(dr, 2.0);
  EXPECT_LT(dv, 0.1);
  EXPECT_NEAR(s->clock_drift_mps, gen.truth.drift_mps, 0.05);
  EXPECT_NEAR(s->inter_signal_bias_m.at(kE1X), gen.truth.isb_m, 2.0);
  EXPECT_GE(inside, static_cast<int>(0.95 * total));
  // 0.2 s ahead the NCV model's own velocity uncertainty dominates: σ_v ≈ √(q_a·Δt) per axis.
  const double model_sigma_hz = std::sqrt(test_options().accel_psd_m2ps3 * 0.2) / kG1C.wavelength_m();
  EXPECT_GT(max_sigma, model_sigma_hz);
  EXPECT_LT(max_sigma, 1.1 * model_sigma_hz);
  EXPECT_LT(std::sqrt(sum_err2 / total), 0.5);  // 10 cm/s: well inside a 10 Hz loop's pull-in
}

TEST(VectorFilter, RejectsABadChannel) {
  const uint64_t seed = 22;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  EpochGen gen(seed);
  VectorFilter f(test_options(), [&](const gnss::SatId& s, const gnss::GpsTime& t) { return gen.sky.state(s, t); });
  gnss::SatId bad_pr, bad_dopp;
  for (int k = 0; k <= 150; ++k) {
    const double t = 0.2 * k;
    auto e = gen.epoch(t);
    bad_pr = e.sats[0].sat;
    bad_dopp = e.sats[1].sat;
    if (k >= 100) {
      *e.sats[0].signals[0].pseudorange_m += 150.0;  // a multipath / false-lock code error
      *e.sats[1].signals[0].doppler_hz += 30.0;       // a channel pulled off frequency
    }
    const auto d = f.update(e);
    ASSERT_FALSE(d.reinitialised && k > 0) << k;
    if (k >= 100) {
      bool pr = false, dp = false;
      for (const auto& r : d.rejected) {
        pr |= r.sat == bad_pr && r.kind == MeasurementKind::kPseudorange;
        dp |= r.sat == bad_dopp && r.kind == MeasurementKind::kDoppler;
      }
      EXPECT_TRUE(pr) << k;
      EXPECT_TRUE(dp) << k;
      EXPECT_EQ(d.rejected.size(), 2u) << k;
    }
  }
  const double dr = (f.state()->r_ecef_m - gen.truth.position(30.0)).norm();
  std::printf("position error after 10 s with one bad pseudorange and one bad Doppler: %.2f m\n", dr);
  EXPECT_LT(dr, 2.0);
}

TEST(VectorFilter, ABadChannelAtStartIsScreenedFromTheFix) {
  EpochGen gen(23);
  VectorFilter f(test_options(), [&](const gnss::SatId& s, const gnss::GpsTime& t) { return gen.sky.state(s, t); });
  auto e = gen.epoch(0.0);
  *e.sats[2].signals[0].pseudorange_m += 300.0;
  const auto d = f.update(e);
  ASSERT_TRUE(d.initialised);
  ASSERT_EQ(d.rejected.size(), 1u);
  EXPECT_EQ(d.rejected[0].sat, e.sats[2].sat);
  EXPECT_LT((f.state()->r_ecef_m - gen.truth.position(0.0)).norm(), 10.0);
}

TEST(VectorFilter, ReinitialisesAfterACoastOrAJump) {
  EpochGen gen(24);
  VectorFilter f(test_options(), [&](const gnss::SatId& s, const gnss::GpsTime& t) { return gen.sky.state(s, t); });
  for (int k = 0; k < 50; ++k) f.update(gen.epoch(0.2 * k));
  // No epoch for 12 s (> max_coast_s 10 s): the next one starts from a fix.
  auto d = f.update(gen.epoch(22.0));
  EXPECT_TRUE(d.reinitialised);
  for (int k = 1; k < 20; ++k) EXPECT_FALSE(f.update(gen.epoch(22.0 + 0.2 * k)).reinitialised);
  // The clock jumps by 1 ms (300 km): every pseudorange fails the gate; the filter restarts.
  gen.truth.b0_m += 1e-3 * kC;
  d = f.update(gen.epoch(26.0));
  EXPECT_TRUE(d.reinitialised);
  EXPECT_FALSE(d.rejected.empty());
  EXPECT_NEAR(f.state()->clock_bias_m, gen.truth.bias(26.0), 10.0);
  f.reset();
  EXPECT_FALSE(f.initialised());
  EXPECT_FALSE(f.predict_doppler(gen.sky.orbits[0].sat, kG1C, gen.tag(26.0)).has_value());
}

// Dopplers of channels out of lock (s_θ below doppler_lock_min) are not used.
TEST(VectorFilter, UnlockedDopplersAreNotUsed) {
  EpochGen gen(25);
  VectorFilter f(test_options(), [&](const gnss::SatId& s, const gnss::GpsTime& t) { return gen.sky.state(s, t); });
  f.update(gen.epoch(0.0));
  auto e = gen.epoch(0.2);
  const int n = static_cast<int>(e.sats.size());
  for (auto& s : e.sats) s.signals[0].lock_stat = 0.1;
  *e.sats[0].signals[0].doppler_hz += 500.0;
  const auto d = f.update(e);
  EXPECT_EQ(d.dopplers_used, 0);
  EXPECT_EQ(d.pseudoranges_used, n);
  EXPECT_TRUE(d.rejected.empty());
}

// Channels below cn0_min_dbhz (a fade) are not used, and however wrong they are they do not
// reinitialise the filter; it coasts on its model and predicts on.
TEST(VectorFilter, WeakChannelsAreNotUsedAndDoNotReinitialise) {
  EpochGen gen(26);
  VectorFilter f(test_options(), [&](const gnss::SatId& s, const gnss::GpsTime& t) { return gen.sky.state(s, t); });
  for (int k = 0; k < 50; ++k) f.update(gen.epoch(0.2 * k));
  for (int k = 50; k < 75; ++k) {
    auto e = gen.epoch(0.2 * k);
    for (auto& s : e.sats) {
      s.signals[0].cn0_dbhz = 22.0;
      *s.signals[0].pseudorange_m += 400.0;
    }
    const auto d = f.update(e);
    EXPECT_FALSE(d.reinitialised) << k;
    EXPECT_EQ(d.pseudoranges_used + d.dopplers_used, 0) << k;
  }
  const auto e = gen.epoch(15.0);
  for (const auto& so : e.sats) {
    const auto p = f.predict_doppler(so.sat, kG1C, gen.tag(15.0));
    ASSERT_TRUE(p.has_value());
    EXPECT_LT(std::abs(p->doppler_hz - gen.true_doppler(so.sat, kG1C, 15.0)), 3.0 * p->sigma_hz);
  }
}

// Fewer than min_sats_update satellites: the filter coasts rather than let one channel swing the
// velocity along its line of sight.
TEST(VectorFilter, CoastsOnTooFewSatellites) {
  EpochGen gen(27);
  VectorFilter f(test_options(), [&](const gnss::SatId& s, const gnss::GpsTime& t) { return gen.sky.state(s, t); });
  for (int k = 0; k < 50; ++k) f.update(gen.epoch(0.2 * k));
  const gnss::Vec3 v0 = f.state()->v_ecef_mps;
  auto e = gen.epoch(10.0);
  e.sats.resize(3);
  for (auto& s : e.sats) *s.signals[0].doppler_hz += 1.0;  // 0.2 m/s: inside the gate
  const auto d = f.update(e);
  EXPECT_TRUE(d.coasted);
  EXPECT_EQ(d.pseudoranges_used + d.dopplers_used, 0);
  EXPECT_EQ((f.state()->v_ecef_mps - v0).norm(), 0.0);
}

// f̄_D on the city drive, as the receiver uses it: after every 0.2 s update the aid is the
// prediction over the next 0.2 s (until the next update). Scored at 0.05, 0.1, 0.15 and 0.2 s
// ahead, every satellite, after 5 s of convergence, over three 20 s laps.
struct AidScore {
  double rms_hz = 0, max_hz = 0, within_3sigma = 0;
  int n = 0;
};
AidScore city_aid_score(const VectorFilterOptions& opt, uint64_t seed) {
  EpochGen gen(seed);
  gen.truth.make_city(61.0);
  VectorFilter f(opt, [&](const gnss::SatId& s, const gnss::GpsTime& t) { return gen.sky.state(s, t); });
  AidScore a;
  double ss = 0;
  int inside = 0;
  const auto e0 = gen.epoch(0.0);
  for (int k = 0; k < 300; ++k) {
    const double t = 0.2 * k;
    const auto d = f.update(gen.epoch(t));
    EXPECT_TRUE(d.initialised) << k;
    if (k < 25) continue;
    for (const double h : {0.05, 0.1, 0.15, 0.2})
      for (const auto& so : e0.sats) {
        const auto p = f.predict_doppler(so.sat, so.signals[0].sig, gen.tag(t + h));
        if (!p) continue;
        const double err = p->doppler_hz - gen.true_doppler(so.sat, so.signals[0].sig, t + h);
        ss += err * err;
        a.max_hz = std::max(a.max_hz, std::abs(err));
        inside += std::abs(err) <= 3.0 * p->sigma_hz;
        ++a.n;
      }
  }
  a.rms_hz = std::sqrt(ss / a.n);
  a.within_3sigma = static_cast<double>(inside) / a.n;
  return a;
}

// The aid on a car in town. Bound from the dynamics: a constant-velocity extrapolation of even
// the true state is wrong by a·h/λ after h s of an acceleration a, i.e. up to
// 2.29 m/s²·0.2 s/λ_L1 = 2.4 Hz here; a filter that estimates the acceleration (NCA) is wrong only
// after the acceleration changes (each step of CityDrive), by Δa·h/λ until its next updates
// catch up. So: the rms of f̄_D's error over the aid's span stays below a tenth of
// a_max·0.2 s/λ (0.24 Hz), and its σ covers it (≥ 95 % within 3σ). The nearly-constant-velocity
// model (q_a 4 m²/s³, the default) fails the bound (its wide σ still covers it; measured: see the printout).
TEST(VectorFilter, AidFollowsACarInTown) {
  const uint64_t seed = 28;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  VectorFilterOptions nca;
  nca.dynamics = Dynamics::kConstantAcceleration;
  nca.troposphere = false;
  nca.pseudorange_sigma_floor_m = 1.0;
  nca.pseudorange_sigma_ref_m = 0.1;
  nca.doppler_sigma_ref_hz = 0.1;
  VectorFilterOptions ncv = nca;
  ncv.dynamics = Dynamics::kConstantVelocity;
  ncv.accel_psd_m2ps3 = 4.0;
  const double bound_hz = 0.1 * CityDrive::max_accel_mps2() * 0.2 / kG1C.wavelength_m();
  const AidScore a = city_aid_score(nca, seed), b = city_aid_score(ncv, seed);
  std::printf("f̄_D error over the aid's span (%d predictions): constant acceleration (q_j %.1f m²/s⁵) rms %.3f Hz, max "
              "%.3f Hz, within 3σ %.3f; constant velocity (q_a %.1f m²/s³) rms %.3f Hz, max %.3f Hz, within 3σ %.3f; "
              "bound %.3f Hz\n",
              a.n, nca.jerk_psd_m2ps5, a.rms_hz, a.max_hz, a.within_3sigma, ncv.accel_psd_m2ps3, b.rms_hz, b.max_hz,
              b.within_3sigma, bound_hz);
  EXPECT_LT(a.rms_hz, bound_hz);
  EXPECT_GE(a.within_3sigma, 0.95);
  // The old model, for the record (this test's reason): it lags the turns.
  EXPECT_GT(b.rms_hz, bound_hz);
}

// The coast after an acceleration, as a blockage on the urban drive gives it: the car accelerates
// at 1.2 m/s² (CityDrive, 4 → 10 m/s) and the updates stop the instant it starts to cruise
// (u = 5 s), for coast_s. The largest |f̄_D error| over the satellites at the end of the coast.
double coast_error_hz(const VectorFilterOptions& opt, double coast_s) {
  EpochGen gen(31);
  gen.truth.make_city(30.0);
  VectorFilter f(opt, [&](const gnss::SatId& s, const gnss::GpsTime& t) { return gen.sky.state(s, t); });
  const auto e0 = gen.epoch(0.0);
  for (int k = 0; k <= 125; ++k) f.update(gen.epoch(0.2 * k));  // to t = 25 s: u = 5 s of the second lap
  double worst = 0;
  for (const auto& so : e0.sats)
    if (const auto p = f.predict_doppler(so.sat, so.signals[0].sig, gen.tag(25.0 + coast_s)))
      worst = std::max(worst, std::abs(p->doppler_hz - gen.true_doppler(so.sat, so.signals[0].sig, 25.0 + coast_s)));
  return worst;
}

// The Singer model (the default since docs/receiver.md "L2C slips traced"): on the car in town it
// follows the accelerations as NCA does (the bound of AidFollowsACarInTown, a tenth of
// a_max·0.2 s/λ), where the old default NCV lags them — the L2C open-loop drifts of 1.4-2 Hz on
// the IF were that lag; through a coast it forgets its acceleration: after 3 s without updates
// following a 1.2 m/s² acceleration that stopped, NCA extrapolates a·3 s (3.6 m/s, ~19 Hz at L1
// on a satellite along the track), Singer at most a·τ·(1 − e^{−3 s/τ}). Fails on the old
// default (NCV) and on NCA.
TEST(VectorFilter, DefaultSingerFollowsTheCarAndForgetsItsAccelerationInACoast) {
  VectorFilterOptions def;
  ASSERT_EQ(def.dynamics, Dynamics::kSinger);
  def.troposphere = false;
  def.pseudorange_sigma_floor_m = 1.0;
  def.pseudorange_sigma_ref_m = 0.1;
  def.doppler_sigma_ref_hz = 0.1;
  VectorFilterOptions nca = def, ncv = def;
  nca.dynamics = Dynamics::kConstantAcceleration;
  ncv.dynamics = Dynamics::kConstantVelocity;
  const double bound_hz = 0.1 * CityDrive::max_accel_mps2() * 0.2 / kG1C.wavelength_m();
  const AidScore a = city_aid_score(def, 28), b = city_aid_score(ncv, 28);
  const double ca = coast_error_hz(def, 3.0), cn = coast_error_hz(nca, 3.0);
  const double singer_bound_hz =
      CityDrive::kAccel_mps2 * def.accel_time_constant_s * (1.0 - std::exp(-3.0 / def.accel_time_constant_s)) / kG1C.wavelength_m();
  std::printf("Singer (tau %.1f s): city aid rms %.3f Hz (NCV %.3f; bound %.3f), within 3 sigma %.3f; after a 3 s coast "
              "%.2f Hz (NCA %.2f Hz; a tau (1 - e^-3/tau) / lambda = %.2f Hz)\n",
              def.accel_time_constant_s, a.rms_hz, b.rms_hz, bound_hz, a.within_3sigma, ca, cn, singer_bound_hz);
  EXPECT_LT(a.rms_hz, bound_hz);
  EXPECT_GE(a.within_3sigma, 0.95);
  EXPECT_GT(b.rms_hz, bound_hz);
  EXPECT_LT(ca, 1.2 * singer_bound_hz);
  EXPECT_GT(cn, 2.0 * ca);
}

}  // namespace
}  // namespace ldrn::sdr::vector_tracking
