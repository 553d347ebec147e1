// The RTK engine on synthetic observations: fixes, recovers the baseline, excludes outliers,
// screens, resets.
#include "rover/rtk/engine.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>

#include "common/gnss/constants.hpp"
#include "rover/rtk/numerics/aperture.hpp"
#include "rover/rtk/numerics/srif.hpp"
#include "rover/rtk/tests/synthetic.hpp"

namespace ldrn::rtk {
namespace {

struct Scenario {
  nav::NavStore nav = testing::load_test_nav();
  gnss::Vec3 base = gnss::ecef_from_geodetic({35.1347 * gnss::kDegToRad, 136.9776 * gnss::kDegToRad, 100.0});
  gnss::Vec3 rover0 = base + gnss::Vec3(1200.0, -700.0, 300.0);
  gnss::Vec3 vel{0, 0, 0};
  testing::SynthOptions so;
  std::mt19937 rng{42};
  gnss::Vec3 truth(double dt) const { return rover0 + vel * dt; }
};

struct RunResult {
  std::vector<EpochSolution> sols;
  std::vector<double> err_m;
};

template <class Mutate>
RunResult run(Scenario& sc, RtkOptions opt, int epochs, Mutate mutate) {
  RtkEngine eng(opt, sc.nav, sc.base, {}, default_difference_table());
  RunResult r;
  for (int k = 0; k < epochs; ++k) {
    const double dt = 0.2 * k;
    const auto t = testing::kStart() + 60.0 + dt;
    auto eb = testing::synth_epoch(sc.nav, t, sc.base, 2e-4, 1, sc.rng, sc.so);
    auto er = testing::synth_epoch(sc.nav, t, sc.truth(dt), -5e-4 + 1e-6 * k, 2, sc.rng, sc.so);
    mutate(k, er);
    r.sols.push_back(eng.process(er, &eb));
    r.err_m.push_back((r.sols.back().r_ecef_m - sc.truth(dt)).norm());
  }
  return r;
}

auto no_change = [](int, gnss::ObsEpoch&) {};

TEST(RtkEngine, FixesCleanStaticBaselineToMillimetres) {
  Scenario sc;
  ASSERT_GT(sc.nav.size(), 10u);
  const RunResult r = run(sc, RtkOptions{}, 25, no_change);
  int fixed = 0;
  for (size_t k = 0; k < r.sols.size(); ++k) {
    if (r.sols[k].status == FixStatus::kFixed) {
      ++fixed;
      EXPECT_LT(r.err_m[k], 0.01) << "epoch " << k;
    }
  }
  EXPECT_EQ(fixed, 25);
  EXPECT_TRUE(r.sols[0].diag.reset);
  EXPECT_FALSE(r.sols[1].diag.reset);
  EXPECT_GE(r.sols[5].diag.n_dd, 10);
  EXPECT_TRUE(r.sols[5].diag.excluded.empty());
}

TEST(RtkEngine, TracksAMovingRover) {
  Scenario sc;
  sc.vel = gnss::Vec3(8.0, -5.0, 0.3);
  const RunResult r = run(sc, RtkOptions{}, 50, no_change);
  int fixed = 0;
  for (size_t k = 0; k < r.sols.size(); ++k) {
    if (r.sols[k].status != FixStatus::kFixed) continue;
    ++fixed;
    EXPECT_LT(r.err_m[k], 0.02) << "epoch " << k;
  }
  EXPECT_GE(fixed, 45);
  EXPECT_NEAR((r.sols.back().v_ecef_mps - sc.vel).norm(), 0.0, 0.1);
}

TEST(RtkEngine, ExcludesAPseudorangeOutlierAtTheFloatLevel) {
  Scenario sc;
  gnss::SatId bad{};
  auto mutate = [&](int k, gnss::ObsEpoch& e) {
    if (k < 10 || e.sats.size() < 3) return;
    // Urban multipath: a large code error on a low satellite whose C/N0 is low but above the
    // mask, so it scores lowest and is the first the scored exclusion tries.
    const auto geo = nav::compute_geometry(e, sc.nav, sc.truth(0), -5e-4, {});
    size_t low = 0;
    double low_el = 10.0;
    for (size_t i = 0; i < e.sats.size(); ++i)
      for (const auto& g : geo)
        if (g.sat == e.sats[i].sat && g.el_rad > 17.0 * gnss::kDegToRad && g.el_rad < low_el) {
          low_el = g.el_rad;
          low = i;
        }
    auto& s = e.sats[low];
    bad = s.sat;
    for (auto& o : s.signals) {
      if (o.sig.band == '1') *o.pseudorange_m += 80.0;  // low satellite: sigma_DD is ~4 m
      o.cn0_dbhz = 38.0;
    }
  };
  const RunResult r = run(sc, RtkOptions{}, 20, mutate);
  for (int k = 10; k < 20; ++k) {
    const auto& d = r.sols[static_cast<size_t>(k)].diag;
    bool excluded = false;
    for (const auto& x : d.excluded) excluded |= (x.sat == bad && x.stage == "float" && x.freq.band == '1');
    // The reference satellite cannot be excluded alone; when `bad` is a reference the test
    // excludes around it or resets. Most epochs must show the exclusion and keep the fix.
    if (excluded) {
      EXPECT_EQ(r.sols[static_cast<size_t>(k)].status, FixStatus::kFixed) << "epoch " << k;
      EXPECT_LT(r.err_m[static_cast<size_t>(k)], 0.02);
    }
    EXPECT_LE(d.nis_per_dof, d.nis_threshold) << "epoch " << k;
  }
  int n_excl = 0;
  for (int k = 10; k < 20; ++k)
    for (const auto& x : r.sols[static_cast<size_t>(k)].diag.excluded) n_excl += x.sat == bad;
  EXPECT_GE(n_excl, 8) << "bad " << bad.to_string() << " epoch 12 excluded "
                       << (r.sols[12].diag.excluded.empty() ? std::string("none") : r.sols[12].diag.excluded[0].sat.to_string());
}

TEST(RtkEngine, NoScoredExclusionResetsInstead) {
  Scenario sc;
  RtkOptions opt;
  opt.exclusion_depth = 0;
  auto mutate = [&](int k, gnss::ObsEpoch& e) {
    if (k != 10 || e.sats.size() < 3) return;
    for (auto& o : e.sats[2].signals) *o.pseudorange_m += 40.0;
  };
  const RunResult r = run(sc, opt, 12, mutate);
  EXPECT_TRUE(r.sols[10].diag.reset);
  EXPECT_TRUE(r.sols[10].diag.excluded.empty());
  EXPECT_FALSE(r.sols[11].diag.reset);
}

// A time update that cannot be done (zero process noise: Q = 0 is not positive definite) is not
// skipped silently: the epoch resets from the code solution and says so, and still solves.
TEST(RtkEngine, FailedTimeUpdateResetsFromTheCodeSolutionAndIsFlagged) {
  Scenario sc;
  sc.vel = gnss::Vec3(8.0, -5.0, 0.3);
  RtkOptions opt;
  opt.vel_noise_h_mps = 0.0;
  opt.vel_noise_v_mps = 0.0;
  const RunResult r = run(sc, opt, 6, no_change);
  EXPECT_TRUE(r.sols[0].diag.reset);  // first epoch: the ordinary start
  EXPECT_FALSE(r.sols[0].diag.time_update_failed);
  for (size_t k = 1; k < r.sols.size(); ++k) {
    EXPECT_TRUE(r.sols[k].diag.time_update_failed) << "epoch " << k;
    EXPECT_TRUE(r.sols[k].diag.reset) << "epoch " << k;
    EXPECT_NE(r.sols[k].status, FixStatus::kNone) << "epoch " << k;
    EXPECT_LT(r.err_m[k], r.sols[k].status == FixStatus::kFixed ? 0.02 : 5.0) << "epoch " << k;
  }
  // The same run with the default noise never flags it.
  Scenario ok;
  ok.vel = sc.vel;
  const RunResult d = run(ok, RtkOptions{}, 6, no_change);
  for (size_t k = 1; k < d.sols.size(); ++k) {
    EXPECT_FALSE(d.sols[k].diag.time_update_failed) << "epoch " << k;
    EXPECT_FALSE(d.sols[k].diag.reset) << "epoch " << k;
  }
}

// Time running backwards cannot be propagated either: flagged and reset, not ignored.
TEST(RtkEngine, EpochBeforeThePreviousOneIsAFailedTimeUpdate) {
  Scenario sc;
  RtkEngine eng(RtkOptions{}, sc.nav, sc.base, {}, default_difference_table());
  auto epoch = [&](double dt) {
    const auto t = testing::kStart() + 60.0 + dt;
    const auto eb = testing::synth_epoch(sc.nav, t, sc.base, 2e-4, 1, sc.rng, sc.so);
    const auto er = testing::synth_epoch(sc.nav, t, sc.rover0, -5e-4, 2, sc.rng, sc.so);
    return eng.process(er, &eb);
  };
  EXPECT_FALSE(epoch(0.0).diag.time_update_failed);
  const EpochSolution same = epoch(0.0);  // the same time again: nothing to propagate
  EXPECT_FALSE(same.diag.time_update_failed);
  EXPECT_FALSE(same.diag.reset);
  EXPECT_FALSE(epoch(1.0).diag.time_update_failed);
  const EpochSolution back = epoch(0.4);
  EXPECT_TRUE(back.diag.time_update_failed);
  EXPECT_TRUE(back.diag.reset);
  EXPECT_NE(back.status, FixStatus::kNone);
  EXPECT_FALSE(epoch(0.6).diag.time_update_failed);
}

TEST(RtkEngine, ScreensLowCn0AndLowElevation) {
  Scenario sc;
  auto mutate = [&](int, gnss::ObsEpoch& e) {
    for (auto& o : e.sats[0].signals) o.cn0_dbhz = 30.0;
  };
  const RunResult r = run(sc, RtkOptions{}, 3, mutate);
  const auto& d = r.sols[2].diag;
  int cn0 = 0, elev = 0;
  for (const auto& s : d.screened) {
    cn0 += s.reason == "cn0";
    elev += s.reason == "elevation";
  }
  EXPECT_GE(cn0, 1);
  EXPECT_GE(elev, 1);  // the generator emits satellites from 5 degrees, the mask is 15
}

TEST(RtkEngine, NoBaseGivesACodeSolutionOnly) {
  Scenario sc;
  RtkEngine eng(RtkOptions{}, sc.nav, sc.base, {}, default_difference_table());
  const auto t = testing::kStart() + 60.0;
  const auto er = testing::synth_epoch(sc.nav, t, sc.rover0, 1e-4, 2, sc.rng, sc.so);
  const auto s = eng.process(er, nullptr);
  EXPECT_EQ(s.status, FixStatus::kSingle);
  EXPECT_LT((s.r_ecef_m - sc.rover0).norm(), 5.0);
}

}  // namespace
}  // namespace ldrn::rtk

