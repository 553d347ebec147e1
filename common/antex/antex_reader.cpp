// ANTEX 1.4 reader. Record formats (ANTEX 1.4, section 5, "receiver and satellite antennas"):
//   TYPE / SERIAL NO      A20 (type A16 + radome A4), A20 serial / satellite code, A10, A10
//   DAZI                  2X,F6.1
//   ZEN1 / ZEN2 / DZEN    2X,3F6.1
//   # OF FREQUENCIES      I6
//   START OF FREQUENCY    3X,A1,I2      END OF FREQUENCY   3X,A1,I2
//   NORTH / EAST / UP     3F10.2 [mm]
//   NOAZI row             3X,A5,mF8.2 [mm]
//   azimuth rows          F8.1,mF8.2 [mm], azimuth 0, DAZI, ..., 360
#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include "common/antex/antex.hpp"

namespace ldrn::antex {
namespace {

constexpr double kMmToM = 1e-3;
constexpr std::size_t kLabelCol = 60;

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// Columns [first, first+width) (0-based), clipped to the line.
std::string_view cols(std::string_view line, std::size_t first, std::size_t width) {
  if (first >= line.size()) return {};
  return line.substr(first, std::min(width, line.size() - first));
}

std::string_view label_of(std::string_view line) { return trim(cols(line, kLabelCol, 20)); }

std::optional<double> parse_double(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<int> parse_int(std::string_view s) {
  s = trim(s);
  if (s.empty()) return std::nullopt;
  int v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

bool is_known_label(std::string_view l) {
  static constexpr std::array<std::string_view, 19> kLabels{
      "ANTEX VERSION / SYST", "PCV TYPE / REFANT", "COMMENT",          "END OF HEADER",
      "START OF ANTENNA",     "TYPE / SERIAL NO",  "METH / BY / # / DATE", "DAZI",
      "ZEN1 / ZEN2 / DZEN",   "# OF FREQUENCIES",  "VALID FROM",       "VALID UNTIL",
      "SINEX CODE",           "START OF FREQUENCY", "NORTH / EAST / UP", "END OF FREQUENCY",
      "START OF FREQ RMS",    "END OF FREQ RMS",   "END OF ANTENNA"};
  return std::find(kLabels.begin(), kLabels.end(), l) != kLabels.end();
}

// Antenna grid (shared by all frequency blocks of one antenna).
struct Grid {
  std::optional<double> dazi_deg;
  std::optional<double> zen1_deg, zen2_deg, dzen_deg;
  int n_zen() const { return static_cast<int>(std::lround((*zen2_deg - *zen1_deg) / *dzen_deg)) + 1; }
  int n_azi() const { return *dazi_deg > 0.0 ? static_cast<int>(std::lround(360.0 / *dazi_deg)) + 1 : 0; }
};

class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  gnss::Result<AntexFile> run() {
    AntexFile out;
    if (auto st = header(out); !st) return st.error();
    while (true) {
      auto got = next_line();
      if (!got) return got.error();
      if (!*got) break;  // end of file between antennas: fine
      const std::string_view l = label_of(line_);
      if (trim(line_).empty() || l == "COMMENT") continue;
      if (l != "START OF ANTENNA") return err(l.empty() ? "record" : std::string(l), "expected START OF ANTENNA");
      Antenna a;
      bool is_satellite = false;
      if (auto st = antenna(a, is_satellite); !st) return st.error();
      if (is_satellite) {
        ++out.satellite_antenna_count;
      } else {
        out.antennas.push_back(std::move(a));
      }
    }
    return out;
  }

 private:
  gnss::Error err(const std::string& field, const std::string& what) const {
    // An error on an unterminated last line is most likely a cut-off file: say so.
    const std::string why = unterminated_ ? what + " (truncated file? last line has no end of line)" : what;
    return gnss::Error{source_ + ":" + std::to_string(std::max(line_no_, 1)) + ":" + field, why};
  }

  // Advances to the next line. Result false at end of input; error on non-text content.
  gnss::Result<bool> next_line() {
    if (pos_ >= text_.size()) return false;
    auto nl = text_.find('\n', pos_);
    unterminated_ = nl == std::string_view::npos;
    if (unterminated_) nl = text_.size();
    line_ = text_.substr(pos_, nl - pos_);
    pos_ = nl + 1;
    ++line_no_;
    if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
    for (const char c : line_) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 && c != '\t') return err("text", "non-text byte 0x" + hex(u) + " (binary file?)");
    }
    return true;
  }

