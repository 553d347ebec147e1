#include "common/nav/sp3.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace ldrn::nav {

namespace {

std::string_view cols(std::string_view line, size_t col, size_t width) {
  if (col >= line.size()) return {};
  return line.substr(col, width);
}

std::optional<double> number(std::string_view f) {
  while (!f.empty() && f.front() == ' ') f.remove_prefix(1);
  while (!f.empty() && (f.back() == ' ' || f.back() == '\r')) f.remove_suffix(1);
  if (f.empty() || f.size() > 30) return std::nullopt;
  char buf[32];
  for (size_t i = 0; i < f.size(); ++i) {
    const char c = f[i];
    if (!((c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.')) return std::nullopt;
    buf[i] = c;
  }
  buf[f.size()] = '\0';
  char* end = nullptr;
  const double v = std::strtod(buf, &end);
  if (end != buf + f.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

gnss::Error err(const std::string& name, size_t line, const char* field, const char* what) {
  return {name + ":" + std::to_string(line) + ":" + field, what};
}

}  // namespace

gnss::Result<Sp3File> read_sp3_string(std::string_view text, const std::string& name) {
  Sp3File f;
  size_t pos = 0, line_no = 0;
  bool first = true, seen_c = false;
  while (pos < text.size()) {
    size_t e = text.find('\n', pos);
    if (e == std::string_view::npos) e = text.size();
    std::string_view line = text.substr(pos, e - pos);
    pos = e + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (first) {
      if (line.size() < 2 || line[0] != '#' || (line[1] != 'c' && line[1] != 'd'))
        return err(name, line_no, "version", "not an SP3-c/d file");
      first = false;
      continue;
    }
    if (line.starts_with("%c") && !seen_c) {
      seen_c = true;
      const std::string_view ts = cols(line, 9, 3);
      if (ts != "GPS" && ts != "GAL" && ts != "ccc")
        return err(name, line_no, "time system", "unsupported SP3 time system");
    } else if (line.starts_with("* ")) {
      const auto y = number(cols(line, 3, 4)), mo = number(cols(line, 8, 2)), d = number(cols(line, 11, 2)),
                 h = number(cols(line, 14, 2)), mi = number(cols(line, 17, 2)), s = number(cols(line, 20, 11));
      if (!y || !mo || !d || !h || !mi || !s || *mo < 1 || *mo > 12 || *d < 1 || *d > 31 || *h < 0 ||
          *h > 23 || *mi < 0 || *mi > 59 || *s < 0 || *s >= 61 || *y < 1980 || *y > 2200)
        return err(name, line_no, "epoch", "bad epoch");
      Sp3Epoch ep;
      ep.time = gnss::GpsTime::from_calendar({static_cast<int>(*y), static_cast<int>(*mo), static_cast<int>(*d),
                                              static_cast<int>(*h), static_cast<int>(*mi), *s});
      f.epochs.push_back(std::move(ep));
    } else if (line.size() > 1 && line[0] == 'P' && !f.epochs.empty()) {
      const auto sat = gnss::SatId::parse(cols(line, 1, 3));
      const auto x = number(cols(line, 4, 14)), y = number(cols(line, 18, 14)), z = number(cols(line, 32, 14));
      if (!sat || !x || !y || !z) return err(name, line_no, "position", "bad position record");
      if (*x == 0.0 && *y == 0.0 && *z == 0.0) continue;  // absent
      Sp3Sat s;
      s.sat = *sat;
      s.r_ecef_m = gnss::Vec3(*x, *y, *z) * 1e3;
      const auto c = number(cols(line, 46, 14));
      if (c && std::abs(*c) < 999999.0) s.clock_s = *c * 1e-6;
      f.epochs.back().sats.push_back(s);
    }
  }
  if (first) return err(name, 1, "version", "empty file");
  return f;
}

gnss::Result<Sp3File> read_sp3(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return gnss::Error{path, "cannot open file"};
  std::ostringstream ss;
  ss << in.rdbuf();
  return read_sp3_string(ss.str(), path);
}

}  // namespace ldrn::nav
