#pragma once
// Reference trajectories ("truth") for scoring, read from files.
//
// Accepted files (read_truth_file detects which):
//  * an RTKLIB .pos file (see pos_file.hpp): every record's time and position, any Q.
//  * CSV with a header row naming the columns, comma separated, '#' comment lines allowed:
//      gps_week,gps_tow_s,x_ecef_m,y_ecef_m,z_ecef_m        (WGS-84 ECEF, metres)
//      gps_week,gps_tow_s,lat_deg,lon_deg,h_m               (WGS-84, degrees, ellipsoidal m)
//    Columns may appear in any order; extra columns (velocity, attitude, ...) are ignored.
//    A bad row is skipped, counted in TruthTrack::bad_rows and reported as file:line:column.
// Detection: first non-blank line starting with '%' -> .pos; a line containing "gps_week"
// (optionally after '#') before any data -> CSV; otherwise .pos.
// Samples are returned sorted by time; duplicate times keep the first.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::solution {

struct TruthSample {
  gnss::GpsTime t;
  gnss::Vec3 r_ecef_m{0, 0, 0};
};

struct TruthTrack {
  std::vector<TruthSample> samples;  // sorted by time, unique times
  std::size_t bad_rows = 0;
  std::vector<gnss::Error> errors;   // first 100 bad-row errors
};

// Errors: file unreadable, CSV header without the required columns, no samples at all.
gnss::Result<TruthTrack> read_truth_file(const std::string& path);
gnss::Result<TruthTrack> parse_truth_csv(std::string_view content, const std::string& name);

}  // namespace ldrn::solution