  static std::string hex(unsigned char u) {
    static constexpr char kDigits[] = "0123456789abcdef";
    return {kDigits[u >> 4], kDigits[u & 0xf]};
  }

  // Next line inside a block: end of input is an error naming what was still open.
  gnss::Status need_line(const std::string& open_block) {
    auto got = next_line();
    if (!got) return got.error();
    if (!*got) return err(open_block, "truncated file: missing " + open_block);
    return {};
  }

  gnss::Status header(AntexFile& out) {
    auto got = next_line();
    if (!got) return got.error();
    if (!*got || label_of(line_) != "ANTEX VERSION / SYST")
      return err("ANTEX VERSION / SYST", "not an ANTEX file: first record must be ANTEX VERSION / SYST");
    const auto v = parse_double(cols(line_, 0, 8));
    if (!v) return err("ANTEX VERSION / SYST", "bad version number '" + std::string(cols(line_, 0, 8)) + "'");
    if (*v < 1.0 || *v >= 2.0) return err("ANTEX VERSION / SYST", "unsupported ANTEX version " + std::to_string(*v));
    out.version = *v;
    while (true) {
      if (auto st = need_line("END OF HEADER"); !st) return st;
      const std::string_view l = label_of(line_);
      if (l == "END OF HEADER") return {};
      if (l == "PCV TYPE / REFANT") {
        const char t = line_.empty() ? ' ' : line_[0];
        if (t != 'A' && t != 'R') return err("PCV TYPE / REFANT", std::string("PCV type must be A or R, got '") + t + "'");
        out.pcv_type = t;
      }
    }
  }

  gnss::Status antenna(Antenna& a, bool& is_satellite) {
    if (auto st = need_line("END OF ANTENNA"); !st) return st;
    if (label_of(line_) != "TYPE / SERIAL NO") return err("TYPE / SERIAL NO", "first record after START OF ANTENNA must be TYPE / SERIAL NO");
    a.type = std::string(trim(cols(line_, 0, 16)));
    a.radome = std::string(trim(cols(line_, 16, 4)));
    a.serial = std::string(trim(cols(line_, 20, 20)));
    const std::string_view sat_code = cols(line_, 20, 3);
    is_satellite = a.radome.empty() && sat_code.size() == 3 && gnss::system_from_rinex_char(sat_code[0]) &&
                   std::isdigit(static_cast<unsigned char>(sat_code[1])) && std::isdigit(static_cast<unsigned char>(sat_code[2]));
    if (a.type.empty()) return err("TYPE / SERIAL NO", "empty antenna type");
    if (!is_satellite && a.radome.empty()) return err("TYPE / SERIAL NO", "empty radome code (cols 17-20), expected e.g. NONE");

    Grid g;
    std::optional<int> n_freq;
    while (true) {
      if (auto st = need_line("END OF ANTENNA"); !st) return st;
      const std::string_view l = label_of(line_);
      if (l == "END OF ANTENNA") break;
      if (l == "START OF ANTENNA") return err("END OF ANTENNA", "START OF ANTENNA before END OF ANTENNA of " + a.type);
      if (l == "DAZI") {
        g.dazi_deg = parse_double(cols(line_, 0, 8));
        if (!g.dazi_deg) return err("DAZI", "bad number '" + std::string(cols(line_, 0, 8)) + "'");
        if (*g.dazi_deg < 0.0 || *g.dazi_deg > 360.0 ||
            (*g.dazi_deg > 0.0 && std::abs(360.0 / *g.dazi_deg - std::round(360.0 / *g.dazi_deg)) > 1e-9))
          return err("DAZI", "azimuth step must be 0 or divide 360");
      } else if (l == "ZEN1 / ZEN2 / DZEN") {
        if (auto st = zen_record(g); !st) return st;
      } else if (l == "# OF FREQUENCIES") {
        n_freq = parse_int(cols(line_, 0, 6));
        if (!n_freq || *n_freq < 1) return err("# OF FREQUENCIES", "bad count '" + std::string(cols(line_, 0, 6)) + "'");
      } else if (l == "START OF FREQUENCY") {
        if (!g.dazi_deg) return err("DAZI", "START OF FREQUENCY before DAZI");
        if (!g.zen1_deg) return err("ZEN1 / ZEN2 / DZEN", "START OF FREQUENCY before ZEN1 / ZEN2 / DZEN");
        FreqPattern p;
        if (auto st = freq_block(g, p); !st) return st;
        if (a.find(p.freq_code)) return err("START OF FREQUENCY", "duplicate frequency " + p.freq_code);
        a.freqs.push_back(std::move(p));
      } else if (l == "START OF FREQ RMS") {
        if (auto st = skip_rms_block(); !st) return st;
      } else if (l == "METH / BY / # / DATE" || l == "VALID FROM" || l == "VALID UNTIL" || l == "SINEX CODE" ||
                 l == "COMMENT") {
        continue;
      } else {
        return err(l.empty() ? "record" : std::string(l), is_known_label(l) ? "record out of place" : "unknown record");
      }
    }
    if (!n_freq) return err("# OF FREQUENCIES", "antenna " + a.type + " has no # OF FREQUENCIES");
    if (static_cast<std::size_t>(*n_freq) != a.freqs.size())
      return err("# OF FREQUENCIES", "declared " + std::to_string(*n_freq) + " frequencies, found " + std::to_string(a.freqs.size()));
    return {};
  }

