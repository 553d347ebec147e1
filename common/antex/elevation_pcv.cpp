#include "common/antex/elevation_pcv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include "common/gnss/constants.hpp"
#include "common/gnss/text.hpp"

namespace ldrn::antex {
namespace {

using gnss::parse_double;
using gnss::split_csv;
using gnss::trim;

}  // namespace

double ElevationPcv::at(double el_rad) const {
  const double el = std::clamp(el_rad * gnss::kRadToDeg, el_deg.front(), el_deg.back());
  auto hi = std::upper_bound(el_deg.begin(), el_deg.end(), el);
  if (hi == el_deg.end()) return pcv_m.back();
  if (hi == el_deg.begin()) return pcv_m.front();
  const auto i = static_cast<std::size_t>(hi - el_deg.begin()) - 1;
  const double t = (el - el_deg[i]) / (el_deg[i + 1] - el_deg[i]);
  return pcv_m[i] * (1.0 - t) + pcv_m[i + 1] * t;
}

gnss::Result<std::map<char, ElevationPcv>> parse_elevation_pcv_csv(std::string_view text,
                                                                   const std::string& source_name) {
  auto where = [&](int line, std::string_view col) {
    return source_name + ":" + std::to_string(std::max(line, 1)) + ":" + std::string(col);
  };
  std::vector<std::string> header;
  std::vector<char> bands;
  std::map<char, ElevationPcv> out;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    auto nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view raw = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    for (const char c : raw) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 && c != '\t' && c != '\r') return gnss::Error{where(line_no, "text"), "non-text byte (binary file?)"};
    }
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    const auto fields = split_csv(line);
    if (header.empty()) {
      if (fields.size() < 2 || fields[0] != "el_deg")
        return gnss::Error{where(line_no, "header"), "expected header 'el_deg,l1_m[,l2_m...]'"};
      for (std::size_t i = 1; i < fields.size(); ++i) {
        const auto f = fields[i];
        if (f.size() != 4 || f[0] != 'l' || f[2] != '_' || f[3] != 'm' || f[1] < '1' || f[1] > '9')
          return gnss::Error{where(line_no, f), "column name must be l<band>_m, e.g. l1_m"};
        if (out.count(f[1])) return gnss::Error{where(line_no, f), "duplicate column"};
        bands.push_back(f[1]);
        out[f[1]] = {};
      }
      header.assign(fields.begin(), fields.end());
      continue;
    }
    if (fields.size() != header.size())
      return gnss::Error{where(line_no, "row"), "expected " + std::to_string(header.size()) + " columns, found " +
                                                   std::to_string(fields.size())};
    std::vector<double> v(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const auto d = parse_double(fields[i]);
      if (!d) return gnss::Error{where(line_no, header[i]), "bad number '" + std::string(fields[i]) + "'"};
      v[i] = *d;
    }
    if (v[0] < -90.0 || v[0] > 90.0) return gnss::Error{where(line_no, "el_deg"), "elevation outside [-90, 90]"};
    const auto& first = out[bands[0]].el_deg;
    if (!first.empty() && !(v[0] > first.back()))
      return gnss::Error{where(line_no, "el_deg"), "elevations must be strictly increasing"};
    for (std::size_t i = 1; i < v.size(); ++i) {
      out[bands[i - 1]].el_deg.push_back(v[0]);
      out[bands[i - 1]].pcv_m.push_back(v[i]);
    }
  }
  if (header.empty()) return gnss::Error{where(line_no, "header"), "empty file: no header"};
  if (out[bands[0]].el_deg.size() < 2) return gnss::Error{where(line_no, "el_deg"), "need at least two rows"};
  return out;
}

gnss::Result<std::map<char, ElevationPcv>> read_elevation_pcv_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return gnss::Error{path, "cannot open file"};
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return gnss::Error{path, "read error"};
  return parse_elevation_pcv_csv(ss.str(), path);
}

}  // namespace ldrn::antex
