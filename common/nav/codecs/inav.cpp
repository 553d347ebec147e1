#include "common/nav/codecs/inav.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/gnss/constants.hpp"
#include "common/nav/codecs/fec.hpp"

namespace ldrn::nav::codecs {
namespace {
using gnss::Error;
constexpr double kSc = gnss::kPi;
inline double p2(int e) { return std::ldexp(1.0, e); }
constexpr uint8_t kSync[10] = {0, 1, 0, 1, 1, 0, 0, 0, 0, 0};

int sisa_index(double m) {
  if (m < 0) return 255;
  if (m <= 0.49) return static_cast<int>(std::round(m * 100));
  if (m <= 0.98) return 50 + static_cast<int>(std::round((m - 0.5) * 50));
  if (m <= 2.0) return 75 + static_cast<int>(std::round((m - 1.0) * 25));
  if (m <= 6.0) return 100 + static_cast<int>(std::round((m - 2.0) / 0.16));
  return 255;
}
double sisa_m(int i) {
  if (i < 50) return i * 0.01;
  if (i < 75) return 0.5 + (i - 50) * 0.02;
  if (i < 100) return 1.0 + (i - 75) * 0.04;
  if (i < 126) return 2.0 + (i - 100) * 0.16;
  return -1.0;
}

Bits part_symbols(const Bits& part114) {
  Bits in = part114;
  in.resize(120, 0);
  ConvEncoder enc(true);
  Bits e = enc.encode(in);
  Bits out(kSync, kSync + 10);
  out.resize(250);
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 30; ++c) out[static_cast<size_t>(10 + r * 30 + c)] = e[static_cast<size_t>(c * 8 + r)];
  return out;
}

std::optional<Bits> decode_part(const std::vector<float>& soft, size_t off) {
  std::vector<float> deint(240);
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 30; ++c) deint[static_cast<size_t>(c * 8 + r)] = soft[off + 10 + static_cast<size_t>(r * 30 + c)];
  ViterbiOptions o;
  o.invert_g2 = true;
  o.start_state_zero = true;
  o.end_state_zero = true;
  Bits b = viterbi_decode(deint, o);
  b.resize(114);
  return b;
}
}  // namespace

int inav_word_type_at(int tow_s) { return kInavSubframeWords[static_cast<size_t>((tow_s % 30) / 2)]; }

