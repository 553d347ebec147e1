#pragma once
// RTKLIB ".pos" solution files: reading and writing (the format rnx2rtkp/rtkpost write and
// pos2kml/rtkplot read), so LDRN solutions can be plotted and compared with RTKLIB tools.
//
// Layout (checked against rnx2rtkp 2.4.3 b34 output, out-solformat=llh|xyz,
// out-timeform=tow|hms, out-timendec=3):
//   header   comment lines "% <label padded to 10>: <value>" (program, inp file, obs start,
//            obs end, pos mode, ..., ref pos), a lone "%", the legend line
//            "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,...)" or "% (x/y/z-ecef=WGS84,...)",
//            and the column line "%  GPST ..." whose labels are right-aligned over the columns.
//   rows     time, then separated by one space:
//              llh: lat %14.9f deg, lon %14.9f deg, h %10.4f m (WGS-84 ellipsoidal)
//              xyz: x, y, z %14.4f m (ECEF)
//            Q %3d, ns %3d, six %8.4f standard deviations, age %6.2f s, ratio %6.1f.
//            Time is "2024/06/24 08:20:00.000" (hms, 23 chars) or "2320 116400.000"
//            (week %4d, tow %10.3f). Extra trailing columns (velocities) are ignored on read.
//   sd       llh: sdn sde sdu sdne sdeu sdun in local north/east/up at the solution;
//            xyz: sdx sdy sdz sdxy sdyz sdzx. Cross terms are signed square roots of the
//            covariance, sgn(P_ij) sqrt(|P_ij|), as RTKLIB writes them.
//
// Reading: the solution format (llh or xyz) and time system come from the "%  GPST" /
// "%  UTC" / "%  JST" column line; without a column line the format is taken from the first
// row (|first three numbers| > 1e6 m means xyz). Each row's time may be calendar or
// "week tow". Comment lines (starting with '%' or '#') and blank lines are skipped; a bad row
// is skipped, counted in PosFile::bad_rows and reported as "file:line:field". Line endings
// may be LF or CRLF. Times are converted to GPST (UTC/JST via the leap-second table).
// Unsupported: out-degform=dms, NMEA and ENU solution formats (rows then fail as bad rows).
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::solution {

// RTKLIB solution quality flag (the Q column).
enum class Quality : int { kFix = 1, kFloat = 2, kSbas = 3, kDgps = 4, kSingle = 5, kPpp = 6 };
std::string to_string(Quality q);
std::optional<Quality> quality_from_int(int q);  // nullopt outside 1..6

enum class PosFormat { kLlh, kXyz };        // RTKLIB out-solformat
enum class TimeForm { kCalendar, kWeekTow };  // RTKLIB out-timeform hms | tow
enum class TimeSystem { kGpst, kUtc, kJst };  // RTKLIB out-timesys (JST = UTC + 9 h)
std::string to_string(PosFormat f);
std::string to_string(TimeForm f);
std::string to_string(TimeSystem s);

struct PosRecord {
  gnss::GpsTime t;                         // GPST
  gnss::Vec3 r_ecef_m{0, 0, 0};            // WGS-84 ECEF position
  Quality q = Quality::kSingle;
  int ns = 0;                              // number of satellites used
  std::optional<gnss::Mat3> cov_ecef_m2;   // ECEF position covariance; written as 0 when absent
  double age_s = 0.0;                      // age of differential corrections
  double ratio = 0.0;                      // ambiguity validation ratio (0 if not fixed)
};

// Standard deviations as they appear in a file of the given format:
// llh -> (sdn, sde, sdu, sdne, sdeu, sdun) in the ENU frame at r_ecef_m, xyz -> (sdx..sdzx).
// Zeros when the record has no covariance.
std::array<double, 6> sd_columns(const PosRecord& rec, PosFormat format);
// Inverse of sd_columns: the ECEF covariance from six written values at position r_ecef_m.
gnss::Mat3 cov_from_sd_columns(const std::array<double, 6>& sd, PosFormat format,
                               const gnss::Vec3& r_ecef_m);

struct PosHeaderInfo {
  std::string program = "LDRN ver.0.1.0";
  std::vector<std::string> input_files;                        // one "% inp file" line each
  std::optional<gnss::GpsTime> obs_start, obs_end;
  std::vector<std::pair<std::string, std::string>> options;   // e.g. {"pos mode", "Kinematic"}
  std::optional<gnss::Vec3> ref_pos_ecef_m;                    // base position, if any
};

struct PosWriteOptions {
  PosFormat format = PosFormat::kLlh;
  TimeForm time_form = TimeForm::kCalendar;  // GPST always
};

struct PosFile {
  PosFormat format = PosFormat::kLlh;
  TimeSystem time_system = TimeSystem::kGpst;
  bool has_column_line = false;             // false: format guessed from the first row
  std::vector<std::string> header_lines;    // comment lines as read (without line ending)
  std::vector<PosRecord> records;           // in file order
  std::size_t bad_rows = 0;
  std::vector<gnss::Error> errors;          // first kMaxStoredErrors bad-row errors
};
inline constexpr std::size_t kMaxStoredErrors = 100;

// Errors: file missing/unreadable. Bad rows are not errors (see PosFile::bad_rows).
gnss::Result<PosFile> read_pos(const std::string& path);
// The same from memory; name is used in error locations.
PosFile parse_pos(std::string_view content, const std::string& name = "<string>");

// Pure formatting (no trailing newline on rows; the header ends with '\n').
std::string format_pos_header(const PosHeaderInfo& info, const PosWriteOptions& opt);
std::string format_pos_row(const PosRecord& rec, const PosWriteOptions& opt);
std::string format_pos_time(const gnss::GpsTime& t, TimeForm form);  // rounded to 1 ms

// Whole file at once. Errors: cannot create or write the file.
gnss::Status write_pos(const std::string& path, const PosHeaderInfo& info,
                       const std::vector<PosRecord>& records, const PosWriteOptions& opt = {});

// Streaming writer for the rover: open, write_header once, write each record, flush.
class PosWriter {
 public:
  static gnss::Result<PosWriter> open(const std::string& path, const PosWriteOptions& opt = {});
  gnss::Status write_header(const PosHeaderInfo& info);
  gnss::Status write(const PosRecord& rec);
  gnss::Status flush();
  const std::string& path() const { return path_; }

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  PosWriter(std::unique_ptr<std::FILE, FileCloser> f, std::string path, PosWriteOptions opt)
      : file_(std::move(f)), path_(std::move(path)), opt_(opt) {}
  gnss::Status put(const std::string& s);
  std::unique_ptr<std::FILE, FileCloser> file_;
  std::string path_;
  PosWriteOptions opt_;
};

}  // namespace ldrn::solution
