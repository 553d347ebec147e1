#include "common/solution/nmea.hpp"

#include <cmath>
#include <cstdio>

#include "common/gnss/constants.hpp"

namespace ldrn::solution {

uint8_t nmea_checksum(std::string_view body) {
  uint8_t cs = 0;
  for (const char c : body) cs = static_cast<uint8_t>(cs ^ static_cast<uint8_t>(c));
  return cs;
}

int nmea_fix_quality(Quality q) {
  switch (q) {
    case Quality::kFix: return 4;
    case Quality::kFloat: return 5;
    case Quality::kSbas: return 2;
    case Quality::kDgps: return 2;
    case Quality::kSingle: return 1;
    case Quality::kPpp: return 5;
  }
  return 0;
}

namespace {

// Degrees to (whole degrees, minutes) with minutes rounded to 7 decimals, carrying 60 -> 1 deg.
void deg_min(double deg, int& d, double& m) {
  const double total_min = std::round(std::abs(deg) * 60.0 * 1e7) / 1e7;
  d = static_cast<int>(std::floor(total_min / 60.0));
  m = total_min - 60.0 * d;
  if (m < 0.0) m = 0.0;
}

}  // namespace

std::string nmea_gga(const PosRecord& rec, int num_sats, double hdop) {
  const gnss::CalendarTime utc = gnss::utc_from_gps(rec.t.rounded(0.01));
  const gnss::Geodetic g = gnss::geodetic_from_ecef(rec.r_ecef_m);
  const double lat_deg = g.lat_rad * gnss::kRadToDeg;
  double lon_deg = g.lon_rad * gnss::kRadToDeg;
  if (lon_deg > 180.0) lon_deg -= 360.0;
  int lat_d = 0, lon_d = 0;
  double lat_m = 0, lon_m = 0;
  deg_min(lat_deg, lat_d, lat_m);
  deg_min(lon_deg, lon_d, lon_m);
  const bool differential =
      rec.q == Quality::kFix || rec.q == Quality::kFloat || rec.q == Quality::kDgps;
  char diff[32] = "";
  if (differential) std::snprintf(diff, sizeof diff, "%.1f,0000", rec.age_s);
  else std::snprintf(diff, sizeof diff, ",");
  char body[256];
  std::snprintf(body, sizeof body,
                "GPGGA,%02d%02d%05.2f,%02d%010.7f,%c,%03d%010.7f,%c,%d,%02d,%.1f,%.3f,M,0.000,M,%s",
                utc.hour, utc.minute, utc.second, lat_d, lat_m, lat_deg < 0 ? 'S' : 'N', lon_d,
                lon_m, lon_deg < 0 ? 'W' : 'E', nmea_fix_quality(rec.q), num_sats, hdop, g.h_m,
                diff);
  char cs[8];
  std::snprintf(cs, sizeof cs, "*%02X", nmea_checksum(body));
  return std::string("$") + body + cs;
}

}  // namespace ldrn::solution
