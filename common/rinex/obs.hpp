#pragma once
// RINEX observation files: a streaming reader for RINEX 2.10/2.11 and 3.02-3.05 (4.0x
// observation records are read as 3.05), and a RINEX 3.04 writer.
//
// Reading (format: RINEX 3.04 / 3.05 specification, IGS/RTCM-SC104; RINEX 2.11, Gurtner):
//  * Header labels are read from columns 61-80. Header errors are fatal and name
//    file:line:label (e.g. "rover.obs:8:APPROX POSITION XYZ").
//  * Each observation field is F14.3 + LLI (I1) + SSI (I1), 16 columns. Blank fields and
//    fields beyond the end of a (shortened) line are std::nullopt. A non-blank field that is
//    not a decimal number, or that is cut short by the end of the line, is dropped, counted
//    in ReadStats::skipped_values and reported as file:line:obs-code.
//  * Values map into gnss::SignalObs by the first letter of the obs code: C -> pseudorange_m,
//    L -> carrier_cyc (its LLI digit -> lli), D -> doppler_hz, S -> cn0_dbhz. One SignalObs
//    per (system, band, attribute). SSI digits are not read (S observations carry C/N0).
//    Signals with no value in an epoch are omitted; satellites with no signal are omitted.
//  * Obs codes that are not C/L/D/S + band digit + attribute (e.g. Septentrio's "X1"
//    channel number, "I1" ionosphere) are ignored. Satellites whose system letter is not a
//    gnss::System (e.g. 'M' Transit) are skipped without error.
//  * RINEX 2 WAVELENGTH FACT L1/2 is ignored: phases are taken as full cycles.
//  * RINEX 3.02 and older BeiDou band "1" (B1I) is renamed to band "2" as from RINEX 3.03.
//  * Time tags are converted to GPST. The file's time system is the one named in TIME OF
//    FIRST OBS (default by file system: 'R' GLO, 'E' GAL, 'C' BDT, otherwise GPS):
//    GPS/GAL/QZS/IRN tags are used as they are, BDT + 14 s, GLO (= UTC) via the
//    leap-second table (gnss::gps_from_utc).
//  * Epoch flags 0/1 yield epochs; flags 2-5 (event records, including the header records
//    of flags 3/4, which are NOT applied) and 6 (cycle-slip records) are consumed silently.
//  * A malformed epoch (bad epoch line, bad satellite id, truncated by the next epoch line
//    or by EOF, a line longer than 64 KiB) is skipped and counted in skipped_epochs with a
//    file:line:field error; RINEX 3 resynchronises at the next '>' line, RINEX 2 at the next
//    line that parses as an epoch line. Counts are exact; at most kMaxStoredErrors errors are
//    stored. The time of a dropped epoch whose epoch line parsed is kept in
//    ReadStats::skipped_epoch_times (a scorer counts it as an epoch the rover had to solve).
//
// RINEX 2 -> RINEX 3 signal mapping (the RINEX 2 code's letter gives C/L/D/S; P -> code):
//   GPS     C1 -> 1C, P1 -> 1W, C2 -> 2X (L2C M+L), P2 -> 2W, C5 -> 5X.
//           L1/D1/S1 join 1C when C1 is among the file's types or P1 is not, otherwise 1W.
//           L2/D2/S2 join 2W when P2 is among the types or C2 is not, otherwise 2X.
//           L5/D5/S5 -> 5X.
//   GLONASS as GPS with P in place of W: C1 -> 1C, P1 -> 1P, C2 -> 2C, P2 -> 2P.
//   Galileo band k -> kX (1X E1 B+C, 5X, 6X, 7X, 8X).
//   SBAS    band 1 -> 1C, band 5 -> 5X.
//   QZSS    band 1 -> 1C, band 2 -> 2X, band 5 -> 5X, band 6 -> 6X.
//   BeiDou  band 1 or 2 -> 2I (B1I), 7 -> 7I, 6 -> 6I.
//   NavIC   band 5 -> 5A, band 9 -> 9A.
// ObsHeader::obs_types of a RINEX 2 file holds the mapped RINEX 3 codes of the types that map,
// for the systems the header's satellite system names ('M' -> G, R, E, S).
//
// Writing: RINEX 3.04, GPST time tags, F14.3 values, the LLI digit on L observations when
// non-zero, SSI = min(max(int(cn0/6), 1), 9) on every value of a signal with C/N0, blank for
// absent values. A system missing from ObsHeader::obs_types gets C/L/D/S codes of the signals
// and kinds present in the epochs. Values that do not fit F14.3 are written blank.
#include <cstddef>
#include <istream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/observation.hpp"
#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::rinex {

