// Antenna lookup and phase-centre evaluation (see antex.hpp for the sign convention).
#include <algorithm>
#include <cassert>
#include <cmath>

#include "common/antex/antex.hpp"
#include "common/gnss/constants.hpp"

namespace ldrn::antex {
namespace {

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// Continuous grid coordinate of `v` on a grid first, first+step, ..., with n nodes: returns the
// cell index i in [0, n-2] and the fraction t in [0, 1]. Values on a node (to 1e-9 of a step)
// snap to it so that evaluation at nodes returns the stored value exactly.
struct Cell {
  std::size_t i;
  double t;
};
Cell cell_of(double v, double first, double step, std::size_t n) {
  double x = (v - first) / step;
  if (std::abs(x - std::round(x)) < 1e-9) x = std::round(x);
  x = std::clamp(x, 0.0, static_cast<double>(n - 1));
  auto i = static_cast<std::size_t>(std::floor(x));
  if (i > n - 2) i = n - 2;
  return {i, x - static_cast<double>(i)};
}

double lerp_row(const std::vector<double>& row, const Cell& c) {
  return row[c.i] * (1.0 - c.t) + row[c.i + 1] * c.t;
}

}  // namespace

std::string to_string(PcvMode m) {
  switch (m) {
    case PcvMode::Noazi: return "noazi";
    case PcvMode::AzimuthDependent: return "azimuth_dependent";
  }
  return "?";
}

const FreqPattern* Antenna::find(std::string_view freq_code) const {
  for (const auto& f : freqs) {
    if (f.freq_code == freq_code) return &f;
  }
  return nullptr;
}

AntennaLookup AntexFile::lookup(std::string_view type, std::string_view radome) const {
  type = trim(type);
  // "TYPE RADOME" in one string (RINEX ANT # / TYPE style): IGS antenna codes contain no blanks.
  if (const auto sp = type.find_first_of(" \t"); sp != std::string_view::npos) {
    radome = trim(type.substr(sp));
    type = type.substr(0, sp);
  }
  radome = trim(radome);
  if (radome.empty()) radome = "NONE";
  auto best = [&](std::string_view r) -> const Antenna* {
    const Antenna* any = nullptr;
    for (const auto& a : antennas) {
      if (a.type != type || a.radome != r) continue;
      if (a.serial.empty()) return &a;
      if (!any) any = &a;
    }
    return any;
  };
  if (const Antenna* a = best(radome)) return {a, false};
  if (radome != "NONE") {
    if (const Antenna* a = best("NONE")) return {a, true};
  }
  return {};
}

double pcv_m(const FreqPattern& p, double zenith_rad, std::optional<double> azimuth_rad) {
  const std::size_t n_zen = p.noazi_m.size();
  assert(n_zen >= 2 && p.dzen_deg > 0.0);
  const Cell cz = cell_of(zenith_rad * gnss::kRadToDeg, p.zen1_deg, p.dzen_deg, n_zen);
  if (!azimuth_rad || p.azi_m.size() < 2 || !(p.dazi_deg > 0.0)) return lerp_row(p.noazi_m, cz);
  double az_deg = std::fmod(*azimuth_rad * gnss::kRadToDeg, 360.0);
  if (az_deg < 0.0) az_deg += 360.0;
  const Cell ca = cell_of(az_deg, 0.0, p.dazi_deg, p.azi_m.size());
  const double v0 = lerp_row(p.azi_m[ca.i], cz);
  const double v1 = lerp_row(p.azi_m[ca.i + 1], cz);
  return v0 * (1.0 - ca.t) + v1 * ca.t;
}

double los_correction_m(const FreqPattern& p, const gnss::Vec3& los_enu_unit, PcvMode mode) {
  const gnss::Vec3 e = los_enu_unit.normalized();
  const gnss::Vec3 pco_enu_m(p.pco_neu_m.y(), p.pco_neu_m.x(), p.pco_neu_m.z());
  const double zenith_rad = std::acos(std::clamp(e.z(), -1.0, 1.0));
  std::optional<double> azimuth_rad;
  if (mode == PcvMode::AzimuthDependent) azimuth_rad = std::atan2(e.x(), e.y());
  return -pco_enu_m.dot(e) + pcv_m(p, zenith_rad, azimuth_rad);
}

double los_correction_m(const FreqPattern& p, const gnss::AzEl& az_el, PcvMode mode) {
  const double ce = std::cos(az_el.el_rad);
  const gnss::Vec3 e(ce * std::sin(az_el.az_rad), ce * std::cos(az_el.az_rad), std::sin(az_el.el_rad));
  return los_correction_m(p, e, mode);
}

std::string antex_freq_code(const gnss::Signal& s) {
  return std::string{gnss::to_rinex_char(s.sys), '0', s.band};
}

std::optional<std::string> antex_fallback_freq_code(const gnss::Signal& s) {
  using gnss::System;
  switch (s.sys) {
    case System::Gps:
      return std::nullopt;
    case System::Galileo:
    case System::Sbas:
    case System::Beidou:
      if (s.band == '1') return "G01";
      if (s.band == '5') return "G05";
      return std::nullopt;
    case System::Qzss:
      if (s.band == '1') return "G01";
      if (s.band == '2') return "G02";
      if (s.band == '5') return "G05";
      return std::nullopt;
    case System::Glonass:
      if (s.band == '1') return "G01";
      if (s.band == '2') return "G02";
      return std::nullopt;
    case System::Irnss:
      if (s.band == '5') return "G05";
      return std::nullopt;
  }
  return std::nullopt;
}

PatternLookup find_pattern(const Antenna& a, const gnss::Signal& s) {
  if (const FreqPattern* p = a.find(antex_freq_code(s))) return {p, false};
  if (const auto fb = antex_fallback_freq_code(s)) {
    if (const FreqPattern* p = a.find(*fb)) return {p, true};
  }
  return {};
}

}  // namespace ldrn::antex
