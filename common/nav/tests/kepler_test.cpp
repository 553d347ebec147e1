// Broadcast orbit/clock evaluation checked against IGS precise orbits and against numerical
// derivatives of itself.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "common/gnss/constants.hpp"
#include "common/nav/nav_store.hpp"
#include "common/nav/rinex_nav.hpp"
#include "common/nav/sp3.hpp"
#include "common/nav/tests/test_data.hpp"

using namespace ldrn;
using namespace ldrn::nav;
using gnss::GpsTime;
using gnss::SatId;
using gnss::System;

namespace {

// Bounds for broadcast - IGS final, 2010-07-01 (measured: per-satellite position RMS 0.8-3.2 m,
// max 5.7 m; clock RMS about the satellite mean 0.3-5.8 ns, means within 7 ns; omitting or
// doubling the relativistic term gives 3-39 ns RMS, constellation mean ~15 ns).
constexpr double kPosRmsBound_m = 4.0;
constexpr double kPosMaxBound_m = 10.0;
constexpr double kPosRmsAllBound_m = 2.5;
constexpr double kClockRmsBound_s = 8e-9;
constexpr double kClockRmsMeanBound_s = 3e-9;

// G02 from brdc1820.10n (toe 2010-07-01 00:00 GPST, week 1590).
KeplerEph sample_gps() {
  KeplerEph e;
  e.sat = {System::Gps, 2};
  e.toc = GpsTime::from_week_tow(1590, 345600.0);
  e.toe = e.toc;
  e.week = 1590;
  e.af0_s = 0.269108917564e-03;
  e.af1_sps = 0.318323145621e-11;
  e.iode = 85;
  e.crs_m = 0.414375000000e+02;
  e.delta_n_radps = 0.525557597442e-08;
  e.m0_rad = 0.165772167412e+01;
  e.cuc_rad = 0.232271850109e-05;
  e.e = 0.960697804112e-02;
  e.cus_rad = 0.617466866970e-05;
  e.sqrt_a_sqrtm = 0.515359739113e+04;
  e.cic_rad = -0.558793544769e-08;
  e.omega0_rad = -0.127458719764e+01;
  e.cis_rad = 0.167638063431e-06;
  e.i0_rad = 0.939349150611e+00;
  e.crc_m = 0.249937500000e+03;
  e.omega_rad = 0.309739903949e+01;
  e.omega_dot_radps = -0.838784952606e-08;
  e.idot_radps = -0.232152526369e-10;
  e.tgd_s = -0.172294676304e-07;
  e.accuracy_m = 2.0;
  return e;
}

}  // namespace

TEST(Kepler, PositionAtToeMatchesIgsFinalOrbit) {
  // IGS final orbit for G02 at 2010-07-01 00:00:00 GPST (igs15904.sp3), km.
  const SatState s = kepler_state(sample_gps(), GpsTime::from_week_tow(1590, 345600.0));
  const gnss::Vec3 sp3(-14889.160729e3, -5131.952946e3, -21416.801336e3);
  EXPECT_LT((s.r_ecef_m - sp3).norm(), 5.0);
  EXPECT_NEAR(s.r_ecef_m.norm(), 26.56e6, 0.1e6);
  // SP3 clock 269.108429 us; broadcast polynomial (without the relativistic term) agrees to ns.
  const double rel_s = -2.0 * s.r_ecef_m.dot(s.v_ecef_mps) / (gnss::kSpeedOfLight_mps * gnss::kSpeedOfLight_mps);
  EXPECT_NEAR(s.clock_s - rel_s, 269.108429e-6, 10e-9);
}

TEST(Kepler, VelocityAndDriftMatchNumericalDerivative) {
  for (int sys = 0; sys < 2; ++sys) {
    KeplerEph e = sample_gps();
    if (sys == 1) e.sat = {System::Galileo, 11};
    e.af2_sps2 = 1e-18;
    for (double dt : {-7000.0, -1800.0, 0.0, 900.0, 5400.0}) {
      const GpsTime t = e.toe + dt;
      const SatState s0 = kepler_state(e, t);
      const SatState sm = kepler_state(e, t - 0.5), sp = kepler_state(e, t + 0.5);
      const gnss::Vec3 v_num = sp.r_ecef_m - sm.r_ecef_m;
      EXPECT_LT((v_num - s0.v_ecef_mps).norm(), 2e-4) << "sys " << sys << " dt " << dt;
      EXPECT_NEAR(sp.clock_s - sm.clock_s, s0.clock_drift_sps, 1e-15);
    }
  }
}

