// RINEX observation reader (format notes in obs.hpp).
#include <algorithm>
#include <array>
#include <fstream>

#include "common/rinex/fields.hpp"
#include "common/rinex/line_source.hpp"
#include "common/rinex/obs.hpp"
#include "common/rinex/obs_codes.hpp"

namespace ldrn::rinex {

using detail::field;
using detail::is_blank;
using detail::Line;
using detail::ObsKind;
using detail::Parsed;
using detail::parse_fixed;
using detail::parse_int;
using detail::trim;

namespace {

constexpr int kMaxObsTypes = 999;
constexpr std::size_t kMaxV2SatsPerLine = 12;

enum class TimeSystem : uint8_t { kGps, kBdt, kGlo };

struct Column {
  int16_t slot = -1;  // index into SysPlan::signals, -1 = ignored code
  ObsKind kind = ObsKind::kCode;
};

// How the columns of one system's observation records map into signals.
struct SysPlan {
  std::vector<Column> cols;
  std::vector<std::string> codes;  // the file's code per column, for error locations
  std::vector<gnss::Signal> signals;
};

struct EpochHead {
  gnss::CalendarTime cal;
  bool has_date = false;
  int flag = 0;
  int nsat = 0;
  std::optional<double> clock_s;
  bool bad_clock = false;
};

enum class SatParse : uint8_t { kOk, kSkip, kBad };

SatParse parse_sat(std::string_view s, gnss::SatId& out) {
  if (s.size() < 3) return SatParse::kBad;
  const char c = s[0];
  if (!gnss::system_from_rinex_char(c)) {
    // A letter with a number: a system gnss::System does not know (skipped); anything else is bad.
    const bool letter = c >= 'A' && c <= 'Z';
    const bool num = (s[1] == ' ' || detail::is_digit(s[1])) && detail::is_digit(s[2]);
    return letter && num ? SatParse::kSkip : SatParse::kBad;
  }
  const auto id = gnss::SatId::parse(s.substr(0, 3));
  if (!id) return SatParse::kBad;
  out = *id;
  return SatParse::kOk;
}

bool valid_calendar(const gnss::CalendarTime& c) {
  return c.year >= 1980 && c.year <= 2200 && c.month >= 1 && c.month <= 12 && c.day >= 1 && c.day <= 31 &&
         c.hour >= 0 && c.hour <= 23 && c.minute >= 0 && c.minute <= 59 && c.second >= 0.0 && c.second < 61.0;
}

// Parses the date fields; returns the failing field name or nullptr.
const char* parse_date(std::string_view line, const std::array<std::size_t, 6>& col,
                       const std::array<std::size_t, 6>& width, gnss::CalendarTime& c) {
  static constexpr const char* kNames[6] = {"year", "month", "day", "hour", "minute", "second"};
  int* ints[5] = {&c.year, &c.month, &c.day, &c.hour, &c.minute};
  for (int i = 0; i < 5; ++i)
    if (parse_int(field(line, col[i], width[i]), *ints[i]) != Parsed::kOk) return kNames[i];
  if (parse_fixed(field(line, col[5], width[5]), c.second) != Parsed::kOk) return "second";
  if (!valid_calendar(c)) {
    if (c.month < 1 || c.month > 12) return "month";
    if (c.day < 1 || c.day > 31) return "day";
    if (c.hour < 0 || c.hour > 23) return "hour";
    if (c.minute < 0 || c.minute > 59) return "minute";
    if (c.second < 0.0 || c.second >= 61.0) return "second";
    return "year";
  }
  return nullptr;
}

// Flag and count shared by both versions; the date may be blank for event flags 2-5.
const char* parse_flag_count(std::string_view line, std::size_t flag_col, std::size_t n_col, EpochHead& e) {
  if (parse_int(field(line, flag_col, 1), e.flag) != Parsed::kOk || e.flag < 0 || e.flag > 6) return "flag";
  if (parse_int(field(line, n_col, 3), e.nsat) != Parsed::kOk || e.nsat < 0 || e.nsat > kMaxObsTypes) return "numsat";
  return nullptr;
}

// RINEX 3: "> yyyy mm dd hh mm ss.sssssss  f nnn      clock(F15.12)"
const char* parse_epoch_v3(std::string_view line, EpochHead& e) {
  if (line.size() < 35) return "epoch";
  if (const char* f = parse_flag_count(line, 31, 32, e)) return f;
  const auto date = field(line, 2, 27);
  if (is_blank(date) && e.flag >= 2 && e.flag <= 5) return nullptr;
  if (const char* f = parse_date(line, {2, 7, 10, 13, 16, 18}, {4, 2, 2, 2, 2, 11}, e.cal)) return f;
  e.has_date = true;
  double clk = 0.0;
  const Parsed pc = parse_fixed(field(line, 41, 15), clk);
  if (pc == Parsed::kOk) e.clock_s = clk;
  e.bad_clock = pc == Parsed::kBad;
  return nullptr;
}

// RINEX 2: " yy mm dd hh mm ss.sssssss  fnnn" + 12 satellites + clock (F12.9, cols 69-80).
const char* parse_epoch_v2(std::string_view line, EpochHead& e) {
  if (line.size() < 32) return "epoch";
  for (const std::size_t c : {0u, 3u, 6u, 9u, 12u})
    if (line[c] != ' ') return "epoch";
  if (const char* f = parse_flag_count(line, 28, 29, e)) return f;
  const auto date = field(line, 1, 25);
  if (is_blank(date) && e.flag >= 2 && e.flag <= 5) return nullptr;
  gnss::CalendarTime& c = e.cal;
  int yy = 0;
  if (parse_int(field(line, 1, 2), yy) != Parsed::kOk || yy < 0) return "year";
  // Two-digit year: 80-99 -> 19xx, 00-79 -> 20xx (RINEX 2.11 section 6.5).
  c.year = yy < 80 ? 2000 + yy : 1900 + yy;
  int* ints[4] = {&c.month, &c.day, &c.hour, &c.minute};
  static constexpr const char* kNames[4] = {"month", "day", "hour", "minute"};
  for (int i = 0; i < 4; ++i)
    if (parse_int(field(line, 4 + 3 * static_cast<std::size_t>(i), 2), *ints[i]) != Parsed::kOk) return kNames[i];
  if (parse_fixed(field(line, 15, 11), c.second) != Parsed::kOk) return "second";
  if (!valid_calendar(c)) return "epoch";
  e.has_date = true;
  double clk = 0.0;
  const Parsed pc = parse_fixed(field(line, 68, 12), clk);
  if (pc == Parsed::kOk) e.clock_s = clk;
  e.bad_clock = pc == Parsed::kBad;
  return nullptr;
}

}  // namespace

struct ObsReader::Impl {
  std::string name;
  detail::LineSource src;
  ObsHeader header;
  ReadStats stats;
  std::optional<gnss::Error> fatal;
  int major = 3;
  TimeSystem tsys = TimeSystem::kGps;
  std::array<SysPlan, gnss::kNumSystems> plans;
  std::vector<std::string> v2_types;
  bool resync = false;  // skipping lines until the next epoch record
  std::vector<std::pair<gnss::SatId, bool>> v2_sats;  // satellite list of the epoch, bool = known system