  gnss::Status zen_record(Grid& g) {
    static constexpr std::array<const char*, 3> kNames{"zen1", "zen2", "dzen"};
    std::array<double, 3> v{};
    for (std::size_t i = 0; i < 3; ++i) {
      const auto f = cols(line_, 2 + 6 * i, 6);
      const auto d = parse_double(f);
      if (!d) return err(std::string("ZEN1 / ZEN2 / DZEN.") + kNames[i], "bad number '" + std::string(f) + "'");
      v[i] = *d;
    }
    if (!(v[2] > 0.0) || !(v[1] > v[0]) || v[0] < 0.0 || v[1] > 180.0)
      return err("ZEN1 / ZEN2 / DZEN", "need 0 <= zen1 < zen2 <= 180 and dzen > 0");
    const double n = (v[1] - v[0]) / v[2];
    if (std::abs(n - std::round(n)) > 1e-9) return err("ZEN1 / ZEN2 / DZEN", "zen2 - zen1 is not a multiple of dzen");
    g.zen1_deg = v[0];
    g.zen2_deg = v[1];
    g.dzen_deg = v[2];
    return {};
  }

  // Parses n fixed-width F8.2 values starting at column `first`, in mm, into metres.
  gnss::Status grid_row(std::size_t first, int n, const std::string& row_name, std::vector<double>& out) {
    out.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const auto f = cols(line_, first + 8 * static_cast<std::size_t>(i), 8);
      const auto d = parse_double(f);
      if (!d) {
        const std::string field = row_name + "[" + std::to_string(i) + "]";
        if (trim(f).empty()) return err(field, "expected " + std::to_string(n) + " values, found " + std::to_string(i));
        return err(field, "bad number '" + std::string(trim(f)) + "'");
      }
      out[static_cast<std::size_t>(i)] = *d * kMmToM;
    }
    if (!trim(cols(line_, first + 8 * static_cast<std::size_t>(n), std::string_view::npos)).empty())
      return err(row_name, "more than " + std::to_string(n) + " values");
    return {};
  }

