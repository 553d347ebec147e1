#pragma once
// Internal: fixed-column field access and allocation-free number parsing for RINEX records.
// Columns are 0-based here (RINEX documents count from 1).
#include <charconv>
#include <cstdint>
#include <string_view>

namespace ldrn::rinex::detail {

enum class Parsed : uint8_t { kOk, kBlank, kBad };

// Columns [col, col+width) of line, clipped to the line's end (may be shorter or empty).
inline std::string_view field(std::string_view line, std::size_t col, std::size_t width) {
  if (col >= line.size()) return {};
  return line.substr(col, width);
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

inline bool is_blank(std::string_view s) { return trim(s).empty(); }
inline bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Any number std::from_chars accepts (exponent forms, more than 18 digits), blanks around it.
inline Parsed parse_general(std::string_view f, double& out) {
  std::string_view t = trim(f);
  if (t.empty()) return Parsed::kBlank;
  if (t.front() == '+') t.remove_prefix(1);
  double v = 0.0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size()) return Parsed::kBad;
  out = v;
  return Parsed::kOk;
}

// Decimal "[-+]ddd[.ddd]" surrounded by blanks (F format), as fixed point: exact up to 18
// significant digits (one correctly rounded division). Exponent forms and longer mantissas
// go to parse_general.
inline Parsed parse_fixed(std::string_view f, double& out) {
  static constexpr double kPow10[19] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8, 1e9,
                                        1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18};
  std::size_t i = 0;
  const std::size_t n = f.size();
  while (i < n && f[i] == ' ') ++i;
  if (i == n) return Parsed::kBlank;
  bool neg = false;
  if (f[i] == '-' || f[i] == '+') {
    neg = f[i] == '-';
    ++i;
  }
  int64_t mant = 0;
  int digits = 0, frac = 0;
  bool point = false;
  for (; i < n; ++i) {
    const char c = f[i];
    if (is_digit(c)) {
      if (++digits > 18) return parse_general(f, out);
      mant = mant * 10 + (c - '0');
      frac += point;
    } else if (c == '.' && !point) {
      point = true;
    } else {
      break;
    }
  }
  if (digits == 0) return Parsed::kBad;
  std::size_t j = i;
  while (j < n && f[j] == ' ') ++j;
  if (j != n) {
    const char c = f[i];
    return (c == 'e' || c == 'E') ? parse_general(f, out) : Parsed::kBad;
  }
  const double v = static_cast<double>(mant) / kPow10[frac];
  out = neg ? -v : v;
  return Parsed::kOk;
}

// Integer "[-+]ddd" surrounded by blanks (I format), at most 9 digits.
inline Parsed parse_int(std::string_view f, int& out) {
  std::size_t i = 0;
  const std::size_t n = f.size();
  while (i < n && f[i] == ' ') ++i;
  if (i == n) return Parsed::kBlank;
  bool neg = false;
  if (f[i] == '-' || f[i] == '+') {
    neg = f[i] == '-';
    ++i;
  }
  int v = 0, digits = 0;
  while (i < n && is_digit(f[i])) {
    if (++digits > 9) return Parsed::kBad;
    v = v * 10 + (f[i] - '0');
    ++i;
  }
  if (digits == 0) return Parsed::kBad;
  while (i < n && f[i] == ' ') ++i;
  if (i != n) return Parsed::kBad;
  out = neg ? -v : v;
  return Parsed::kOk;
}

}  // namespace ldrn::rinex::detail
