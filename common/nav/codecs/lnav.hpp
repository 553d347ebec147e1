#pragma once
// GPS LNAV (IS-GPS-200 20.3): 300-bit subframes of ten 30-bit words, 50 bps.
//
// Word: 24 data bits d1..d24 then parity D25..D30 (20.3.5.2, Table 20-XIV); transmitted data bits
// are Di = di xor D30* (D29*, D30*: last two bits of the previous word). Words 2 (HOW) and 10 carry
// two "t" bits (d23, d24) chosen so that D29 = D30 = 0; hence every subframe starts with
// D29* = D30* = 0 and can be encoded alone.
// TLM (word 1): preamble 10001011, 14-bit TLM message, integrity status flag, reserved.
// HOW (word 2): 17-bit truncated TOW count of the NEXT subframe's start (tow/6 + 1), alert flag,
// anti-spoof flag, 3-bit subframe ID.
// Subframes 1-3 (Table 20-I, 20-III scale factors) carry clock and ephemeris; subframes 4 and 5
// cycle through 25 pages (20.3.3.5): SF5 pages 1-24 almanac of SV 1-24, SF5 page 25 health of
// SV 1-24 with toa/WNa; SF4 pages 2-5 and 7-10 almanac of SV 25-32, page 18 ionosphere and UTC,
// page 25 anti-spoof flags and health of SV 25-32; other SF4 pages carry their SV ID and an
// alternating 1/0 reserved pattern.
#include <array>
#include <optional>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/nav/codecs/bits.hpp"
#include "common/nav/ephemeris.hpp"

namespace ldrn::nav::codecs {

struct LnavAlmanac {
  int prn = 0;
  double e = 0, toa_s = 0, delta_i_rad = 0, omega_dot_radps = 0, sqrt_a_sqrtm = 0;
  double omega0_rad = 0, omega_rad = 0, m0_rad = 0, af0_s = 0, af1_sps = 0;
  int health = 0;
};
// Almanac entry approximating an ephemeris at reference time toa (mean anomaly propagated).
LnavAlmanac almanac_from_ephemeris(const KeplerEph& e, const GpsTime& toa);

struct LnavUtc {
  double a0_s = 0, a1_sps = 0;
  int tot_s = 0, wnt = 0, dt_ls_s = 18, wn_lsf = 0, dn = 0, dt_lsf_s = 18;
};

struct LnavContent {
  KeplerEph eph;                      // subframes 1-3 (sat.prn, week, iode, iodc, toe/toc ...)
  std::vector<LnavAlmanac> almanac;   // any PRNs 1-32; missing ones are sent as "SV not available" pages (health 63)
  int almanac_week = 0;               // full week of toa
  double almanac_toa_s = 0;
  KlobucharCoeffs iono;
  LnavUtc utc;
  int tlm_message = 0;
  bool integrity_flag = false;
  bool alert = false;
  bool anti_spoof = true;
  int ura_index = 0;
};

// The 300 bits (transmission order, parity applied) of the subframe starting at GPS time-of-week
// tow_start_s (a multiple of 6). Subframe ID = (tow/6) mod 5 + 1; SF4/5 page = (tow/30) mod 25 + 1.
// Fails when any value — ephemeris, almanac, ionosphere or UTC — does not fit its ICD field (never
// encoded as 0): where = "lnav:<sat>:subframe N[ page P]", what names the field and the value.
gnss::Result<Bits> encode_lnav_subframe(const LnavContent& c, int tow_start_s);

// Parity of one word: returns the 6 parity bits D25..D30 (bit 5 = D25) for data d (bit 23 = d1).
uint32_t lnav_parity(uint32_t d24, int d29s, int d30s);

struct LnavSubframe {
  std::array<uint32_t, 10> words{};  // 24 data bits each (inversion removed), bit 23 = d1
  int subframe_id = 0;
  int tow_next_s = 0;   // HOW TOW count * 6: start time of the next subframe
  int page_id = 0;      // SF4/5 SV ID (data ID stripped); 0 for SF1-3
  bool alert = false, anti_spoof = false;
};
// Checks preamble and all ten parities (given D29*, D30* of the previous word; a subframe that
// begins inverted (D30* = 1) is accepted). Error names the failing word.
gnss::Result<LnavSubframe> decode_lnav_subframe(const Bits& bits, size_t off = 0, int d29s = 0, int d30s = 0);

// Ephemeris from subframes 1, 2, 3 (same IODE/IODC-LSB required). The 10-bit week is resolved
// against week_reference. sat.prn must be set by the caller (LNAV does not carry it).
gnss::Result<KeplerEph> lnav_ephemeris(const LnavSubframe& sf1, const LnavSubframe& sf2, const LnavSubframe& sf3,
                                       const GpsTime& week_reference, int prn);
// Almanac entry from an SF4/SF5 almanac page, nullopt for other pages.
std::optional<LnavAlmanac> lnav_almanac(const LnavSubframe& sf);
// Ionosphere from SF4 page 18.
std::optional<KlobucharCoeffs> lnav_iono(const LnavSubframe& sf);

}  // namespace ldrn::nav::codecs