namespace ldrn::rtk {
namespace {

// Real-data regression (cssrlib 2021078, Trimble base 2X vs Septentrio rover 2L/2W): tracking modes
// whose phases differ by a receiver-specific offset must not share a DD reference, or the
// integers come out wrong with confidence.
TEST(RtkEngine, DifferentTrackingModesDoNotShareAReference) {
  Scenario sc;
  RtkOptions opt;
  opt.use_gps_l2w = true;
  int sat_count = 0;
  auto relabel = [&](gnss::ObsEpoch& e, bool is_base) {
    int k = 0;
    for (auto& s : e.sats) {
      if (s.sat.sys != gnss::System::Gps) continue;
      const bool old_sat = (k++ % 2) == 0;  // every other satellite has no L2C: P(Y) at both
      for (auto& o : s.signals) {
        if (o.sig.band != '2') continue;
        if (old_sat) {
          o.sig.attr = 'W';
        } else if (is_base) {
          o.sig.attr = 'X';
          *o.carrier_cyc += 0.25;  // the base's L2C(M+L) phase sits a quarter cycle off its L2W
        }
      }
    }
    sat_count = k;
  };
  RtkEngine eng(opt, sc.nav, sc.base, {}, default_difference_table());
  int fixed = 0, good = 0;
  for (int k = 0; k < 10; ++k) {
    const auto t = testing::kStart() + 60.0 + 0.2 * k;
    auto eb = testing::synth_epoch(sc.nav, t, sc.base, 2e-4, 1, sc.rng, sc.so);
    auto er = testing::synth_epoch(sc.nav, t, sc.rover0, -5e-4, 2, sc.rng, sc.so);
    relabel(eb, true);
    relabel(er, false);
    const auto s = eng.process(er, &eb);
    if (s.status == FixStatus::kFixed) {
      ++fixed;
      good += (s.r_ecef_m - sc.rover0).norm() < 0.02;
    }
  }
  ASSERT_GE(sat_count, 6);
  EXPECT_EQ(fixed, 10);
  EXPECT_EQ(good, fixed);
}

}  // namespace
}  // namespace ldrn::rtk

namespace ldrn::rtk {
namespace {

// Unmodelled carrier biases (a fraction of a cycle on several satellites, as a 15 km ionosphere
// gradient or NLOS phase would give) leave the float ambiguities far from every integer. The
// difference test still sees a clear winner; the fit test (fix_q1_per_dim_max) refuses it.
TEST(RtkEngine, PoorIntegerFitIsNotAccepted) {
  auto biased = [](int, gnss::ObsEpoch& e) {
    int k = 0;
    for (auto& s : e.sats)
      for (auto& o : s.signals)
        if (o.sig.band == '1' && (k++ % 3) == 0) *o.carrier_cyc += 0.4;
  };
  Scenario sc_on, sc_off;
  RtkOptions off;
  off.fix_q1_per_dim_max = 0.0;
  const RunResult on_r = run(sc_on, RtkOptions{}, 15, biased);
  const RunResult off_r = run(sc_off, off, 15, biased);
  int off_fixed_poor = 0, on_fixed = 0, on_rejected = 0;
  for (size_t k = 0; k < 15; ++k) {
    const auto& a = off_r.sols[k];
    if (a.status == FixStatus::kFixed && a.diag.q1 / a.diag.ils_dim > 2.0) ++off_fixed_poor;
    const auto& b = on_r.sols[k];
    if (b.status == FixStatus::kFixed) {
      ++on_fixed;
      EXPECT_LE(b.diag.q1 / b.diag.ils_dim, 2.0) << "epoch " << k;
    }
    on_rejected += b.diag.fit_rejected || b.status != FixStatus::kFixed;
  }
  EXPECT_GE(off_fixed_poor, 10);  // the paper's engine accepts these poor fits
  EXPECT_GE(on_rejected, 10);
}

}  // namespace
}  // namespace ldrn::rtk

