// An SBAS channel pushed onto its Costas false lock on simulated IF (sim/ifgen, open sky): the
// GEO's carrier steps by +250 Hz = 1/(2 T_a) of the 2 ms Costas loop once the receiver tracks and
// dates it, which the loop cannot see. Without the false-lock detector the receiver keeps
// publishing that GEO 250 Hz off, its phase drifting 250 cycles/s, with no LLI (the defect seen
// on the stations and the rover, docs/receiver.md "Costas false frequency lock"); with it the
// channel is stepped back within the derived delay, counted in the diagnostics, and the first
// epoch after the correction carries LLI loss of lock (and the half cycle unresolved until the
// next message).
#include <gtest/gtest.h>

#include "tests/receiver/receiver_sim_util.hpp"

namespace ldrn::receiver_test {
namespace {

// The open sky with one satellite's carrier stepped by step_hz from t_step on (phase continuous;
// the RINEX sign: the phase falls at +Doppler).
class SteppedSource : public sim::ChannelSource {
 public:
  SteppedSource(const sim::ChannelSource& base, gnss::SatId sat, GpsTime t_step, double step_hz)
      : base_(base), sat_(sat), t_step_(t_step), step_hz_(step_hz) {}
  std::vector<sim::ChannelState> channels_at(const GpsTime& t_rx) const override {
    auto v = base_.channels_at(t_rx);
    const double dt = t_rx - t_step_;
    if (dt > 0)
      for (auto& cs : v)
        if (cs.sat == sat_)
          for (auto& p : cs.paths) {
            p.carrier_phase_cyc -= step_hz_ * dt;
            p.doppler_hz += step_hz_;
          }
    return v;
  }