TEST(Kepler, RelativisticTermEqualsMinusTwoRdotVOverC2) {
  const KeplerEph e = sample_gps();
  for (double dt = -7200.0; dt <= 7200.0; dt += 600.0) {
    const GpsTime t = e.toe + dt;
    const SatState s = kepler_state(e, t);
    const double poly = e.af0_s + e.af1_sps * (t - e.toc);
    const double rel = -2.0 * s.r_ecef_m.dot(s.v_ecef_mps) / (gnss::kSpeedOfLight_mps * gnss::kSpeedOfLight_mps);
    // Identical for a Keplerian orbit; the harmonic corrections make a ~0.1 ns difference.
    EXPECT_NEAR(s.clock_s - poly, rel, 0.2e-9);
  }
}

TEST(Kepler, ClockPolynomialIsReferencedToToc) {
  KeplerEph e = sample_gps();
  e.toc = e.toe + 16.0;
  e.af0_s = 1e-4;
  e.af1_sps = 1e-9;
  e.af2_sps2 = 1e-12;
  e.e = 0.0;  // no relativistic term
  const SatState s = kepler_state(e, e.toc + 100.0);
  EXPECT_NEAR(s.clock_s, 1e-4 + 1e-7 + 1e-8, 1e-16);
  // Across the week boundary (toc late in week 1590, t early in week 1591).
  e.toc = GpsTime::from_week_tow(1590, 604790.0);
  e.toe = e.toc;
  const SatState w = kepler_state(e, GpsTime::from_week_tow(1591, 10.0));
  EXPECT_NEAR(w.clock_s, 1e-4 + 20e-9 + 400e-12, 1e-16);
}

TEST(Kepler, GroupDelaySignConvention) {
  const KeplerEph g = sample_gps();
  EXPECT_DOUBLE_EQ(group_delay_s(g, gnss::signals::kGpsL1CA), g.tgd_s);
  EXPECT_NEAR(group_delay_s(g, gnss::signals::kGpsL2CL), 1.6469444444444444 * g.tgd_s, 1e-21);
  KeplerEph e = g;
  e.sat = {System::Galileo, 3};
  e.tgd_s = 3e-9;      // BGD(E1,E5a)
  e.bgd_e5b_s = 4e-9;  // BGD(E1,E5b)
  e.data_sources = 517;  // I/NAV
  EXPECT_DOUBLE_EQ(group_delay_s(e, gnss::signals::kGalE1C), 4e-9);
  e.data_sources = 258;  // F/NAV
  EXPECT_DOUBLE_EQ(group_delay_s(e, gnss::signals::kGalE1C), 3e-9);
  SbasGeoEph s;
  EXPECT_EQ(group_delay_s(s, gnss::signals::kSbasL1), 0.0);
}

TEST(Sbas, StateIsQuadraticPropagation) {
  SbasGeoEph e;
  e.sat = {System::Sbas, 130};
  e.t0 = GpsTime::from_week_tow(2270, 532800.0);
  e.r_ecef_m = {-32267960.4, 27117002.72, -35258.4};
  e.v_ecef_mps = {-1.320625, -0.720625, 74.74};
  e.a_ecef_mps2 = {3.75e-5, 1.25e-5, 6.25e-5};
  e.agf0_s = 3.5e-7;
  e.agf1_sps = 1e-12;
  const double dt = 120.0;
  const SatState s = sbas_state(e, e.t0 + dt);
  EXPECT_NEAR(s.r_ecef_m.z(), -35258.4 + 74.74 * dt + 0.5 * 6.25e-5 * dt * dt, 1e-6);
  EXPECT_NEAR(s.v_ecef_mps.x(), -1.320625 + 3.75e-5 * dt, 1e-12);
  EXPECT_NEAR(s.clock_s, 3.5e-7 + 1e-12 * dt, 1e-20);
}

