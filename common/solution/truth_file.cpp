#include "common/solution/truth_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "common/gnss/constants.hpp"
#include "common/gnss/text.hpp"
#include "common/solution/pos_file.hpp"

namespace ldrn::solution {

using gnss::Error;

namespace {

using gnss::trim;
using gnss::parse_double;
using gnss::split_csv;

void sort_unique(std::vector<TruthSample>& s) {
  std::stable_sort(s.begin(), s.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  s.erase(std::unique(s.begin(), s.end(), [](const auto& a, const auto& b) { return a.t == b.t; }),
          s.end());
}

std::vector<std::string_view> lines_of(std::string_view content) {
  std::vector<std::string_view> out;
  std::size_t pos = 0;
  while (pos < content.size()) {
    auto e = content.find('\n', pos);
    if (e == std::string_view::npos) e = content.size();
    out.push_back(content.substr(pos, e - pos));
    pos = e + 1;
  }
  return out;
}

}  // namespace

gnss::Result<TruthTrack> parse_truth_csv(std::string_view content, const std::string& name) {
  const auto lines = lines_of(content);
  std::map<std::string, std::size_t> col;
  std::size_t i = 0;
  for (; i < lines.size(); ++i) {
    std::string_view l = trim(lines[i]);
    if (l.empty()) continue;
    if (l.front() == '#') l = trim(l.substr(1));
    if (l.find("gps_week") != std::string_view::npos) {
      const auto names = split_csv(l);
      for (std::size_t k = 0; k < names.size(); ++k) col.emplace(std::string(names[k]), k);
      ++i;
      break;
    }
    if (lines[i].find_first_not_of(" \t\r") != std::string_view::npos && trim(lines[i]).front() != '#')
      return Error{name + ":" + std::to_string(i + 1), "CSV truth needs a header row with gps_week"};
  }
  const bool xyz = col.count("x_ecef_m") && col.count("y_ecef_m") && col.count("z_ecef_m");
  const bool llh = col.count("lat_deg") && col.count("lon_deg") && col.count("h_m");
  if (!col.count("gps_week") || !col.count("gps_tow_s") || (!xyz && !llh))
    return Error{name + ":" + std::to_string(i) + ":header",
                 "needs columns gps_week,gps_tow_s and x_ecef_m,y_ecef_m,z_ecef_m or "
                 "lat_deg,lon_deg,h_m"};
  const std::vector<std::string> need =
      xyz ? std::vector<std::string>{"gps_week", "gps_tow_s", "x_ecef_m", "y_ecef_m", "z_ecef_m"}
          : std::vector<std::string>{"gps_week", "gps_tow_s", "lat_deg", "lon_deg", "h_m"};
  TruthTrack tr;
  for (; i < lines.size(); ++i) {
    const std::string_view l = trim(lines[i]);
    if (l.empty() || l.front() == '#') continue;
    const auto f = split_csv(l);
    double v[5] = {0, 0, 0, 0, 0};
    std::optional<Error> err;
    for (std::size_t k = 0; k < need.size() && !err; ++k) {
      const std::size_t c = col.at(need[k]);
      const auto x = c < f.size() ? parse_double(f[c]) : std::nullopt;
      if (!x) err = Error{name + ":" + std::to_string(i + 1) + ":" + need[k], "missing or not a number"};
      else v[k] = *x;
    }
    if (!err && (v[0] < 0 || v[0] != std::floor(v[0])))
      err = Error{name + ":" + std::to_string(i + 1) + ":gps_week", "not a week number"};
    if (!err && (v[1] < 0 || v[1] >= gnss::kSecondsPerWeek))
      err = Error{name + ":" + std::to_string(i + 1) + ":gps_tow_s", "out of range [0, 604800)"};
    if (!err && llh && !xyz && std::abs(v[2]) > 90.0)
      err = Error{name + ":" + std::to_string(i + 1) + ":lat_deg", "out of range [-90, 90]"};
    if (err) {
      ++tr.bad_rows;
      if (tr.errors.size() < 100) tr.errors.push_back(*err);
      continue;
    }
    TruthSample s;
    s.t = gnss::GpsTime::from_week_tow(static_cast<int>(v[0]), v[1]);
    s.r_ecef_m = xyz ? gnss::Vec3(v[2], v[3], v[4])
                     : gnss::ecef_from_geodetic({v[2] * gnss::kDegToRad, v[3] * gnss::kDegToRad, v[4]});
    tr.samples.push_back(s);
  }
  if (tr.samples.empty()) return Error{name, "no valid truth samples"};
  sort_unique(tr.samples);
  return tr;
}

gnss::Result<TruthTrack> read_truth_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path, "cannot open truth file"};
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string content = ss.str();
  bool csv = false;
  for (const auto l0 : lines_of(content)) {
    const auto l = trim(l0);
    if (l.empty()) continue;
    if (l.front() == '%') break;
    if (l.find("gps_week") != std::string_view::npos) {
      csv = true;
      break;
    }
    if (l.front() != '#') break;
  }
  if (csv) return parse_truth_csv(content, path);
  PosFile pf = parse_pos(content, path);
  TruthTrack tr;
  tr.bad_rows = pf.bad_rows;
  tr.errors = std::move(pf.errors);
  for (const auto& r : pf.records) tr.samples.push_back({r.t, r.r_ecef_m});
  if (tr.samples.empty()) {
    if (!tr.errors.empty()) return Error{tr.errors.front().where, "no valid truth samples; first error: " + tr.errors.front().what};
    return Error{path, "no valid truth samples"};
  }
  sort_unique(tr.samples);
  return tr;
}

}  // namespace ldrn::solution