gnss::Result<Bits> inav_word(const KeplerEph& e, int type, const GpsTime& t_page, const InavIono& iono) {
  Bits b(128, 0);
  FieldWriter w(b);
  w.u(6, static_cast<uint64_t>(type));
  const int gst_wn = t_page.gst_week() & 0xFFF;
  const auto tow = static_cast<uint64_t>(std::floor(t_page.tow_s() + 1e-6));
  switch (type) {
    case 1:
      w.u(10, static_cast<uint64_t>(e.iode & 0x3FF));
      w.scaled(14, e.toe.tow_s(), 60, false, "toe");
      w.scaled(32, e.m0_rad / kSc, p2(-31), true, "m0");
      w.scaled(32, e.e, p2(-33), false, "e");
      w.scaled(32, e.sqrt_a_sqrtm, p2(-19), false, "sqrt_a");
      break;
    case 2:
      w.u(10, static_cast<uint64_t>(e.iode & 0x3FF));
      w.scaled(32, e.omega0_rad / kSc, p2(-31), true, "omega0");
      w.scaled(32, e.i0_rad / kSc, p2(-31), true, "i0");
      w.scaled(32, e.omega_rad / kSc, p2(-31), true, "omega");
      w.scaled(14, e.idot_radps / kSc, p2(-43), true, "idot");
      break;
    case 3:
      w.u(10, static_cast<uint64_t>(e.iode & 0x3FF));
      w.scaled(24, e.omega_dot_radps / kSc, p2(-43), true, "omega_dot");
      w.scaled(16, e.delta_n_radps / kSc, p2(-43), true, "delta_n");
      w.scaled(16, e.cuc_rad, p2(-29), true, "cuc");
      w.scaled(16, e.cus_rad, p2(-29), true, "cus");
      w.scaled(16, e.crc_m, p2(-5), true, "crc");
      w.scaled(16, e.crs_m, p2(-5), true, "crs");
      w.u(8, static_cast<uint64_t>(sisa_index(e.accuracy_m)));
      break;
    case 4:
      w.u(10, static_cast<uint64_t>(e.iode & 0x3FF));
      w.u(6, static_cast<uint64_t>(e.sat.prn & 63));
      w.scaled(16, e.cic_rad, p2(-29), true, "cic");
      w.scaled(16, e.cis_rad, p2(-29), true, "cis");
      w.scaled(14, e.toc.tow_s(), 60, false, "toc");
      w.scaled(31, e.af0_s, p2(-34), true, "af0");
      w.scaled(21, e.af1_sps, p2(-46), true, "af1");
      w.scaled(6, e.af2_sps2, p2(-59), true, "af2");
      break;
    case 5:
      w.scaled(11, iono.ai0, p2(-2), false, "ai0");
      w.scaled(11, iono.ai1, p2(-8), true, "ai1");
      w.scaled(14, iono.ai2, p2(-15), true, "ai2");
      w.u(5, 0);
      w.scaled(10, e.tgd_s, p2(-32), true, "bgd_e1e5a");
      w.scaled(10, e.bgd_e5b_s, p2(-32), true, "bgd_e1e5b");
      w.u(2, static_cast<uint64_t>((e.health >> 7) & 3));  // E5b HS (RINEX bits 7-8)
      w.u(2, static_cast<uint64_t>((e.health >> 1) & 3));  // E1-B HS (RINEX bits 1-2)
      w.u(1, static_cast<uint64_t>((e.health >> 6) & 1));  // E5b DVS
      w.u(1, static_cast<uint64_t>(e.health & 1));         // E1-B DVS
      w.u(12, static_cast<uint64_t>(gst_wn));
      w.u(20, tow);
      break;
    case 6:
      w.u(32, 0);
      w.u(24, 0);
      w.u(8, 18);
      w.u(8, 0);
      w.u(8, static_cast<uint64_t>(gst_wn & 0xFF));
      w.u(8, static_cast<uint64_t>(gst_wn & 0xFF));
      w.u(3, 7);
      w.u(8, 18);
      w.u(20, tow);
      break;
    default:  // word type 0 with time field "10"
      w.u(2, 2);
      w.seek(96);
      w.u(12, static_cast<uint64_t>(gst_wn));
      w.u(20, tow);
      break;
  }
  if (w.bad_field()) return Error{"inav:" + e.sat.to_string() + ":word " + std::to_string(type), std::string("field out of range: ") + w.bad_field()};
  return b;
}

Bits inav_page_symbols(const Bits& word) {
  Bits even(114, 0), odd(114, 0);
  even[0] = 0;
  even[1] = 0;
  for (int i = 0; i < 112; ++i) even[static_cast<size_t>(2 + i)] = word[static_cast<size_t>(i)];
  odd[0] = 1;
  odd[1] = 0;
  for (int i = 0; i < 16; ++i) odd[static_cast<size_t>(2 + i)] = word[static_cast<size_t>(112 + i)];
  // reserved 1 (40), SAR (22), spare (2) zero; CRC over even(114) + odd(82)
  // Filled by copy into a sized vector: GCC 12 -O3 reports a false -Warray-bounds on
  // vector::insert after a copy here.
  Bits crc_in(114 + 82);
  std::copy(even.begin(), even.end(), crc_in.begin());
  std::copy(odd.begin(), odd.begin() + 82, crc_in.begin() + 114);
  put_u(odd, 82, 24, crc24q(crc_in, 0, 196));
  Bits out = part_symbols(even);
  Bits o = part_symbols(odd);
  out.insert(out.end(), o.begin(), o.end());
  return out;
}

gnss::Result<Bits> inav_decode_page(const std::vector<float>& soft) {
  if (soft.size() < 500) return Error{"inav", "fewer than 500 symbols"};
  for (size_t part = 0; part < 2; ++part)
    for (size_t i = 0; i < 10; ++i)
      if ((soft[part * 250 + i] < 0) != (kSync[i] == 1)) return Error{"inav:sync", "sync pattern not found"};
  auto even = decode_part(soft, 0), odd = decode_part(soft, 250);
  if ((*even)[0] != 0 || (*odd)[0] != 1) return Error{"inav:even_odd", "page parts out of order"};
  Bits crc_in(*even);
  crc_in.insert(crc_in.end(), odd->begin(), odd->begin() + 82);
  if (crc24q(crc_in, 0, 196) != get_u(*odd, 82, 24)) return Error{"inav:crc", "CRC-24Q mismatch"};
  Bits word(128);
  for (int i = 0; i < 112; ++i) word[static_cast<size_t>(i)] = (*even)[static_cast<size_t>(2 + i)];
  for (int i = 0; i < 16; ++i) word[static_cast<size_t>(112 + i)] = (*odd)[static_cast<size_t>(2 + i)];
  return word;
}

