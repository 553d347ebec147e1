// The observation-level simulator plays the calibrated receiver (issue 10): on the urban-core
// drive, the re-acquisition delays after every return of a signal and the half-cycle (LLI bit 1)
// times are distributed as the calibration file says, and a station's code and phase noise has
// the file's sigma(C/N0); tolerances from the sample size (DKW for the distributions, the
// chi-square spread of a variance). The ideal receiver is still there when asked for.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unistd.h>

#include "sim/receiver_model/receiver_calibration.hpp"
#include "sim/run/run.hpp"

namespace ldrn::sim {
namespace {

namespace fs = std::filesystem;

double dkw_eps(size_t n, double alpha = 1e-4) { return std::sqrt(std::log(2.0 / alpha) / (2.0 * static_cast<double>(n))); }

// Short delays so that most returns are observed in full; no slips (the noise test needs fixed
// integers); a half cycle on every Costas family.
std::string test_calibration_file() {
  ReceiverCalibration c;
  c.scenario = "test";
  for (SignalKind f : {SignalKind::kGpsL1CA, SignalKind::kGpsL2C, SignalKind::kGalE1, SignalKind::kSbasL1}) {
    FamilyCalibration r;
    r.family = f;
    r.integration_s = 0.01;
    r.code_lock_delay_s.q = {0.0, 0.1, 0.3, 0.5, 0.9, 1.3};
    r.half_cycle_s.q = pilot_tracked(f) ? std::vector<double>{0, 0} : std::vector<double>{0, 0.3, 0.5, 0.8, 1.2};
    r.full_cycle_lock_delay_s = r.code_lock_delay_s;
    r.code_m = {3000, 5e5};
    r.phase_cyc = {2e-3, 2};
    c.rows.push_back(r);
  }
  const fs::path p = fs::temp_directory_path() / ("ldrn_sim_receiver_test_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(p) << format_receiver_calibration(c, {"test calibration"});
  return p.string();
}

// Slips at 0.01/s at every C/N0, all of them half cycles, never flagged by the row itself (no
// slip_flag_* keys): what the polarity check of the receiver's telemetry flags.
std::string half_slip_calibration_file() {
  ReceiverCalibration c;
  c.scenario = "test";
  for (SignalKind f : {SignalKind::kGpsL1CA, SignalKind::kGpsL2C, SignalKind::kGalE1, SignalKind::kSbasL1}) {
    FamilyCalibration r;
    r.family = f;
    r.integration_s = 0.01;
    r.code_lock_delay_s.q = {0.0, 0.0};
    r.half_cycle_s.q = {0, 0};
    r.full_cycle_lock_delay_s = r.code_lock_delay_s;
    r.code_m = {3000, 5e5};
    r.phase_cyc = {1e-6, 0};
    r.slips = {SlipBin{0, 100, 100, 1}};
    r.half_cycle_slip_share = 1;
    c.rows.push_back(r);
  }
  const fs::path p = fs::temp_directory_path() / ("ldrn_sim_receiver_test_half_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(p) << format_receiver_calibration(c, {"test calibration: half-cycle slips"});
  return p.string();
}

std::unique_ptr<World> urban(ReceiverModelKind model, const std::string& cal_file) {
  std::ifstream f("sim/scenarios/urban-core-drive.toml");
  std::stringstream ss;
  ss << f.rdbuf();
  auto sc = parse_scenario(ss.str(), "sim/scenarios/urban-core-drive.toml", LengthMode::kShort);
  if (!sc) {
    ADD_FAILURE() << sc.error().message();
    return nullptr;
  }
  sc->receiver.model = model;
  sc->receiver.calibration_file = cal_file;
  // The test files' rows are of the default-constructed mode (no wipeoff, scalar fixed: Costas
  // on every data signal); the scenario's rover runs the wiped vector receiver now.
  sc->receiver.rover_wipeoff = WipeoffMode::kNone;
  sc->receiver.rover_carrier = CarrierTracking::kScalarFixed;
  auto w = build_world(*sc, std::nullopt);
  if (!w) {
    ADD_FAILURE() << w.error().message();
    return nullptr;
  }
  return std::move(*w);
}

struct Returns {
  std::vector<double> delay_s;       // return -> first output, of returns present long enough
  std::vector<double> half_cycle_s;  // first output -> first output without LLI bit 1 (Costas families)
  long lli_half_epochs = 0, pilot_lli_half_epochs = 0;
};

// The rover over the route: per signal, the returns (present again after absent) and what the
// receiver output after them.
Returns rover_returns(World& w, double min_present_s, uint64_t observer_seed) {
  Observer rover(*w.geo, w.sc, w.rover_model(), observer_seed);
  const double dt = 1.0 / w.sc.output.obs_rate_hz;
  struct Sig {
    bool present = false, seen = false, counting = false, half_counting = false, half_open = false;
    double since = 0, present_for = 0, half = 0, arc_age = 0;
    double delay = -1;
  };
  std::map<std::pair<int, char>, Sig> st;
  std::vector<std::pair<double, double>> pending;  // (delay, present run) of finished returns
  Returns out;
  std::vector<VisibilityRow> rows;
  for (long k = 0; k < w.epochs; ++k) {
    const double t = static_cast<double>(k) * dt;
    const RouteState rs = w.rover_at(t);
    rows.clear();
    const gnss::ObsEpoch ep = rover.step(w.sc.start_time + t, rs.p_enu_m, rs.v_enu_mps, &rows);
    for (const auto& r : rows) {
      Sig& s = st[{r.sat.index(), r.sig.band}];
      const bool present = r.cn0_dbhz > 0;
      const gnss::SatObs* so = ep.find(r.sat);
      const gnss::SignalObs* o = so ? so->find(r.sig) : nullptr;
      const bool pilot = pilot_tracked(family_of(r.sig));
      if (o && (o->lli & 2)) ++(pilot ? out.pilot_lli_half_epochs : out.lli_half_epochs);
      // half cycle after a return's lock: kept only for arcs that last min_present_s after the
      // lock (independent of the half-cycle time, so no censoring bias)
      if (s.half_counting) {
        if (!o) {
          s.half_counting = false;  // the arc ended first: left out
        } else {
          s.arc_age += dt;
          if ((o->lli & 2) && s.half_open) s.half += dt;
          else s.half_open = false;
          if (s.arc_age >= min_present_s - 1e-9) {
            if (!s.half_open) out.half_cycle_s.push_back(s.half);
            s.half_counting = false;
          }
        }
      }
      if (present && !s.present && s.seen && k > 0) {  // a return
        s.counting = true;
        s.since = 0;
        s.present_for = 0;
        s.delay = -1;
      } else if (present && s.counting) {
        s.since += dt;
        s.present_for += dt;
      }
      if (s.counting && s.delay < 0 && r.tracked) {
        s.delay = s.since;
        if (!pilot && o) {
          s.half_counting = true;
          s.half_open = (o->lli & 2) != 0;
          s.half = s.half_open ? dt : 0.0;
          s.arc_age = 0;
        }
      }
      if (s.counting && (!present || k + 1 == w.epochs)) {
        if (s.present_for >= min_present_s && s.delay >= 0) out.delay_s.push_back(s.delay);
        s.counting = false;
      }
      if (s.counting && s.delay >= 0 && s.present_for >= min_present_s) {
        out.delay_s.push_back(s.delay);
        s.counting = false;
      }
      s.present = present;
      s.seen = s.seen || present;
    }
  }
  return out;
}

// Empirical CDF against the file's at the epoch grid (the simulator outputs at the first epoch
// at or after the drawn time, so P(observed <= k dt) = F(k dt) exactly).
void expect_cdf_on_grid(const std::vector<double>& v, const QuantileTable& q, double dt, double top_s, const char* what) {
  ASSERT_GT(v.size(), 100u) << what;
  const double eps = dkw_eps(v.size());
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  for (double x = 0; x <= top_s + 1e-9; x += dt) {
    const double emp = static_cast<double>(std::upper_bound(s.begin(), s.end(), x + 1e-6) - s.begin()) / static_cast<double>(s.size());
    EXPECT_NEAR(emp, q.cdf(x + 1e-9), eps) << what << " at " << x << " s (n " << s.size() << ")";
  }
  std::printf("%s: n %zu, DKW tolerance %.3f\n", what, v.size(), eps);
}

TEST(SimReceiver, ReacquisitionAndHalfCyclesFollowTheCalibration) {
  const std::string cal = test_calibration_file();
  auto w = urban(ReceiverModelKind::kCalibrated, cal);
  ASSERT_TRUE(w);
  // the route's returns with independent receiver draws (observer seeds 1..12)
  Returns r;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    const Returns x = rover_returns(*w, 1.4, seed);
    r.delay_s.insert(r.delay_s.end(), x.delay_s.begin(), x.delay_s.end());
    r.half_cycle_s.insert(r.half_cycle_s.end(), x.half_cycle_s.begin(), x.half_cycle_s.end());
    r.lli_half_epochs += x.lli_half_epochs;
    r.pilot_lli_half_epochs += x.pilot_lli_half_epochs;
  }
  auto file = load_receiver_calibration(cal);
  ASSERT_TRUE(file.ok());
  const FamilyCalibration* l1 = file->find(SignalKind::kGpsL1CA, WipeoffMode::kNone);
  expect_cdf_on_grid(r.delay_s, l1->code_lock_delay_s, 0.2, 1.4, "re-acquisition delay");
  expect_cdf_on_grid(r.half_cycle_s, l1->half_cycle_s, 0.2, 1.4, "half cycle (LLI bit 1) time");
  EXPECT_GT(r.lli_half_epochs, 0);
  EXPECT_EQ(r.pilot_lli_half_epochs, 0);  // the file gives the pilot families none
  fs::remove(cal);
}

TEST(SimReceiver, IdealReceiverOutputsAtOnceWithoutHalfCycles) {
  auto w = urban(ReceiverModelKind::kIdeal, "unused");
  ASSERT_TRUE(w);
  const Returns r = rover_returns(*w, 0.4, 99);
  ASSERT_GT(r.delay_s.size(), 20u);
  for (double d : r.delay_s) EXPECT_EQ(d, 0.0);  // reacquisition_s 0.2: the first epoch present
  EXPECT_EQ(r.lli_half_epochs, 0);
}

// A station (no multipath, no blockage): code and phase residuals against the noise-free model,
// divided by the file's sigma at the output C/N0, have unit variance.
TEST(SimReceiver, StationNoiseHasTheFileSigma) {
  const std::string cal = test_calibration_file();
  auto w = urban(ReceiverModelKind::kCalibrated, cal);
  ASSERT_TRUE(w);
  const StationInfo& m = w->master();
  const ReceiverModel model = w->station_model(m);
  Observer obs(*w->geo, w->sc, model, 5);
  std::map<std::pair<int, char>, double> amb;
  double zc2 = 0, zp2 = 0;
  long n = 0;
  for (long k = 0; k < w->epochs; k += 2) {
    const gnss::GpsTime t = w->sc.start_time + static_cast<double>(k) / w->sc.output.obs_rate_hz;
    const gnss::ObsEpoch ep = obs.step(t, {}, {}, nullptr);
    for (const auto& e : obs.take_lock_events()) amb[{e.sat.index(), e.sig.band}] = e.ambiguity_cyc;
    const ClockState clk = obs.clock();
    for (const auto& g : w->geo->evaluate(model, t - clk.bias_s, model.fixed_enu_m, gnss::Vec3::Zero(), clk)) {
      const gnss::SatObs* so = ep.find(g.sat);
      const gnss::SignalObs* o = so ? so->find(g.sig) : nullptr;
      if (!o) continue;
      const double sc = w->station_behaviour->code_sigma_m(g.sig, *o->cn0_dbhz);
      const double sp = w->station_behaviour->phase_sigma_cyc(g.sig, *o->cn0_dbhz);
      const double zc = (*o->pseudorange_m - g.code_m) / sc;
      const double zp = (*o->carrier_cyc - g.phase_m / g.lambda_m - amb.at({g.sat.index(), g.sig.band})) / sp;
      zc2 += zc * zc;
      zp2 += zp * zp;
      ++n;
    }
  }
  ASSERT_GT(n, 1000);
  const double tol = 5 * std::sqrt(2.0 / static_cast<double>(n));  // chi-square: var of mean z^2 is 2/n
  std::printf("station noise: n %ld, mean z^2 code %.4f phase %.4f (tolerance %.4f)\n", n, zc2 / static_cast<double>(n), zp2 / static_cast<double>(n), tol);
  EXPECT_NEAR(zc2 / static_cast<double>(n), 1.0, tol);
  EXPECT_NEAR(zp2 / static_cast<double>(n), 1.0, tol);
  fs::remove(cal);
}

// A station's unflagged half-cycle slips: with the telemetry polarity check each lasts at most
// two frames of its family (ReceiverBehaviour::polarity_flag_delay_s) and ends with LLI bit 0 and
// the carrier back on a whole cycle; without it (half_cycle_polarity_flag = false, the files
// before) some last longer. The state is read off the carrier against the noise-free model.
TEST(SimReceiver, StationHalfCycleSlipsEndAtTheNextWholeFrame) {
  const std::string cal = half_slip_calibration_file();
  for (bool flag : {true, false}) {
    auto w = urban(ReceiverModelKind::kCalibrated, cal);
    ASSERT_TRUE(w);
    w->sc.receiver.half_cycle_polarity_flag = flag;
    auto sb = ReceiverBehaviour::calibrated(w->calibration, w->sc.receiver.station_mode(), w->sc.sky.signals, cal);
    ASSERT_TRUE(sb.ok());
    sb->set_polarity_flag(flag);
    w->station_behaviour = std::move(*sb);
    const ReceiverModel model = w->station_model(w->master());
    Observer obs(*w->geo, w->sc, model, 5);
    std::map<std::pair<int, char>, double> base;  // the integer of the arc's lock
    std::map<std::pair<int, char>, double> half_since;
    double longest_over_frames = 0;  // longest half-cycle run / (2 T_f)
    long halves = 0, flagged_ends = 0;
    const double dt = 1.0 / w->sc.output.obs_rate_hz;
    for (long k = 0; k < w->epochs; ++k) {
      const gnss::GpsTime t = w->sc.start_time + static_cast<double>(k) * dt;
      const gnss::ObsEpoch ep = obs.step(t, {}, {}, nullptr);
      (void)obs.take_lock_events();
      const ClockState clk = obs.clock();
      for (const auto& g : w->geo->evaluate(model, t - clk.bias_s, model.fixed_enu_m, gnss::Vec3::Zero(), clk)) {
        const gnss::SatObs* so = ep.find(g.sat);
        const gnss::SignalObs* o = so ? so->find(g.sig) : nullptr;
        if (!o) continue;
        const auto key = std::make_pair(g.sat.index(), g.sig.band);
        const double x = *o->carrier_cyc - g.phase_m / g.lambda_m;
        const double f = std::abs(x - std::round(x));
        const double T = ReceiverBehaviour::frame_period_s(family_of(g.sig));
        const auto it = half_since.find(key);
        if (f > 0.25) {
          if (it == half_since.end()) {
            half_since[key] = 0;
            ++halves;
          } else {
            it->second += dt;
            longest_over_frames = std::max(longest_over_frames, it->second / (2 * T));
          }
        } else if (it != half_since.end()) {
          if (o->lli & 1) ++flagged_ends;
          half_since.erase(it);
        }
      }
    }
    std::printf("polarity flag %d: %ld half-cycle states, %ld ended with LLI, longest %.2f x two frames\n", flag, halves,
                flagged_ends, longest_over_frames);
    ASSERT_GT(halves, 20);
    if (flag) {
      EXPECT_LE(longest_over_frames, 1.0 + 1e-6);
      // the others: a second half cycle first (about 1 - exp(-0.01 x 9 s) of them), or the data ended
      EXPECT_GE(flagged_ends, halves * 3 / 4);
    } else {
      EXPECT_GT(longest_over_frames, 1.0);
    }
  }
  fs::remove(cal);
}


// A receiver without carrier phase on weak signals ([receiver] rover_phase_min_cn0_dbhz, a u-blox
// F9P-class receiver in a street): below the threshold the rover's phase is left out and its code
// and Doppler are those of the same receiver without the gate (same draws); the phase comes back
// rover_phase_relock_s after the C/N0 is above the threshold again, with LLI loss of lock. Off (0),
// every output signal has its phase.
TEST(SimReceiver, RoverWithoutPhaseBelowItsThresholdKeepsCodeAndDopplerAndRelocks) {
  const std::string cal = test_calibration_file();
  auto w0 = urban(ReceiverModelKind::kCalibrated, cal), w1 = urban(ReceiverModelKind::kCalibrated, cal);
  ASSERT_TRUE(w0 && w1);
  const double thr = 38.0, relock = 1.0;
  w1->sc.receiver.rover_phase_min_cn0_dbhz = thr;
  w1->sc.receiver.rover_phase_relock_s = relock;
  Observer off(*w0->geo, w0->sc, w0->rover_model(), 7), on(*w1->geo, w1->sc, w1->rover_model(), 7);
  const double dt = 1.0 / w0->sc.output.obs_rate_hz;
  std::map<std::pair<int, char>, int> above_without;  // epochs with C/N0 >= thr and no phase, in a row
  long outputs = 0, without_phase = 0, relocks = 0, off_without_phase = 0;
  for (long k = 0; k < w0->epochs; ++k) {
    const double t = static_cast<double>(k) * dt;
    const RouteState rs = w0->rover_at(t);
    const gnss::ObsEpoch a = off.step(w0->sc.start_time + t, rs.p_enu_m, rs.v_enu_mps, nullptr);
    const gnss::ObsEpoch b = on.step(w1->sc.start_time + t, rs.p_enu_m, rs.v_enu_mps, nullptr);
    ASSERT_EQ(a.sats.size(), b.sats.size()) << "epoch " << k;
    // a signal not output this epoch starts again at its next lock (a new lock has its phase)
    std::erase_if(above_without, [&](const auto& kv) {
      const gnss::SatObs* so = nullptr;
      for (const auto& sat : b.sats)
        if (sat.sat.index() == kv.first.first) so = &sat;
      if (!so) return true;
      for (const auto& o : so->signals)
        if (o.sig.band == kv.first.second) return false;
      return true;
    });
    for (size_t i = 0; i < a.sats.size(); ++i) {
      ASSERT_EQ(a.sats[i].sat, b.sats[i].sat);
      ASSERT_EQ(a.sats[i].signals.size(), b.sats[i].signals.size());
      for (size_t j = 0; j < a.sats[i].signals.size(); ++j) {
        const auto& x = a.sats[i].signals[j];
        const auto& y = b.sats[i].signals[j];
        ++outputs;
        if (!x.carrier_cyc) ++off_without_phase;
        EXPECT_EQ(x.pseudorange_m, y.pseudorange_m);
        EXPECT_EQ(x.doppler_hz, y.doppler_hz);
        EXPECT_EQ(x.cn0_dbhz, y.cn0_dbhz);
        const auto key = std::make_pair(b.sats[i].sat.index(), y.sig.band);
        if (*y.cn0_dbhz < thr) {
          EXPECT_FALSE(y.carrier_cyc) << "epoch " << k;
          ++without_phase;
          above_without[key] = 0;
          continue;
        }
        if (!y.carrier_cyc) {
          ++without_phase;
          ++above_without[key];
          EXPECT_LT(above_without[key] * dt, relock + 1e-9) << "epoch " << k;  // back within relock_s
          continue;
        }
        const auto it = above_without.find(key);
        if (it != above_without.end()) {  // the phase is back: a new lock, after relock_s above
          EXPECT_TRUE(y.lli & 1) << "epoch " << k;
          EXPECT_GE((it->second + 1) * dt, relock - 1e-9) << "epoch " << k;
          ++relocks;
          above_without.erase(it);
        }
      }
    }
  }
  std::printf("%ld signal epochs, %ld without phase at %.0f dB-Hz, %ld re-locks\n", outputs, without_phase, thr, relocks);
  EXPECT_EQ(off_without_phase, 0);
  EXPECT_GT(without_phase, outputs / 20);
  EXPECT_GT(relocks, 10);
  fs::remove(cal);
}

}  // namespace
}  // namespace ldrn::sim
