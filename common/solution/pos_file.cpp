#include "common/solution/pos_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "common/gnss/constants.hpp"

namespace ldrn::solution {

using gnss::Error;
using gnss::GpsTime;
using gnss::Mat3;
using gnss::Vec3;

std::string to_string(Quality q) {
  switch (q) {
    case Quality::kFix: return "fix";
    case Quality::kFloat: return "float";
    case Quality::kSbas: return "sbas";
    case Quality::kDgps: return "dgps";
    case Quality::kSingle: return "single";
    case Quality::kPpp: return "ppp";
  }
  return "unknown";
}

std::optional<Quality> quality_from_int(int q) {
  if (q < 1 || q > 6) return std::nullopt;
  return static_cast<Quality>(q);
}

std::string to_string(PosFormat f) { return f == PosFormat::kLlh ? "llh" : "xyz"; }
std::string to_string(TimeForm f) { return f == TimeForm::kCalendar ? "hms" : "tow"; }
std::string to_string(TimeSystem s) {
  switch (s) {
    case TimeSystem::kGpst: return "GPST";
    case TimeSystem::kUtc: return "UTC";
    case TimeSystem::kJst: return "JST";
  }
  return "unknown";
}

namespace {

double signed_sqrt(double x) { return x < 0.0 ? -std::sqrt(-x) : std::sqrt(x); }
double signed_square(double x) { return x < 0.0 ? -x * x : x * x; }
double safe_sqrt(double x) { return std::sqrt(std::max(0.0, x)); }

Mat3 R_enu_at(const Vec3& r_ecef_m) {
  return gnss::R_enu_from_ecef(gnss::geodetic_from_ecef(r_ecef_m));
}

}  // namespace

std::array<double, 6> sd_columns(const PosRecord& rec, PosFormat format) {
  if (!rec.cov_ecef_m2) return {0, 0, 0, 0, 0, 0};
  const Mat3& P = *rec.cov_ecef_m2;
  if (format == PosFormat::kXyz) {
    return {safe_sqrt(P(0, 0)), safe_sqrt(P(1, 1)), safe_sqrt(P(2, 2)),
            signed_sqrt(P(0, 1)), signed_sqrt(P(1, 2)), signed_sqrt(P(2, 0))};
  }
  const Mat3 R = R_enu_at(rec.r_ecef_m);
  const Mat3 Q = R * P * R.transpose();  // e=0, n=1, u=2
  return {safe_sqrt(Q(1, 1)), safe_sqrt(Q(0, 0)), safe_sqrt(Q(2, 2)),
          signed_sqrt(Q(1, 0)), signed_sqrt(Q(0, 2)), signed_sqrt(Q(2, 1))};
}

Mat3 cov_from_sd_columns(const std::array<double, 6>& sd, PosFormat format, const Vec3& r_ecef_m) {
  Mat3 P;
  if (format == PosFormat::kXyz) {
    P(0, 0) = sd[0] * sd[0];
    P(1, 1) = sd[1] * sd[1];
    P(2, 2) = sd[2] * sd[2];
    P(0, 1) = P(1, 0) = signed_square(sd[3]);
    P(1, 2) = P(2, 1) = signed_square(sd[4]);
    P(2, 0) = P(0, 2) = signed_square(sd[5]);
    return P;
  }
  Mat3 Q;  // e=0, n=1, u=2
  Q(1, 1) = sd[0] * sd[0];
  Q(0, 0) = sd[1] * sd[1];
  Q(2, 2) = sd[2] * sd[2];
  Q(1, 0) = Q(0, 1) = signed_square(sd[3]);
  Q(0, 2) = Q(2, 0) = signed_square(sd[4]);
  Q(2, 1) = Q(1, 2) = signed_square(sd[5]);
  const Mat3 R = R_enu_at(r_ecef_m);
  return R.transpose() * Q * R;
}

// ---------------------------------------------------------------------------------------------
// Formatting

namespace {

std::string printf_string(const char* fmt, auto... args) {
  char buf[256];
  const int n = std::snprintf(buf, sizeof buf, fmt, args...);
  return std::string(buf, static_cast<std::size_t>(std::clamp(n, 0, 255)));
}

std::string header_line(const std::string& label, const std::string& value) {
  return printf_string("%% %-10s: %s\n", label.c_str(), value.c_str());
}

std::string obs_time_string(const GpsTime& t) {
  const GpsTime r = t.rounded(0.1);
  const gnss::CalendarTime c = r.to_calendar();
  return printf_string("%04d/%02d/%02d %02d:%02d:%04.1f GPST (week%04d %8.1fs)", c.year, c.month,
                       c.day, c.hour, c.minute, c.second, r.week(), r.tow_s());
}

constexpr const char* kLegendLlh =
    "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of "
    "satellites)\n";
constexpr const char* kLegendXyz =
    "% (x/y/z-ecef=WGS84,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n";

std::size_t time_width(TimeForm f) { return f == TimeForm::kCalendar ? 23 : 15; }

}  // namespace

std::string format_pos_time(const GpsTime& t, TimeForm form) {
  const GpsTime r = t.rounded(1e-3);
  if (form == TimeForm::kCalendar) return r.to_string();
  return printf_string("%4d %10.3f", r.week(), r.tow_s());
}

std::string format_pos_header(const PosHeaderInfo& info, const PosWriteOptions& opt) {
  std::string s = header_line("program", info.program);
  for (const auto& f : info.input_files) s += header_line("inp file", f);
  if (info.obs_start) s += header_line("obs start", obs_time_string(*info.obs_start));
  if (info.obs_end) s += header_line("obs end", obs_time_string(*info.obs_end));
  for (const auto& [k, v] : info.options) s += header_line(k, v);
  if (info.ref_pos_ecef_m) {
    const Vec3& r = *info.ref_pos_ecef_m;
    if (opt.format == PosFormat::kLlh) {
      const gnss::Geodetic g = gnss::geodetic_from_ecef(r);
      s += header_line("ref pos", printf_string("%.9f %14.9f %10.4f", g.lat_rad * gnss::kRadToDeg,
                                                g.lon_rad * gnss::kRadToDeg, g.h_m));
    } else {
      s += header_line("ref pos", printf_string("%.4f %14.4f %14.4f", r.x(), r.y(), r.z()));
    }
  }
  s += "%\n";
  s += opt.format == PosFormat::kLlh ? kLegendLlh : kLegendXyz;
  std::string cols = "%  GPST";
  cols.resize(time_width(opt.time_form), ' ');
  if (opt.format == PosFormat::kLlh) {
    cols += printf_string(" %14s %14s %10s", "latitude(deg)", "longitude(deg)", "height(m)");
    cols += printf_string(" %3s %3s %8s %8s %8s %8s %8s %8s", "Q", "ns", "sdn(m)", "sde(m)",
                          "sdu(m)", "sdne(m)", "sdeu(m)", "sdun(m)");
  } else {
    cols += printf_string(" %14s %14s %14s", "x-ecef(m)", "y-ecef(m)", "z-ecef(m)");
    cols += printf_string(" %3s %3s %8s %8s %8s %8s %8s %8s", "Q", "ns", "sdx(m)", "sdy(m)",
                          "sdz(m)", "sdxy(m)", "sdyz(m)", "sdzx(m)");
  }
  cols += printf_string(" %6s %6s\n", "age(s)", "ratio");
  return s + cols;
}

std::string format_pos_row(const PosRecord& rec, const PosWriteOptions& opt) {
  std::string s = format_pos_time(rec.t, opt.time_form);
  if (opt.format == PosFormat::kLlh) {
    const gnss::Geodetic g = gnss::geodetic_from_ecef(rec.r_ecef_m);
    s += printf_string(" %14.9f %14.9f %10.4f", g.lat_rad * gnss::kRadToDeg,
                       g.lon_rad * gnss::kRadToDeg, g.h_m);
  } else {
    s += printf_string(" %14.4f %14.4f %14.4f", rec.r_ecef_m.x(), rec.r_ecef_m.y(),
                       rec.r_ecef_m.z());
  }
  const auto sd = sd_columns(rec, opt.format);
  s += printf_string(" %3d %3d", static_cast<int>(rec.q), rec.ns);
  s += printf_string(" %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f", sd[0], sd[1], sd[2], sd[3], sd[4],
                     sd[5]);
  s += printf_string(" %6.2f %6.1f", rec.age_s, rec.ratio);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Reading

namespace {

std::vector<std::string_view> split_ws(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

std::optional<double> to_double(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<int> to_int(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  int v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

// Parses "yyyy/mm/dd" + "hh:mm:ss.sss" or "week" + "tow" in the file's time scale.
std::optional<GpsTime> parse_time(std::string_view a, std::string_view b, TimeSystem ts) {
  GpsTime t;
  gnss::CalendarTime c;
  if (a.find('/') != std::string_view::npos) {
    if (a.size() != 10 || a[4] != '/' || a[7] != '/' || b.size() < 8 || b[2] != ':' ||
        b[5] != ':')
      return std::nullopt;
    const auto y = to_int(a.substr(0, 4)), mo = to_int(a.substr(5, 2)), d = to_int(a.substr(8, 2));
    const auto h = to_int(b.substr(0, 2)), mi = to_int(b.substr(3, 2));
    const auto sec = to_double(b.substr(6));
    if (!y || !mo || !d || !h || !mi || !sec) return std::nullopt;
    if (*mo < 1 || *mo > 12 || *d < 1 || *d > 31 || *h < 0 || *h > 23 || *mi < 0 || *mi > 59 ||
        *sec < 0.0 || *sec >= 61.0)
      return std::nullopt;
    c = {*y, *mo, *d, *h, *mi, *sec};
    t = GpsTime::from_calendar(c);
  } else {
    const auto w = to_int(a);
    const auto tow = to_double(b);
    if (!w || !tow || *w < 0 || *tow < 0.0 || *tow >= gnss::kSecondsPerWeek) return std::nullopt;
    t = GpsTime::from_week_tow(*w, *tow);
  }
  if (ts == TimeSystem::kGpst) return t;
  if (ts == TimeSystem::kJst) t = t - 9.0 * 3600.0;
  // t now holds a UTC calendar time read as if it were GPST.
  const gnss::CalendarTime utc = t.to_calendar();
  return t + static_cast<double>(gnss::leap_seconds_at_utc(utc));
}

struct ColumnLine {
  std::optional<PosFormat> format;  // nullopt: unsupported variant
  TimeSystem ts = TimeSystem::kGpst;
};

// Recognises the "%  GPST  latitude(deg) ..." line; nullopt if the line is another comment.
std::optional<ColumnLine> parse_column_line(std::string_view line) {
  const auto tok = split_ws(line.substr(1));
  if (tok.size() < 2) return std::nullopt;
  ColumnLine cl;
  if (tok[0] == "GPST") cl.ts = TimeSystem::kGpst;
  else if (tok[0] == "UTC") cl.ts = TimeSystem::kUtc;
  else if (tok[0] == "JST") cl.ts = TimeSystem::kJst;
  else return std::nullopt;
  if (tok[1] == "latitude(deg)") cl.format = PosFormat::kLlh;
  else if (tok[1] == "x-ecef(m)") cl.format = PosFormat::kXyz;
  return cl;
}

constexpr std::array<const char*, 13> kFieldsLlh = {
    "latitude", "longitude", "height", "Q", "ns", "sdn", "sde", "sdu", "sdne", "sdeu", "sdun",
    "age", "ratio"};
constexpr std::array<const char*, 13> kFieldsXyz = {
    "x-ecef", "y-ecef", "z-ecef", "Q", "ns", "sdx", "sdy", "sdz", "sdxy", "sdyz", "sdzx",
    "age", "ratio"};

struct Parser {
  PosFile out;
  std::string name;
  bool format_known = false;
  std::optional<std::size_t> unsupported_line;  // column line of an unsupported variant

  void bad(std::size_t line_no, const std::string& field, const std::string& what) {
    ++out.bad_rows;
    if (out.errors.size() < kMaxStoredErrors)
      out.errors.push_back(Error{name + ":" + std::to_string(line_no) + ":" + field, what});
  }

  void row(std::string_view line, std::size_t line_no) {
    const auto tok = split_ws(line);
    if (unsupported_line)
      return bad(line_no, "header",
                 "unsupported solution format (column line " + std::to_string(*unsupported_line) +
                     "): only llh in degrees and xyz are read");
    if (tok.size() < 15)
      return bad(line_no, "columns", "expected at least 15 fields, got " + std::to_string(tok.size()));
    const auto t = parse_time(tok[0], tok[1], out.time_system);
    if (!t) return bad(line_no, "time", "bad time '" + std::string(tok[0]) + " " + std::string(tok[1]) + "'");
    std::array<double, 13> v{};
    if (!format_known) {  // no column line: guess from the magnitude of the first row
      const auto a = to_double(tok[2]), b = to_double(tok[3]), c = to_double(tok[4]);
      if (!a || !b || !c) return bad(line_no, "position", "not a number");
      out.format = std::hypot(*a, *b, *c) > 1e6 ? PosFormat::kXyz : PosFormat::kLlh;
      format_known = true;
    }
    const auto& names = out.format == PosFormat::kLlh ? kFieldsLlh : kFieldsXyz;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const auto x = to_double(tok[i + 2]);
      if (!x) return bad(line_no, names[i], "not a number: '" + std::string(tok[i + 2]) + "'");
      v[i] = *x;
    }
    PosRecord rec;
    rec.t = *t;
    if (out.format == PosFormat::kLlh) {
      if (std::abs(v[0]) > 90.0) return bad(line_no, names[0], "out of range [-90, 90]");
      if (v[1] < -180.0 || v[1] > 360.0) return bad(line_no, names[1], "out of range [-180, 360]");
      rec.r_ecef_m = gnss::ecef_from_geodetic({v[0] * gnss::kDegToRad, v[1] * gnss::kDegToRad, v[2]});
    } else {
      rec.r_ecef_m = Vec3(v[0], v[1], v[2]);
    }
    const auto q = to_int(tok[5]);
    if (!q || !quality_from_int(*q)) return bad(line_no, "Q", "not a quality flag 1..6: '" + std::string(tok[5]) + "'");
    rec.q = *quality_from_int(*q);
    const auto ns = to_int(tok[6]);
    if (!ns || *ns < 0) return bad(line_no, "ns", "not a satellite count: '" + std::string(tok[6]) + "'");
    rec.ns = *ns;
    for (std::size_t i = 5; i < 8; ++i)
      if (v[i] < 0.0) return bad(line_no, names[i], "negative standard deviation");
    rec.cov_ecef_m2 = cov_from_sd_columns({v[5], v[6], v[7], v[8], v[9], v[10]}, out.format,
                                          rec.r_ecef_m);
    rec.age_s = v[11];
    rec.ratio = v[12];
    out.records.push_back(rec);
  }

  void comment(std::string_view line, std::size_t line_no) {
    out.header_lines.emplace_back(line);
    if (line.front() != '%' || out.has_column_line) return;
    const auto cl = parse_column_line(line);
    if (!cl) return;
    out.has_column_line = true;
    out.time_system = cl->ts;
    if (cl->format) {
      out.format = *cl->format;
      format_known = true;
    } else {
      unsupported_line = line_no;
    }
  }
};

}  // namespace

PosFile parse_pos(std::string_view content, const std::string& name) {
  Parser p;
  p.name = name;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < content.size()) {
    std::size_t e = content.find('\n', pos);
    if (e == std::string_view::npos) e = content.size();
    std::string_view line = content.substr(pos, e - pos);
    pos = e + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos) continue;
    if (line[first] == '%' || line[first] == '#') {
      p.comment(line.substr(first), line_no);
      continue;
    }
    p.row(line, line_no);
  }
  return std::move(p.out);
}

gnss::Result<PosFile> read_pos(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path, "cannot open solution file"};
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Error{path, "read error"};
  return parse_pos(ss.str(), path);
}

// ---------------------------------------------------------------------------------------------
// Writing

gnss::Result<PosWriter> PosWriter::open(const std::string& path, const PosWriteOptions& opt) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "wb"));
  if (!f) return Error{path, "cannot create solution file"};
  return PosWriter(std::move(f), path, opt);
}

gnss::Status PosWriter::put(const std::string& s) {
  if (std::fwrite(s.data(), 1, s.size(), file_.get()) != s.size())
    return Error{path_, "write failed"};
  return {};
}

gnss::Status PosWriter::write_header(const PosHeaderInfo& info) {
  return put(format_pos_header(info, opt_));
}

gnss::Status PosWriter::write(const PosRecord& rec) { return put(format_pos_row(rec, opt_) + "\n"); }

gnss::Status PosWriter::flush() {
  if (std::fflush(file_.get()) != 0) return Error{path_, "flush failed"};
  return {};
}

gnss::Status write_pos(const std::string& path, const PosHeaderInfo& info,
                       const std::vector<PosRecord>& records, const PosWriteOptions& opt) {
  auto w = PosWriter::open(path, opt);
  if (!w) return w.error();
  if (auto s = w->write_header(info); !s) return s;
  for (const auto& r : records)
    if (auto s = w->write(r); !s) return s;
  return w->flush();
}

}  // namespace ldrn::solution