  Impl(std::string n, detail::LineSource s) : name(std::move(n)), src(std::move(s)) {}

  std::string where(std::size_t line, std::string_view fld) const {
    std::string w = name;
    w += ':';
    w += std::to_string(line);
    w += ':';
    w += fld;
    return w;
  }
  void error(std::size_t line, std::string_view fld, std::string what) {
    ++stats.error_count;
    if (stats.errors.size() < kMaxStoredErrors) stats.errors.push_back({where(line, fld), std::move(what)});
  }
  gnss::Error header_error(std::size_t line, std::string_view fld, std::string what) const {
    return {where(line, fld), std::move(what)};
  }

  gnss::Status parse_header();
  gnss::Status header_line(std::string_view text, std::size_t line_no, std::string_view label);
  gnss::Status finish_header(std::size_t line_no);
  void build_plans();
  gnss::GpsTime to_gpst(const gnss::CalendarTime& c) const;

  std::optional<gnss::ObsEpoch> next_v3();
  std::optional<gnss::ObsEpoch> next_v2();
  void skip_records(int n, bool stop_at_gt);
  bool read_values(std::string_view text, std::size_t line_no, std::size_t base_col, std::size_t first_col_index,
                   std::size_t ncols, const SysPlan& plan);
  void start_sat(const gnss::SatId& id, const SysPlan& plan, gnss::SatObs& so);
  void finish_sat(gnss::SatObs& so, gnss::ObsEpoch& ep);
  std::vector<gnss::SignalObs> scratch;  // one satellite's signals while its fields are read
  std::optional<gnss::ObsEpoch> eof_in_epoch(std::size_t line_no, const EpochHead& eh);
  // A flag 0/1 epoch dropped after its epoch line parsed: its time is known (ReadStats).
  void note_skipped_time(const EpochHead& eh) {
    if (eh.flag <= 1 && eh.has_date) stats.skipped_epoch_times.push_back(to_gpst(eh.cal));
  }

