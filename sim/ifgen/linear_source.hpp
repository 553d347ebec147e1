#pragma once
// A ChannelSource with fixed Doppler per signal (delay changes linearly with time), for unit tests
// and benchmarks that must not depend on an ephemeris file.
#include <vector>

#include "common/gnss/constants.hpp"
#include "sim/channel_state.hpp"

namespace ldrn::sim {

struct LinearSignal {
  gnss::SatId sat;
  gnss::Signal sig;
  double delay0_s = 0.07;   // at t0
  double doppler_hz = 0.0;  // constant
  double cn0_dbhz = 45.0;
};

class LinearSource : public ChannelSource {
 public:
  LinearSource(gnss::GpsTime t0, std::vector<LinearSignal> sigs) : t0_(t0), sigs_(std::move(sigs)) {}
  std::vector<ChannelState> channels_at(const gnss::GpsTime& t_rx) const override {
    std::vector<ChannelState> out;
    out.reserve(sigs_.size());
    const double dt = t_rx - t0_;
    for (const auto& s : sigs_) {
      const double f = s.sig.carrier_hz();
      ChannelState c;
      c.sat = s.sat;
      c.sig = s.sig;
      c.t_rx = t_rx;
      const double delay = s.delay0_s - s.doppler_hz / f * dt;
      c.t_tx = t_rx - delay;
      c.cn0_dbhz = s.cn0_dbhz;
      c.state = PathState::kLineOfSight;
      c.paths.push_back({delay, delay * f, s.doppler_hz, 1.0});
      out.push_back(std::move(c));
    }
    return out;
  }

 private:
  gnss::GpsTime t0_;
  std::vector<LinearSignal> sigs_;
};

}  // namespace ldrn::sim
