#pragma once
// Broadcast ephemerides as decoded from the navigation message or RINEX NAV records.
// Units: SI (s, m, rad, rad/s). RINEX stores radians for the Keplerian angles; so do these.
#include <variant>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/ids.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::nav {

using gnss::GpsTime;
using gnss::SatId;
using gnss::Vec3;

// Keplerian broadcast elements shared by GPS LNAV (IS-GPS-200 Table 20-III) and
// Galileo I/NAV + F/NAV (OS SIS ICD Table 60).
struct KeplerEph {
  SatId sat;
  GpsTime toc;          // clock reference time
  GpsTime toe;          // ephemeris reference time
  double af0_s = 0, af1_sps = 0, af2_sps2 = 0;
  double sqrt_a_sqrtm = 0, e = 0, i0_rad = 0, omega0_rad = 0, omega_rad = 0, m0_rad = 0;
  double delta_n_radps = 0, omega_dot_radps = 0, idot_radps = 0;
  double cuc_rad = 0, cus_rad = 0, crc_m = 0, crs_m = 0, cic_rad = 0, cis_rad = 0;
  double tgd_s = 0;      // GPS: TGD (L1/L2). Galileo: BGD(E1,E5a) (RINEX "BGD E5a/E1")
  double bgd_e5b_s = 0;  // Galileo: BGD(E1,E5b) (RINEX "BGD E5b/E1"), used with I/NAV clocks
  int iode = 0;          // GPS IODE / Galileo IODnav
  int iodc = 0;
  int week = 0;          // full GPS week of toe (Galileo: GST week in RINEX is GPS-aligned)
  int health = 0;        // GPS SV health / Galileo SVH bits
  double accuracy_m = 0; // URA (GPS) or SISA (Galileo)
  int data_sources = 0;  // Galileo: RINEX data-source bits (bit0 I/NAV E1-B, bit1 F/NAV, bit2 I/NAV E5b)
  double fit_interval_h = 4.0;
  double transmit_tow_s = 0;  // transmission time of message, seconds of GPS week (RINEX)
  int l2_codes = 0;           // GPS: codes on L2 channel (RINEX, kept for round trips)
  int l2p_flag = 0;           // GPS: L2 P data flag
};

// Galileo data-source bits (RINEX 3.04 Table A8).
inline constexpr int kGalSrcInavE1B = 1 << 0;
inline constexpr int kGalSrcFnavE5a = 1 << 1;
inline constexpr int kGalSrcInavE5b = 1 << 2;
inline constexpr int kGalSrcClkE5aE1 = 1 << 8;
inline constexpr int kGalSrcClkE5bE1 = 1 << 9;
// True for I/NAV records (data_sources bit 0 or 2); F/NAV otherwise.
inline bool is_inav(const KeplerEph& e) { return (e.data_sources & (kGalSrcInavE1B | kGalSrcInavE5b)) != 0; }

// SBAS GEO navigation (RINEX 'S' record, MT9): position/velocity/acceleration at t0, ECEF.
struct SbasGeoEph {
  SatId sat;
  GpsTime t0;
  Vec3 r_ecef_m{0, 0, 0}, v_ecef_mps{0, 0, 0}, a_ecef_mps2{0, 0, 0};
  double agf0_s = 0, agf1_sps = 0;
  double ura_m = 0;            // RINEX "Accuracy code (URA, m)"
  int health = 0;              // RINEX 3.04 §8.3.3 bit mask: bits 0-3 MT17 health, bit 4 MT17
                               // health unavailable, bit 5 URA index 15 (do not use)
  int iodn = 0;
  double transmit_tow_s = 0;   // transmission time of message, seconds of GPS week
};

using Ephemeris = std::variant<KeplerEph, SbasGeoEph>;

// Satellite state at signal transmit time, ECEF at that time (not yet rotated for Sagnac).
struct SatState {
  Vec3 r_ecef_m{0, 0, 0};
  Vec3 v_ecef_mps{0, 0, 0};
  double clock_s = 0;        // satellite clock offset incl. the relativistic term; group delay
                             // (TGD/BGD) is applied per signal by nav::group_delay_s
  double clock_drift_sps = 0;
  double variance_m2 = 0;    // broadcast accuracy squared (URA/SISA)
  bool healthy = true;
};

// Klobuchar ionosphere coefficients (GPS LNAV subframe 4 page 18; RINEX "GPSA"/"GPSB").
struct KlobucharCoeffs {
  double alpha[4] = {0, 0, 0, 0};
  double beta[4] = {0, 0, 0, 0};
  bool valid = false;
};

}  // namespace ldrn::nav
