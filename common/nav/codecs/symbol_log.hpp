#pragma once
// The navigation symbol log: the data symbols of satellite signals, one line per satellite signal
// and GPS second, as text. Written by the simulator (what each satellite transmitted, sim/navsym
// nav_symbols.hpp) and read by the station node (symbols "as observed" until the station's own
// receiver decodes them).
//
//   <gps_week> <tow_s> <sat> <rinex_signal_code> <symbol_period_s> <hex>
//   2269 534600 S23 1C 0.002 A3F0...
//
// The symbols sent during [tow, tow+1) in transmit (satellite) time, MSB first, bit 1 = level -1,
// the last hex digit padded with zero bits (50 symbols -> 13 digits, 250 -> 63, 500 -> 125).
// Lines starting with '#' and blank lines are comments. Files are sorted by time, then satellite,
// then signal.
#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "common/gnss/ids.hpp"
#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"
#include "common/nav/codecs/bits.hpp"

namespace ldrn::nav::codecs {

struct SymbolLogLine {
  gnss::GpsTime t;           // start of the second (transmit time, GPST), a whole second
  gnss::SatId sat;
  gnss::Signal sig;
  double period_s = 0.02;    // 1 / symbols per second; 1/period_s is a whole number <= 10000
  Bits symbols;              // round(1 / period_s) symbols, 0/1
};

std::string format_symbol_log_line(const SymbolLogLine& l);

// One line (no comment). Errors name `where` (e.g. "file:12") and the field.
gnss::Result<SymbolLogLine> parse_symbol_log_line(std::string_view line, const std::string& where);

// Streams a log file line by line. A malformed line is skipped and counted (its message kept for
// the first few); I/O errors are fatal.
class SymbolLogReader {
 public:
  static gnss::Result<SymbolLogReader> open(const std::string& path);
  // Next valid line, nullopt at end of file.
  std::optional<SymbolLogLine> next();
  size_t bad_lines() const { return bad_; }
  const std::vector<std::string>& first_errors() const { return errors_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<std::ifstream> in_;
  size_t line_no_ = 0, bad_ = 0;
  std::vector<std::string> errors_;
};

}  // namespace ldrn::nav::codecs
