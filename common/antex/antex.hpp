#pragma once
// ANTEX 1.4 antenna phase-centre calibrations (Rothacher & Schmid, "ANTEX: The Antenna
// Exchange Format, Version 1.4", IGS, 15 Sep 2010) and their use in the range model.
//
// Sign convention (ANTEX 1.4 section 3, receiver antenna):
//   mean phase centre position = ARP position + PCO   (PCO in a local north/east/up system)
//   observed distance          = geometric distance to the mean phase centre + PCV(zen, azi)
// With e = unit line-of-sight vector receiver -> satellite (local ENU) and rho_arp the
// geometric range from the ARP, |sat - (arp + pco)| ~= rho_arp - pco . e, so
//   observed distance = rho_arp + los_correction_m,   los_correction_m = -(pco . e) + PCV.
// i.e. los_correction_m is ADDED to the geometric range (to the ARP) in the observation model.
// Azimuth counts clockwise from north toward east (same as gnss::AzEl::az_rad); zenith = 90 deg
// - elevation. The file stores millimetres; everything here is metres.
//
// Scope: receiver antennas are kept. Satellite antennas (TYPE / SERIAL NO with a blank radome
// field, cols 17-20, and a satellite code "sNN" in cols 21-23) are parsed and validated with the
// same rules and then dropped (only counted). FREQ RMS blocks are skipped.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/ids.hpp"
#include "common/gnss/result.hpp"

namespace ldrn::antex {

// One frequency block of one antenna.
struct FreqPattern {
  std::string freq_code;  // ANTEX 1.4 frequency code, e.g. "G01", "G02", "E01"
  gnss::Vec3 pco_neu_m = gnss::Vec3::Zero();  // phase-centre offset: north, east, up [m]
  double zen1_deg = 0.0;  // first zenith (receiver) / nadir (satellite) angle of the grid
  double zen2_deg = 0.0;  // last grid angle (inclusive)
  double dzen_deg = 0.0;  // grid step (> 0)
  double dazi_deg = 0.0;  // azimuth step; 0 = no azimuth-dependent rows (azi_m empty)
  std::vector<double> noazi_m;             // PCV [m] at zen1, zen1+dzen, ..., zen2
  std::vector<std::vector<double>> azi_m;  // rows for azimuth 0, dazi, ..., 360 deg; each like noazi_m
};

struct Antenna {
  std::string type;    // antenna code, cols 1-16 trimmed ("TRM57971.00")
  std::string radome;  // radome code, cols 17-20 trimmed ("NONE")
  std::string serial;  // cols 21-40 trimmed; empty for type-mean calibrations
  std::vector<FreqPattern> freqs;
  // Exact match of the ANTEX frequency code; nullptr if absent.
  const FreqPattern* find(std::string_view freq_code) const;
};

struct AntennaLookup {
  const Antenna* antenna = nullptr;  // nullptr: neither the radome asked for nor NONE exists
  bool radome_fallback = false;      // true: the radome asked for is absent, NONE values used
};

struct AntexFile {
  double version = 0.0;  // "ANTEX VERSION / SYST" (1.3 and 1.4 accepted)
  char pcv_type = 'A';   // 'A' absolute, 'R' relative ("PCV TYPE / REFANT")
  std::vector<Antenna> antennas;          // receiver antennas, in file order
  std::size_t satellite_antenna_count = 0;  // parsed, validated and dropped

  // Receiver antenna by type and radome. `type` may also be a 20-column RINEX "ANT # / TYPE"
  // style code ("TRM57971.00     NONE"): columns 17-20, when non-blank, then give the radome
  // and override `radome`. An empty radome means "NONE". Type-mean entries (empty serial) are
  // preferred over individual calibrations. If the exact radome is absent the NONE entry is
  // returned with radome_fallback = true (IGS practice, see the igs05.atx header).
  AntennaLookup lookup(std::string_view type, std::string_view radome = "NONE") const;
  const Antenna* find(std::string_view type, std::string_view radome = "NONE") const {
    return lookup(type, radome).antenna;
  }
};

// Parse an ANTEX file. Errors name "path:line:field" (field = ANTEX record label or grid item).
// Rejects: missing END OF ANTENNA / END OF FREQUENCY (also at end of file), bad numbers, wrong
// counts of grid values or azimuth rows, # OF FREQUENCIES mismatch, non-text (binary) content.
gnss::Result<AntexFile> read_antex(const std::string& path);
// Same, from text in memory; `source_name` is used in error locations.
gnss::Result<AntexFile> parse_antex(std::string_view text, const std::string& source_name = "<string>");

// ---- evaluation (pure numerics, no I/O) ----

enum class PcvMode { Noazi, AzimuthDependent };
std::string to_string(PcvMode m);

// Phase-centre variation [m] at zenith angle zenith_rad. With an azimuth and azimuth rows
// present: bilinear interpolation in (azimuth, zenith), azimuth wrapped into [0, 2pi);
// otherwise linear interpolation in the NOAZI row. Zenith outside [zen1, zen2] is clamped to
// the nearest grid edge (e.g. slightly negative elevations use the 90 deg zenith value).
// Precondition: the pattern came from the reader (non-empty, consistent grid).
double pcv_m(const FreqPattern& p, double zenith_rad, std::optional<double> azimuth_rad);

// Range correction [m] to ADD to the geometric range from the ARP: -(pco . e) + PCV(zen, azi),
// where e = los_enu_unit (receiver -> satellite, east/north/up; normalised internally) and pco is
// p.pco_neu_m reordered to ENU. zen = acos(e_up), azi = atan2(e_east, e_north).
double los_correction_m(const FreqPattern& p, const gnss::Vec3& los_enu_unit,
                        PcvMode mode = PcvMode::AzimuthDependent);
// Same from azimuth/elevation of the line of sight.
double los_correction_m(const FreqPattern& p, const gnss::AzEl& az_el,
                        PcvMode mode = PcvMode::AzimuthDependent);

// ---- signal -> ANTEX frequency code ----

// Native ANTEX 1.4 code: system letter + "0" + RINEX band digit, e.g. GPS L1 -> "G01",
// GPS L2 -> "G02", GPS L5 -> "G05", Galileo E1 -> "E01", E5a -> "E05", SBAS L1 -> "S01",
// GLONASS G1 -> "R01", QZSS L1 -> "J01", BeiDou band b -> "C0b".
std::string antex_freq_code(const gnss::Signal& s);

// Fallback rule (receiver antennas; most files, e.g. igs05.atx, only hold G01/G02):
// try the native code first; if absent, use the GPS code of the same carrier:
//   E01, S01, J01, C01 (1575.42 MHz) -> G01;  E05, S05, J05, C05, I05 (1176.45 MHz) -> G05;
//   J02 -> G02;  R01 -> G01 and R02 -> G02 (GLONASS FDMA is near but not equal: approximation).
// Anything else has no fallback.
std::optional<std::string> antex_fallback_freq_code(const gnss::Signal& s);

struct PatternLookup {
  const FreqPattern* pattern = nullptr;  // nullptr: neither native nor fallback code present
  bool freq_fallback = false;            // true: the fallback (GPS) code was used
};
PatternLookup find_pattern(const Antenna& a, const gnss::Signal& s);

}  // namespace ldrn::antex
