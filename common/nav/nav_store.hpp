#pragma once
// A store of broadcast ephemerides keyed by satellite, with selection by time:
// the ephemeris whose reference time is nearest to t, within its validity window, healthy.
#include <map>
#include <optional>
#include <vector>

#include "common/gnss/observation.hpp"
#include "common/nav/ephemeris.hpp"

namespace ldrn::nav {

class NavStore {
 public:
  void add(const Ephemeris& eph);
  void set_klobuchar(const KlobucharCoeffs& k) { klobuchar_ = k; }
  const KlobucharCoeffs& klobuchar() const { return klobuchar_; }

  // Ephemeris to use at time t for sat (nearest toe within the validity window: GPS 2 h +
  // fit, Galileo 4 h, SBAS 360 s). For Galileo prefer I/NAV records (data_sources bit 0/2).
  const Ephemeris* select(const SatId& sat, const GpsTime& t) const;
  // Satellite state at transmit time t_tx (GPST), std::nullopt without a usable ephemeris.
  std::optional<SatState> sat_state(const SatId& sat, const GpsTime& t_tx) const;
  size_t size() const;
  std::vector<SatId> satellites() const;

 private:
  std::map<SatId, std::vector<Ephemeris>> by_sat_;
  KlobucharCoeffs klobuchar_;
};

// Satellite state from one ephemeris (pure functions).
SatState kepler_state(const KeplerEph& e, const GpsTime& t_tx);   // IS-GPS-200 Table 20-IV
SatState sbas_state(const SbasGeoEph& e, const GpsTime& t_tx);    // RTCA DO-229 A.4.4.11
// Group delay to add to the satellite clock correction for this signal, seconds
// (IS-GPS-200 20.3.3.3.3.2: L1 C/A uses TGD, L2 uses gamma*TGD; Galileo E1 BGD).
double group_delay_s(const Ephemeris& e, const gnss::Signal& sig);

}  // namespace ldrn::nav
