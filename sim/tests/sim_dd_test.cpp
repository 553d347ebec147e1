// Double differences of the simulated observables between rover and stations against the truth
// geometry: the error magnitudes the scenario promises (scenario label: reads the shared nav file).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <array>
#include <map>

#include "common/gnss/constants.hpp"
#include "common/gnss/observation.hpp"
#include "sim/run/run.hpp"

namespace ldrn::sim {
namespace {

std::unique_ptr<World> world(const std::string& name, bool ideal_receiver = false) {
  auto sc = load_scenario("sim/scenarios/" + name + ".toml", LengthMode::kShort);
  EXPECT_TRUE(sc.ok()) << (sc.ok() ? "" : sc.error().message());
  if (!sc) return nullptr;
  if (ideal_receiver) sc->receiver.model = ReceiverModelKind::kIdeal;
  auto w = build_world(*sc, std::nullopt);
  EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message());
  return w ? std::move(*w) : nullptr;
}

const StationInfo* by_role(const World& w, const std::string& role) {
  for (const auto& s : w.stations)
    if (s.spec.role == role) return &s;
  return nullptr;
}

// RMS over epochs and satellites of the double-differenced L1 ionosphere ((code - phase) / 2 of
// the noise-free model, open sky) between the rover and a station, elevation >= 15 deg.
double dd_iono_rms(World& w, const StationInfo& st) {
  const ReceiverModel rm = w.rover_model(), sm = w.station_model(st);
  double sum = 0;
  long n = 0;
  for (double t = 0; t < w.duration_s; t += 10.0) {
    const gnss::GpsTime tt = w.sc.start_time + t;
    const RouteState rs = w.rover_at(t);
    const auto a = w.geo->evaluate(rm, tt, rs.p_enu_m, rs.v_enu_mps, {});
    const auto b = w.geo->evaluate(sm, tt, sm.fixed_enu_m, gnss::Vec3::Zero(), {});
    std::map<gnss::SatId, double> sd;
    std::map<gnss::SatId, double> el;
    for (const auto& x : a)
      if (x.sig.band == '1' && x.el_rad > 15 * gnss::kDegToRad) {
        sd[x.sat] = 0.5 * (x.code_m - x.phase_m);
        el[x.sat] = x.el_rad;
      }
    std::map<gnss::SatId, double> sd2;
    for (const auto& x : b)
      if (sd.count(x.sat) && x.sig.band == '1') sd2[x.sat] = sd[x.sat] - 0.5 * (x.code_m - x.phase_m);
    if (sd2.size() < 2) continue;
    // reference: highest satellite
    gnss::SatId ref = sd2.begin()->first;
    for (const auto& [s, v] : sd2)
      if (el[s] > el[ref]) ref = s;
    for (const auto& [s, v] : sd2) {
      if (s == ref) continue;
      const double dd = v - sd2[ref];
      sum += dd * dd;
      ++n;
    }
  }
  return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

TEST(SimDoubleDifference, IonosphereGrowsWithBaseline) {
  auto w = world("open-sky-drive");
  ASSERT_TRUE(w);
  const StationInfo* m = by_role(*w, "master");
  const StationInfo* a = by_role(*w, "alternate");
  ASSERT_TRUE(m && a);
  const double rm = dd_iono_rms(*w, *m), ra = dd_iono_rms(*w, *a);
  std::printf("DD L1 iono RMS: master (max %.0f m) %.4f m, alternate (max %.0f m) %.4f m\n", m->max_distance_to_route_m,
              rm, a->max_distance_to_route_m, ra);
  EXPECT_LT(m->max_distance_to_route_m, 4000.0);
  EXPECT_NEAR(a->max_distance_to_route_m, 15000.0, 100.0);
  EXPECT_LT(rm, 0.015);
  EXPECT_GT(ra, 0.02);
  EXPECT_LT(ra, 0.12);
  EXPECT_GT(ra, 2.5 * rm);
}

}  // namespace
}  // namespace ldrn::sim

