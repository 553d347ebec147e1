#include "common/nav/codecs/lnav.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/gnss/constants.hpp"

namespace ldrn::nav::codecs {
namespace {
using gnss::Error;
constexpr double kSc = gnss::kPi;  // semicircles -> rad
inline double p2(int e) { return std::ldexp(1.0, e); }

// Parity equations (Table 20-XIV): bit lists of d1..d24 per parity bit.
constexpr uint32_t mask_of(std::initializer_list<int> idx) {
  uint32_t m = 0;
  for (int i : idx) m |= 1u << (24 - i);
  return m;
}
constexpr uint32_t kP[6] = {
    mask_of({1, 2, 3, 5, 6, 10, 11, 12, 13, 14, 17, 18, 20, 23}),
    mask_of({2, 3, 4, 6, 7, 11, 12, 13, 14, 15, 18, 19, 21, 24}),
    mask_of({1, 3, 4, 5, 7, 8, 12, 13, 14, 15, 16, 19, 20, 22}),
    mask_of({2, 4, 5, 6, 8, 9, 13, 14, 15, 16, 17, 20, 21, 23}),
    mask_of({1, 3, 5, 6, 7, 9, 10, 14, 15, 16, 17, 18, 21, 22, 24}),
    mask_of({3, 5, 6, 8, 9, 10, 11, 13, 15, 19, 22, 23, 24})};
constexpr int kUsesD29[6] = {1, 0, 1, 0, 0, 1};
inline int par(uint32_t x) { return std::popcount(x) & 1; }

// Transmitted 30-bit word for data d24 after a word ending in (d29s, d30s).
uint32_t make_word(uint32_t d24, int d29s, int d30s) {
  uint32_t p = lnav_parity(d24, d29s, d30s);
  uint32_t data = d30s ? (~d24 & 0xFFFFFFu) : d24;
  return (data << 6) | p;
}
// Choose t bits (d23, d24) so that D29 = D30 = 0.
uint32_t solve_t_bits(uint32_t d24, int d29s, int d30s) {
  for (uint32_t t = 0; t < 4; ++t) {
    uint32_t d = (d24 & ~3u) | t;
    if ((lnav_parity(d, d29s, d30s) & 3u) == 0) return d;
  }
  return d24;  // unreachable: the t bits always solve the two equations
}

std::string field_desc(int n, bool sgn, double scale) {
  char b[64];
  std::snprintf(b, sizeof b, "%d-bit %s field, scale 2^%d", n, sgn ? "signed" : "unsigned", std::ilogb(scale));
  return b;
}

struct Sf {
  std::array<uint32_t, 10> w{};  // 24-bit data words 1..10 (index 0..9)
  Bits bits = Bits(240);          // data bits of words 1..10 concatenated (24 each)
  FieldWriter fw{bits};
  std::string bad;                // the first field that did not fit: name, value and field
  void fail(const char* name, double value, const std::string& field) {
    if (!bad.empty()) return;
    char b[48];
    std::snprintf(b, sizeof b, "%.9g", value);
    bad = std::string(name) + " = " + b + " does not fit its " + field;
  }
  // put n bits at bit position `pos` (1-based within word `word` 1..10)
  void at(int word, int pos, int n, uint64_t v) {
    fw.seek(static_cast<size_t>((word - 1) * 24 + pos - 1));
    fw.u(n, v);
  }
  // x / scale rounded into an n-bit field (two's complement when sgn); a value that does not fit
  // is recorded (the subframe then fails) and 0 written in its place.
  std::optional<uint64_t> quantised(double x, double scale, int n, bool sgn, const char* name) {
    auto q = quantise(x, scale, n, sgn);
    if (!q) fail(name, x, field_desc(n, sgn, scale));
    return q;
  }
  void sc(int word, int pos, int n, double x, double scale, bool sgn, const char* name) {
    at(word, pos, n, quantised(x, scale, n, sgn, name).value_or(0));
  }
  // An integer field of n bits holding v in [lo, hi] (two's complement when lo < 0).
  void integer(int word, int pos, int n, int v, int lo, int hi, const char* name) {
    if (v < lo || v > hi) fail(name, v, std::to_string(n) + "-bit field [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    at(word, pos, n, v < lo || v > hi ? 0u : static_cast<uint64_t>(static_cast<uint32_t>(v)) & ((uint64_t{1} << n) - 1));
  }
  // a 32-bit field split as 8 MSBs at the end of word w1 (bits 17-24) and 24 LSBs in word w1+1
  void split32(int w1, double x, double scale, bool sgn, const char* name) {
    const uint64_t v = quantised(x, scale, 32, sgn, name).value_or(0);
    at(w1, 17, 8, v >> 24);
    at(w1 + 1, 1, 24, v & 0xFFFFFFu);
  }
};

void alternating(Sf& s, int from_word, int from_pos) {
  for (int w = from_word; w <= 10; ++w)
    for (int p = (w == from_word ? from_pos : 1); p <= (w == 10 ? 22 : 24); ++p) s.at(w, p, 1, ((p & 1) ? 1u : 0u));
}

void almanac_page(Sf& s, const LnavAlmanac& a) {
  s.at(3, 1, 2, 1);
  s.at(3, 3, 6, static_cast<uint64_t>(a.prn));
  s.sc(3, 9, 16, a.e, p2(-21), false, "alm.e");
  s.sc(4, 1, 8, a.toa_s, p2(12), false, "alm.toa");
  s.sc(4, 9, 16, a.delta_i_rad / kSc, p2(-19), true, "alm.delta_i");
  s.sc(5, 1, 16, a.omega_dot_radps / kSc, p2(-38), true, "alm.omega_dot");
  s.integer(5, 17, 8, a.health, 0, 255, "alm.health");
  s.sc(6, 1, 24, a.sqrt_a_sqrtm, p2(-11), false, "alm.sqrt_a");
  s.sc(7, 1, 24, a.omega0_rad / kSc, p2(-23), true, "alm.omega0");
  s.sc(8, 1, 24, a.omega_rad / kSc, p2(-23), true, "alm.omega");
  s.sc(9, 1, 24, a.m0_rad / kSc, p2(-23), true, "alm.m0");
  const uint64_t af0 = s.quantised(a.af0_s, p2(-20), 11, true, "alm.af0").value_or(0);
  s.at(10, 1, 8, af0 >> 3);
  s.sc(10, 9, 11, a.af1_sps, p2(-38), true, "alm.af1");
  s.at(10, 20, 3, af0 & 7u);
}

const LnavAlmanac* find_alm(const LnavContent& c, int prn) {
  for (const auto& a : c.almanac)
    if (a.prn == prn) return &a;
  return nullptr;
}

void fill_sf4(Sf& s, const LnavContent& c, int page) {
  static const int kSvId[26] = {0, 57, 25, 26, 27, 28, 57, 29, 30, 31, 32, 57, 62, 52, 53,
                                54, 57, 55, 56, 58, 59, 57, 60, 61, 62, 63};
  int svid = kSvId[page];
  if (svid <= 32) {
    const LnavAlmanac* a = find_alm(c, svid);
    LnavAlmanac unavailable;  // no almanac for this SV: page sent with health 63 (SV not available)
    unavailable.prn = svid;
    unavailable.health = 63;
    almanac_page(s, a ? *a : unavailable);
    return;
  }
  s.at(3, 1, 2, 1);
  s.at(3, 3, 6, static_cast<uint64_t>(svid));
  if (svid == 56) {
    const auto& k = c.iono;
    s.sc(3, 9, 8, k.alpha[0], p2(-30), true, "alpha0");
    s.sc(3, 17, 8, k.alpha[1], p2(-27), true, "alpha1");
    s.sc(4, 1, 8, k.alpha[2], p2(-24), true, "alpha2");
    s.sc(4, 9, 8, k.alpha[3], p2(-24), true, "alpha3");
    s.sc(4, 17, 8, k.beta[0], p2(11), true, "beta0");
    s.sc(5, 1, 8, k.beta[1], p2(14), true, "beta1");
    s.sc(5, 9, 8, k.beta[2], p2(16), true, "beta2");
    s.sc(5, 17, 8, k.beta[3], p2(16), true, "beta3");
    s.sc(6, 1, 24, c.utc.a1_sps, p2(-50), true, "A1");
    const uint64_t a0 = s.quantised(c.utc.a0_s, p2(-30), 32, true, "A0").value_or(0);
    s.at(7, 1, 24, a0 >> 8);
    s.at(8, 1, 8, a0 & 0xFFu);
    s.sc(8, 9, 8, c.utc.tot_s, p2(12), false, "tot");
    // WNt and WN_LSF are sent as the 8 LSBs of the week (20.3.3.5.2.4); negative weeks are errors.
    s.integer(8, 17, 8, c.utc.wnt < 0 ? c.utc.wnt : c.utc.wnt & 0xFF, 0, 255, "WNt");
    s.integer(9, 1, 8, c.utc.dt_ls_s, -128, 127, "dt_LS");
    s.integer(9, 9, 8, c.utc.wn_lsf < 0 ? c.utc.wn_lsf : c.utc.wn_lsf & 0xFF, 0, 255, "WN_LSF");
    s.integer(9, 17, 8, c.utc.dn, 0, 255, "DN");
    s.integer(10, 1, 8, c.utc.dt_lsf_s, -128, 127, "dt_LSF");
    return;
  }
  if (svid == 63) {  // A-S flags (4 bits per SV 1-32: 1001 = A-S on, M-code) and health SV 25-32
    int bit = 9;  // word 3 bit 9
    for (int sv = 1; sv <= 32; ++sv) {
      int w = 3 + (bit - 1) / 24, p = (bit - 1) % 24 + 1;
      s.at(w, p, 4, c.anti_spoof ? 9u : 0u);
      bit += 4;
    }
    // word 8 bits 17-18 reserved, 19-24 health SV25; words 9-10 health SV26-32
    int pos = (8 - 1) * 24 + 19;
    for (int sv = 25; sv <= 32; ++sv) {
      const LnavAlmanac* a = find_alm(c, sv);
      int w = (pos - 1) / 24 + 1, p = (pos - 1) % 24 + 1;
      s.at(w, p, 6, a ? static_cast<uint64_t>(a->health & 63) : 63u);
      pos += 6;
    }
    return;
  }
  alternating(s, 3, 9);
}

void fill_sf5(Sf& s, const LnavContent& c, int page) {
  if (page <= 24) {
    const LnavAlmanac* a = find_alm(c, page);
    LnavAlmanac unavailable;  // no almanac for this SV: page sent with health 63 (SV not available)
    unavailable.prn = page;
    unavailable.health = 63;
    almanac_page(s, a ? *a : unavailable);
    return;
  }
  s.at(3, 1, 2, 1);
  s.at(3, 3, 6, 51);
  s.sc(3, 9, 8, c.almanac_toa_s, p2(12), false, "toa");
  s.at(3, 17, 8, static_cast<uint64_t>(c.almanac_week & 0xFF));
  int pos = 3 * 24 + 1;
  for (int sv = 1; sv <= 24; ++sv) {
    const LnavAlmanac* a = find_alm(c, sv);
    int w = (pos - 1) / 24 + 1, p = (pos - 1) % 24 + 1;
    s.at(w, p, 6, a ? static_cast<uint64_t>(a->health & 63) : 63u);
    pos += 6;
  }
}

}  // namespace

uint32_t lnav_parity(uint32_t d24, int d29s, int d30s) {
  uint32_t p = 0;
  for (int i = 0; i < 6; ++i) {
    int b = par(d24 & kP[i]) ^ (kUsesD29[i] ? d29s : d30s);
    p = (p << 1) | static_cast<uint32_t>(b);
  }
  return p;
}

LnavAlmanac almanac_from_ephemeris(const KeplerEph& e, const GpsTime& toa) {
  LnavAlmanac a;
  a.prn = e.sat.prn;
  a.e = e.e;
  a.toa_s = std::fmod(toa.tow_s(), 602112.0);
  a.delta_i_rad = e.i0_rad - 0.30 * kSc;
  a.omega_dot_radps = e.omega_dot_radps;
  a.sqrt_a_sqrtm = e.sqrt_a_sqrtm;
  const double dt = toa - e.toe;
  const double n = std::sqrt(gnss::kMuGps_m3ps2) / std::pow(e.sqrt_a_sqrtm, 3) + e.delta_n_radps;
  a.m0_rad = std::remainder(e.m0_rad + n * dt, 2 * kSc);
  a.omega0_rad = std::remainder(e.omega0_rad + e.omega_dot_radps * dt, 2 * kSc);
  a.omega_rad = std::remainder(e.omega_rad, 2 * kSc);
  a.af0_s = e.af0_s + e.af1_sps * (toa - e.toc);
  a.af1_sps = e.af1_sps;
  a.health = e.health & 0xFF;
  return a;
}

gnss::Result<Bits> encode_lnav_subframe(const LnavContent& c, int tow_start_s) {
  if (tow_start_s < 0 || tow_start_s % 6 != 0 || tow_start_s >= 604800)
    return Error{"lnav", "subframe start TOW must be a multiple of 6 s within the week"};
  const int sf_id = (tow_start_s / 6) % 5 + 1;
  const int page = (tow_start_s / 30) % 25 + 1;
  const auto& e = c.eph;
  Sf s;
  s.at(1, 1, 8, 0x8B);
  s.at(1, 9, 14, static_cast<uint64_t>(c.tlm_message & 0x3FFF));
  s.at(1, 23, 1, c.integrity_flag ? 1u : 0u);
  s.at(2, 1, 17, static_cast<uint64_t>((tow_start_s / 6 + 1) % 100800));
  s.at(2, 18, 1, c.alert ? 1u : 0u);
  s.at(2, 19, 1, c.anti_spoof ? 1u : 0u);
  s.at(2, 20, 3, static_cast<uint64_t>(sf_id));
  const double toc = e.toc.tow_s(), toe = e.toe.tow_s();
  switch (sf_id) {
    case 1:
      s.at(3, 1, 10, static_cast<uint64_t>(e.week % 1024));
      s.at(3, 11, 2, static_cast<uint64_t>(e.l2_codes & 3));
      s.at(3, 13, 4, static_cast<uint64_t>(c.ura_index & 15));
      s.at(3, 17, 6, static_cast<uint64_t>(e.health & 63));
      s.at(3, 23, 2, static_cast<uint64_t>((e.iodc >> 8) & 3));
      s.at(4, 1, 1, static_cast<uint64_t>(e.l2p_flag & 1));
      s.sc(7, 17, 8, e.tgd_s, p2(-31), true, "tgd");
      s.at(8, 1, 8, static_cast<uint64_t>(e.iodc & 0xFF));
      s.sc(8, 9, 16, toc, p2(4), false, "toc");
      s.sc(9, 1, 8, e.af2_sps2, p2(-55), true, "af2");
      s.sc(9, 9, 16, e.af1_sps, p2(-43), true, "af1");
      s.sc(10, 1, 22, e.af0_s, p2(-31), true, "af0");
      break;
    case 2:
      s.at(3, 1, 8, static_cast<uint64_t>(e.iode & 0xFF));
      s.sc(3, 9, 16, e.crs_m, p2(-5), true, "crs");
      s.sc(4, 1, 16, e.delta_n_radps / kSc, p2(-43), true, "delta_n");
      s.split32(4, e.m0_rad / kSc, p2(-31), true, "m0");
      s.sc(6, 1, 16, e.cuc_rad, p2(-29), true, "cuc");
      s.split32(6, e.e, p2(-33), false, "e");
      s.sc(8, 1, 16, e.cus_rad, p2(-29), true, "cus");
      s.split32(8, e.sqrt_a_sqrtm, p2(-19), false, "sqrt_a");
      s.sc(10, 1, 16, toe, p2(4), false, "toe");
      s.at(10, 17, 1, e.fit_interval_h > 4.0 ? 1u : 0u);
      break;
    case 3:
      s.sc(3, 1, 16, e.cic_rad, p2(-29), true, "cic");
      s.split32(3, e.omega0_rad / kSc, p2(-31), true, "omega0");
      s.sc(5, 1, 16, e.cis_rad, p2(-29), true, "cis");
      s.split32(5, e.i0_rad / kSc, p2(-31), true, "i0");
      s.sc(7, 1, 16, e.crc_m, p2(-5), true, "crc");
      s.split32(7, e.omega_rad / kSc, p2(-31), true, "omega");
      s.sc(9, 1, 24, e.omega_dot_radps / kSc, p2(-43), true, "omega_dot");
      s.at(10, 1, 8, static_cast<uint64_t>(e.iode & 0xFF));
      s.sc(10, 9, 14, e.idot_radps / kSc, p2(-43), true, "idot");
      break;
    case 4: fill_sf4(s, c, page); break;
    default: fill_sf5(s, c, page); break;
  }
  if (!s.bad.empty())
    return Error{"lnav:" + e.sat.to_string() + ":subframe " + std::to_string(sf_id) +
                     (sf_id >= 4 ? " page " + std::to_string(page) : std::string()),
                 s.bad};
  Bits out;
  out.reserve(300);
  int d29s = 0, d30s = 0;
  for (int w = 0; w < 10; ++w) {
    auto d = static_cast<uint32_t>(get_u(s.bits, static_cast<size_t>(w * 24), 24));
    if (w == 1 || w == 9) d = solve_t_bits(d, d29s, d30s);
    uint32_t word = make_word(d, d29s, d30s);
    for (int b = 29; b >= 0; --b) out.push_back(static_cast<uint8_t>((word >> b) & 1u));
    d29s = static_cast<int>((word >> 1) & 1u);
    d30s = static_cast<int>(word & 1u);
  }
  return out;
}

gnss::Result<LnavSubframe> decode_lnav_subframe(const Bits& bits, size_t off, int d29s, int d30s) {
  if (bits.size() < off + 300) return Error{"lnav", "fewer than 300 bits"};
  LnavSubframe sf;
  for (int w = 0; w < 10; ++w) {
    auto word = static_cast<uint32_t>(get_u(bits, off + static_cast<size_t>(w * 30), 30));
    uint32_t data = (word >> 6) & 0xFFFFFFu;
    if (d30s) data = ~data & 0xFFFFFFu;
    if (lnav_parity(data, d29s, d30s) != (word & 63u))
      return Error{"lnav:word " + std::to_string(w + 1), "parity check failed"};
    sf.words[static_cast<size_t>(w)] = data;
    d29s = static_cast<int>((word >> 1) & 1u);
    d30s = static_cast<int>(word & 1u);
  }
  if ((sf.words[0] >> 16) != 0x8B) return Error{"lnav:word 1", "no preamble"};
  sf.tow_next_s = static_cast<int>(sf.words[1] >> 7) * 6;
  sf.alert = (sf.words[1] >> 6) & 1u;
  sf.anti_spoof = (sf.words[1] >> 5) & 1u;
  sf.subframe_id = static_cast<int>((sf.words[1] >> 2) & 7u);
  if (sf.subframe_id < 1 || sf.subframe_id > 5) return Error{"lnav:word 2", "subframe ID out of range"};
  if (sf.subframe_id >= 4) sf.page_id = static_cast<int>((sf.words[2] >> 16) & 63u);
  return sf;
}

namespace {
Bits data_bits(const LnavSubframe& sf) {
  Bits b(240);
  for (int w = 0; w < 10; ++w) put_u(b, static_cast<size_t>(w * 24), 24, sf.words[static_cast<size_t>(w)]);
  return b;
}
inline size_t pos(int word, int p) { return static_cast<size_t>((word - 1) * 24 + p - 1); }
double split32(const Bits& b, int w1, bool sgn, double scale) {
  uint64_t v = (get_u(b, pos(w1, 17), 8) << 24) | get_u(b, pos(w1 + 1, 1), 24);
  int64_t iv = sgn && (v >> 31) ? static_cast<int64_t>(v) - (int64_t{1} << 32) : static_cast<int64_t>(v);
  return static_cast<double>(iv) * scale;
}
}  // namespace

gnss::Result<KeplerEph> lnav_ephemeris(const LnavSubframe& sf1, const LnavSubframe& sf2, const LnavSubframe& sf3,
                                       const GpsTime& week_reference, int prn) {
  if (sf1.subframe_id != 1 || sf2.subframe_id != 2 || sf3.subframe_id != 3) return Error{"lnav", "need subframes 1, 2, 3"};
  const Bits a = data_bits(sf1), b = data_bits(sf2), c = data_bits(sf3);
  KeplerEph e;
  e.sat = {gnss::System::Gps, prn};
  int wn10 = static_cast<int>(get_u(a, pos(3, 1), 10));
  e.l2_codes = static_cast<int>(get_u(a, pos(3, 11), 2));
  int ura = static_cast<int>(get_u(a, pos(3, 13), 4));
  static const double kUra[16] = {2, 2.8, 4, 5.7, 8, 11.3, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 6144};
  e.accuracy_m = kUra[ura];
  e.health = static_cast<int>(get_u(a, pos(3, 17), 6));
  e.iodc = static_cast<int>((get_u(a, pos(3, 23), 2) << 8) | get_u(a, pos(8, 1), 8));
  e.l2p_flag = static_cast<int>(get_u(a, pos(4, 1), 1));
  e.tgd_s = static_cast<double>(get_s(a, pos(7, 17), 8)) * p2(-31);
  const double toc = static_cast<double>(get_u(a, pos(8, 9), 16)) * p2(4);
  e.af2_sps2 = static_cast<double>(get_s(a, pos(9, 1), 8)) * p2(-55);
  e.af1_sps = static_cast<double>(get_s(a, pos(9, 9), 16)) * p2(-43);
  e.af0_s = static_cast<double>(get_s(a, pos(10, 1), 22)) * p2(-31);
  e.iode = static_cast<int>(get_u(b, pos(3, 1), 8));
  e.crs_m = static_cast<double>(get_s(b, pos(3, 9), 16)) * p2(-5);
  e.delta_n_radps = static_cast<double>(get_s(b, pos(4, 1), 16)) * p2(-43) * kSc;
  e.m0_rad = split32(b, 4, true, p2(-31)) * kSc;
  e.cuc_rad = static_cast<double>(get_s(b, pos(6, 1), 16)) * p2(-29);
  e.e = split32(b, 6, false, p2(-33));
  e.cus_rad = static_cast<double>(get_s(b, pos(8, 1), 16)) * p2(-29);
  e.sqrt_a_sqrtm = split32(b, 8, false, p2(-19));
  const double toe = static_cast<double>(get_u(b, pos(10, 1), 16)) * p2(4);
  e.fit_interval_h = get_u(b, pos(10, 17), 1) ? 6.0 : 4.0;
  e.cic_rad = static_cast<double>(get_s(c, pos(3, 1), 16)) * p2(-29);
  e.omega0_rad = split32(c, 3, true, p2(-31)) * kSc;
  e.cis_rad = static_cast<double>(get_s(c, pos(5, 1), 16)) * p2(-29);
  e.i0_rad = split32(c, 5, true, p2(-31)) * kSc;
  e.crc_m = static_cast<double>(get_s(c, pos(7, 1), 16)) * p2(-5);
  e.omega_rad = split32(c, 7, true, p2(-31)) * kSc;
  e.omega_dot_radps = static_cast<double>(get_s(c, pos(9, 1), 24)) * p2(-43) * kSc;
  int iode3 = static_cast<int>(get_u(c, pos(10, 1), 8));
  e.idot_radps = static_cast<double>(get_s(c, pos(10, 9), 14)) * p2(-43) * kSc;
  if (iode3 != e.iode || (e.iodc & 0xFF) != e.iode) return Error{"lnav:" + e.sat.to_string(), "IODE/IODC mismatch between subframes"};
  e.week = gnss::resolve_week(wn10, 1024, week_reference);
  e.toc = GpsTime::from_week_tow(e.week, toc);
  e.toe = GpsTime::from_week_tow(e.week, toe);
  // toe/toc may belong to the next week when transmitted near the week end.
  const double ref_tow = week_reference.tow_s();
  if (toe - ref_tow < -302400) e.toe = e.toe + gnss::kSecondsPerWeek;
  if (toc - ref_tow < -302400) e.toc = e.toc + gnss::kSecondsPerWeek;
  e.transmit_tow_s = std::fmod(static_cast<double>(sf1.tow_next_s) - 6.0 + gnss::kSecondsPerWeek, gnss::kSecondsPerWeek);
  return e;
}

std::optional<LnavAlmanac> lnav_almanac(const LnavSubframe& sf) {
  if (sf.subframe_id < 4 || sf.page_id < 1 || sf.page_id > 32) return std::nullopt;
  const Bits b = data_bits(sf);
  LnavAlmanac a;
  a.prn = sf.page_id;
  a.e = static_cast<double>(get_u(b, pos(3, 9), 16)) * p2(-21);
  a.toa_s = static_cast<double>(get_u(b, pos(4, 1), 8)) * p2(12);
  a.delta_i_rad = static_cast<double>(get_s(b, pos(4, 9), 16)) * p2(-19) * kSc;
  a.omega_dot_radps = static_cast<double>(get_s(b, pos(5, 1), 16)) * p2(-38) * kSc;
  a.health = static_cast<int>(get_u(b, pos(5, 17), 8));
  a.sqrt_a_sqrtm = static_cast<double>(get_u(b, pos(6, 1), 24)) * p2(-11);
  a.omega0_rad = static_cast<double>(get_s(b, pos(7, 1), 24)) * p2(-23) * kSc;
  a.omega_rad = static_cast<double>(get_s(b, pos(8, 1), 24)) * p2(-23) * kSc;
  a.m0_rad = static_cast<double>(get_s(b, pos(9, 1), 24)) * p2(-23) * kSc;
  uint64_t af0 = (get_u(b, pos(10, 1), 8) << 3) | get_u(b, pos(10, 20), 3);
  a.af0_s = static_cast<double>((af0 >> 10) ? static_cast<int64_t>(af0) - 2048 : static_cast<int64_t>(af0)) * p2(-20);
  a.af1_sps = static_cast<double>(get_s(b, pos(10, 9), 11)) * p2(-38);
  return a;
}

std::optional<KlobucharCoeffs> lnav_iono(const LnavSubframe& sf) {
  if (sf.subframe_id != 4 || sf.page_id != 56) return std::nullopt;
  const Bits b = data_bits(sf);
  KlobucharCoeffs k;
  k.alpha[0] = static_cast<double>(get_s(b, pos(3, 9), 8)) * p2(-30);
  k.alpha[1] = static_cast<double>(get_s(b, pos(3, 17), 8)) * p2(-27);
  k.alpha[2] = static_cast<double>(get_s(b, pos(4, 1), 8)) * p2(-24);
  k.alpha[3] = static_cast<double>(get_s(b, pos(4, 9), 8)) * p2(-24);
  k.beta[0] = static_cast<double>(get_s(b, pos(4, 17), 8)) * p2(11);
  k.beta[1] = static_cast<double>(get_s(b, pos(5, 1), 8)) * p2(14);
  k.beta[2] = static_cast<double>(get_s(b, pos(5, 9), 8)) * p2(16);
  k.beta[3] = static_cast<double>(get_s(b, pos(5, 17), 8)) * p2(16);
  k.valid = true;
  return k;
}

}  // namespace ldrn::nav::codecs