gnss::Result<KeplerEph> inav_ephemeris(const InavEphAccumulator& acc, int prn) {
  for (int t = 1; t <= 5; ++t)
    if (!acc.w[t]) return Error{"inav:E" + std::to_string(prn), "missing word type " + std::to_string(t)};
  KeplerEph e;
  e.sat = {gnss::System::Galileo, prn};
  e.data_sources = kGalSrcInavE1B | kGalSrcClkE5bE1;
  FieldReader r1(*acc.w[1], 6), r2(*acc.w[2], 6), r3(*acc.w[3], 6), r4(*acc.w[4], 6), r5(*acc.w[5], 6);
  int iod[4] = {static_cast<int>(r1.u(10)), static_cast<int>(r2.u(10)), static_cast<int>(r3.u(10)), static_cast<int>(r4.u(10))};
  if (iod[0] != iod[1] || iod[0] != iod[2] || iod[0] != iod[3]) return Error{"inav:E" + std::to_string(prn), "IODnav mismatch"};
  e.iode = e.iodc = iod[0];
  const double toe = r1.su(14, 60);
  e.m0_rad = r1.ss(32, p2(-31)) * kSc;
  e.e = r1.su(32, p2(-33));
  e.sqrt_a_sqrtm = r1.su(32, p2(-19));
  e.omega0_rad = r2.ss(32, p2(-31)) * kSc;
  e.i0_rad = r2.ss(32, p2(-31)) * kSc;
  e.omega_rad = r2.ss(32, p2(-31)) * kSc;
  e.idot_radps = r2.ss(14, p2(-43)) * kSc;
  e.omega_dot_radps = r3.ss(24, p2(-43)) * kSc;
  e.delta_n_radps = r3.ss(16, p2(-43)) * kSc;
  e.cuc_rad = r3.ss(16, p2(-29));
  e.cus_rad = r3.ss(16, p2(-29));
  e.crc_m = r3.ss(16, p2(-5));
  e.crs_m = r3.ss(16, p2(-5));
  e.accuracy_m = sisa_m(static_cast<int>(r3.u(8)));
  r4.skip(6);
  e.cic_rad = r4.ss(16, p2(-29));
  e.cis_rad = r4.ss(16, p2(-29));
  const double toc = r4.su(14, 60);
  e.af0_s = r4.ss(31, p2(-34));
  e.af1_sps = r4.ss(21, p2(-46));
  e.af2_sps2 = r4.ss(6, p2(-59));
  r5.skip(11 + 11 + 14 + 5);
  e.tgd_s = r5.ss(10, p2(-32));
  e.bgd_e5b_s = r5.ss(10, p2(-32));
  int e5bhs = static_cast<int>(r5.u(2)), e1bhs = static_cast<int>(r5.u(2));
  int e5bdvs = static_cast<int>(r5.u(1)), e1bdvs = static_cast<int>(r5.u(1));
  e.health = e1bdvs | (e1bhs << 1) | (e5bdvs << 6) | (e5bhs << 7);
  const int wn = static_cast<int>(r5.u(12));
  const double tow = r5.su(20, 1.0);
  e.week = wn + 1024;
  e.toe = GpsTime::from_week_tow(e.week, toe);
  e.toc = GpsTime::from_week_tow(e.week, toc);
  if (toe - tow > 302400) e.toe = e.toe - gnss::kSecondsPerWeek;
  if (toe - tow < -302400) e.toe = e.toe + gnss::kSecondsPerWeek;
  if (toc - tow > 302400) e.toc = e.toc - gnss::kSecondsPerWeek;
  if (toc - tow < -302400) e.toc = e.toc + gnss::kSecondsPerWeek;
  e.transmit_tow_s = tow;
  return e;
}

}  // namespace ldrn::nav::codecs