  gnss::Status freq_block(const Grid& g, FreqPattern& p) {
    p.freq_code = std::string(trim(cols(line_, 3, 3)));
    if (p.freq_code.size() != 3 || !gnss::system_from_rinex_char(p.freq_code[0]) || !parse_int(p.freq_code.substr(1)))
      return err("START OF FREQUENCY", "bad frequency code '" + p.freq_code + "'");
    p.zen1_deg = *g.zen1_deg;
    p.zen2_deg = *g.zen2_deg;
    p.dzen_deg = *g.dzen_deg;
    p.dazi_deg = *g.dazi_deg;
    const int n_zen = g.n_zen();
    const int n_azi = g.n_azi();
    bool have_neu = false, have_noazi = false;
    while (true) {
      if (auto st = need_line("END OF FREQUENCY"); !st) return st;
      const std::string_view l = label_of(line_);
      if (l == "END OF FREQUENCY") {
        if (trim(cols(line_, 3, 3)) != p.freq_code) return err("END OF FREQUENCY", "does not match START OF FREQUENCY " + p.freq_code);
        break;
      }
      if (l == "NORTH / EAST / UP") {
        static constexpr std::array<const char*, 3> kNames{"north", "east", "up"};
        for (std::size_t i = 0; i < 3; ++i) {
          const auto f = cols(line_, 10 * i, 10);
          const auto d = parse_double(f);
          if (!d) return err(std::string("NORTH / EAST / UP.") + kNames[i], "bad number '" + std::string(trim(f)) + "'");
          p.pco_neu_m[static_cast<Eigen::Index>(i)] = *d * kMmToM;
        }
        have_neu = true;
        continue;
      }
      if (is_known_label(l)) return err("END OF FREQUENCY", "missing END OF FREQUENCY " + p.freq_code + " before " + std::string(l));
      if (!have_neu) return err("NORTH / EAST / UP", "pattern row before NORTH / EAST / UP");
      if (trim(cols(line_, 0, 8)) == "NOAZI") {
        if (have_noazi) return err("NOAZI", "duplicate NOAZI row");
        if (auto st = grid_row(8, n_zen, "NOAZI", p.noazi_m); !st) return st;
        have_noazi = true;
        continue;
      }
      // azimuth-dependent row
      if (!have_noazi) return err("NOAZI", "azimuth row before NOAZI row");
      const int k = static_cast<int>(p.azi_m.size());
      if (k >= n_azi) return err("azimuth", n_azi == 0 ? "azimuth row but DAZI = 0" : "more than " + std::to_string(n_azi) + " azimuth rows");
      const auto az = parse_double(cols(line_, 0, 8));
      if (!az) return err("azimuth", "bad azimuth '" + std::string(trim(cols(line_, 0, 8))) + "'");
      if (std::abs(*az - k * p.dazi_deg) > 1e-6)
        return err("azimuth", "expected azimuth " + std::to_string(k * p.dazi_deg) + ", got " + std::to_string(*az));
      std::vector<double> row;
      if (auto st = grid_row(8, n_zen, "azimuth " + std::string(trim(cols(line_, 0, 8))), row); !st) return st;
      p.azi_m.push_back(std::move(row));
    }
    if (!have_neu) return err("NORTH / EAST / UP", "frequency " + p.freq_code + " has no NORTH / EAST / UP");
    if (!have_noazi) return err("NOAZI", "frequency " + p.freq_code + " has no NOAZI row");
    if (static_cast<int>(p.azi_m.size()) != n_azi)
      return err("END OF FREQUENCY", "expected " + std::to_string(n_azi) + " azimuth rows, found " + std::to_string(p.azi_m.size()));
    return {};
  }

  gnss::Status skip_rms_block() {
    while (true) {
      if (auto st = need_line("END OF FREQ RMS"); !st) return st;
      const std::string_view l = label_of(line_);
      if (l == "END OF FREQ RMS") return {};
      if (is_known_label(l) && l != "NORTH / EAST / UP") return err("END OF FREQ RMS", "missing END OF FREQ RMS before " + std::string(l));
    }
  }

  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
  int line_no_ = 0;
  std::string_view line_;
  bool unterminated_ = false;
};

}  // namespace

gnss::Result<AntexFile> parse_antex(std::string_view text, const std::string& source_name) {
  return Parser(text, source_name).run();
}

gnss::Result<AntexFile> read_antex(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return gnss::Error{path, "cannot open file"};
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return gnss::Error{path, "read error"};
  const std::string text = std::move(ss).str();
  return parse_antex(text, path);
}

}  // namespace ldrn::antex
