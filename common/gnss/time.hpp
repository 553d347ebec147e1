#pragma once
// One absolute time type: GPS time as integer seconds since the GPS epoch
// (1980-01-06 00:00:00 GPST) plus a fraction in [0, 1). Thin views give
// GPS week/TOW, Galileo GST week/TOW (GST week 0 = GPS week 1024, IS-GPS /
// Galileo OS SIS ICD 5.1.2), calendar GPST, and UTC via the leap-second table.
#include <cstdint>
#include <string>

#include "common/gnss/result.hpp"

namespace ldrn::gnss {

struct CalendarTime {
  int year = 1980, month = 1, day = 6, hour = 0, minute = 0;
  double second = 0.0;
};

class GpsTime {
 public:
  GpsTime() = default;
  // whole seconds since the GPS epoch and a fraction; the fraction is normalised into [0,1).
  static GpsTime from_seconds(int64_t whole_s, double frac_s);
  static GpsTime from_week_tow(int week, double tow_s);
  // Calendar date/time expressed in the GPS time scale (no leap seconds applied).
  static GpsTime from_calendar(const CalendarTime& c);
  static GpsTime from_gst_week_tow(int gst_week, double tow_s) { return from_week_tow(gst_week + 1024, tow_s); }

  int week() const;
  double tow_s() const;
  int gst_week() const { return week() - 1024; }
  CalendarTime to_calendar() const;
  int64_t whole_s() const { return whole_s_; }
  double frac_s() const { return frac_s_; }
  // Seconds since the GPS epoch as a double: for plotting and logs only (loses precision ~1e-7 s).
  double seconds_since_epoch() const { return static_cast<double>(whole_s_) + frac_s_; }

  GpsTime operator+(double dt_s) const;
  GpsTime operator-(double dt_s) const { return *this + (-dt_s); }
  GpsTime& operator+=(double dt_s) { return *this = *this + dt_s; }
  double operator-(const GpsTime& o) const {
    return static_cast<double>(whole_s_ - o.whole_s_) + (frac_s_ - o.frac_s_);
  }
  bool operator==(const GpsTime& o) const = default;
  auto operator<=>(const GpsTime& o) const = default;

  // Round to the nearest multiple of step_s (e.g. 1e-3 to snap RINEX epochs).
  GpsTime rounded(double step_s) const;
  std::string to_string() const;  // "2024/06/24 08:20:00.000" (GPST)

 private:
  int64_t whole_s_ = 0;
  double frac_s_ = 0.0;
};

// GPST - UTC in whole seconds at the given UTC calendar time (table up to 2017-01-01: 18 s).
int leap_seconds_at_utc(const CalendarTime& utc);
int leap_seconds_at_gps(const GpsTime& t);
GpsTime gps_from_utc(const CalendarTime& utc);
CalendarTime utc_from_gps(const GpsTime& t);

// Resolve a truncated broadcast week number (10-bit GPS LNAV, 12-bit Galileo) to the full
// week nearest to a reference time. modulus = 1024 for LNAV, 4096 for Galileo GST.
int resolve_week(int truncated_week, int modulus, const GpsTime& reference);

// Seconds between t and a time-of-week reference toc within the same or adjacent week:
// returns t - (week-of-t, tow) wrapped into [-302400, 302400) (IS-GPS-200 20.3.3.4.3 "tk").
double wrap_half_week(double dt_s);

// Integer nanoseconds since the GPS epoch (1980-01-06 00:00:00 GPST), rounded to the nearest ns:
// the archive's key and the wire's time base. gps_from_ns(gps_ns(t)) == t to 1 ns.
int64_t gps_ns(const GpsTime& t);
GpsTime gps_from_ns(int64_t ns_since_epoch);

// GPS time from "YYYY/MM/DD HH:MM:SS[.f]", "YYYY-MM-DDTHH:MM:SS[.f]" (both GPST) or "WEEK:TOW",
// as given on command lines; an Error naming the text otherwise.
Result<GpsTime> parse_gps_time(const std::string& s);

int64_t days_from_civil(int y, int m, int d);
void civil_from_days(int64_t z, int& y, int& m, int& d);

}  // namespace ldrn::gnss