  // Header parsing state.
  std::optional<gnss::System> cur_sys;  // system of the SYS / # / OBS TYPES list being read
  bool cur_sys_known = false;
  int cur_remaining = 0;
  int v2_remaining = 0;
  bool have_types = false;
  std::string tsys_name;
};

gnss::GpsTime ObsReader::Impl::to_gpst(const gnss::CalendarTime& c) const {
  switch (tsys) {
    case TimeSystem::kGps: return gnss::GpsTime::from_calendar(c);
    case TimeSystem::kBdt: return gnss::GpsTime::from_calendar(c) + 14.0;
    case TimeSystem::kGlo: return gnss::gps_from_utc(c);
  }
  return gnss::GpsTime::from_calendar(c);
}

gnss::Status ObsReader::Impl::parse_header() {
  auto first = src.next();
  if (!first) return header_error(1, "file", src.io_error() ? "read error" : "empty file");
  if (first->too_long) return header_error(1, "file", "not a RINEX file: first line longer than 64 KiB");
  {
    const std::string_view t = first->text;
    const std::string_view label = trim(field(t, 60, 20));
    if (t.substr(0, 6) == "CRINEX" || label.substr(0, 6) == "CRINEX")
      return header_error(1, "RINEX VERSION / TYPE", "Hatanaka-compressed (CRINEX) files are not supported");
    if (label != "RINEX VERSION / TYPE")
      return header_error(1, "RINEX VERSION / TYPE", "not a RINEX file: first record is not RINEX VERSION / TYPE");
    double v = 0.0;
    if (parse_fixed(field(t, 0, 9), v) != Parsed::kOk) return header_error(1, "RINEX VERSION / TYPE", "bad version");
    if (v < 2.0 || v >= 5.0) return header_error(1, "RINEX VERSION / TYPE", "unsupported RINEX version " + std::string(trim(field(t, 0, 9))));
    header.version = v;
    major = v < 3.0 ? 2 : 3;
    const char type = t.size() > 20 ? t[20] : ' ';
    if (type != 'O')
      return header_error(1, "RINEX VERSION / TYPE",
                          std::string("not an observation file (file type '") + type + "')");
    header.file_type = 'O';
    const char sys = t.size() > 40 ? t[40] : ' ';
    header.sat_system = sys == ' ' ? 'G' : sys;
  }
  for (;;) {
    auto l = src.next();
    if (!l) {
      if (src.io_error()) return header_error(src.line_number(), "file", "read error");
      return header_error(src.line_number(), "END OF HEADER", "end of file inside the header");
    }
    if (l->too_long) return header_error(l->number, "line", "header line longer than 64 KiB");
    const std::string_view label = trim(field(l->text, 60, 20));
    if (label == "END OF HEADER") return finish_header(l->number);
    if (auto st = header_line(l->text, l->number, label); !st) return st;
  }
}

gnss::Status ObsReader::Impl::header_line(std::string_view t, std::size_t ln, std::string_view label) {
  auto str = [&](std::size_t col, std::size_t w) { return std::string(trim(field(t, col, w))); };
  auto vec3 = [&](std::optional<gnss::Vec3>& out) -> gnss::Status {
    gnss::Vec3 v;
    int blanks = 0;
    for (int i = 0; i < 3; ++i) {
      const Parsed p = parse_fixed(field(t, 14 * static_cast<std::size_t>(i), 14), v[i]);
      if (p == Parsed::kBad) return header_error(ln, label, "bad number");
      blanks += p == Parsed::kBlank;
    }
    if (blanks == 3) return gnss::Status::success();
    if (blanks != 0) return header_error(ln, label, "missing coordinate");
    out = v;
    return gnss::Status::success();
  };
  if (major == 3 && label != "SYS / # / OBS TYPES" && cur_remaining > 0)
    return header_error(ln, "SYS / # / OBS TYPES", "obs type list ends early (missing continuation line)");
  if (major == 2 && label != "# / TYPES OF OBSERV" && v2_remaining > 0)
    return header_error(ln, "# / TYPES OF OBSERV", "obs type list ends early (missing continuation line)");

  if (label == "COMMENT") {
    header.comments.emplace_back(trim(field(t, 0, 60)));
  } else if (label == "PGM / RUN BY / DATE") {
    header.program = str(0, 20);
    header.run_by = str(20, 20);
    header.date = str(40, 20);
  } else if (label == "MARKER NAME") {
    header.marker_name = str(0, 60);
  } else if (label == "MARKER NUMBER") {
    header.marker_number = str(0, 20);
  } else if (label == "MARKER TYPE") {
    header.marker_type = str(0, 20);
  } else if (label == "OBSERVER / AGENCY") {
    header.observer = str(0, 20);
    header.agency = str(20, 40);
  } else if (label == "REC # / TYPE / VERS") {
    header.receiver_number = str(0, 20);
    header.receiver_type = str(20, 20);
    header.receiver_version = str(40, 20);
  } else if (label == "ANT # / TYPE") {
    header.antenna_number = str(0, 20);
    header.antenna_type = str(20, 20);
  } else if (label == "APPROX POSITION XYZ") {
    return vec3(header.approx_position_ecef_m);
  } else if (label == "ANTENNA: DELTA H/E/N") {
    std::optional<gnss::Vec3> d;
    if (auto st = vec3(d); !st) return st;
    if (d) header.antenna_delta_hen_m = *d;
  } else if (label == "INTERVAL") {
    double v = 0.0;
    const Parsed p = parse_fixed(field(t, 0, 10), v);
    if (p == Parsed::kBad || (p == Parsed::kOk && v < 0.0)) return header_error(ln, label, "bad interval");
    if (p == Parsed::kOk && v > 0.0) header.interval_s = v;
  } else if (label == "LEAP SECONDS") {
    int v = 0;
    const Parsed p = parse_int(field(t, 0, 6), v);
    if (p == Parsed::kBad) return header_error(ln, label, "bad leap seconds");
    if (p == Parsed::kOk) header.leap_seconds = v;
  } else if (label == "TIME OF FIRST OBS") {
    gnss::CalendarTime c;
    if (const char* f = parse_date(t, {0, 6, 12, 18, 24, 30}, {6, 6, 6, 6, 6, 13}, c))
      return header_error(ln, label, std::string("bad ") + f);
    tsys_name = str(48, 3);
    header.time_first_obs = gnss::GpsTime::from_calendar(c);  // converted in finish_header
  } else if (label == "SYS / # / OBS TYPES" && major == 3) {
    const char sc = t.empty() ? ' ' : t[0];
    if (sc != ' ') {
      if (cur_remaining > 0) return header_error(ln, label, "previous system's obs type list is incomplete");
      int n = 0;
      if (parse_int(field(t, 3, 3), n) != Parsed::kOk || n < 0 || n > kMaxObsTypes)
        return header_error(ln, label, "bad number of obs types");
      cur_sys = gnss::system_from_rinex_char(sc);
      cur_sys_known = cur_sys.has_value() && sc != ' ';
      if (cur_sys_known) header.obs_types[*cur_sys].clear();
      cur_remaining = n;
      have_types = true;
    } else if (cur_remaining == 0) {
      return header_error(ln, label, "continuation line without a system");
    }
    for (std::size_t k = 0; k < 13 && cur_remaining > 0; ++k, --cur_remaining) {
      const std::string_view code = trim(field(t, 7 + 4 * k, 3));
      if (code.empty()) return header_error(ln, label, "missing obs type (count larger than the list)");
      if (cur_sys_known) header.obs_types[*cur_sys].emplace_back(code);
    }
  } else if (label == "# / TYPES OF OBSERV" && major == 2) {
    const std::string_view count = field(t, 0, 6);
    if (!is_blank(count)) {
      if (v2_remaining > 0) return header_error(ln, label, "previous obs type list is incomplete");
      int n = 0;
      if (parse_int(count, n) != Parsed::kOk || n < 0 || n > kMaxObsTypes)
        return header_error(ln, label, "bad number of obs types");
      v2_types.clear();
      v2_remaining = n;
      have_types = true;
    } else if (v2_remaining == 0) {
      return header_error(ln, label, "continuation line without a count");
    }
    for (std::size_t k = 0; k < 9 && v2_remaining > 0; ++k, --v2_remaining) {
      const std::string_view code = trim(field(t, 10 + 6 * k, 2));
      if (code.size() != 2) return header_error(ln, label, "missing obs type (count larger than the list)");
      v2_types.emplace_back(code);
    }
  }
  return gnss::Status::success();
}

gnss::Status ObsReader::Impl::finish_header(std::size_t ln) {
  if (cur_remaining > 0 || v2_remaining > 0)
    return header_error(ln, major == 3 ? "SYS / # / OBS TYPES" : "# / TYPES OF OBSERV",
                        "obs type list ends early (missing continuation line)");
  if (!have_types)
    return header_error(ln, major == 3 ? "SYS / # / OBS TYPES" : "# / TYPES OF OBSERV", "no observation types in the header");
  std::string ts = tsys_name;
  if (ts.empty()) {
    switch (header.sat_system) {
      case 'R': ts = "GLO"; break;
      case 'E': ts = "GAL"; break;
      case 'C': ts = "BDT"; break;
      default: ts = "GPS";
    }
  }
  if (ts == "GLO") {
    tsys = TimeSystem::kGlo;
  } else if (ts == "BDT") {
    tsys = TimeSystem::kBdt;
  } else if (ts == "GPS" || ts == "GAL" || ts == "QZS" || ts == "IRN") {
    tsys = TimeSystem::kGps;
  } else {
    return header_error(ln, "TIME OF FIRST OBS", "unknown time system '" + ts + "'");
  }
  if (header.time_first_obs) header.time_first_obs = to_gpst(header.time_first_obs->to_calendar());
  build_plans();
  return gnss::Status::success();
}

void ObsReader::Impl::build_plans() {
  using gnss::System;
  auto add = [](SysPlan& p, const std::string& raw, std::optional<detail::ObsCode> oc, System sys) {
    Column c;
    if (oc) {
      const gnss::Signal sig{sys, oc->band, oc->attr};
      auto it = std::find(p.signals.begin(), p.signals.end(), sig);
      if (it == p.signals.end()) it = p.signals.insert(p.signals.end(), sig);
      c.slot = static_cast<int16_t>(it - p.signals.begin());
      c.kind = oc->kind;
    }
    p.cols.push_back(c);
    p.codes.push_back(raw);
  };
  for (int s = 0; s < gnss::kNumSystems; ++s) {
    const auto sys = static_cast<System>(s);
    SysPlan& p = plans[s];
    if (major == 3) {
      const auto it = header.obs_types.find(sys);
      if (it == header.obs_types.end()) continue;
      for (const auto& code : it->second) add(p, code, detail::classify_v3(code, sys, header.version), sys);
    } else {
      for (const auto& code : v2_types) add(p, code, detail::map_v2(code, sys, v2_types), sys);
    }
  }
  if (major == 2) {
    std::vector<System> listed;
    switch (header.sat_system) {
      case 'M': listed = {System::Gps, System::Glonass, System::Galileo, System::Sbas}; break;
      default:
        if (auto s = gnss::system_from_rinex_char(header.sat_system)) listed = {*s};
    }
    for (const System sys : listed) {
      auto& out = header.obs_types[sys];
      for (const auto& code : v2_types)
        if (auto oc = detail::map_v2(code, sys, v2_types))
          out.push_back(std::string{detail::letter_from_kind(oc->kind), oc->band, oc->attr});
    }
  }
}

void ObsReader::Impl::start_sat(const gnss::SatId& id, const SysPlan& plan, gnss::SatObs& so) {
  so.sat = id;
  scratch.resize(plan.signals.size());
  for (std::size_t j = 0; j < plan.signals.size(); ++j) {
    scratch[j] = gnss::SignalObs{};
    scratch[j].sig = plan.signals[j];
  }
}

// Moves the signals that got a value from the scratch row into an exactly sized vector.
void ObsReader::Impl::finish_sat(gnss::SatObs& so, gnss::ObsEpoch& ep) {
  auto has_value = [](const gnss::SignalObs& o) {
    return o.pseudorange_m || o.carrier_cyc || o.doppler_hz || o.cn0_dbhz;
  };
  const auto n = static_cast<std::size_t>(std::count_if(scratch.begin(), scratch.end(), has_value));
  if (n == 0) return;
  so.signals.reserve(n);
  for (const auto& o : scratch)
    if (has_value(o)) so.signals.push_back(o);
  ep.sats.push_back(std::move(so));
}

// Reads up to ncols 16-column fields starting at base_col; column i of the line is plan
// column first_col_index + i. Returns false if the line ended before all ncols fields.
bool ObsReader::Impl::read_values(std::string_view text, std::size_t line_no, std::size_t base_col,
                                  std::size_t first, std::size_t ncols, const SysPlan& plan) {
  for (std::size_t i = 0; i < ncols; ++i) {
    const std::size_t off = base_col + 16 * i;
    if (off >= text.size()) return false;
    const Column& c = plan.cols[first + i];
    if (c.slot < 0) continue;
    const std::string_view f = text.substr(off, 14);
    double v = 0.0;
    const Parsed p = parse_fixed(f, v);
    if (p == Parsed::kBlank) continue;
    if (p == Parsed::kBad || f.size() < 14) {
      ++stats.skipped_values;
      error(line_no, plan.codes[first + i],
            p == Parsed::kBad ? "bad number '" + std::string(trim(f)) + "'" : "value cut short by the end of the line");
      continue;
    }
    gnss::SignalObs& o = scratch[static_cast<std::size_t>(c.slot)];
    switch (c.kind) {
      case ObsKind::kCode: o.pseudorange_m = v; break;
      case ObsKind::kPhase: {
        o.carrier_cyc = v;
        if (off + 14 < text.size() && detail::is_digit(text[off + 14]))
          o.lli = static_cast<uint8_t>(text[off + 14] - '0');
        break;
      }
      case ObsKind::kDoppler: o.doppler_hz = v; break;
      case ObsKind::kSnr: o.cn0_dbhz = v; break;
    }
  }
  return true;
}

void ObsReader::Impl::skip_records(int n, bool stop_at_gt) {
  for (int i = 0; i < n; ++i) {
    auto l = src.next();
    if (!l) return;
    if (stop_at_gt && !l->too_long && !l->text.empty() && l->text[0] == '>') {
      src.unget();
      return;
    }
  }
}

std::optional<gnss::ObsEpoch> ObsReader::Impl::eof_in_epoch(std::size_t line_no, const EpochHead& eh) {
  ++stats.skipped_epochs;
  note_skipped_time(eh);
  error(line_no, "epoch", "truncated epoch: end of file inside the epoch");
  if (src.io_error()) fatal = header_error(line_no, "file", "read error");
  return std::nullopt;
}

std::optional<gnss::ObsEpoch> ObsReader::Impl::next_v3() {
  for (;;) {
    auto l = src.next();
    if (!l) {
      if (src.io_error()) fatal = header_error(src.line_number(), "file", "read error");
      return std::nullopt;
    }
    if (l->too_long) {
      error(l->number, "line", "line longer than 64 KiB");
      resync = true;
      continue;
    }
    const std::string_view t = l->text;
    if (t.empty() || t[0] != '>') {
      if (!resync && !is_blank(t)) {
        error(l->number, "record", "unexpected line where an epoch record ('>') was expected");
        resync = true;
      }
      continue;
    }
    resync = false;
    EpochHead eh;
    if (const char* f = parse_epoch_v3(t, eh)) {
      ++stats.skipped_epochs;
      error(l->number, f, "bad epoch record");
      resync = true;
      continue;
    }
    if (eh.flag >= 2) {  // events (2-5) and cycle-slip records (6)
      skip_records(eh.nsat, true);
      continue;
    }
    if (eh.bad_clock) {
      ++stats.skipped_values;
      error(l->number, "clock", "bad receiver clock offset");
    }
    gnss::ObsEpoch ep;
    ep.time = to_gpst(eh.cal);
    ep.flag = eh.flag;
    ep.rx_clock_offset_s = eh.clock_s;
    ep.sats.reserve(static_cast<std::size_t>(eh.nsat));
    bool bad = false;
    for (int i = 0; i < eh.nsat && !bad; ++i) {
      auto sl = src.next();
      if (!sl) return eof_in_epoch(src.line_number(), eh);
      if (sl->too_long) {
        ++stats.skipped_epochs;
        note_skipped_time(eh);
        error(sl->number, "line", "line longer than 64 KiB");
        resync = true;
        bad = true;
        break;
      }
      const std::string_view st = sl->text;
      if (!st.empty() && st[0] == '>') {
        ++stats.skipped_epochs;
        note_skipped_time(eh);
        error(sl->number, "epoch",
              "truncated epoch: " + std::to_string(i) + " of " + std::to_string(eh.nsat) + " satellites before the next epoch");
        src.unget();
        bad = true;
        break;
      }
      gnss::SatId id;
      const SatParse sp = parse_sat(field(st, 0, 3), id);
      if (sp == SatParse::kSkip) continue;
      if (sp == SatParse::kBad) {
        ++stats.skipped_epochs;
        note_skipped_time(eh);
        error(sl->number, "satellite", "bad satellite id '" + std::string(field(st, 0, 3)) + "'");
        resync = true;
        bad = true;
        break;
      }
      const SysPlan& plan = plans[static_cast<std::size_t>(id.sys)];
      if (plan.cols.empty()) {
        error(sl->number, "satellite", "system of " + id.to_string() + " has no SYS / # / OBS TYPES");
        continue;
      }
      gnss::SatObs so;
      start_sat(id, plan, so);
      read_values(st, sl->number, 3, 0, plan.cols.size(), plan);
      finish_sat(so, ep);
    }
    if (bad) continue;
    ++stats.epochs;
    return ep;
  }
}

std::optional<gnss::ObsEpoch> ObsReader::Impl::next_v2() {
  const std::size_t ntypes = v2_types.size();
  const std::size_t lines_per_sat = ntypes == 0 ? 1 : (ntypes + 4) / 5;
  for (;;) {
    auto l = src.next();
    if (!l) {
      if (src.io_error()) fatal = header_error(src.line_number(), "file", "read error");
      return std::nullopt;
    }
    if (l->too_long) {
      error(l->number, "line", "line longer than 64 KiB");
      resync = true;
      continue;
    }
    const std::string_view t = l->text;
    if (is_blank(t)) continue;
    EpochHead eh;
    if (const char* f = parse_epoch_v2(t, eh)) {
      if (!resync) {
        ++stats.skipped_epochs;
        error(l->number, f, "bad epoch record");
        resync = true;
      }
      continue;
    }
    if (resync && !eh.has_date) continue;  // only a dated epoch line ends resynchronisation
    resync = false;
    if (eh.flag >= 2 && eh.flag <= 5) {
      skip_records(eh.nsat, false);
      continue;
    }
    // Satellite list: 12 per line from column 33, continued on following lines.
    v2_sats.clear();
    bool bad = false;
    std::string_view cur = t;
    std::size_t cur_no = l->number;
    for (int k = 0; k < eh.nsat; ++k) {
      const std::size_t slot = static_cast<std::size_t>(k) % kMaxV2SatsPerLine;
      if (k > 0 && slot == 0) {
        auto cl = src.next();
        if (!cl) return eof_in_epoch(src.line_number(), eh);
        if (cl->too_long) {
          bad = true;
          cur_no = cl->number;
          break;
        }
        cur = cl->text;
        cur_no = cl->number;
      }
      gnss::SatId id;
      const SatParse sp = parse_sat(field(cur, 32 + 3 * slot, 3), id);
      if (sp == SatParse::kBad) {
        bad = true;
        break;
      }
      v2_sats.emplace_back(id, sp == SatParse::kOk);
    }
    if (bad) {
      ++stats.skipped_epochs;
      note_skipped_time(eh);
      error(cur_no, "satellite", "bad satellite list");
      resync = true;
      continue;
    }
    if (eh.flag == 6) {
      skip_records(eh.nsat * static_cast<int>(lines_per_sat), false);
      continue;
    }
    gnss::ObsEpoch ep;
    ep.time = to_gpst(eh.cal);
    ep.flag = eh.flag;
    ep.rx_clock_offset_s = eh.clock_s;
    if (eh.bad_clock) {
      ++stats.skipped_values;
      error(l->number, "clock", "bad receiver clock offset");
    }
    ep.sats.reserve(v2_sats.size());
    for (const auto& [id, known] : v2_sats) {
      const SysPlan& plan = plans[static_cast<std::size_t>(id.sys)];
      gnss::SatObs so;
      if (known) start_sat(id, plan, so);
      for (std::size_t k = 0; k < lines_per_sat && !bad; ++k) {
        auto dl = src.next();
        if (!dl) return eof_in_epoch(src.line_number(), eh);
        if (dl->too_long) {
          ++stats.skipped_epochs;
          note_skipped_time(eh);
          error(dl->number, "line", "line longer than 64 KiB");
          resync = true;
          bad = true;
          break;
        }
        EpochHead probe;
        if (parse_epoch_v2(dl->text, probe) == nullptr && probe.has_date) {
          ++stats.skipped_epochs;
          note_skipped_time(eh);
          error(dl->number, "epoch", "truncated epoch: next epoch record inside the observations");
          src.unget();
          bad = true;
          break;
        }
        if (!known) continue;
        const std::size_t first = 5 * k;
        read_values(dl->text, dl->number, 0, first, std::min<std::size_t>(5, ntypes - first), plan);
      }
      if (bad) break;
      if (known) finish_sat(so, ep);
    }
    if (bad) continue;
    ++stats.epochs;
    return ep;
  }
}

ObsReader::ObsReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ObsReader::ObsReader(ObsReader&&) noexcept = default;
ObsReader& ObsReader::operator=(ObsReader&&) noexcept = default;
ObsReader::~ObsReader() = default;

const ObsHeader& ObsReader::header() const { return impl_->header; }
const ReadStats& ObsReader::stats() const { return impl_->stats; }
const std::optional<gnss::Error>& ObsReader::fatal_error() const { return impl_->fatal; }

std::optional<gnss::ObsEpoch> ObsReader::next() {
  if (impl_->fatal) return std::nullopt;
  return impl_->major == 2 ? impl_->next_v2() : impl_->next_v3();
}

gnss::Result<ObsReader> ObsReader::from_string(std::string content, std::string name) {
  auto impl = std::make_unique<Impl>(std::move(name), detail::LineSource(std::move(content)));
  if (auto st = impl->parse_header(); !st) return st.error();
  return ObsReader(std::move(impl));
}

gnss::Result<ObsReader> ObsReader::from_stream(std::unique_ptr<std::istream> in, std::string name) {
  if (!in || !*in) return gnss::Error{name, "cannot read stream"};
  auto impl = std::make_unique<Impl>(std::move(name), detail::LineSource(std::move(in)));
  if (auto st = impl->parse_header(); !st) return st.error();
  return ObsReader(std::move(impl));
}

gnss::Result<ObsReader> ObsReader::open(const std::string& path) {
  auto in = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!in->is_open()) return gnss::Error{path, "cannot open file"};
  return from_stream(std::move(in), path);
}

namespace {
gnss::Result<std::vector<gnss::ObsEpoch>> drain(gnss::Result<ObsReader> r, ObsHeader* header_out,
                                                ReadStats* stats_out) {
  if (!r) return r.error();
  std::vector<gnss::ObsEpoch> out;
  out.reserve(1024);
  while (auto ep = r->next()) out.push_back(std::move(*ep));
  if (header_out) *header_out = r->header();
  if (stats_out) *stats_out = r->stats();
  if (r->fatal_error()) return *r->fatal_error();
  return out;
}
}  // namespace

gnss::Result<std::vector<gnss::ObsEpoch>> read_obs(const std::string& path, ObsHeader* header_out,
                                                   ReadStats* stats_out) {
  return drain(ObsReader::open(path), header_out, stats_out);
}

gnss::Result<std::vector<gnss::ObsEpoch>> read_obs_string(std::string content, const std::string& name,
                                                          ObsHeader* header_out, ReadStats* stats_out) {
  return drain(ObsReader::from_string(std::move(content), name), header_out, stats_out);
}

}  // namespace ldrn::rinex
