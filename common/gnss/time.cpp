#include "common/gnss/time.hpp"

#include <array>
#include <cmath>
#include <cstdio>

#include "common/gnss/constants.hpp"

namespace ldrn::gnss {

// Howard Hinnant's civil-calendar algorithms (public domain description of the Gregorian count).
int64_t days_from_civil(int y, int m, int d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;
  const int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

void civil_from_days(int64_t z, int& y, int& m, int& d) {
  z += 719468;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const int64_t doe = z - era * 146097;
  const int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const int64_t yy = yoe + era * 400;
  const int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const int64_t mp = (5 * doy + 2) / 153;
  d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  y = static_cast<int>(yy + (m <= 2));
}

namespace {
const int64_t kGpsEpochDays = days_from_civil(1980, 1, 6);
}

GpsTime GpsTime::from_seconds(int64_t whole_s, double frac_s) {
  GpsTime t;
  const double fl = std::floor(frac_s);
  t.whole_s_ = whole_s + static_cast<int64_t>(fl);
  t.frac_s_ = frac_s - fl;
  if (t.frac_s_ >= 1.0) {  // guard against rounding to exactly 1.0
    t.frac_s_ -= 1.0;
    t.whole_s_ += 1;
  }
  return t;
}

GpsTime GpsTime::from_week_tow(int week, double tow_s) {
  return from_seconds(static_cast<int64_t>(week) * kSecondsPerWeekI, tow_s);
}

GpsTime GpsTime::from_calendar(const CalendarTime& c) {
  const int64_t days = days_from_civil(c.year, c.month, c.day) - kGpsEpochDays;
  const int64_t whole = days * 86400 + c.hour * 3600 + c.minute * 60;
  return from_seconds(whole, c.second);
}

int GpsTime::week() const {
  int64_t w = whole_s_ / kSecondsPerWeekI;
  if (whole_s_ < 0 && whole_s_ % kSecondsPerWeekI != 0) --w;
  return static_cast<int>(w);
}

double GpsTime::tow_s() const {
  const int64_t rem = whole_s_ - static_cast<int64_t>(week()) * kSecondsPerWeekI;
  return static_cast<double>(rem) + frac_s_;
}

CalendarTime GpsTime::to_calendar() const {
  int64_t days = whole_s_ / 86400;
  int64_t sod = whole_s_ % 86400;
  if (sod < 0) {
    sod += 86400;
    --days;
  }
  CalendarTime c;
  civil_from_days(days + kGpsEpochDays, c.year, c.month, c.day);
  c.hour = static_cast<int>(sod / 3600);
  c.minute = static_cast<int>((sod % 3600) / 60);
  c.second = static_cast<double>(sod % 60) + frac_s_;
  return c;
}

GpsTime GpsTime::operator+(double dt_s) const {
  const double whole = std::floor(dt_s);
  return from_seconds(whole_s_ + static_cast<int64_t>(whole), frac_s_ + (dt_s - whole));
}

GpsTime GpsTime::rounded(double step_s) const {
  const double f = std::round(frac_s_ / step_s) * step_s;
  return from_seconds(whole_s_, f);
}

std::string GpsTime::to_string() const {
  const CalendarTime c = to_calendar();
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d/%02d/%02d %02d:%02d:%06.3f", c.year, c.month, c.day, c.hour,
                c.minute, c.second);
  return buf;
}

namespace {
struct Leap {
  int y, m, d, gps_minus_utc_s;
};
// Dates (UTC) from which GPST-UTC takes the value (IERS Bulletin C).
constexpr std::array<Leap, 18> kLeaps{{{1981, 7, 1, 1},  {1982, 7, 1, 2},  {1983, 7, 1, 3},
                                       {1985, 7, 1, 4},  {1988, 1, 1, 5},  {1990, 1, 1, 6},
                                       {1991, 1, 1, 7},  {1992, 7, 1, 8},  {1993, 7, 1, 9},
                                       {1994, 7, 1, 10}, {1996, 1, 1, 11}, {1997, 7, 1, 12},
                                       {1999, 1, 1, 13}, {2006, 1, 1, 14}, {2009, 1, 1, 15},
                                       {2012, 7, 1, 16}, {2015, 7, 1, 17}, {2017, 1, 1, 18}}};
}  // namespace

int leap_seconds_at_utc(const CalendarTime& utc) {
  const int64_t d = days_from_civil(utc.year, utc.month, utc.day);
  int ls = 0;
  for (const auto& l : kLeaps) {
    if (d >= days_from_civil(l.y, l.m, l.d)) ls = l.gps_minus_utc_s;
  }
  return ls;
}

int leap_seconds_at_gps(const GpsTime& t) {
  // A UTC instant u maps to GPS u+ls; evaluate the table at (t - ls) iteratively.
  int ls = 18;
  for (int i = 0; i < 3; ++i) {
    const CalendarTime c = (t - static_cast<double>(ls)).to_calendar();
    ls = leap_seconds_at_utc(c);
  }
  return ls;
}

GpsTime gps_from_utc(const CalendarTime& utc) {
  return GpsTime::from_calendar(utc) + static_cast<double>(leap_seconds_at_utc(utc));
}

CalendarTime utc_from_gps(const GpsTime& t) {
  return (t - static_cast<double>(leap_seconds_at_gps(t))).to_calendar();
}

int resolve_week(int truncated_week, int modulus, const GpsTime& reference) {
  const int ref = reference.week();
  int w = ref - ((ref - truncated_week) % modulus + modulus) % modulus;  // <= ref, same residue
  if (ref - w > modulus / 2) w += modulus;
  return w;
}

double wrap_half_week(double dt_s) {
  if (dt_s >= 302400.0) dt_s -= kSecondsPerWeek;
  if (dt_s < -302400.0) dt_s += kSecondsPerWeek;
  return dt_s;
}

namespace {
constexpr int64_t kNsPerS = 1'000'000'000;
}  // namespace

int64_t gps_ns(const GpsTime& t) {
  return t.whole_s() * kNsPerS + static_cast<int64_t>(std::llround(t.frac_s() * 1e9));
}
GpsTime gps_from_ns(int64_t ns) {
  int64_t s = ns / kNsPerS, r = ns % kNsPerS;
  if (r < 0) {
    r += kNsPerS;
    --s;
  }
  return GpsTime::from_seconds(s, static_cast<double>(r) * 1e-9);
}
Result<GpsTime> parse_gps_time(const std::string& s) {
  int week = 0;
  double tow = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%d:%lf%c", &week, &tow, &tail) == 2 && week >= 0 && tow >= 0 && tow < 604800)
    return GpsTime::from_week_tow(week, tow);
  CalendarTime c;
  char sep1 = 0, sep2 = 0, mid = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c%d%c%d:%d:%lf%c", &c.year, &sep1, &c.month, &sep2, &c.day, &mid, &c.hour,
                  &c.minute, &c.second, &tail) == 9 &&
      (sep1 == '/' || sep1 == '-') && sep2 == sep1 && (mid == ' ' || mid == 'T') && c.month >= 1 && c.month <= 12 &&
      c.day >= 1 && c.day <= 31 && c.hour >= 0 && c.hour < 24 && c.minute >= 0 && c.minute < 60 && c.second >= 0 &&
      c.second < 61)
    return GpsTime::from_calendar(c);
  return Error{s, "expected GPST 'YYYY/MM/DD HH:MM:SS', 'YYYY-MM-DDTHH:MM:SS' or 'WEEK:TOW'"};
}

}  // namespace ldrn::gnss
