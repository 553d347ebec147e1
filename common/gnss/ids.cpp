#include "common/gnss/ids.hpp"

#include <cctype>
#include <cstdio>

#include "common/gnss/constants.hpp"

namespace ldrn::gnss {

char to_rinex_char(System s) {
  switch (s) {
    case System::Gps: return 'G';
    case System::Galileo: return 'E';
    case System::Sbas: return 'S';
    case System::Glonass: return 'R';
    case System::Beidou: return 'C';
    case System::Qzss: return 'J';
    case System::Irnss: return 'I';
  }
  return '?';
}

std::optional<System> system_from_rinex_char(char c) {
  switch (c) {
    case 'G': case ' ': return System::Gps;  // RINEX 2: blank means GPS
    case 'E': return System::Galileo;
    case 'S': return System::Sbas;
    case 'R': return System::Glonass;
    case 'C': return System::Beidou;
    case 'J': return System::Qzss;
    case 'I': return System::Irnss;
    default: return std::nullopt;
  }
}

std::string to_string(System s) {
  switch (s) {
    case System::Gps: return "GPS";
    case System::Galileo: return "Galileo";
    case System::Sbas: return "SBAS";
    case System::Glonass: return "GLONASS";
    case System::Beidou: return "BeiDou";
    case System::Qzss: return "QZSS";
    case System::Irnss: return "NavIC";
  }
  return "?";
}

std::string SatId::to_string() const {
  char buf[8];
  const int n = sys == System::Sbas ? prn - 100 : (sys == System::Qzss && prn > 192 ? prn - 192 : prn);
  std::snprintf(buf, sizeof buf, "%c%02d", to_rinex_char(sys), n % 100);
  return buf;
}

std::optional<SatId> SatId::parse(std::string_view s) {
  if (s.size() < 2 || s.size() > 3) return std::nullopt;
  const auto sys = system_from_rinex_char(s[0]);
  if (!sys) return std::nullopt;
  int n = 0;
  bool any = false;
  for (size_t i = 1; i < s.size(); ++i) {
    if (s[i] == ' ' && !any) continue;
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return std::nullopt;
    n = n * 10 + (s[i] - '0');
    any = true;
  }
  if (!any || n <= 0) return std::nullopt;
  SatId id{*sys, n};
  if (*sys == System::Sbas) id.prn = n + 100;
  if (*sys == System::Qzss && n < 100) id.prn = n;  // keep RINEX numbering J01..
  return id;
}

int SatId::index() const {
  int n = prn;
  if (sys == System::Sbas) n -= 100;
  if (n < 0 || n > 63) n = 0;
  return static_cast<int>(sys) * 64 + n;
}

std::string Signal::to_string() const { return std::string{to_rinex_char(sys), band, attr}; }

double Signal::carrier_hz(int glonass_k) const {
  switch (sys) {
    case System::Gps:
    case System::Qzss:
    case System::Sbas:
      if (band == '1') return kFreqL1_hz;
      if (band == '2') return kFreqL2_hz;
      if (band == '5') return kFreqL5_hz;
      if (band == '6') return kFreqE6_hz;
      break;
    case System::Galileo:
      if (band == '1') return kFreqL1_hz;
      if (band == '5') return kFreqL5_hz;
      if (band == '7') return kFreqE5b_hz;
      if (band == '8') return kFreqE5_hz;
      if (band == '6') return kFreqE6_hz;
      break;
    case System::Glonass:
      if (band == '1') return 1602.0e6 + 0.5625e6 * glonass_k;
      if (band == '2') return 1246.0e6 + 0.4375e6 * glonass_k;
      break;
    case System::Beidou:
      if (band == '2') return 1561.098e6;
      if (band == '7') return 1207.14e6;
      if (band == '6') return 1268.52e6;
      if (band == '1') return 1575.42e6;
      if (band == '5') return kFreqL5_hz;
      break;
    case System::Irnss:
      if (band == '5') return kFreqL5_hz;
      break;
  }
  return 0.0;
}

double Signal::wavelength_m(int glonass_k) const {
  const double f = carrier_hz(glonass_k);
  return f > 0.0 ? kSpeedOfLight_mps / f : 0.0;
}

std::string FreqId::to_string() const {
  const char* b = "?";
  if (sys == System::Galileo) {
    b = band == '1' ? "E1" : band == '5' ? "E5a" : band == '7' ? "E5b" : band == '8' ? "E5" : "E6";
  } else {
    b = band == '1' ? "L1" : band == '2' ? "L2" : band == '5' ? "L5" : "L6";
  }
  return gnss::to_string(sys) + " " + b;
}

}  // namespace ldrn::gnss