inline constexpr std::size_t kMaxStoredErrors = 100;
inline constexpr std::size_t kMaxLineBytes = 64 * 1024;  // longer lines are errors

struct ObsHeader {
  double version = 3.04;
  char file_type = 'O';
  char sat_system = 'M';
  std::string program, run_by, date, marker_name, marker_number, marker_type, observer, agency;
  std::string receiver_number, receiver_type, receiver_version, antenna_number;
  std::string antenna_type;  // ANT # / TYPE type field (20 chars incl. radome), trimmed
  std::optional<gnss::Vec3> approx_position_ecef_m;
  gnss::Vec3 antenna_delta_hen_m{0, 0, 0};  // height, east, north
  std::map<gnss::System, std::vector<std::string>> obs_types;  // RINEX 3 codes "C1C", "L1C"
  std::optional<double> interval_s;
  std::optional<gnss::GpsTime> time_first_obs;  // converted to GPST
  std::optional<int> leap_seconds;
  std::vector<std::string> comments;
};

struct ReadStats {
  std::size_t epochs = 0;          // epochs returned
  std::size_t skipped_epochs = 0;  // malformed epochs dropped
  // Times (GPST) of the dropped flag 0/1 epochs whose epoch line parsed (all of them, in file
  // order); the other skipped_epochs - size() had an unreadable epoch line, time unknown.
  std::vector<gnss::GpsTime> skipped_epoch_times;
  std::size_t skipped_values = 0;  // malformed observation fields dropped
  std::size_t error_count = 0;     // all errors seen (errors holds the first kMaxStoredErrors)
  std::vector<gnss::Error> errors;
};

// Streaming reader: open() parses the header; next() yields one epoch at a time.
class ObsReader {
 public:
  // Errors: file missing or unreadable, empty, not a RINEX observation file (navigation,
  // CRINEX, garbage), unsupported version, or a malformed header record.
  static gnss::Result<ObsReader> open(const std::string& path);
  // The same from memory (tests, fuzzing); name is used in error locations.
  static gnss::Result<ObsReader> from_string(std::string content, std::string name = "<string>");
  static gnss::Result<ObsReader> from_stream(std::unique_ptr<std::istream> in, std::string name);

  ObsReader(ObsReader&&) noexcept;
  ObsReader& operator=(ObsReader&&) noexcept;
  ~ObsReader();

  const ObsHeader& header() const;
  // Next good epoch (flag 0 or 1). std::nullopt at end of file or after an unrecoverable
  // error (stream failure: see fatal_error()).
  std::optional<gnss::ObsEpoch> next();
  const ReadStats& stats() const;
  const std::optional<gnss::Error>& fatal_error() const;

  struct Impl;

 private:
  explicit ObsReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Whole-file conveniences. The error is the open error or a fatal read error.
gnss::Result<std::vector<gnss::ObsEpoch>> read_obs(const std::string& path, ObsHeader* header_out = nullptr,
                                                   ReadStats* stats_out = nullptr);
gnss::Result<std::vector<gnss::ObsEpoch>> read_obs_string(std::string content, const std::string& name,
                                                          ObsHeader* header_out = nullptr,
                                                          ReadStats* stats_out = nullptr);

// RINEX 3.04 output (see the notes above). write_obs fails only when the file cannot be written.
gnss::Status write_obs(const std::string& path, const ObsHeader& h, const std::vector<gnss::ObsEpoch>& epochs);
std::string format_obs(const ObsHeader& h, const std::vector<gnss::ObsEpoch>& epochs);

}  // namespace ldrn::rinex
