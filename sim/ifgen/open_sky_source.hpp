#pragma once
// A simple open-sky ChannelSource for tests and the gnss-sdr acceptance run: a static receiver
// at r_rx_ecef_m, satellites from a NavStore, every satellite above the elevation mask seen on the
// line of sight, no atmosphere, no multipath.
//
// For each satellite signal at receive time t_rx (receiver clock = GPST + rx_clock_bias_s):
//   flight time tau: tau = |R(tau) r_sat(t_rx - tau) - r_rx| / c (Sagnac rotation R, 3 iterations)
//   delay_s           = tau - (dt_sv(t_tx) - group_delay(sig)) + rx_clock_bias_s   (= pseudorange / c)
//   carrier_phase_cyc = delay_s * f_carrier       (ambiguity 0; RINEX sign, no ionosphere)
//   doppler_hz        = -(d tau/dt) f_carrier from the satellite velocity and clock drift
//   cn0_dbhz          = cn0_horizon + (cn0_zenith - cn0_horizon) sin(el), or cn0_dbhz_of[sat]
// t_tx in ChannelState is t_rx - delay_s (the satellite-clock transmit time that selects code chip
// and data symbol).
// The record is the store's selection at t_rx (NavStore::select). Where the selection changes,
// two records' orbits and clocks disagree (SBAS GEOs: metres; GPS/Galileo: centimetres to
// decimetres), so delay and Doppler are blended over ±10 s around the change with a smoothstep
// weight h(u) = 3u² − 2u³ (Doppler including the −f·ḣ·(delay_new − delay_old) term): the
// signal stays continuous, as a satellite's is, instead of stepping (a 2 m step made a PLL slip).
#include <map>
#include <optional>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/nav/nav_store.hpp"
#include "sim/channel_state.hpp"

namespace ldrn::sim {

struct OpenSkyOptions {
  gnss::Vec3 r_rx_ecef_m{0, 0, 0};
  double elevation_mask_deg = 10.0;
  // Signals to emit; a satellite gets each signal of its system.
  std::vector<gnss::Signal> signals{gnss::signals::kGpsL1CA, gnss::signals::kGalE1BC, gnss::signals::kSbasL1};
  double cn0_zenith_dbhz = 47.0;
  double cn0_horizon_dbhz = 39.0;
  double rx_clock_bias_s = 0.0;
  std::map<gnss::SatId, double> cn0_dbhz_of;  // these satellites at a fixed C/N0 (every signal; sweeps) ...
  std::optional<gnss::GpsTime> cn0_of_from;   // ... from this receive time on (before: the elevation model)
  std::vector<gnss::SatId> exclude;  // satellites never emitted
  // Fades (a blockage, foliage): the C/N0 of every satellite (or of `sats`) lowered by
  // attenuation_db over receive times [from, to), abrupt edges.
  struct Fade {
    gnss::GpsTime from, to;
    double attenuation_db = 0;
    std::vector<gnss::SatId> sats;  // empty: all
  };
  std::vector<Fade> fades;
  // GPS PRNs without L2C (Block IIR, constellation of 2023): no L2 signal is emitted for them.
  std::vector<int> no_l2c_prns{2, 13, 16, 19, 20, 21, 22};
};

class OpenSkySource : public ChannelSource {
 public:
  OpenSkySource(const nav::NavStore& nav, OpenSkyOptions opt);
  std::vector<ChannelState> channels_at(const gnss::GpsTime& t_rx) const override;
  // Elevation (rad) of a satellite at t_rx, std::nullopt without ephemeris.
  std::optional<double> elevation_rad(const gnss::SatId& sat, const gnss::GpsTime& t_rx) const;

 private:
  const nav::NavStore& nav_;
  OpenSkyOptions opt_;
  std::vector<gnss::SatId> sats_;
};

}  // namespace ldrn::sim
