#pragma once
// Receiver observations of one epoch: the domain type shared by RINEX, the RTK engine and
// (later) DDS. Absent values are std::nullopt, never NaN or zero sentinels.
#include <cstdint>
#include <optional>
#include <vector>

#include "common/gnss/ids.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::gnss {

// RINEX 3.04 loss-of-lock indicator bits (RINEX 3.04 §5.7, Table A3 note): bit 0 "lost lock
// between the previous and the current observation: cycle slip possible"; bit 1 "half-cycle
// ambiguity/slip possible" (the carrier may be off by half a cycle: software that cannot handle
// half cycles skips the observation); bit 2 Galileo BOC tracking of an MBOC signal.
inline constexpr uint8_t kLliLossOfLock = 0x1;
inline constexpr uint8_t kLliHalfCycle = 0x2;
inline constexpr uint8_t kLliBocTracking = 0x4;

// What was removed from the carrier prompt before the carrier loop (the paper's data wipeoff):
// nothing (a Costas loop on a data signal, or a pilot), symbols predicted by the network, symbols
// observed by the network (stations' demodulated or fused decisions), or the receiver's own
// decisions (decision-directed).
enum class Wipeoff : uint8_t { kNone, kPredicted, kObserved, kOwnDecisions };
inline const char* to_string(Wipeoff w) {
  switch (w) {
    case Wipeoff::kNone: return "none";
    case Wipeoff::kPredicted: return "predicted";
    case Wipeoff::kObserved: return "observed";
    case Wipeoff::kOwnDecisions: return "own_decisions";
  }
  return "?";
}

// A software receiver's tracking state at the measurement instant (absent from RINEX and from
// ldrn_v1 messages; the ldrn_v2 observation topics carry it).
struct TrackingFlags {
  // The code measurement came from the coherent (dot-product) DLL discriminator, run while the
  // carrier loop is phase locked (s_theta >= the channel's coherent_lock_min); false: the
  // non-coherent early-minus-late power discriminator (phase trauma or pull-in).
  bool coherent_code = false;
  Wipeoff wipeoff = Wipeoff::kNone;
  bool operator==(const TrackingFlags&) const = default;
};

struct SignalObs {
  Signal sig;
  std::optional<double> pseudorange_m;
  std::optional<double> carrier_cyc;  // accumulated carrier phase, cycles (RINEX L)
  std::optional<double> doppler_hz;
  std::optional<double> cn0_dbhz;
  std::optional<double> lock_stat;    // s_theta in [-1, 1] where the receiver provides it
  // RINEX loss-of-lock indicator bits (kLli*): the loss-of-lock and half-cycle flags. A receiver
  // sets kLliLossOfLock on the first epoch of a signal after (re)acquisition or a half-cycle slip
  // (loss of lock since the previous epoch it published that signal in), and kLliHalfCycle while a
  // Costas loop's half-cycle ambiguity is not resolved by telemetry.
  uint8_t lli = 0;
  std::optional<TrackingFlags> tracking;  // a software receiver's own; nullopt from RINEX / v1
  bool loss_of_lock() const { return (lli & kLliLossOfLock) != 0; }
  bool half_cycle_resolved() const { return (lli & kLliHalfCycle) == 0; }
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