namespace ldrn::sim {
namespace {

// Range from receiver r to satellite s (broadcast ephemeris) at receive time t, Sagnac included.
std::optional<double> broadcast_range(const nav::NavStore& nav, const gnss::SatId& s, const gnss::GpsTime& t,
                                      const gnss::Vec3& r) {
  double tau = 0.075, rho = 0;
  for (int it = 0; it < 3; ++it) {
    auto st = nav.sat_state(s, t - tau);
    if (!st) return std::nullopt;
    rho = (gnss::rotate_earth(st->r_ecef_m, tau) - r).norm();
    tau = rho / gnss::kSpeedOfLight_mps;
  }
  return rho;
}

// The written RINEX files against the truth geometry: DD carrier phase (ambiguity removed by its
// first value) and DD code between rover and master follow DD range to mm/dm level.
TEST(SimDoubleDifference, WrittenObservablesMatchTruthGeometry) {
  // The geometry of what is written, so the ideal receiver: the calibrated one draws the IF
  // receiver's measured unflagged slips and half cycles, a cycle of which in 2 min is 3 cm of RMS
  // here (sim/tests and sim_receiver_test check those draws).
  auto w = world("open-sky-static", true);
  ASSERT_TRUE(w);
  const StationInfo* m = by_role(*w, "master");
  Observer rover(*w->geo, w->sc, w->rover_model(), 1), base(*w->geo, w->sc, w->station_model(*m), 2);
  const gnss::Vec3 rr = w->geo->ecef_from_enu(w->rover_at(0).p_enu_m), rb = m->r_ecef_m;
  const gnss::SatId ref{gnss::System::Gps, 0};
  std::map<gnss::SatId, double> first;
  double s_phase = 0, s_code = 0;
  long n = 0;
  gnss::SatId refsat;
  for (long k = 0; k < w->epochs; k += 5) {
    const gnss::GpsTime t = w->sc.start_time + static_cast<double>(k) / w->sc.output.obs_rate_hz;
    const auto er = rover.step(t, w->rover_at(0).p_enu_m, gnss::Vec3::Zero(), nullptr);
    const auto eb = base.step(t, {}, {}, nullptr);
    if (k == 0) refsat = er.sats.front().sat;
    // single differences of GPS L1 (phase in metres, code, range)
    std::map<gnss::SatId, std::array<double, 3>> sd;
    for (const auto& a : er.sats) {
      if (a.sat.sys != gnss::System::Gps) continue;
      const auto* b = eb.find(a.sat);
      const auto* oa = a.find(gnss::signals::kGpsL1CA);
      const auto* ob = b ? b->find(gnss::signals::kGpsL1CA) : nullptr;
      if (!oa || !ob) continue;
      const auto ra = broadcast_range(w->sky->store(), a.sat, t, rr), rb2 = broadcast_range(w->sky->store(), a.sat, t, rb);
      if (!ra || !rb2) continue;
      const double lam = gnss::signals::kGpsL1CA.wavelength_m();
      sd[a.sat] = {(*oa->carrier_cyc - *ob->carrier_cyc) * lam, *oa->pseudorange_m - *ob->pseudorange_m, *ra - *rb2};
    }
    if (!sd.count(refsat)) continue;
    for (const auto& [s, v] : sd) {
      if (s == refsat) continue;
      const auto& r0 = sd[refsat];
      const double ddp = (v[0] - r0[0]) - (v[2] - r0[2]), ddc = (v[1] - r0[1]) - (v[2] - r0[2]);
      if (!first.count(s)) first[s] = ddp;
      s_phase += (ddp - first[s]) * (ddp - first[s]);
      s_code += ddc * ddc;
      ++n;
    }
  }
  (void)ref;
  ASSERT_GT(n, 100);
  const double rms_phase = std::sqrt(s_phase / static_cast<double>(n)), rms_code = std::sqrt(s_code / static_cast<double>(n));
  std::printf("open-sky-static vs master, GPS L1 DD - DD range: phase change RMS %.4f m, code RMS %.3f m (n=%ld)\n", rms_phase,
              rms_code, n);
  EXPECT_LT(rms_phase, 0.01);  // noise, multipath-free, slowly varying atmosphere/PCV over 2 min
  EXPECT_GT(rms_code, 0.1);    // thermal code noise is there
  EXPECT_LT(rms_code, 1.5);
}

}  // namespace
}  // namespace ldrn::sim
