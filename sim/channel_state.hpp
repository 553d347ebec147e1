#pragma once
// The contract between the scenario/propagation model (sim/scenario, sim/channel) and the IF
// signal generator (sim/ifgen): what one receiver antenna sees of one satellite signal at one
// instant. The scenario produces these at any time t (it interpolates its own tracks); the IF
// generator samples them every millisecond or so and synthesises samples in between.
#include <vector>

#include "common/gnss/ids.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::sim {

enum class PathState { kLineOfSight, kReflectedOnly, kBlocked };

struct SignalPath {
  double delay_s = 0;          // total signal delay (geometric + clocks + atmosphere + path excess), s
  double carrier_phase_cyc = 0;  // carrier phase of the received replica, cycles (RINEX sign: grows with range)
  double doppler_hz = 0;       // −d(range)/dt / λ incl. receiver clock drift
  double amplitude = 0;        // relative to the direct path at the given C/N0 (1 = direct)
};

struct ChannelState {
  gnss::SatId sat;
  gnss::Signal sig;            // e.g. kGpsL1CA, kGalE1BC (data+pilot), kSbasL1, kGpsL2CML
  gnss::GpsTime t_rx;          // receiver time of validity (GPST)
  gnss::GpsTime t_tx;          // transmit time of the direct path (GPST): selects code chip and data symbol
  double cn0_dbhz = 0;         // of the direct path (or of the strongest path if reflected only)
  PathState state = PathState::kBlocked;
  std::vector<SignalPath> paths;  // [0] direct (absent when blocked or reflected only), then reflections
};

// Something that can tell the IF generator what an antenna receives at time t.
class ChannelSource {
 public:
  virtual ~ChannelSource() = default;
  virtual std::vector<ChannelState> channels_at(const gnss::GpsTime& t_rx) const = 0;
};

}  // namespace ldrn::sim
