#pragma once
// Receiver observations of one epoch: the domain type shared by RINEX, the RTK engine and
// (later) DDS. Absent values are std::nullopt, never NaN or zero sentinels.
#include <cstdint>
#include <optional>
#include <vector>

#include "common/gnss/ids.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::gnss {

struct SignalObs {
  Signal sig;
  std::optional<double> pseudorange_m;
  std::optional<double> carrier_cyc;  // accumulated carrier phase, cycles (RINEX L)
  std::optional<double> doppler_hz;
  std::optional<double> cn0_dbhz;
  std::optional<double> lock_stat;    // s_theta in [-1, 1] where the receiver provides it
  uint8_t lli = 0;                    // RINEX loss-of-lock indicator bits (bit0: slip, bit1: half-cycle)
};

struct SatObs {
  SatId sat;
  std::vector<SignalObs> signals;
  const SignalObs* find(const Signal& s) const {
    for (const auto& o : signals)
      if (o.sig == s) return &o;
    return nullptr;
  }
};

struct ObsEpoch {
  GpsTime time;        // receiver time tag (GPST)
  int flag = 0;        // RINEX epoch flag (0 OK, 1 power failure, ...)
  std::optional<double> rx_clock_offset_s;
  std::vector<SatObs> sats;
  const SatObs* find(const SatId& id) const {
    for (const auto& s : sats)
      if (s.sat == id) return &s;
    return nullptr;
  }
};

}  // namespace ldrn::gnss