// Broadcast (brdc1820.10n) vs IGS final (igs15904.sp3), every 15-min epoch of 2010-07-01.
TEST(OrbitCheck, BroadcastMatchesIgsFinalOrbitsAndClocks) {
  const std::string nav_path = test_data::shared_file("orbit_check/brdc1820.10n");
  const std::string sp3_path = test_data::shared_file("orbit_check/igs15904.sp3");
  if (nav_path.empty() || sp3_path.empty()) GTEST_SKIP() << "orbit_check data not available";
  auto nav = read_nav(nav_path);
  ASSERT_TRUE(nav.ok()) << nav.error().message();
  EXPECT_TRUE(nav->errors.empty());
  EXPECT_TRUE(nav->klobuchar.valid);
  auto sp3 = read_sp3(sp3_path);
  ASSERT_TRUE(sp3.ok()) << sp3.error().message();
  ASSERT_EQ(sp3->epochs.size(), 96u);
  NavStore store;
  load_into(store, *nav);

  constexpr double kC2 = gnss::kSpeedOfLight_mps * gnss::kSpeedOfLight_mps;
  struct Stats {
    double sum2 = 0, max = 0;
    int n = 0;
    std::vector<double> clk, clk_norel;
  };
  // G01 (SVN49) was unusable in 2010: IGS gives no clock for it, and brdc1820.10n holds one
  // spurious "healthy" G01 record (toe 06:00, IODE 90) whose orbit is another satellite's.
  // Satellites without any IGS clock are therefore left out.
  std::map<int, Stats> per_sat;
  for (size_t ei = 0; ei < sp3->epochs.size(); ++ei) {
    const auto& ep = sp3->epochs[ei];
    for (const auto& ps : ep.sats) {
      const auto st = store.sat_state(ps.sat, ep.time);
      if (!st) continue;
      Stats& s = per_sat[ps.sat.prn];
      const double d = (st->r_ecef_m - ps.r_ecef_m).norm();
      s.sum2 += d * d;
      s.max = std::max(s.max, d);
      ++s.n;
      if (ps.clock_s) {
        const double rel = -2.0 * st->r_ecef_m.dot(st->v_ecef_mps) / kC2;
        s.clk.push_back(st->clock_s - rel - *ps.clock_s);
        s.clk_norel.push_back(st->clock_s - *ps.clock_s);  // relativistic term double-counted
      }
    }
  }
  ASSERT_GE(per_sat.size(), 30u);
  double worst_norel = 0.0, sum_clk_rms = 0.0, sum_norel_rms = 0.0, all_sum2 = 0.0;
  int n_sats = 0, all_n = 0;
  for (auto& [prn, s] : per_sat) {
    if (s.clk.empty()) {
      std::printf("G%02d excluded: no IGS clock\n", prn);
      continue;
    }
    const double rms = std::sqrt(s.sum2 / s.n);
    // Clock: remove the satellite's mean (IGS time vs GPST and the P1-C1/iono-free datum).
    auto centred_rms = [](const std::vector<double>& v) {
      double m = 0;
      for (double x : v) m += x;
      m /= static_cast<double>(v.size());
      double q = 0;
      for (double x : v) q += (x - m) * (x - m);
      return std::sqrt(q / static_cast<double>(v.size()));
    };
    double clk_rms = 0, clk_mean = 0, norel_rms = 0;
    if (!s.clk.empty()) {
      clk_rms = centred_rms(s.clk);
      for (double x : s.clk) clk_mean += x;
      clk_mean /= static_cast<double>(s.clk.size());
      norel_rms = centred_rms(s.clk_norel);
      worst_norel = std::max(worst_norel, norel_rms);
    }
    std::printf("G%02d n=%2d pos rms %.2f m max %.2f m | clk mean %+.2f ns rms %.2f ns (no-rel rms %.2f ns)\n",
                prn, s.n, rms, s.max, clk_mean * 1e9, clk_rms * 1e9, norel_rms * 1e9);
    EXPECT_GE(s.n, 90) << "G" << prn;
    EXPECT_LT(rms, kPosRmsBound_m) << "G" << prn;
    EXPECT_LT(s.max, kPosMaxBound_m) << "G" << prn;
    EXPECT_LT(clk_rms, kClockRmsBound_s) << "G" << prn;
    EXPECT_LT(std::abs(clk_mean), 15e-9) << "G" << prn;
    sum_clk_rms += clk_rms;
    sum_norel_rms += norel_rms;
    all_sum2 += s.sum2;
    all_n += s.n;
    ++n_sats;
  }
  ASSERT_GE(n_sats, 30);
  const double all_rms = std::sqrt(all_sum2 / all_n);
  std::printf("all: pos rms %.2f m, mean clock rms %.2f ns (without relativistic handling %.2f ns)\n",
              all_rms, 1e9 * sum_clk_rms / n_sats, 1e9 * sum_norel_rms / n_sats);
  EXPECT_LT(all_rms, kPosRmsAllBound_m);
  EXPECT_LT(sum_clk_rms / n_sats, kClockRmsMeanBound_s);
  // The bounds catch a missing/doubled relativistic correction.
  EXPECT_GT(worst_norel, kClockRmsBound_s);
  EXPECT_GT(sum_norel_rms / n_sats, kClockRmsMeanBound_s);
}
