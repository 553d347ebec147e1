#include "common/rinex/obs_codes.hpp"

#include <algorithm>

namespace ldrn::rinex::detail {
namespace {
bool is_attr(char c) { return (c >= 'A' && c <= 'Z'); }
bool has(const std::vector<std::string>& v, std::string_view s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}
}  // namespace

std::optional<ObsKind> kind_from_letter(char c) {
  switch (c) {
    case 'C': return ObsKind::kCode;
    case 'L': return ObsKind::kPhase;
    case 'D': return ObsKind::kDoppler;
    case 'S': return ObsKind::kSnr;
    default: return std::nullopt;
  }
}

char letter_from_kind(ObsKind k) {
  switch (k) {
    case ObsKind::kCode: return 'C';
    case ObsKind::kPhase: return 'L';
    case ObsKind::kDoppler: return 'D';
    case ObsKind::kSnr: return 'S';
  }
  return '?';
}

std::optional<ObsCode> classify_v3(std::string_view code, gnss::System sys, double version) {
  if (code.size() != 3) return std::nullopt;
  const auto kind = kind_from_letter(code[0]);
  if (!kind || code[1] < '1' || code[1] > '9' || !is_attr(code[2])) return std::nullopt;
  char band = code[1];
  if (sys == gnss::System::Beidou && version < 3.025 && band == '1') band = '2';  // B1I renamed in 3.03
  return ObsCode{*kind, band, code[2]};
}

std::optional<ObsCode> map_v2(std::string_view code, gnss::System sys, const std::vector<std::string>& all) {
  using gnss::System;
  if (code.size() != 2) return std::nullopt;
  const char letter = code[0];
  const char band = code[1];
  std::optional<ObsKind> kind = letter == 'P' ? std::optional<ObsKind>(ObsKind::kCode) : kind_from_letter(letter);
  if (!kind || band < '1' || band > '9') return std::nullopt;
  auto out = [&](char b, char a) { return std::optional<ObsCode>(ObsCode{*kind, b, a}); };
  switch (sys) {
    case System::Gps:
    case System::Glonass: {
      const char precise = sys == System::Gps ? 'W' : 'P';
      if (band == '1') {
        if (letter == 'P') return out('1', precise);
        if (letter == 'C') return out('1', 'C');
        const bool with_ca = has(all, "C1") || !has(all, "P1");
        return out('1', with_ca ? 'C' : precise);
      }
      if (band == '2') {
        const char civil = sys == System::Gps ? 'X' : 'C';
        if (letter == 'P') return out('2', precise);
        if (letter == 'C') return out('2', civil);
        const bool with_p = has(all, "P2") || !has(all, "C2");
        return out('2', with_p ? precise : civil);
      }
      if (band == '5' && sys == System::Gps) return out('5', 'X');
      return std::nullopt;
    }
    case System::Galileo:
      if (letter == 'P') return std::nullopt;
      if (band == '1' || band == '5' || band == '6' || band == '7' || band == '8') return out(band, 'X');
      return std::nullopt;
    case System::Sbas:
      if (letter == 'P') return std::nullopt;
      if (band == '1') return out('1', 'C');
      if (band == '5') return out('5', 'X');
      return std::nullopt;
    case System::Qzss:
      if (letter == 'P') return std::nullopt;
      if (band == '1') return out('1', 'C');
      if (band == '2' || band == '5' || band == '6') return out(band, 'X');
      return std::nullopt;
    case System::Beidou:
      if (letter == 'P') return std::nullopt;
      if (band == '1' || band == '2') return out('2', 'I');
      if (band == '7' || band == '6') return out(band, 'I');
      return std::nullopt;
    case System::Irnss:
      if (letter == 'P') return std::nullopt;
      if (band == '5' || band == '9') return out(band, 'A');
      return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace ldrn::rinex::detail
