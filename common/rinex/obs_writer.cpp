// RINEX 3.04 observation writer (format notes in obs.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "common/rinex/obs.hpp"
#include "common/rinex/obs_codes.hpp"

namespace ldrn::rinex {
namespace {

using detail::ObsKind;

struct OutColumn {
  std::string code;                    // as written
  std::optional<gnss::Signal> signal;  // nullopt: unknown code, always blank
  ObsKind kind = ObsKind::kCode;
};

// One header record: 60 columns of content, the label in columns 61-80.
void record(std::string& out, std::string content, std::string_view label) {
  content.resize(60, ' ');
  out += content;
  out += label;
  out.append(20 - std::min<std::size_t>(20, label.size()), ' ');
  out += '\n';
}

std::string fit(const std::string& s, std::size_t width) {
  std::string r = s.substr(0, width);
  r.resize(width, ' ');
  return r;
}

// 3F14.4; blank when a value does not fit its field (read back as absent).
std::string vec3_fields(const gnss::Vec3& v) {
  char buf[96];
  const int n = std::snprintf(buf, sizeof buf, "%14.4f%14.4f%14.4f", v.x(), v.y(), v.z());
  if (n != 42 || !v.allFinite()) return "";
  return buf;
}

const std::optional<double>& value_of(const gnss::SignalObs& o, ObsKind k) {
  switch (k) {
    case ObsKind::kCode: return o.pseudorange_m;
    case ObsKind::kPhase: return o.carrier_cyc;
    case ObsKind::kDoppler: return o.doppler_hz;
    case ObsKind::kSnr: return o.cn0_dbhz;
  }
  return o.pseudorange_m;
}

// Codes from the epochs: per signal in order of first appearance, the kinds that carry a value.
std::vector<std::string> derive_codes(gnss::System sys, const std::vector<gnss::ObsEpoch>& epochs) {
  std::vector<gnss::Signal> sigs;
  std::vector<std::array<bool, 4>> kinds;
  for (const auto& ep : epochs)
    for (const auto& so : ep.sats) {
      if (so.sat.sys != sys) continue;
      for (const auto& o : so.signals) {
        auto it = std::find(sigs.begin(), sigs.end(), o.sig);
        if (it == sigs.end()) {
          sigs.push_back(o.sig);
          kinds.push_back({false, false, false, false});
          it = sigs.end() - 1;
        }
        auto& k = kinds[static_cast<std::size_t>(it - sigs.begin())];
        k[0] = k[0] || o.pseudorange_m.has_value();
        k[1] = k[1] || o.carrier_cyc.has_value();
        k[2] = k[2] || o.doppler_hz.has_value();
        k[3] = k[3] || o.cn0_dbhz.has_value();
      }
    }
  std::vector<std::string> codes;
  static constexpr char kLetters[4] = {'C', 'L', 'D', 'S'};
  for (std::size_t i = 0; i < sigs.size(); ++i)
    for (int k = 0; k < 4; ++k)
      if (kinds[i][static_cast<std::size_t>(k)]) codes.push_back(std::string{kLetters[k], sigs[i].band, sigs[i].attr});
  return codes;
}

std::map<gnss::System, std::vector<OutColumn>> plan_columns(const ObsHeader& h,
                                                             const std::vector<gnss::ObsEpoch>& epochs) {
  std::map<gnss::System, std::vector<OutColumn>> plan;
  std::array<bool, gnss::kNumSystems> seen{};
  for (const auto& ep : epochs)
    for (const auto& so : ep.sats) seen[static_cast<std::size_t>(so.sat.sys)] = true;
  for (int s = 0; s < gnss::kNumSystems; ++s) {
    const auto sys = static_cast<gnss::System>(s);
    const auto it = h.obs_types.find(sys);
    std::vector<std::string> codes;
    if (it != h.obs_types.end() && !it->second.empty()) {
      codes = it->second;
    } else if (seen[static_cast<std::size_t>(s)]) {
      codes = derive_codes(sys, epochs);
    }
    if (codes.empty()) continue;
    auto& cols = plan[sys];
    for (const auto& code : codes) {
      OutColumn c;
      c.code = code.substr(0, 3);
      if (auto oc = detail::classify_v3(code, sys, h.version)) {  // renames pre-3.03 BeiDou B1
        c.signal = gnss::Signal{sys, oc->band, oc->attr};
        c.kind = oc->kind;
        c.code = std::string{detail::letter_from_kind(oc->kind), oc->band, oc->attr};
      }
      cols.push_back(std::move(c));
    }
  }
  return plan;
}

void write_header(std::string& out, const ObsHeader& h, const std::map<gnss::System, std::vector<OutColumn>>& plan,
                  const std::vector<gnss::ObsEpoch>& epochs) {
  char sys_char = h.sat_system;
  if (plan.size() > 1) sys_char = 'M';
  if (plan.size() == 1) sys_char = gnss::to_rinex_char(plan.begin()->first);
  record(out, std::string("     3.04           OBSERVATION DATA    ") + sys_char, "RINEX VERSION / TYPE");
  record(out, fit(h.program.empty() ? "ldrn_rinex" : h.program, 20) + fit(h.run_by, 20) + fit(h.date, 20),
         "PGM / RUN BY / DATE");
  for (const auto& c : h.comments) {
    for (std::size_t i = 0; i < std::max<std::size_t>(c.size(), 1); i += 60) record(out, c.substr(i, 60), "COMMENT");
  }
  record(out, h.marker_name, "MARKER NAME");
  if (!h.marker_number.empty()) record(out, h.marker_number, "MARKER NUMBER");
  if (!h.marker_type.empty()) record(out, h.marker_type, "MARKER TYPE");
  record(out, fit(h.observer, 20) + fit(h.agency, 40), "OBSERVER / AGENCY");
  record(out, fit(h.receiver_number, 20) + fit(h.receiver_type, 20) + fit(h.receiver_version, 20),
         "REC # / TYPE / VERS");
  record(out, fit(h.antenna_number, 20) + fit(h.antenna_type, 20), "ANT # / TYPE");
  if (const auto& p = h.approx_position_ecef_m)
    record(out, vec3_fields(*p), "APPROX POSITION XYZ");
  record(out, vec3_fields(h.antenna_delta_hen_m), "ANTENNA: DELTA H/E/N");
  if (plan.empty()) record(out, "G    0", "SYS / # / OBS TYPES");  // the record is mandatory
  for (const auto& [sys, cols] : plan) {
    // A1, 2X, I3, 13(1X, A3); continuation lines 6X, 13(1X, A3).
    for (std::size_t i = 0; i < cols.size(); i += 13) {
      char head[8];
      if (i == 0) {
        std::snprintf(head, sizeof head, "%c  %3d", gnss::to_rinex_char(sys), static_cast<int>(cols.size()));
      } else {
        std::snprintf(head, sizeof head, "      ");
      }
      std::string line = head;
      for (std::size_t k = i; k < std::min(cols.size(), i + 13); ++k) line += ' ' + fit(cols[k].code, 3);
      record(out, line, "SYS / # / OBS TYPES");
    }
  }
  if (h.interval_s) {
    char buf[64];
    if (std::snprintf(buf, sizeof buf, "%10.3f", *h.interval_s) == 10) record(out, buf, "INTERVAL");
  }
  std::optional<gnss::GpsTime> first = h.time_first_obs;
  if (!first && !epochs.empty()) first = epochs.front().time;
  if (first) {
    const gnss::CalendarTime c = first->rounded(1e-7).to_calendar();
    char buf[64];
    std::snprintf(buf, sizeof buf, "%6d%6d%6d%6d%6d%13.7f     GPS", c.year, c.month, c.day, c.hour, c.minute, c.second);
    record(out, buf, "TIME OF FIRST OBS");
  }
  // SYS / PHASE SHIFT (mandatory since 3.01): one record per system and phase type, the
  // correction field blank: the phases are as tracked, no quarter-cycle shift was applied here.
  for (const auto& [sys, cols] : plan)
    for (const auto& c : cols)
      if (c.kind == ObsKind::kPhase && c.signal)
        record(out, std::string{gnss::to_rinex_char(sys), ' '} + fit(c.code, 3), "SYS / PHASE SHIFT");
  if (h.leap_seconds) {
    char buf[16];
    if (std::snprintf(buf, sizeof buf, "%6d", *h.leap_seconds) == 6) record(out, buf, "LEAP SECONDS");
  }
  record(out, "", "END OF HEADER");
}

void write_value(std::string& line, const std::optional<double>& v, uint8_t lli, std::optional<int> ssi) {
  char buf[32];
  int n = -1;
  if (v && std::isfinite(*v)) n = std::snprintf(buf, sizeof buf, "%14.3f", *v);
  if (n != 14) {  // absent or does not fit F14.3
    line.append(16, ' ');
    return;
  }
  line.append(buf, 14);
  line += (lli > 0 && lli <= 9) ? static_cast<char>('0' + lli) : ' ';
  line += ssi ? static_cast<char>('0' + *ssi) : ' ';
}

void write_epoch(std::string& out, const gnss::ObsEpoch& ep, const std::map<gnss::System, std::vector<OutColumn>>& plan) {
  int nsat = 0;
  for (const auto& so : ep.sats) nsat += plan.count(so.sat.sys) > 0;
  const gnss::CalendarTime c = ep.time.rounded(1e-7).to_calendar();
  char buf[96];
  std::snprintf(buf, sizeof buf, "> %4d %02d %02d %02d %02d%11.7f  %1d%3d", c.year, c.month, c.day, c.hour, c.minute,
                c.second, std::clamp(ep.flag, 0, 9), std::min(nsat, 999));
  out += buf;
  if (ep.rx_clock_offset_s && std::abs(*ep.rx_clock_offset_s) < 99.0) {
    std::snprintf(buf, sizeof buf, "      %15.12f", *ep.rx_clock_offset_s);
    out += buf;
  }
  out += '\n';
  std::string line;
  for (const auto& so : ep.sats) {
    const auto it = plan.find(so.sat.sys);
    if (it == plan.end()) continue;
    line = so.sat.to_string();
    for (const auto& col : it->second) {
      const gnss::SignalObs* o = col.signal ? so.find(*col.signal) : nullptr;
      if (o == nullptr) {
        line.append(16, ' ');
        continue;
      }
      std::optional<int> ssi;
      if (o->cn0_dbhz) {  // min(max(int(cn0 / 6), 1), 9), clamped before the conversion
        const double x = *o->cn0_dbhz / 6.0;
        ssi = x < 1.0 ? 1 : (x >= 9.0 ? 9 : static_cast<int>(x));
      }
      write_value(line, value_of(*o, col.kind), col.kind == ObsKind::kPhase ? o->lli : uint8_t{0}, ssi);
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line;
    out += '\n';
  }
}

}  // namespace

std::string format_obs(const ObsHeader& h, const std::vector<gnss::ObsEpoch>& epochs) {
  const auto plan = plan_columns(h, epochs);
  std::string out;
  std::size_t nsig = 0;
  for (const auto& ep : epochs) nsig += ep.sats.size();
  out.reserve(4096 + epochs.size() * 40 + nsig * 260);
  write_header(out, h, plan, epochs);
  for (const auto& ep : epochs) write_epoch(out, ep, plan);
  return out;
}

gnss::Status write_obs(const std::string& path, const ObsHeader& h, const std::vector<gnss::ObsEpoch>& epochs) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return gnss::Error{path, "cannot open file for writing"};
  const std::string s = format_obs(h, epochs);
  f.write(s.data(), static_cast<std::streamsize>(s.size()));
  f.close();
  if (!f) return gnss::Error{path, "write failed"};
  return gnss::Status::success();
}

}  // namespace ldrn::rinex
