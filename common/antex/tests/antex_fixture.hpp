#pragma once
// Synthetic ANTEX text for tests, written column-exactly per ANTEX 1.4.
#include <cstdio>
#include <string>
#include <vector>

namespace ldrn::antex::test {

inline std::string rec(const std::string& content, const std::string& label) {
  std::string s = content;
  s.resize(60, ' ');
  std::string l = label;
  l.resize(20, ' ');
  return s + l + "\n";
}

inline std::string f(const char* fmt, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

inline std::string noazi_row(const std::vector<double>& mm) {
  std::string s = "   NOAZI";
  for (double v : mm) s += f("%8.2f", v);
  return s + "\n";
}

inline std::string azi_row(double az_deg, const std::vector<double>& mm) {
  std::string s = f("%8.1f", az_deg);
  for (double v : mm) s += f("%8.2f", v);
  return s + "\n";
}

inline std::string neu(double n, double e, double u) {
  return rec(f("%10.2f", n) + f("%10.2f", e) + f("%10.2f", u), "NORTH / EAST / UP");
}

// Grid zenith 0..90 step 30 (4 nodes), azimuth 0..360 step 120 (4 rows).
// Line numbers (1-based) of key records are noted for error-location tests.
inline std::string synthetic_antex() {
  std::string t;
  t += rec("     1.4            M", "ANTEX VERSION / SYST");               // 1
  t += rec("A", "PCV TYPE / REFANT");                                      // 2
  t += rec("synthetic test file", "COMMENT");                              // 3
  t += rec("", "END OF HEADER");                                           // 4
  // satellite antenna (dropped)
  t += rec("", "START OF ANTENNA");                                        // 5
  t += rec("BLOCK IIA           G01                 G032      1992-079A", "TYPE / SERIAL NO");
  t += rec("     0.0", "DAZI");
  t += rec("     0.0  14.0   7.0", "ZEN1 / ZEN2 / DZEN");
  t += rec("     1", "# OF FREQUENCIES");
  t += rec("   G01", "START OF FREQUENCY");                                // 10
  t += neu(279.0, 0.0, 2201.0);
  t += noazi_row({-0.8, -0.9, 0.7});
  t += rec("   G01", "END OF FREQUENCY");
  t += rec("", "END OF ANTENNA");                                          // 14
  // receiver antenna, type mean, NONE
  t += rec("", "START OF ANTENNA");                                        // 15
  t += rec("TST1000         NONE", "TYPE / SERIAL NO");                    // 16
  t += rec("ROBOT               Test lab                 1    01-JAN-20", "METH / BY / # / DATE");
  t += rec("   120.0", "DAZI");                                            // 18
  t += rec("     0.0  90.0  30.0", "ZEN1 / ZEN2 / DZEN");                  // 19
  t += rec("     2", "# OF FREQUENCIES");                                  // 20
  t += rec("TEST_1", "SINEX CODE");                                        // 21
  t += rec("   G01", "START OF FREQUENCY");                                // 22
  t += neu(1.0, -2.0, 60.0);                                               // 23
  t += noazi_row({0.0, -1.0, -2.0, 3.0});                                  // 24
  t += azi_row(0.0, {0.0, -1.0, -2.0, 3.0});                               // 25
  t += azi_row(120.0, {0.0, -0.5, -1.0, 4.0});                             // 26
  t += azi_row(240.0, {0.0, -1.5, -3.0, 2.0});                             // 27
  t += azi_row(360.0, {0.0, -1.0, -2.0, 3.0});                             // 28
  t += rec("   G01", "END OF FREQUENCY");                                  // 29
  t += rec("   G02", "START OF FREQUENCY");                                // 30
  t += neu(0.5, 0.5, 50.0);
  t += noazi_row({0.0, 1.0, 2.0, 4.0});
  t += azi_row(0.0, {0.0, 1.0, 2.0, 4.0});
  t += azi_row(120.0, {0.0, 1.0, 2.0, 4.0});
  t += azi_row(240.0, {0.0, 1.0, 2.0, 4.0});
  t += azi_row(360.0, {0.0, 1.0, 2.0, 4.0});
  t += rec("   G02", "END OF FREQUENCY");
  t += rec("   G01", "START OF FREQ RMS");                                 // 38
  t += neu(0.1, 0.1, 0.2);
  t += noazi_row({0.0, 0.1, 0.1, 0.2});
  t += rec("   G01", "END OF FREQ RMS");
  t += rec("", "END OF ANTENNA");                                          // 42
  // same type, individual calibration (serial), NONE: type mean must win in lookup
  t += rec("", "START OF ANTENNA");
  t += rec("TST1000         NONE12345", "TYPE / SERIAL NO");
  t += rec("     0.0", "DAZI");
  t += rec("     0.0  90.0  45.0", "ZEN1 / ZEN2 / DZEN");
  t += rec("     1", "# OF FREQUENCIES");
  t += rec("   G01", "START OF FREQUENCY");
  t += neu(9.0, 9.0, 99.0);
  t += noazi_row({0.0, 9.0, 9.0});
  t += rec("   G01", "END OF FREQUENCY");
  t += rec("", "END OF ANTENNA");
  // radome-only antenna (no NONE entry)
  t += rec("", "START OF ANTENNA");
  t += rec("LEITEST         LEIT", "TYPE / SERIAL NO");
  t += rec("     0.0", "DAZI");
  t += rec("     0.0  90.0  45.0", "ZEN1 / ZEN2 / DZEN");
  t += rec("     1", "# OF FREQUENCIES");
  t += rec("   G01", "START OF FREQUENCY");
  t += neu(0.0, 0.0, 10.0);
  t += noazi_row({0.0, 1.0, 2.0});
  t += rec("   G01", "END OF FREQUENCY");
  t += rec("", "END OF ANTENNA");
  return t;
}

}  // namespace ldrn::antex::test
