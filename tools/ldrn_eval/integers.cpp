#include "tools/ldrn_eval/integers.hpp"

#include <charconv>
#include <fstream>
#include <sstream>

namespace ldrn::eval {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) f.push_back(x);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

template <class T>
bool parse_num(const std::string& s, T& out) {
  const auto* b = s.data();
  const auto* e = s.data() + s.size();
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

struct Csv {
  std::ifstream in;
  std::string path;
  std::size_t line_no = 0;
  std::string where(const std::string& field) const { return path + ":" + std::to_string(line_no) + ":" + field; }
};

gnss::Result<Csv> open_csv(const std::string& path, const std::string& header) {
  Csv c;
  c.path = path;
  c.in.open(path);
  if (!c.in) return gnss::Error{path, "cannot open"};
  std::string h;
  if (!std::getline(c.in, h)) return gnss::Error{path + ":1", "empty file"};
  c.line_no = 1;
  if (!h.empty() && h.back() == '\r') h.pop_back();
  if (h != header) return gnss::Error{path + ":1:header", "expected '" + header + "'"};
  return c;
}

// Every non-empty data line as its fields (exactly n_fields, else an error naming the line);
// fn(fields) returns an error for a bad row, which stops the read.
template <class Fn>
gnss::Status each_row(Csv& c, std::size_t n_fields, Fn&& fn) {
  std::string line;
  while (std::getline(c.in, line)) {
    ++c.line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto f = split(line);
    if (f.size() != n_fields) return gnss::Error{c.where("row"), "expected " + std::to_string(n_fields) + " fields"};
    if (auto st = fn(f); !st) return st;
  }
  return {};
}

// week, tow -> time; sat -> SatId (fields i, i + 1 and k).
bool parse_time(const std::vector<std::string>& f, std::size_t i, gnss::GpsTime& t) {
  int week = 0;
  double tow = 0;
  if (!parse_num(f[i], week) || !parse_num(f[i + 1], tow) || week < 0 || tow < 0 || tow >= 604800) return false;
  t = gnss::GpsTime::from_week_tow(week, tow);
  return true;
}

}  // namespace

gnss::Result<std::vector<metrics::LockRow>> read_ambiguities(const std::string& path) {
  auto c = open_csv(path, "receiver,gps_week,gps_tow_s,sat,signal,ambiguity_cyc,path");
  if (!c) return c.error();
  std::vector<metrics::LockRow> rows;
  const auto st = each_row(*c, 7, [&](const std::vector<std::string>& f) -> gnss::Status {
    metrics::LockRow r;
    r.receiver = f[0];
    if (r.receiver.empty()) return gnss::Error{c->where("receiver"), "empty"};
    if (!parse_time(f, 1, r.t)) return gnss::Error{c->where("gps_week,gps_tow_s"), "bad time"};
    const auto sat = gnss::SatId::parse(f[3]);
    if (!sat) return gnss::Error{c->where("sat"), "bad satellite '" + f[3] + "'"};
    r.sat = *sat;
    if (f[4].size() != 2) return gnss::Error{c->where("signal"), "expected a RINEX signal code like 1C"};
    r.band = f[4][0];
    if (!parse_num(f[5], r.n_cyc)) return gnss::Error{c->where("ambiguity_cyc"), "not an integer: '" + f[5] + "'"};
    if (f[6] != "los" && f[6] != "reflected") return gnss::Error{c->where("path"), "expected los or reflected"};
    r.line_of_sight = f[6] == "los";
    rows.push_back(std::move(r));
    return {};
  });
  if (!st) return st.error();
  return rows;
}

gnss::Result<std::vector<metrics::FixedDdRow>> read_fixed_integers(const std::string& path) {
  auto c = open_csv(path, "gps_week,gps_tow_s,sat,ref,band,n_cyc");
  if (!c) return c.error();
  std::vector<metrics::FixedDdRow> rows;
  const auto st = each_row(*c, 6, [&](const std::vector<std::string>& f) -> gnss::Status {
    metrics::FixedDdRow r;
    if (!parse_time(f, 0, r.t)) return gnss::Error{c->where("gps_week,gps_tow_s"), "bad time"};
    const auto sat = gnss::SatId::parse(f[2]), ref = gnss::SatId::parse(f[3]);
    if (!sat) return gnss::Error{c->where("sat"), "bad satellite '" + f[2] + "'"};
    if (!ref) return gnss::Error{c->where("ref"), "bad satellite '" + f[3] + "'"};
    r.sat = *sat;
    r.ref = *ref;
    if (f[4].size() != 1) return gnss::Error{c->where("band"), "expected one band digit"};
    r.band = f[4][0];
    if (!parse_num(f[5], r.n_cyc)) return gnss::Error{c->where("n_cyc"), "not an integer: '" + f[5] + "'"};
    rows.push_back(r);
    return {};
  });
  if (!st) return st.error();
  return rows;
}

}  // namespace ldrn::eval
