#pragma once
// A store of broadcast ephemerides keyed by satellite, with selection by time:
// the ephemeris whose reference time is nearest to t, within its validity window, healthy.
#include <array>
#include <optional>
#include <vector>

#include "common/gnss/observation.hpp"
#include "common/nav/ephemeris.hpp"

namespace ldrn::nav {

// Validity windows around the reference time (toe / t0).
inline constexpr double kGpsMinWindow_s = 7200.0;   // |t - toe| <= max(2 h, fit interval / 2)
inline constexpr double kGalWindow_s = 4.0 * 3600;  // |t - toe| <= 4 h
inline constexpr double kSbasWindow_s = 360.0;      // |t - t0| <= 360 s

class NavStore {
 public:
  // Inserts keeping each satellite's records sorted by reference time. A record with the same
  // satellite, reference time and issue of data (and, for Galileo, the same I/NAV-F/NAV kind)
  // replaces the stored one. Returns false (and stores nothing) for a satellite number outside
  // the dense index range of gnss::SatId::index().
  bool add(const Ephemeris& eph);
  void set_klobuchar(const KlobucharCoeffs& k) { klobuchar_ = k; }
  const KlobucharCoeffs& klobuchar() const { return klobuchar_; }

  // Ephemeris to use at time t for sat (nearest toe within the validity window: GPS 2 h or half
  // the fit interval, Galileo 4 h, SBAS 360 s). For Galileo prefer I/NAV records (data_sources
  // bit 0/2) over F/NAV at any distance within the window. Unhealthy records (is_healthy) are
  // ignored unless include_unhealthy. O(log n + k), no allocation.
  const Ephemeris* select(const SatId& sat, const GpsTime& t, bool include_unhealthy = false) const;
  // Satellite state at transmit time t_tx (GPST), std::nullopt without a usable (healthy)
  // ephemeris. No allocation.
  std::optional<SatState> sat_state(const SatId& sat, const GpsTime& t_tx) const;
  size_t size() const;
  std::vector<SatId> satellites() const;
  // All stored records of one satellite, sorted by reference time.
  const std::vector<Ephemeris>& records(const SatId& sat) const;

 private:
  struct PerSat {
    std::vector<Ephemeris> list;  // sorted by reference_time
    double max_window_s = 0.0;    // largest validity window among list
  };
  std::array<PerSat, gnss::kMaxSatIndex> by_sat_{};
  KlobucharCoeffs klobuchar_;
};

// Helpers on either ephemeris kind.
SatId sat_of(const Ephemeris& e);
GpsTime reference_time(const Ephemeris& e);     // toe (Kepler) or t0 (SBAS)
double validity_window_s(const Ephemeris& e);    // half-width of the validity window
// GPS: health == 0. Galileo: the health bits (DVS/HS) of the signals the record was decoded
// from are zero (I/NAV: E1-B bits 0-2 and E5b bits 6-8; F/NAV: E5a bits 3-5) and SISA is not
// NAPA (accuracy_m >= 0). SBAS: MT17 health bits 0-3 zero and bit 5 (URA index 15) clear.
bool is_healthy(const Ephemeris& e);

// Satellite state from one ephemeris (pure functions).
// IS-GPS-200 Table 20-IV (GPS, mu = kMuGps, F = kRelF) and Galileo OS SIS ICD 5.1.1 (mu = kMuGal,
// F = kRelFGal). Velocity is the analytic time derivative of the same equations; clock_s is
// af0 + af1 dt + af2 dt^2 + F e sqrt(A) sin(E_k), dt = t_tx - toc; clock_drift_sps its derivative.
SatState kepler_state(const KeplerEph& e, const GpsTime& t_tx);
// RTCA DO-229 A.4.4.11: r = r0 + v0 dt + a dt^2/2, v = v0 + a dt, clock = agf0 + agf1 dt.
SatState sbas_state(const SbasGeoEph& e, const GpsTime& t_tx);
SatState ephemeris_state(const Ephemeris& e, const GpsTime& t_tx);

// Group delay of signal sig, seconds, to SUBTRACT from SatState::clock_s:
//   dt_sv(sig) = clock_s - group_delay_s(e, sig).
// GPS (IS-GPS-200 20.3.3.3.3.2): L1 C/A (and L1 P) TGD; L2 gamma*TGD, gamma = (77/60)^2.
// Galileo (OS SIS ICD 5.1.5): I/NAV records (clock for E1,E5b): E1 BGD(E1,E5b),
//   E5b (f1/f5b)^2 BGD(E1,E5b); F/NAV records (clock for E1,E5a): E1 BGD(E1,E5a),
//   E5a (f1/f5a)^2 BGD(E1,E5a). Other Galileo signals of a record: 0.
// SBAS and other bands: 0.
double group_delay_s(const Ephemeris& e, const gnss::Signal& sig);

}  // namespace ldrn::nav
