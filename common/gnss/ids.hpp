#pragma once
// Satellite and signal identities. A signal is a typed triple (system, band, attribute)
// following RINEX 3.04 observation codes: band '1','2','5','7','8','6'; attribute the
// tracking mode letter ('C' C/A or E1-C, 'L' L2C(L), 'S' L2C(M), 'X' M+L or B+C, 'W' Z-tracking,
// 'B' E1-B, 'Q', 'I', ...).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace ldrn::gnss {

enum class System : uint8_t { Gps, Galileo, Sbas, Glonass, Beidou, Qzss, Irnss };
inline constexpr int kNumSystems = 7;

char to_rinex_char(System s);                       // 'G','E','S','R','C','J','I'
std::optional<System> system_from_rinex_char(char c);
std::string to_string(System s);                    // "GPS", "Galileo", ...

struct SatId {
  System sys = System::Gps;
  int prn = 0;  // RINEX PRN: GPS 1-32, Galileo 1-36, SBAS 120-158 (RINEX "S20" = PRN 120)
  bool operator==(const SatId&) const = default;
  auto operator<=>(const SatId&) const = default;
  std::string to_string() const;  // RINEX style "G05", "E11", "S23" (PRN 123)
  // Parses "G05", "G 5", "E11", "S23"; RINEX SBAS numbers are PRN-100.
  static std::optional<SatId> parse(std::string_view s);
  // Dense index for arrays: 0 .. kMaxSatIndex-1.
  int index() const;
};
inline constexpr int kMaxSatIndex = kNumSystems * 64;

struct Signal {
  System sys = System::Gps;
  char band = '1';  // RINEX band digit
  char attr = 'C';  // RINEX attribute
  bool operator==(const Signal&) const = default;
  auto operator<=>(const Signal&) const = default;
  std::string code() const { return std::string{band, attr}; }  // "1C"
  std::string to_string() const;                                // "G1C"
  double carrier_hz(int glonass_k = 0) const;
  double wavelength_m(int glonass_k = 0) const;
};

// Frequency group used for double differencing: signals of one system on one band share
// a wavelength and can be differenced together (L2C L vs X vs S all "L2").
struct FreqId {
  System sys;
  char band;
  bool operator==(const FreqId&) const = default;
  auto operator<=>(const FreqId&) const = default;
  std::string to_string() const;  // "GPS L1"
};
inline FreqId freq_of(const Signal& s) { return {s.sys, s.band}; }

// Named signals of the project (DESIGN §2).
namespace signals {
inline constexpr Signal kGpsL1CA{System::Gps, '1', 'C'};
inline constexpr Signal kGpsL2CM{System::Gps, '2', 'S'};
inline constexpr Signal kGpsL2CL{System::Gps, '2', 'L'};
inline constexpr Signal kGpsL2CML{System::Gps, '2', 'X'};
inline constexpr Signal kGalE1B{System::Galileo, '1', 'B'};
inline constexpr Signal kGalE1C{System::Galileo, '1', 'C'};
inline constexpr Signal kGalE1BC{System::Galileo, '1', 'X'};
inline constexpr Signal kSbasL1{System::Sbas, '1', 'C'};
}  // namespace signals

}  // namespace ldrn::gnss

template <>
struct std::hash<ldrn::gnss::SatId> {
  size_t operator()(const ldrn::gnss::SatId& s) const noexcept { return static_cast<size_t>(s.index()); }
};