 private:
  const sim::ChannelSource& base_;
  gnss::SatId sat_;
  GpsTime t_step_;
  double step_hz_;
};

struct AliasRun {
  std::vector<gnss::ObsEpoch> epochs;
  sdr::ReceiverDiagnostics diag;
};

AliasRun run(const nav::NavStore& nav, const gnss::SatId& geo, double t_step_s, double dur_s, bool detector, uint64_t seed) {
  const SimBand band{gnss::kFreqL1_hz, {gnss::signals::kGpsL1CA, gnss::signals::kSbasL1}, {}, {}};
  const sim::OpenSkySource sky_src(nav, sky(band));
  const SteppedSource src(sky_src, geo, kStart + t_step_s, 250.0);
  sim::IfOptions io;
  io.sample_rate_hz = kFs;
  io.noise_seed = seed;
  sim::IfGenerator gen(src, nav, io, kStart, dur_s);
  sdr::ReceiverOptions ro;
  ro.max_channels_per_band = 16;
  for (const auto& sat : nav.satellites())
    if (sat.sys == gnss::System::Sbas) ro.sbas_prns.push_back(sat.prn);
  ro.signals = band.signals;
  ro.position_ecef_m = station();
  ro.channel.false_lock.enabled = detector;
  auto rx = sdr::Receiver::create({sdr::BandConfig{kFs, gnss::kFreqL1_hz, kStart}}, ro);
  EXPECT_TRUE(rx.ok());
  if (!rx) return {};
  (*rx)->add_assistance(only_system(nav, gnss::System::Gps));
  AliasRun r;
  std::vector<int8_t> iq;
  std::vector<std::complex<int16_t>> block;
  int64_t index = 0;
  const int blocks_ms = static_cast<int>(dur_s * 1000);
  for (int ms = 0; ms < blocks_ms; ms += 20) {
    block.clear();
    for (int k = 0; k < 20 && ms + k < blocks_ms; ++k) {
      gen.next_block(iq);
      for (size_t i = 0; i + 1 < iq.size(); i += 2) block.emplace_back(iq[i], iq[i + 1]);
    }
    EXPECT_TRUE((*rx)->push(0, index, block).ok());
    index += static_cast<int64_t>(block.size());
    for (auto& e : (*rx)->take_epochs()) r.epochs.push_back(std::move(e));
  }
  r.diag = (*rx)->diagnostics();
  return r;
}

// (time from the start, Doppler error against the true Doppler, LLI) of the GEO's epochs.
struct GeoObs {
  double t_s;
  double doppler_err_hz;
  uint8_t lli;
};
std::vector<GeoObs> geo_obs(const AliasRun& r, const nav::NavStore& nav, const gnss::SatId& geo, double t_step_s) {
  const sim::OpenSkySource sky_src(nav, sky(SimBand{gnss::kFreqL1_hz, {gnss::signals::kSbasL1}, {}, {}}));
  std::vector<GeoObs> v;
  for (const auto& e : r.epochs) {
    const auto* so = e.find(geo);
    const auto* o = so ? so->find(gnss::signals::kSbasL1) : nullptr;
    if (!o || !o->doppler_hz) continue;
    const double t = e.time - kStart;
    const auto tr = truth_at(sky_src, e.time);
    if (!tr.count(geo) || tr.at(geo).paths.empty()) continue;
    const double truth = tr.at(geo).paths[0].doppler_hz + (t > t_step_s ? 250.0 : 0.0);
    v.push_back({t, *o->doppler_hz - truth, o->lli});
  }
  return v;
}

TEST(ReceiverSimSbasFalseLock, AliasedGeoIsCorrectedAndFlaggedOnlyWithTheDetector) {
  const nav::NavStore& nav = bundled_nav_cached();
  const uint64_t seed = 31;
  std::printf("noise seed %llu\n", static_cast<unsigned long long>(seed));
  // The highest simulated GEO at its simulated C/N0.
  const sim::OpenSkySource sky_src(nav, sky(SimBand{gnss::kFreqL1_hz, {gnss::signals::kSbasL1}, {}, {}}));
  std::optional<gnss::SatId> geo;
  double best = 0;
  for (const auto& [sat, cs] : truth_at(sky_src, kStart + 10.0))
    if (sat.sys == gnss::System::Sbas && cs.cn0_dbhz > best) geo = sat, best = cs.cn0_dbhz;
  ASSERT_TRUE(geo);
  const double t_step = 12.0, dur = 15.5;
  std::printf("%s at %.1f dB-Hz: carrier +250 Hz at %.1f s\n", geo->to_string().c_str(), best, t_step);

  const AliasRun off = run(nav, *geo, t_step, dur, false, seed);
  const auto vo = geo_obs(off, nav, *geo, t_step);
  int before = 0, aliased = 0, flagged_after = 0;
  for (const auto& x : vo) {
    if (x.t_s < t_step - 0.1) before += std::abs(x.doppler_err_hz) < 15.0;
    if (x.t_s > t_step + 0.5) {
      aliased += std::abs(x.doppler_err_hz + 250.0) < 15.0;
      flagged_after += (x.lli & gnss::kLliLossOfLock) != 0;
    }
  }
  std::printf("without the detector: %d epochs locked before, %d on the alias after, %d with LLI after\n", before, aliased,
              flagged_after);
  ASSERT_GE(before, 5);   // tracked and published before the step
  EXPECT_GE(aliased, 10); // 250 Hz off from the step to the end
  EXPECT_EQ(flagged_after, 0);
  EXPECT_EQ(off.diag.false_locks, 0);

  const AliasRun on = run(nav, *geo, t_step, dur, true, seed);
  EXPECT_EQ(on.diag.false_locks, 1);
  EXPECT_EQ(on.diag.false_locks_by_signal.count(geo->to_string() + ":1C"), 1u);
  const auto vn = geo_obs(on, nav, *geo, t_step);
  std::optional<double> t_lli;
  int locked_after = 0, late = 0;
  for (const auto& x : vn) {
    if (x.t_s > t_step && (x.lli & gnss::kLliLossOfLock) && !t_lli) t_lli = x.t_s;
    if (t_lli && x.t_s > *t_lli) {
      ++late;
      locked_after += std::abs(x.doppler_err_hz) < 15.0;
    }
  }
  ASSERT_TRUE(t_lli) << "no LLI after the step";
  std::printf("with the detector: LLI at %.1f s (%.2f s after the step), %d of %d later epochs on the signal\n", *t_lli,
              *t_lli - t_step, locked_after, late);
  EXPECT_LT(*t_lli - t_step, 0.15 + 0.2);  // 50 intervals at 45 dB-Hz, the next 5 Hz epoch
  EXPECT_GE(late, 5);
  EXPECT_EQ(locked_after, late);
  // Every epoch on the alias before the correction: at most the detection delay's.
  int unflagged_aliased = 0;
  for (const auto& x : vn)
    if (x.t_s > t_step && x.t_s < *t_lli) unflagged_aliased += std::abs(x.doppler_err_hz + 250.0) < 15.0;
  std::printf("epochs published on the alias before the correction: %d\n", unflagged_aliased);
  EXPECT_LE(unflagged_aliased, 1);
}

}  // namespace
}  // namespace ldrn::receiver_test
