#pragma once
// Elevation-only phase-centre variation table for an antenna calibrated outside ANTEX (the
// rover patch antenna). Same sign convention as ANTEX PCV (antex.hpp): the value is ADDED to
// the geometric range, observed distance = geometric distance + pcv.
//
// CSV format (one table per band):
//   el_deg,l1_m,l2_m          header: first column el_deg, then l<band>_m per RINEX band digit
//   0,0.0031,0.0042           rows: elevation [deg], PCV [m] per band
//   ...
// Blank lines and lines starting with '#' are ignored. el_deg must be strictly increasing and
// within [-90, 90]; at least two rows. Errors name "path:line:column".
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/gnss/result.hpp"

namespace ldrn::antex {

struct ElevationPcv {
  std::vector<double> el_deg;  // strictly increasing
  std::vector<double> pcv_m;   // same size as el_deg
  // Linear interpolation in elevation; outside [el_deg.front(), el_deg.back()] the edge value
  // is held. Precondition: at least two nodes (as produced by the reader).
  double at(double el_rad) const;
};

// Map from RINEX band digit ('1', '2', ...) to its table.
gnss::Result<std::map<char, ElevationPcv>> read_elevation_pcv_csv(const std::string& path);
gnss::Result<std::map<char, ElevationPcv>> parse_elevation_pcv_csv(std::string_view text,
                                                                   const std::string& source_name = "<string>");

}  // namespace ldrn::antex
