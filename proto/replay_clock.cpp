#include "proto/replay_clock.hpp"

#include <cstdio>

namespace ldrn::proto {

gnss::Result<gnss::GpsTime> parse_gps_time(const std::string& s) {
  int week = 0;
  double tow = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%d:%lf%c", &week, &tow, &tail) == 2 && week >= 0 && tow >= 0 && tow < 604800)
    return gnss::GpsTime::from_week_tow(week, tow);
  gnss::CalendarTime c;
  char sep1 = 0, sep2 = 0, mid = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c%d%c%d:%d:%lf%c", &c.year, &sep1, &c.month, &sep2, &c.day, &mid, &c.hour,
                  &c.minute, &c.second, &tail) == 9 &&
      (sep1 == '/' || sep1 == '-') && sep2 == sep1 && (mid == ' ' || mid == 'T') && c.month >= 1 && c.month <= 12 &&
      c.day >= 1 && c.day <= 31 && c.hour >= 0 && c.hour < 24 && c.minute >= 0 && c.minute < 60 && c.second >= 0 &&
      c.second < 61)
    return gnss::GpsTime::from_calendar(c);
  return gnss::Error{s, "expected GPST 'YYYY/MM/DD HH:MM:SS', 'YYYY-MM-DDTHH:MM:SS' or 'WEEK:TOW'"};
}

}  // namespace ldrn::proto