namespace ldrn::rtk {
namespace {

// --- Beyond the paper: the code w-test at the float level (RtkOptions::float_wtest_max) ---

// A 25 m code error on L1 of the lowest satellite above 17 degrees (low C/N0 too, as NLOS gives).
struct LowSatOutlier {
  const Scenario& sc;
  double error_m = 25.0;
  gnss::SatId bad{};
  void operator()(gnss::ObsEpoch& e) {
    const auto geo = nav::compute_geometry(e, sc.nav, sc.rover0, -5e-4, {});
    const gnss::SatObs* low = nullptr;
    double low_el = 10.0;
    for (const auto& s : e.sats)
      for (const auto& g : geo)
        if (g.sat == s.sat && g.el_rad > 17.0 * gnss::kDegToRad && g.el_rad < low_el) {
          low_el = g.el_rad;
          low = &s;
        }
    if (!low) return;
    bad = low->sat;
    for (auto& s : e.sats) {
      if (s.sat != bad) continue;
      for (auto& o : s.signals) {
        if (o.sig.band == '1') *o.pseudorange_m += error_m;
        o.cn0_dbhz = 38.0;
      }
    }
  }
};

bool has_exclusion(const EpochDiagnostics& d, const gnss::SatId& sat, char band, const std::string& stage) {
  for (const auto& x : d.excluded)
    if (x.sat == sat && x.freq.band == band && x.stage == stage) return true;
  return false;
}

// One epoch with a code outlier on a low satellite: DD candidates and the rover geometry at a
// linearisation point 0.4-0.7 m off (the w-tests below).
struct WTestEpoch {
  Scenario sc;
  LowSatOutlier bad{sc};
  RtkOptions opt;
  std::vector<nav::SatGeometry> rgeo;
  DdCandidates c;
  WTestEpoch() {
    const auto t = testing::kStart() + 60.0;
    const auto eb = testing::synth_epoch(sc.nav, t, sc.base, 2e-4, 1, sc.rng, sc.so);
    auto er = testing::synth_epoch(sc.nav, t, sc.rover0, -5e-4, 2, sc.rng, sc.so);
    bad(er);
    const nav::GeometryOptions gopt{opt.troposphere_model, opt.ionosphere_model, opt.troposphere_rel_humidity};
    auto geometry_at = [&](const gnss::ObsEpoch& e, const gnss::Vec3& r) {
      auto g = nav::compute_geometry(e, sc.nav, r, 0.0, gopt);
      if (const auto clk = nav::estimate_clock_s(e, g)) g = nav::compute_geometry(e, sc.nav, r, *clk, gopt);
      return g;
    };
    const auto bgeo = geometry_at(eb, sc.base);
    rgeo = geometry_at(er, sc.rover0 + gnss::Vec3(0.4, -0.3, 0.2));
    c = make_candidates(er, rgeo, eb, bgeo, opt, {});
  }
};

// w_k² is the drop of χ² when candidate k's code (with its carrier) leaves the system: checks the
// hypothesis directions, the DD covariance factor and the projection against plain re-solves.
TEST(CodeWTest, SquaredEqualsTheChiSquareDropOfExcludingTheSignal) {
  const WTestEpoch e;
  const auto& bad = e.bad;
  const auto& opt = e.opt;
  const auto& rgeo = e.rgeo;
  const DdCandidates& c = e.c;
  ASSERT_GE(c.list.size(), 12u);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(6, 6);
  R.diagonal() << 2.0, 2.5, 1.5, 1.0, 1.0, 1.0;  // position prior 0.4-0.7 m about the linearisation point
  R(0, 1) = 0.3;
  auto chi2_of = [&](const std::vector<bool>& a, DdSystem* out) {
    const DdSystem sys = build_dd_system(c, rgeo, a, opt);
    Eigen::MatrixXd Hx = Eigen::MatrixXd::Zero(sys.y.size(), 6);
    Hx.leftCols<3>() = sys.H_pos;
    const MixedSolve ms = solve_mixed(SrifState{R, Eigen::VectorXd::Zero(6)}, Hx, sys.H_amb, sys.y);
    EXPECT_TRUE(ms.ok);
    if (out) *out = sys;
    return ms.chi2;
  };
  const std::vector<bool> all(c.list.size(), true);
  DdSystem sys;
  const double chi2 = chi2_of(all, &sys);
  const CodeWTest w = code_wtest(R, sys, c);
  ASSERT_EQ(w.w.size(), c.list.size());
  int tested = 0;
  for (size_t k = 0; k < c.list.size(); ++k) {
    std::vector<bool> a = all;
    a[k] = false;
    const double drop = chi2 - chi2_of(a, nullptr);
    EXPECT_NEAR(w.w[k] * w.w[k], drop, 1e-6 * std::max(1.0, chi2)) << c.list[k].sat.to_string() << " band " << c.list[k].freq.band;
    tested += w.w[k] != 0.0;
  }
  EXPECT_EQ(tested, static_cast<int>(c.list.size()));  // references included
  ASSERT_GE(w.cand, 0);
  EXPECT_EQ(c.list[static_cast<size_t>(w.cand)].sat, bad.bad);
  EXPECT_EQ(c.list[static_cast<size_t>(w.cand)].freq.band, '1');
  EXPECT_GT(w.w_max, 4.0);
}

// The ionosphere-weighted model (options.hpp ionosphere_weight_ppm): the code rows are whitened
// jointly across groups (GPS L1 and L2 share each satellite's ionosphere), and the w-test follows
// that whitening: w_k² is still the χ² drop of excluding candidate k, for every candidate.
TEST(CodeWTest, IonosphereWeightedSquaredEqualsTheChiSquareDrop) {
  WTestEpoch e;
  e.opt.ionosphere_weight_ppm = 2.0;
  e.c.baseline_m = 15000.0;
  const auto& opt = e.opt;
  const auto& rgeo = e.rgeo;
  const DdCandidates& c = e.c;
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(6, 6);
  R.diagonal() << 2.0, 2.5, 1.5, 1.0, 1.0, 1.0;
  auto chi2_of = [&](const std::vector<bool>& a, DdSystem* out) {
    const DdSystem sys = build_dd_system(c, rgeo, a, opt);
    Eigen::MatrixXd Hx = Eigen::MatrixXd::Zero(sys.y.size(), 6);
    Hx.leftCols<3>() = sys.H_pos;
    const MixedSolve ms = solve_mixed(SrifState{R, Eigen::VectorXd::Zero(6)}, Hx, sys.H_amb, sys.y);
    EXPECT_TRUE(ms.ok);
    if (out) *out = sys;
    return ms.chi2;
  };
  const std::vector<bool> all(c.list.size(), true);
  DdSystem sys;
  const double chi2 = chi2_of(all, &sys);
  ASSERT_EQ(sys.code_chol_m.rows(), sys.n_code);
  // the code rows of two bands are correlated: the factor is not block diagonal by group
  EXPECT_GT(sys.code_chol_m.cwiseAbs().sum() - sys.code_chol_m.diagonal().cwiseAbs().sum(), 0.0);
  const CodeWTest w = code_wtest(R, sys, c);
  int tested = 0;
  for (size_t k = 0; k < c.list.size(); ++k) {
    std::vector<bool> a = all;
    a[k] = false;
    const double drop = chi2 - chi2_of(a, nullptr);
    EXPECT_NEAR(w.w[k] * w.w[k], drop, 1e-6 * std::max(1.0, chi2)) << c.list[k].sat.to_string() << " band " << c.list[k].freq.band;
    tested += w.w[k] != 0.0;
  }
  EXPECT_EQ(tested, static_cast<int>(c.list.size()));
  // 0 ppm (or no baseline): the system of the plain model, bit for bit
  e.c.baseline_m = 0.0;
  const DdSystem plain = build_dd_system(e.c, rgeo, all, opt);
  RtkOptions off = opt;
  off.ionosphere_weight_ppm = 0.0;
  const DdSystem ref = build_dd_system(e.c, rgeo, all, off);
  EXPECT_EQ(plain.code_chol_m.size(), 0);
  EXPECT_EQ((plain.y - ref.y).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((plain.H_pos - ref.H_pos).cwiseAbs().maxCoeff(), 0.0);
}

// A pure ionospheric DD (code +I, carrier −I, L2 scaled by (f1/f2)²) of the size the model
// expects costs χ² ≈ its dof share under the weighted model, and far more under the plain one.
TEST(IonosphereWeighting, SigmaAndWhitenedIonosphereError) {
  EXPECT_NEAR(ionosphere_weight_sigma_m(2.0, 15000.0, gnss::kPi / 2), 0.030, 1e-12);
  EXPECT_GT(ionosphere_weight_sigma_m(2.0, 15000.0, 0.0), 3.1 * 0.030);  // obliquity 3.14 at the horizon
  EXPECT_LT(ionosphere_weight_sigma_m(2.0, 15000.0, 0.0), 3.2 * 0.030);
  WTestEpoch e;
  e.c.baseline_m = 15000.0;
  // replace the observations' errors by a satellite-wise ionosphere of ±σ_I (alternating signs)
  std::map<gnss::SatId, double> iono;
  int k = 0;
  for (const auto& cd : e.c.list)
    if (!iono.count(cd.sat)) iono[cd.sat] = (k++ % 2 ? 1.0 : -1.0) * ionosphere_weight_sigma_m(2.0, 15000.0, cd.el_rad);
  DdCandidates c = e.c;
  for (auto& cd : c.list) {
    const auto& g = e.rgeo[static_cast<size_t>(cd.geo_index)];
    const double mu = std::pow(gnss::kFreqL1_hz / cd.rover_sig.carrier_hz(), 2);
    cd.code_sd_m = g.range_m + mu * iono[cd.sat];
    cd.phase_sd_m = g.range_m - mu * iono[cd.sat];
  }
  const std::vector<bool> all(c.list.size(), true);
  auto chi2_at_truth = [&](double ppm) {
    RtkOptions o = e.opt;
    o.ionosphere_weight_ppm = ppm;
    const DdSystem sys = build_dd_system(c, e.rgeo, all, o);
    return sys.y.squaredNorm();  // at δr = 0, N = 0: the true state of these observations
  };
  const double weighted = chi2_at_truth(2.0), plain = chi2_at_truth(0.0);
  const double m = static_cast<double>(build_dd_system(c, e.rgeo, all, e.opt).y.size());
  EXPECT_LT(weighted, 2.0 * m);
  EXPECT_GT(plain, 20.0 * weighted);
}

// A DD group whose code covariance does not factorise is not w-tested, and says so: the group is
// counted, its hypotheses stay untested (w = 0), the other groups are tested as before.
TEST(CodeWTest, GroupWhoseCovarianceDoesNotFactoriseIsCounted) {
  WTestEpoch e;
  const auto& opt = e.opt;
  const auto& rgeo = e.rgeo;
  DdCandidates& c = e.c;
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(6, 6);
  R.diagonal() << 2.0, 2.5, 1.5, 1.0, 1.0, 1.0;
  const DdSystem sys = build_dd_system(c, rgeo, std::vector<bool>(c.list.size(), true), opt);
  const CodeWTest good = code_wtest(R, sys, c);
  EXPECT_EQ(good.groups_skipped, 0);
  ASSERT_GE(good.cand, 0);
  // Zero the code variances of the flagged signal's group (its reference included): C = 0.
  int ref = -1;
  for (const auto& id : sys.ids)
    if (id.cand == good.cand || id.ref_cand == good.cand) ref = id.ref_cand;
  ASSERT_GE(ref, 0);
  std::vector<int> group = {ref};
  for (const auto& id : sys.ids)
    if (id.ref_cand == ref) group.push_back(id.cand);
  for (int k : group) c.list[static_cast<size_t>(k)].var_code_sd_m2 = 0.0;
  const CodeWTest w = code_wtest(R, sys, c);
  EXPECT_EQ(w.groups_skipped, 1);
  int other_tested = 0;
  for (size_t k = 0; k < c.list.size(); ++k) {
    const bool in_group = std::find(group.begin(), group.end(), static_cast<int>(k)) != group.end();
    if (in_group) EXPECT_EQ(w.w[k], 0.0) << "candidate " << k;
    else {
      EXPECT_EQ(w.w[k], good.w[k]) << "candidate " << k;
      other_tested += w.w[k] != 0.0;
    }
  }
  EXPECT_GT(other_tested, 0);
  EXPECT_LT(w.w_max, good.w_max);  // the outlier's group was not tested
}

// One epoch from a fresh engine (prior: the code solution, 30 m), float only, at 30 times of the
// day. Where the 25 m error passes the NIS per dof (diluted among ~20 code DDs; a satellite near
// 17-20 degrees) it biases the float position by metres; the w-test catches and excludes it and
// the float error drops. Where the NIS already fails (a higher satellite), the w-test excludes the
// same signal, first.
TEST(RtkEngine, WTestExcludesACodeOutlierTheNisTestPasses) {
  int nis_passed = 0;
  double err_off_sum = 0, err_on_sum = 0;
  for (int k = 0; k < 30; ++k) {
    Scenario sc;
    sc.rng.seed(100u + static_cast<unsigned>(k));
    LowSatOutlier bad{sc};
    const auto t = testing::kStart() + 60.0 + 120.0 * k;
    const auto eb = testing::synth_epoch(sc.nav, t, sc.base, 2e-4, 1, sc.rng, sc.so);
    auto er = testing::synth_epoch(sc.nav, t, sc.rover0, -5e-4, 2, sc.rng, sc.so);
    bad(er);
    ASSERT_FALSE(bad.bad.to_string().empty());
    RtkOptions off;
    off.float_wtest_max = 0.0;          // the paper's float test
    off.min_ambiguities_to_fix = 1000;  // float solutions only
    // σ₀/sin(el): the low satellite's outlier then often passes the NIS (the premise below);
    // RTKLIB's form weights it more and the NIS catches it more often.
    off.weighting = ElevationWeighting::kInvSin;
    RtkOptions on = off;
    on.float_wtest_max = 4.0;
    RtkEngine e_off(off, sc.nav, sc.base, {}, default_difference_table());
    RtkEngine e_on(on, sc.nav, sc.base, {}, default_difference_table());
    const EpochSolution s_off = e_off.process(er, &eb);
    const EpochSolution s_on = e_on.process(er, &eb);
    ASSERT_EQ(s_off.status, FixStatus::kFloat);
    ASSERT_EQ(s_on.status, FixStatus::kFloat);
    EXPECT_EQ(s_off.diag.wtest_max, 0.0);  // not computed when off
    // Option on: flagged and excluded first (and alone); the rest passes both tests.
    EXPECT_TRUE(has_exclusion(s_on.diag, bad.bad, '1', "float_w")) << "epoch " << k << " bad " << bad.bad.to_string();
    EXPECT_EQ(s_on.diag.excluded.size(), 1u) << "epoch " << k;
    EXPECT_LE(s_on.diag.wtest_max, 4.0);
    EXPECT_LE(s_on.diag.nis_per_dof, s_on.diag.nis_threshold);
    if (!s_off.diag.excluded.empty()) {
      // The NIS caught it; the scored exclusion removed the same signal (it scores lowest).
      EXPECT_TRUE(has_exclusion(s_off.diag, bad.bad, '1', "float")) << "epoch " << k;
      continue;
    }
    // Option off, the NIS passes: the paper's test leaves the outlier in.
    ++nis_passed;
    EXPECT_FALSE(s_off.diag.float_test_failed);
    EXPECT_LE(s_off.diag.nis_per_dof, s_off.diag.nis_threshold);
    const double err_off = (s_off.r_ecef_m - sc.rover0).norm(), err_on = (s_on.r_ecef_m - sc.rover0).norm();
    EXPECT_LT(err_on, 0.5 * err_off) << "epoch " << k;
    err_off_sum += err_off;
    err_on_sum += err_on;
  }
  EXPECT_GE(nis_passed, 12);  // the premise: the NIS per dof often lets 25 m through
  EXPECT_LT(err_on_sum, 0.25 * err_off_sum);
}

// A filter that has been fixing: the outlier appears at epoch 10 and stays; with the option the
// w-test excludes it in every epoch and the fix holds; off, the NIS test never sees it.
TEST(RtkEngine, WTestExcludesAPersistentCodeOutlierWhileFixing) {
  for (const double thr : {0.0, 4.0}) {
    Scenario sc;
    LowSatOutlier bad{sc};
    RtkOptions opt;
    opt.float_wtest_max = thr;
    const RunResult r = run(sc, opt, 20, [&](int k, gnss::ObsEpoch& e) {
      if (k >= 10) bad(e);
    });
    int excl = 0;
    for (int k = 10; k < 20; ++k) {
      const auto& s = r.sols[static_cast<size_t>(k)];
      excl += has_exclusion(s.diag, bad.bad, '1', "float_w");
      EXPECT_EQ(s.status, FixStatus::kFixed) << "thr " << thr << " epoch " << k;
      EXPECT_LT(r.err_m[static_cast<size_t>(k)], 0.02);
    }
    EXPECT_EQ(excl, thr > 0 ? 10 : 0) << "thr " << thr;
  }
}

// Clean data: the w-test at the chosen threshold touches nothing, and the solutions are the
// paper engine's to the bit.
TEST(RtkEngine, WTestLeavesCleanEpochsAlone) {
  Scenario a, b;
  a.vel = b.vel = gnss::Vec3(8.0, -5.0, 0.3);
  RtkOptions on, off;
  on.float_wtest_max = 4.0;
  off.float_wtest_max = 0.0;
  const RunResult off_r = run(a, off, 30, no_change);
  const RunResult on_r = run(b, on, 30, no_change);
  double w_max = 0;
  for (size_t k = 0; k < 30; ++k) {
    const auto& s = on_r.sols[k];
    EXPECT_TRUE(s.diag.excluded.empty()) << "epoch " << k;
    EXPECT_EQ(s.status, off_r.sols[k].status) << "epoch " << k;
    EXPECT_EQ(s.r_ecef_m, off_r.sols[k].r_ecef_m) << "epoch " << k;
    EXPECT_EQ(s.diag.float_trials, off_r.sols[k].diag.float_trials);
    EXPECT_GT(s.diag.wtest_max, 0.0);
    EXPECT_EQ(s.diag.wtest_groups_skipped, 0);
    EXPECT_FALSE(s.diag.time_update_failed);
    w_max = std::max(w_max, s.diag.wtest_max);
  }
  EXPECT_LT(w_max, 4.0);
}

}  // namespace
}  // namespace ldrn::rtk

// --- persistent ambiguities (ambiguity_mode = persistent; engine.hpp "Persistent ambiguities") ---
namespace ldrn::rtk {
namespace {

// Doppler for a synthetic epoch from the clean phase change since the previous epoch
// (D = −ΔΦ/dt; the first epoch copies the second's): what a receiver's frequency lock reports.
void add_doppler(gnss::ObsEpoch& cur, const gnss::ObsEpoch& prev, double dt_s) {
  for (auto& s : cur.sats)
    if (const auto* ps = prev.find(s.sat))
      for (auto& o : s.signals)
        if (const auto* po = ps->find(o.sig)) o.doppler_hz = -(*o.carrier_cyc - *po->carrier_cyc) / dt_s;
}

// As run(), in persistent mode, with Doppler at both receivers; `mutate` acts on the rover epoch
// after its Doppler was taken from the clean phase (so a slip it inserts is seen by the phase only).
template <class Mutate>
RunResult run_persistent(Scenario& sc, RtkOptions opt, int epochs, Mutate mutate) {
  opt.ambiguity_mode = AmbiguityMode::kPersistent;
  RtkEngine eng(opt, sc.nav, sc.base, {}, default_difference_table());
  RunResult r;
  gnss::ObsEpoch pb, pr;
  const double step_s = 0.2;
  for (int k = -1; k < epochs; ++k) {
    const double dt = step_s * k;
    const auto t = testing::kStart() + 60.0 + dt;
    auto eb = testing::synth_epoch(sc.nav, t, sc.base, 2e-4, 1, sc.rng, sc.so);
    auto er = testing::synth_epoch(sc.nav, t, sc.truth(dt), -5e-4 + 1e-6 * k, 2, sc.rng, sc.so);
    if (k >= 0) {
      add_doppler(eb, pb, step_s);
      add_doppler(er, pr, step_s);
    }
    pb = eb;
    pr = er;
    if (k < 0) continue;  // only supplies the first epoch's Doppler
    mutate(k, er);
    r.sols.push_back(eng.process(er, &eb));
    r.err_m.push_back((r.sols.back().r_ecef_m - sc.truth(dt)).norm());
  }
  return r;
}

TEST(RtkEnginePersistent, CarriesAmbiguitiesOnACleanMovingRoverAndFixesAsTheEpochModeDoes) {
  Scenario sc;
  sc.vel = gnss::Vec3(8.0, -5.0, 0.3);
  const RunResult r = run_persistent(sc, RtkOptions{}, 40, no_change);
  int fixed = 0;
  for (size_t k = 0; k < r.sols.size(); ++k) {
    const auto& d = r.sols[k].diag;
    if (k > 0) {
      EXPECT_EQ(d.n_phase_breaks, 0) << "epoch " << k;
      EXPECT_EQ(d.n_amb_carried, d.n_dd) << "epoch " << k;  // every ambiguity has a prior
      EXPECT_FALSE(d.carried_dropped) << "epoch " << k;
    }
    if (r.sols[k].status != FixStatus::kFixed) continue;
    ++fixed;
    EXPECT_LT(r.err_m[k], 0.02) << "epoch " << k;
  }
  EXPECT_GE(fixed, 36);
  EXPECT_EQ(r.sols[0].diag.n_amb_carried, 0);
}

TEST(RtkEnginePersistent, SlipWithoutLliIsCaughtAndNoWrongFixFollows) {
  Scenario sc;
  int slipped_prn = 0;
  // From epoch 10 on, +3 cycles on the first GPS satellite's L1 only, LLI clear.
  const RunResult r = run_persistent(sc, RtkOptions{}, 25, [&](int k, gnss::ObsEpoch& e) {
    if (k < 10) return;
    for (auto& s : e.sats) {
      if (s.sat.sys != gnss::System::Gps) continue;
      slipped_prn = s.sat.prn;
      for (auto& o : s.signals)
        if (o.sig == gnss::signals::kGpsL1CA) *o.carrier_cyc += 3.0;
      break;
    }
  });
  ASSERT_GT(slipped_prn, 0);
  EXPECT_GE(r.sols[10].diag.n_phase_breaks, 2);  // its L1 (Doppler) and L2 (geometry-free)
  EXPECT_LT(r.sols[10].diag.n_amb_carried, r.sols[10].diag.n_dd);
  EXPECT_EQ(r.sols[11].diag.n_phase_breaks, 0);  // new ambiguity carried from there on
  for (size_t k = 0; k < r.sols.size(); ++k) {
    if (r.sols[k].status == FixStatus::kFixed) {
      EXPECT_LT(r.err_m[k], 0.02) << "epoch " << k;
    }
  }
  EXPECT_EQ(r.sols[12].status, FixStatus::kFixed);
}

TEST(RtkEnginePersistent, LliFlagResetsThatAmbiguityOnly) {
  Scenario sc;
  const RunResult r = run_persistent(sc, RtkOptions{}, 12, [&](int k, gnss::ObsEpoch& e) {
    if (k != 6) return;
    for (auto& s : e.sats)
      if (s.sat.sys == gnss::System::Galileo) {
        for (auto& o : s.signals) o.lli = 1;
        break;
      }
  });
  EXPECT_EQ(r.sols[6].diag.n_phase_breaks, 1);
  EXPECT_EQ(r.sols[6].diag.n_amb_carried, r.sols[6].diag.n_dd - 1);
  EXPECT_EQ(r.sols[7].diag.n_amb_carried, r.sols[7].diag.n_dd);
  for (size_t k = 0; k < r.sols.size(); ++k) {
    EXPECT_EQ(r.sols[k].status, FixStatus::kFixed) << "epoch " << k;
    EXPECT_LT(r.err_m[k], 0.02) << "epoch " << k;
  }
}

// A slip the continuity checks cannot see: 9 L1 and 7 L2 cycles on one satellite (the same 1.71 m
// on both carriers: geometry-free blind) with the Doppler test widened (30 Hz) so that it passes.
// The carried ambiguities then disagree with the phase: the float test with the carried prior
// fails and the carried state is dropped, or the satellite is excluded, at that very epoch; never
// a wrong fix.
TEST(RtkEnginePersistent, SlipTheChecksMissIsCaughtByTheCarriedStateAtTheFirstEpoch) {
  Scenario sc;
  RtkOptions opt;
  opt.slip_doppler_sigma_hz = 30.0;
  int prn = 0;
  const RunResult r = run_persistent(sc, opt, 16, [&](int k, gnss::ObsEpoch& e) {
    if (k < 8) return;
    for (auto& s : e.sats) {
      if (s.sat.sys != gnss::System::Gps) continue;
      prn = s.sat.prn;
      for (auto& o : s.signals) *o.carrier_cyc += o.sig == gnss::signals::kGpsL1CA ? 9.0 : 7.0;
      break;
    }
  });
  ASSERT_GT(prn, 0);
  const auto& d8 = r.sols[8].diag;
  EXPECT_EQ(d8.n_phase_breaks, 0);  // the checks are fooled
  bool excluded = false;
  for (const auto& x : d8.excluded) excluded = excluded || x.sat.prn == prn;
  EXPECT_TRUE(d8.carried_dropped || excluded);
  for (size_t k = 0; k < r.sols.size(); ++k) {
    if (r.sols[k].status == FixStatus::kFixed) {
      EXPECT_LT(r.err_m[k], 0.02) << "epoch " << k;
    }
  }
  EXPECT_GT(r.sols[10].diag.n_amb_carried, 0);
}

// Single frequency without Doppler (an L1-only receiver's RINEX 2 with L1 C1 only): no check of
// one receiver can vouch for the phase, so without slip_innovation_test nothing is carried; with
// it every phase is carried on LLI alone and an unflagged slip is caught by the innovation
// w-test of its carried ambiguity (engine.hpp "Persistent ambiguities" step a').
RtkOptions l1_only_persistent() {
  RtkOptions o;
  o.ambiguity_mode = AmbiguityMode::kPersistent;
  o.use_gps_l2c = o.use_gps_l2w = o.use_gps_l5 = false;
  o.use_galileo_e5a = o.use_galileo_e5b = false;
  return o;
}

TEST(RtkEnginePersistent, SingleFrequencyWithoutDopplerIsCarriedOnlyWithTheInnovationTest) {
  RtkOptions off = l1_only_persistent();
  off.slip_innovation_test = false;
  Scenario s_off;
  const RunResult r_off = run(s_off, off, 12, no_change);
  Scenario s_on;
  const RunResult r_on = run(s_on, l1_only_persistent(), 12, no_change);
  for (size_t k = 1; k < r_on.sols.size(); ++k) {
    EXPECT_EQ(r_off.sols[k].diag.n_amb_carried, 0) << "epoch " << k;
    EXPECT_GT(r_off.sols[k].diag.n_phase_breaks, 0) << "epoch " << k;
    EXPECT_EQ(r_on.sols[k].diag.n_phase_breaks, 0) << "epoch " << k;
    EXPECT_EQ(r_on.sols[k].diag.n_amb_carried, r_on.sols[k].diag.n_dd) << "epoch " << k;
    EXPECT_GE(r_on.sols[k].diag.n_dd, 4) << "epoch " << k;
  }
}

TEST(RtkEnginePersistent, SingleFrequencySlipWithoutLliIsCaughtByTheInnovationTest) {
  Scenario sc;
  int prn = 0;
  // From epoch 8 on, +1 cycle on the first GPS satellite's L1 (19 cm), LLI clear, no Doppler.
  const RunResult r = run(sc, l1_only_persistent(), 16, [&](int k, gnss::ObsEpoch& e) {
    if (k < 8) return;
    for (auto& s : e.sats) {
      if (s.sat.sys != gnss::System::Gps) continue;
      prn = s.sat.prn;
      for (auto& o : s.signals)
        if (o.sig == gnss::signals::kGpsL1CA) *o.carrier_cyc += 1.0;
      break;
    }
  });
  ASSERT_GT(prn, 0);
  const auto& d8 = r.sols[8].diag;
  EXPECT_GE(d8.n_phase_breaks, 1);  // the innovation test marked it
  EXPECT_FALSE(d8.carried_dropped); // and only it: the others stay carried
  EXPECT_LT(d8.n_amb_carried, d8.n_dd);
  EXPECT_GE(d8.n_amb_carried, d8.n_dd - 1);
  EXPECT_EQ(r.sols[9].diag.n_phase_breaks, 0);  // the new ambiguity is carried from there on
  for (size_t k = 0; k < r.sols.size(); ++k)
    if (r.sols[k].status == FixStatus::kFixed) {
      EXPECT_LT(r.err_m[k], 0.02) << "epoch " << k;
    }
  EXPECT_EQ(r.sols[10].status, FixStatus::kFixed);
}

TEST(EpochFitChi2, IsTheResidualOfTheRowsWithTheIntegersFixedAndThePositionFree) {
  // 6 rows: 3 code + 3 carrier (ambiguity columns on the carrier rows), whitened.
  DdSystem sys;
  // 3 code + 5 carrier rows (5 ambiguity columns on the carrier rows), whitened.
  sys.H_pos.resize(8, 3);
  sys.H_pos << 0.3, -0.2, 0.9, -0.5, 0.4, 0.7, 0.1, 0.8, 0.6, 3.0, -2.0, 9.0, -5.0, 4.0, 7.0, 1.0, 8.0, 6.0, 6.0, 1.0,
      -4.0, -2.0, -7.0, 5.0;
  sys.H_amb = Eigen::MatrixXd::Zero(8, 5);
  sys.H_amb.bottomRows(5) = 19.0 * Eigen::MatrixXd::Identity(5, 5);
  const Eigen::Vector3d dr(0.1, -0.3, 0.2);
  const Eigen::VectorXd n = (Eigen::VectorXd(5) << 4, -7, 12, 0, 3).finished();
  const Eigen::VectorXd e = (Eigen::VectorXd(8) << 0.5, -1.0, 0.3, 0.8, -0.2, 0.4, -0.6, 0.1).finished();
  sys.y = sys.H_pos * dr + sys.H_amb * n + e;
  const EpochFit f = epoch_fit_chi2(sys, n);
  EXPECT_EQ(f.dof, 5);
  const Eigen::MatrixXd H = sys.H_pos;
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(8, 8) - H * (H.transpose() * H).inverse() * H.transpose();
  EXPECT_NEAR(f.chi2, e.dot(P * e), 1e-9);
  // A wrong integer on one carrier row moves that row by 19 whitened units: the fit sees it.
  Eigen::VectorXd wrong = n;
  wrong(1) += 1;
  const EpochFit g = epoch_fit_chi2(sys, wrong);
  const Eigen::VectorXd d = (Eigen::VectorXd(8) << 0, 0, 0, 0, -19.0, 0, 0, 0).finished();
  EXPECT_NEAR(g.chi2, (e + d).dot(P * (e + d)), 1e-9);
  EXPECT_GT(g.chi2, 10 * f.chi2);
  // Too few rows for a redundancy, or the wrong size: nothing.
  EXPECT_EQ(epoch_fit_chi2(sys, Eigen::VectorXd::Zero(2)).dof, 0);
  DdSystem three = sys;
  three.H_pos = sys.H_pos.topRows(3);
  three.H_amb = sys.H_amb.topRows(3);
  three.y = sys.y.head(3);
  EXPECT_EQ(epoch_fit_chi2(three, n).dof, 0);
}

// The mechanism of persist_epoch_fit_test: a slowly growing phase error on one satellite (the
// time-correlated error an L1 ionosphere drift or multipath makes) is averaged by the carried float
// ambiguities as if it were white, so q(ň₁) of the carried float grows with time and the
// carried-float fit test refuses the right integers; judged on each epoch's own rows they fit, and
// every fix stays right.
TEST(RtkEnginePersistent, SlowPhaseDriftDoesNotMakeTheFitTestRefuseTheRightIntegers) {
  auto drift = [](int k, gnss::ObsEpoch& e) {
    for (auto& s : e.sats) {
      if (s.sat.sys != gnss::System::Gps) continue;
      for (auto& o : s.signals)
        if (o.sig == gnss::signals::kGpsL1CA) *o.carrier_cyc += 0.0005 / o.sig.wavelength_m() * k;  // 0.5 mm per epoch
      break;
    }
  };
  const int n = 80;
  // The carried state alone (no epoch-engine fallback), so each epoch's diagnostics are its trial's.
  RtkOptions epoch_fit = l1_only_persistent();
  epoch_fit.persist_epoch_fallback = false;
  // The fit test alone: the fit-guided aperture exclusion would leave the drifting satellite out
  // and fix on the rest, which is that option's mechanism, not this one's.
  epoch_fit.aperture_fit_guided = 0;
  RtkOptions carried_fit = epoch_fit;
  carried_fit.persist_epoch_fit_test = false;
  Scenario s_off;
  const RunResult off = run(s_off, carried_fit, n, drift);
  Scenario s_on;
  const RunResult on = run(s_on, epoch_fit, n, drift);
  int fixed_off = 0, fixed_on = 0, fit_refused_off = 0, fit_refused_on = 0;
  for (int k = n / 2; k < n; ++k) {
    const auto& a = off.sols[static_cast<size_t>(k)];
    const auto& b = on.sols[static_cast<size_t>(k)];
    fixed_off += a.status == FixStatus::kFixed;
    fixed_on += b.status == FixStatus::kFixed;
    fit_refused_off += a.diag.n_amb_carried > 0 && a.diag.fit_stat > a.diag.fit_threshold && a.diag.fit_threshold > 0;
    fit_refused_on += b.diag.n_amb_carried > 0 && b.diag.fit_stat > b.diag.fit_threshold && b.diag.fit_threshold > 0;
  }
  EXPECT_GE(fit_refused_off, n / 4) << "the carried-float fit should refuse once the drift has grown";
  EXPECT_LE(fixed_off, n / 4);
  EXPECT_EQ(fit_refused_on, 0);
  EXPECT_EQ(fixed_on, n / 2);
  for (size_t k = 0; k < on.sols.size(); ++k)
    if (on.sols[k].status == FixStatus::kFixed) {
      EXPECT_LT(on.err_m[k], 0.03) << "epoch " << k;
    }
}

TEST(PhaseGeometryStrength, ZeroWhenTheRowsSpanTwoDirectionsPositiveInThree) {
  // Line-of-sight unit vectors of four satellites; DD rows e_k - e_ref.
  const Eigen::Vector3d ref = Eigen::Vector3d(0.1, 0.2, 1.0).normalized();
  const Eigen::Vector3d a = Eigen::Vector3d(0.8, 0.1, 0.6).normalized();
  const Eigen::Vector3d b = Eigen::Vector3d(-0.5, 0.7, 0.5).normalized();
  const Eigen::Vector3d c = Eigen::Vector3d(-0.2, -0.9, 0.4).normalized();
  // Two satellites against one reference on two carriers: four rows, two directions.
  Eigen::MatrixXd H2(4, 3);
  H2 << (a - ref).transpose(), (b - ref).transpose(), (a - ref).transpose(), (b - ref).transpose();
  EXPECT_LT(phase_geometry_strength(H2), 1e-12);
  Eigen::MatrixXd H3(3, 3);
  H3 << (a - ref).transpose(), (b - ref).transpose(), (c - ref).transpose();
  const double s3 = phase_geometry_strength(H3);
  EXPECT_GT(s3, 0.1);
  // σ₃ = min ‖H d‖ over unit d: no direction is seen more weakly than that.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(H3, Eigen::ComputeFullV);
  EXPECT_NEAR((H3 * svd.matrixV().col(2)).norm(), s3, 1e-12);
  for (const Eigen::Vector3d d : {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()})
    EXPECT_GE((H3 * d).norm(), s3 - 1e-12);
  EXPECT_EQ(phase_geometry_strength(H3.topRows(2)), 0.0);  // fewer than three rows
  Eigen::MatrixXd Hn = H3;
  Hn(1, 1) = std::nan("");
  EXPECT_EQ(phase_geometry_strength(Hn), 0.0);
}

// The geometry check in the engine (fix_phase_geometry_min, persistent mode): the ambiguities
// are carried over 12 epochs of the full sky, then only three GPS satellites remain (4 carrier DDs
// on L1 and L2, two directions). The carried floats make the difference test pass; the check
// refuses every such fix (float, flagged), and with the check off the engine does publish them.
TEST(RtkEnginePersistent, FixOnATwoDirectionCarrierGeometryIsRefused) {
  auto three_gps = [](int k, gnss::ObsEpoch& e) {
    if (k < 12) return;
    std::vector<gnss::SatObs> keep;
    for (const auto& s : e.sats)
      if (s.sat.sys == gnss::System::Gps && keep.size() < 3) keep.push_back(s);
    e.sats = keep;
  };
  Scenario sc_on;
  RtkOptions on_opt;
  on_opt.persist_epoch_fallback = false;  // the carried state's own check (the fallback is the epoch mode's)
  const RunResult on = run_persistent(sc_on, on_opt, 20, three_gps);
  Scenario sc_off;
  RtkOptions off_opt = on_opt;
  off_opt.fix_phase_geometry_min = 0.0;
  off_opt.fix_radius_m = 0.0;  // the precision check (below) would refuse these fixes too
  const RunResult off = run_persistent(sc_off, off_opt, 20, three_gps);
  EXPECT_EQ(on.sols[11].status, FixStatus::kFixed);
  EXPECT_GT(on.sols[11].diag.phase_geometry_min, RtkOptions{}.fix_phase_geometry_min);
  int rejected = 0, fixed_off = 0;
  for (size_t k = 12; k < on.sols.size(); ++k) {
    const auto& d = on.sols[k].diag;
    ASSERT_EQ(d.n_dd, 4) << "epoch " << k;
    EXPECT_GT(d.n_amb_carried, 0) << "epoch " << k;
    EXPECT_NE(on.sols[k].status, FixStatus::kFixed) << "epoch " << k;
    if (d.geometry_rejected) {
      ++rejected;
      EXPECT_LT(d.phase_geometry_min, 1e-6) << "epoch " << k;
    }
    if (off.sols[k].status == FixStatus::kFixed) ++fixed_off;
  }
  EXPECT_GE(rejected, 4);
  EXPECT_GE(fixed_off, 4);  // without the check these epochs are published as fixed
}

TEST(PositionSigmaMax, IsTheSigmaAlongTheWeakestDirection) {
  // σ = (0.01, 0.02, 0.30) m along a rotated frame: the largest is 0.30 m whatever the rotation.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d C = R * Eigen::Vector3d(1e-4, 4e-4, 0.09).asDiagonal() * R.transpose();
  EXPECT_NEAR(position_sigma_max_m(C), 0.30, 1e-12);
  EXPECT_GT(position_sigma_max_m(C), std::sqrt(C.diagonal().maxCoeff()) - 1e-12);  // ≥ any axis σ
  EXPECT_EQ(position_sigma_max_m(Eigen::Matrix3d::Zero()), 0.0);
  Eigen::Matrix3d neg = Eigen::Matrix3d::Identity();
  neg(2, 2) = -1e-3;
  EXPECT_TRUE(std::isinf(position_sigma_max_m(neg)));
  Eigen::Matrix3d bad = C;
  bad(0, 1) = std::nan("");
  EXPECT_EQ(position_sigma_max_m(bad), 0.0);
}

// The fix precision check (fix_radius_m, both modes): the three-GPS geometry of the test above
// with the geometry check off. The carried floats still pass the difference test, but the fixed
// carrier leaves one direction to code and prior, whose σ grows with the velocity noise: once it
// exceeds fix_radius_m / z(α) (0.30 / 3.29 = 9.1 cm) the fix is refused. No published fix has a
// σ beyond that; with the check off the engine publishes such fixes.
TEST(RtkEnginePersistent, FixWhosePositionSigmaExceedsTheRadiusIsRefused) {
  auto three_gps = [](int k, gnss::ObsEpoch& e) {
    if (k < 12) return;
    std::vector<gnss::SatObs> keep;
    for (const auto& s : e.sats)
      if (s.sat.sys == gnss::System::Gps && keep.size() < 3) keep.push_back(s);
    e.sats = keep;
  };
  RtkOptions on_opt;
  on_opt.fix_phase_geometry_min = 0.0;
  on_opt.ambiguity_mode = AmbiguityMode::kPersistent;
  // The carried state alone: the epoch-engine fallback would fix these epochs from the prior
  // conditioned on the last full-sky fix (σ within the limit, as the epoch mode does; the first
  // expectation below covers every published fix either way).
  on_opt.persist_epoch_fallback = false;
  const double limit_m = on_opt.fix_radius_m / 3.2905;
  Scenario sc_on;
  const RunResult on = run_persistent(sc_on, on_opt, 40, three_gps);
  RtkOptions off_opt = on_opt;
  off_opt.fix_radius_m = 0.0;
  Scenario sc_off;
  const RunResult off = run_persistent(sc_off, off_opt, 40, three_gps);
  int rejected = 0, loose_fixes_off = 0;
  for (size_t k = 0; k < on.sols.size(); ++k) {
    const auto& s = on.sols[k];
    if (s.status == FixStatus::kFixed) {
      EXPECT_LE(position_sigma_max_m(s.cov_r_m2), limit_m * 1.0001) << "epoch " << k;
      EXPECT_LE(s.diag.fix_sigma_m, limit_m * 1.0001) << "epoch " << k;
    }
    if (s.diag.precision_rejected) {
      ++rejected;
      EXPECT_GT(s.diag.fix_sigma_m, limit_m) << "epoch " << k;
      EXPECT_NE(s.status, FixStatus::kFixed) << "epoch " << k;
    }
    if (off.sols[k].status == FixStatus::kFixed && position_sigma_max_m(off.sols[k].cov_r_m2) > limit_m) ++loose_fixes_off;
  }
  EXPECT_GE(rejected, 3);
  EXPECT_GE(loose_fixes_off, 3);  // without the check such fixes are published
  EXPECT_EQ(on.sols[5].status, FixStatus::kFixed);  // the full sky fixes with the check on
  // With the epoch-engine fallback (engine.hpp step f): epochs the carried state cannot fix are
  // fixed from the prior conditioned on the last fix while that keeps σ within the limit, and
  // then refused as the epoch mode refuses them; never a published fix beyond the limit.
  RtkOptions fb_opt = on_opt;
  fb_opt.persist_epoch_fallback = true;
  Scenario sc_fb;
  const RunResult fb = run_persistent(sc_fb, fb_opt, 40, three_gps);
  int from_fallback = 0, refused_late = 0;
  for (size_t k = 12; k < fb.sols.size(); ++k) {
    const auto& s = fb.sols[k];
    if (s.status == FixStatus::kFixed) {
      EXPECT_LE(position_sigma_max_m(s.cov_r_m2), limit_m * 1.0001) << "epoch " << k;
      EXPECT_LT(fb.err_m[k], 0.05) << "epoch " << k;
      if (s.diag.epoch_fallback) ++from_fallback;
    } else if (k > 30) {
      ++refused_late;
    }
  }
  EXPECT_GE(from_fallback, 3);
  EXPECT_GE(refused_late, 5);  // the prior's σ grows with the velocity noise: no fix held forever
}

}  // namespace
}  // namespace ldrn::rtk

namespace ldrn::rtk {
namespace {

// --- Beyond the paper: the fit-guided aperture exclusion (RtkOptions::aperture_fit_guided) ---

// An unflagged half-cycle slip on the L1 carrier of a strong, high satellite: no integer vector
// fits (the fit test refuses every trial that keeps it), and the satellite scores too well for the
// scored exclusion order to reach it within the depth. The failed trial's own integers point at it.
TEST(RtkEngine, FitGuidedExclusionFindsAHalfCycleOnAStrongSignalTheScoreOrderNeverReaches) {
  gnss::SatId bad{};
  auto half_cycle = [&](int, gnss::ObsEpoch& e) {
    if (bad.prn == 0) {
      // The satellite of the second-highest C/N0 with an L1 carrier (the highest may be a reference).
      std::vector<std::pair<double, gnss::SatId>> by_cn0;
      for (const auto& s : e.sats)
        for (const auto& o : s.signals)
          if (o.sig.band == '1' && o.carrier_cyc && o.cn0_dbhz && s.sat.sys == gnss::System::Gps)
            by_cn0.emplace_back(*o.cn0_dbhz, s.sat);
      std::sort(by_cn0.begin(), by_cn0.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      ASSERT_GE(by_cn0.size(), 6u);
      bad = by_cn0[1].second;
    }
    for (auto& s : e.sats)
      if (s.sat == bad)
        for (auto& o : s.signals)
          if (o.sig.band == '1' && o.carrier_cyc) *o.carrier_cyc += 0.5;
  };
  RtkOptions off;
  // A depth the scored order spends on the lowest-scored signals before it reaches the strong one
  // (on the urban drive the slipped signals are past the default depth of 8).
  off.exclusion_depth = 3;
  off.aperture_fit_guided = 0;
  RtkOptions on = off;
  on.aperture_fit_guided = 1;
  Scenario sc_off, sc_on;
  const RunResult r_off = run(sc_off, off, 15, half_cycle);
  const RunResult r_on = run(sc_on, on, 15, half_cycle);
  int fixed_off = 0, fixed_on = 0, found = 0;
  for (size_t k = 0; k < 15; ++k) {
    fixed_off += r_off.sols[k].status == FixStatus::kFixed;
    if (r_on.sols[k].status != FixStatus::kFixed) continue;
    ++fixed_on;
    EXPECT_LT(r_on.err_m[k], 0.05) << "epoch " << k;
    found += has_exclusion(r_on.sols[k].diag, bad, '1', "aperture_w");
  }
  EXPECT_LE(fixed_off, 2);        // the scored order alone: the half cycle blocks the fix
  EXPECT_GE(fixed_on, 12);        // guided: fixed, the slipped signal left out
  EXPECT_GE(found, 12);
}

}  // namespace
}  // namespace ldrn::rtk

namespace ldrn::rtk {
namespace {

// --- Beyond the paper: fix probation (RtkOptions::fix_probation_epochs) ---

// The first fix of a run of fixed epochs carries its position to the next epoch no tighter than
// fix_probation_pos_sigma_m: that epoch's float solution (and so its ILS failure bound) rests on
// its own data as after a reset, not on the fix; from the second fix of the run on the fix's own
// cm-tight state is carried again. Without probation the second epoch's float inherits the fix.
TEST(RtkEngine, FixProbationCarriesTheFirstFixOfARunNoTighterThanAReset) {
  RtkOptions on;
  ASSERT_EQ(on.fix_probation_epochs, 1);  // the default
  RtkOptions off = on;
  off.fix_probation_epochs = 0;  // the paper
  Scenario sc_on, sc_off;
  const RunResult r_on = run(sc_on, on, 4, no_change);
  const RunResult r_off = run(sc_off, off, 4, no_change);
  for (size_t k = 0; k < 4; ++k) {
    ASSERT_EQ(r_on.sols[k].status, FixStatus::kFixed) << "epoch " << k;
    ASSERT_EQ(r_off.sols[k].status, FixStatus::kFixed) << "epoch " << k;
    EXPECT_LT(r_on.err_m[k], 0.01) << "epoch " << k;
    EXPECT_EQ(r_on.sols[k].diag.fix_probation, k == 0) << "epoch " << k;
    EXPECT_FALSE(r_off.sols[k].diag.fix_probation) << "epoch " << k;
    std::printf("epoch %zu: P_f,B on %.3e off %.3e, q2-q1 on %.2f off %.2f\n", k, r_on.sols[k].diag.pf_ils,
                r_off.sols[k].diag.pf_ils, r_on.sols[k].diag.q2 - r_on.sols[k].diag.q1,
                r_off.sols[k].diag.q2 - r_off.sols[k].diag.q1);
  }
  // Epoch 0: both from the reset's prior, the same problem.
  EXPECT_NEAR(r_on.sols[0].diag.pf_ils, r_off.sols[0].diag.pf_ils, 1e-3 * r_off.sols[0].diag.pf_ils);
  // After the reset the velocity is unknown too (reset_vel_sigma_mps), so the fix's tight position
  // shows in the prior one epoch later, once two positions have fixed the velocity: without
  // probation epoch 2's float inherits the fixes of epochs 0 and 1; on probation epoch 0's fix was
  // carried loosely, epoch 2's float is as weak as epoch 1's.
  EXPECT_GT(r_on.sols[2].diag.pf_ils, 100.0 * r_off.sols[2].diag.pf_ils);
  EXPECT_GT(r_on.sols[2].diag.pf_ils, 0.1 * r_on.sols[1].diag.pf_ils);
  // Epoch 3: the run has earned the tight prior (epoch 1's fix was not on probation).
  EXPECT_LT(r_on.sols[3].diag.pf_ils, 100.0 * r_off.sols[3].diag.pf_ils);
  EXPECT_LT(r_on.sols[3].diag.pf_ils, 0.01 * r_on.sols[2].diag.pf_ils);
}

// Fix probation applies to fixes on at least fix_probation_min_bands carrier bands (default 2):
// one epoch of single-band integers needs the last fix's prior, so an L1-only run keeps it; with
// min_bands = 1 the same L1-only fix is on probation.
TEST(RtkEngine, FixProbationLeavesSingleBandFixesTheirPrior) {
  auto l1_only = [](int, gnss::ObsEpoch& e) {
    for (auto& s : e.sats) std::erase_if(s.signals, [](const gnss::SignalObs& o) { return o.sig.band != '1'; });
  };
  RtkOptions opt;
  ASSERT_EQ(opt.fix_probation_min_bands, 2);
  // The difference test passes L1-only one-epoch integers here only with many of them: the
  // scenario's GPS + Galileo L1 DDs, 45 dB-Hz, 2 mm phase.
  Scenario sc_dual, sc_l1, sc_l1_all;
  const RunResult dual = run(sc_dual, opt, 3, no_change);
  const RunResult l1 = run(sc_l1, opt, 3, l1_only);
  RtkOptions all = opt;
  all.fix_probation_min_bands = 1;
  const RunResult l1_all = run(sc_l1_all, all, 3, l1_only);
  ASSERT_EQ(dual.sols[0].status, FixStatus::kFixed);
  ASSERT_EQ(l1.sols[0].status, FixStatus::kFixed);
  ASSERT_EQ(l1_all.sols[0].status, FixStatus::kFixed);
  EXPECT_TRUE(dual.sols[0].diag.fix_probation);
  EXPECT_FALSE(l1.sols[0].diag.fix_probation);
  EXPECT_TRUE(l1_all.sols[0].diag.fix_probation);
  for (size_t k = 1; k < 3; ++k) {
    EXPECT_FALSE(l1.sols[k].diag.fix_probation) << "epoch " << k;
    EXPECT_LT(l1.err_m[k], 0.05) << "epoch " << k;
  }
}

}  // namespace
}  // namespace ldrn::rtk
