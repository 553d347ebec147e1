#include "common/sdr/codes.hpp"

#include <array>
#include <charconv>
#include <map>
#include <sstream>
#include <string>

#include "common/sdr/code_tables.hpp"

namespace ldrn::sdr {
namespace {

// Non-comment lines of an embedded table, split on whitespace.
std::vector<std::vector<std::string>> rows(std::string_view table) {
  std::vector<std::vector<std::string>> out;
  std::istringstream in{std::string(table)};
  std::string line;
  while (std::getline(in, line)) {
    auto p = line.find_first_not_of(" \t");
    if (p == std::string::npos || line[p] == '#') continue;
    std::istringstream ls(line);
    std::vector<std::string> f;
    std::string w;
    while (ls >> w) f.push_back(w);
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<int> lfsr10(std::initializer_list<int> taps) {
  std::array<int, 10> s{};
  s.fill(1);
  std::vector<int> out(1023);
  for (int i = 0; i < 1023; ++i) {
    out[i] = s[9];
    int fb = 0;
    for (int t : taps) fb ^= s[t - 1];
    for (int k = 9; k > 0; --k) s[k] = s[k - 1];
    s[0] = fb;
  }
  return out;
}

struct CaTables {
  std::map<int, int> delay, first10;
};
const CaTables& ca_tables() {
  static const CaTables t = [] {
    CaTables r;
    for (const auto& f : rows(tables::k_gps_ca_test_vectors)) {
      int prn = std::stoi(f.at(0));
      r.delay[prn] = std::stoi(f.at(3));
      r.first10[prn] = std::stoi(f.at(4), nullptr, 8);
    }
    for (const auto& f : rows(tables::k_sbas_prn_codes)) {
      int prn = std::stoi(f.at(0));
      r.delay[prn] = std::stoi(f.at(1));
      r.first10[prn] = std::stoi(f.at(3), nullptr, 8);
    }
    return r;
  }();
  return t;
}

Chips gold(int delay) {
  static const std::vector<int> g1 = lfsr10({3, 10});
  static const std::vector<int> g2 = lfsr10({2, 3, 6, 8, 9, 10});
  Chips c(1023);
  for (int i = 0; i < 1023; ++i) c[i] = static_cast<int8_t>((g1[i] ^ g2[(i - delay + 1023 * 4) % 1023]) ? -1 : 1);
  return c;
}

std::optional<Chips> hex_code(std::string_view table, int prn) {
  for (const auto& f : rows(table)) {
    if (f.size() != 3 || f[0] != "PRN" || std::stoi(f[1]) != prn) continue;
    Chips c;
    c.reserve(f[2].size() * 4);
    for (char h : f[2]) {
      int v = (h >= '0' && h <= '9') ? h - '0' : (h >= 'A' && h <= 'F') ? h - 'A' + 10 : h - 'a' + 10;
      for (int b = 3; b >= 0; --b) c.push_back(static_cast<int8_t>(((v >> b) & 1) ? -1 : 1));
    }
    if (c.size() != kGalE1CodeLength) return std::nullopt;
    return c;
  }
  return std::nullopt;
}

constexpr uint32_t kL2cMask = (1u << 2) | (1u << 3) | (1u << 4) | (1u << 5) | (1u << 8) | (1u << 10) | (1u << 12) |
                              (1u << 15) | (1u << 18) | (1u << 20) | (1u << 23) | (1u << 26);
inline uint32_t l2c_shift(uint32_t x) { return (x >> 1) ^ ((x & 1u) ? kL2cMask : 0u); }

Chips l2c_code(uint32_t init, long n) {
  Chips c(static_cast<size_t>(n));
  uint32_t x = init;
  for (long i = 0; i < n; ++i) {
    c[static_cast<size_t>(i)] = static_cast<int8_t>((x & 1u) ? -1 : 1);
    x = l2c_shift(x);
  }
  return c;
}
}  // namespace

std::optional<int> ca_g2_delay(int prn) {
  const auto& t = ca_tables();
  auto it = t.delay.find(prn);
  if (it == t.delay.end()) return std::nullopt;
  return it->second;
}
std::optional<int> ca_first10_octal(int prn) {
  const auto& t = ca_tables();
  auto it = t.first10.find(prn);
  if (it == t.first10.end()) return std::nullopt;
  return it->second;
}

std::optional<Chips> gps_ca_code(int prn) {
  if (prn < 1 || prn > 63) return std::nullopt;
  auto d = ca_g2_delay(prn);
  if (!d) return std::nullopt;
  return gold(*d);
}
std::optional<Chips> sbas_code(int prn) {
  if (prn < 120 || prn > 158) return std::nullopt;
  auto d = ca_g2_delay(prn);
  if (!d) return std::nullopt;
  return gold(*d);
}
std::optional<Chips> galileo_e1b_code(int prn) { return hex_code(tables::k_galileo_e1b_codes, prn); }
std::optional<Chips> galileo_e1c_code(int prn) { return hex_code(tables::k_galileo_e1c_codes, prn); }

const Chips& galileo_e1c_secondary_code() {
  static const Chips c = [] {
    Chips r;
    for (const auto& f : rows(tables::k_galileo_e1c_secondary))
      if (f.size() == 3 && f[1] == "BITS")
        for (char b : f[2]) r.push_back(static_cast<int8_t>(b == '1' ? -1 : 1));
    return r;
  }();
  return c;
}

std::optional<L2cStates> gps_l2c_states(int prn) {
  for (const auto& f : rows(tables::k_gps_l2c_initial_states)) {
    if (f.size() != 5 || std::stoi(f[0]) != prn) continue;
    return L2cStates{static_cast<uint32_t>(std::stoul(f[1], nullptr, 8)), static_cast<uint32_t>(std::stoul(f[2], nullptr, 8)),
                     static_cast<uint32_t>(std::stoul(f[3], nullptr, 8)), static_cast<uint32_t>(std::stoul(f[4], nullptr, 8))};
  }
  return std::nullopt;
}
uint32_t l2c_advance(uint32_t init, long n_shifts) {
  uint32_t x = init;
  for (long i = 0; i < n_shifts; ++i) x = l2c_shift(x);
  return x;
}
std::optional<Chips> gps_l2cm_code(int prn) {
  auto s = gps_l2c_states(prn);
  if (!s) return std::nullopt;
  return l2c_code(s->cm_init, kL2cmCodeLength);
}
std::optional<Chips> gps_l2cl_code(int prn) {
  auto s = gps_l2c_states(prn);
  if (!s) return std::nullopt;
  return l2c_code(s->cl_init, kL2clCodeLength);
}

}  // namespace ldrn::sdr
