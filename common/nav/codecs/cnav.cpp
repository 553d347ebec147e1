#include "common/nav/codecs/cnav.hpp"

#include <cmath>
#include <string>

#include "common/gnss/constants.hpp"
#include "common/nav/codecs/fec.hpp"

namespace ldrn::nav::codecs {
namespace {
using gnss::Error;
constexpr double kSc = gnss::kPi;
inline double p2(int e) { return std::ldexp(1.0, e); }
}  // namespace

int cnav_type_at(int tow_start_s) {
  static const int kCycle[3] = {10, 11, 30};
  return kCycle[(tow_start_s / 12) % 3];
}

gnss::Result<Bits> encode_cnav_message(const KeplerEph& e, int type, int tow_start_s, const KlobucharCoeffs& k) {
  Bits b(300, 0);
  FieldWriter w(b);
  w.u(8, 0x8B);
  w.u(6, static_cast<uint64_t>(e.sat.prn & 63));
  w.u(6, static_cast<uint64_t>(type));
  w.u(17, static_cast<uint64_t>(((tow_start_s + 12) / 6) % 100800));
  w.u(1, 0);
  const double toe = e.toe.tow_s(), toc = e.toc.tow_s();
  const double top = std::floor(toe / 300.0) * 300.0;
  switch (type) {
    case 10: {
      w.u(13, static_cast<uint64_t>(e.week & 0x1FFF));
      w.u(3, e.health ? 7u : 0u);
      w.scaled(11, top, 300, false, "top");
      w.u(5, 0);
      w.scaled(11, toe, 300, false, "toe");
      const double a = e.sqrt_a_sqrtm * e.sqrt_a_sqrtm;
      w.scaled(26, a - kCnavAref_m, p2(-9), true, "delta_a");
      w.scaled(25, 0.0, p2(-21), true, "a_dot");
      w.scaled(17, e.delta_n_radps / kSc, p2(-44), true, "delta_n0");
      w.scaled(23, 0.0, p2(-57), true, "delta_n0_dot");
      w.scaled(33, e.m0_rad / kSc, p2(-32), true, "m0");
      w.scaled(33, e.e, p2(-34), false, "e");
      w.scaled(33, e.omega_rad / kSc, p2(-32), true, "omega");
      w.u(5, 0);
      break;
    }
    case 11:
      w.scaled(11, toe, 300, false, "toe");
      w.scaled(33, e.omega0_rad / kSc, p2(-32), true, "omega0");
      w.scaled(33, e.i0_rad / kSc, p2(-32), true, "i0");
      w.scaled(17, e.omega_dot_radps / kSc - kCnavOmegaDotRef_scps, p2(-44), true, "delta_omega_dot");
      w.scaled(15, e.idot_radps / kSc, p2(-44), true, "i0_dot");
      w.scaled(16, e.cis_rad, p2(-30), true, "cis");
      w.scaled(16, e.cic_rad, p2(-30), true, "cic");
      w.scaled(24, e.crs_m, p2(-8), true, "crs");
      w.scaled(24, e.crc_m, p2(-8), true, "crc");
      w.scaled(21, e.cus_rad, p2(-30), true, "cus");
      w.scaled(21, e.cuc_rad, p2(-30), true, "cuc");
      break;
    case 30:
      w.scaled(11, top, 300, false, "top");
      w.u(5, 0);
      w.u(3, 0);
      w.u(3, 0);
      w.scaled(11, toc, 300, false, "toc");
      w.scaled(26, e.af0_s, p2(-35), true, "af0");
      w.scaled(20, e.af1_sps, p2(-48), true, "af1");
      w.scaled(10, e.af2_sps2, p2(-60), true, "af2");
      w.scaled(13, e.tgd_s, p2(-35), true, "tgd");
      w.u(13, 0);
      w.u(13, 0);
      w.u(13, 0x1000);  // ISC L5 not available (1000000000000b)
      w.u(13, 0x1000);
      w.scaled(8, k.alpha[0], p2(-30), true, "alpha0");
      w.scaled(8, k.alpha[1], p2(-27), true, "alpha1");
      w.scaled(8, k.alpha[2], p2(-24), true, "alpha2");
      w.scaled(8, k.alpha[3], p2(-24), true, "alpha3");
      w.scaled(8, k.beta[0], p2(11), true, "beta0");
      w.scaled(8, k.beta[1], p2(14), true, "beta1");
      w.scaled(8, k.beta[2], p2(16), true, "beta2");
      w.scaled(8, k.beta[3], p2(16), true, "beta3");
      w.u(8, static_cast<uint64_t>(e.week & 0xFF));
      break;
    default: return Error{"cnav", "message type " + std::to_string(type) + " is not encoded by this codec (types 10, 11 and 30 only)"};
  }
  if (w.bad_field()) return Error{"cnav:" + e.sat.to_string() + ":type " + std::to_string(type), std::string("field out of range: ") + w.bad_field()};
  put_u(b, 276, 24, crc24q(b, 0, 276));
  return b;
}

gnss::Result<CnavMessage> decode_cnav_message(const Bits& bits, size_t off) {
  if (bits.size() < off + 300) return Error{"cnav", "fewer than 300 bits"};
  if (get_u(bits, off, 8) != 0x8B) return Error{"cnav:preamble", "no preamble"};
  if (crc24q(bits, off, 276) != get_u(bits, off + 276, 24)) return Error{"cnav:crc", "CRC-24Q mismatch"};
  CnavMessage m;
  m.bits.assign(bits.begin() + static_cast<long>(off), bits.begin() + static_cast<long>(off) + 300);
  m.prn = static_cast<int>(get_u(m.bits, 8, 6));
  m.type = static_cast<int>(get_u(m.bits, 14, 6));
  m.tow_next_s = static_cast<int>(get_u(m.bits, 20, 17)) * 6;
  m.alert = get_u(m.bits, 37, 1) != 0;
  return m;
}

gnss::Result<KeplerEph> cnav_ephemeris(const CnavEphAccumulator& acc) {
  if (!acc.m10 || !acc.m11 || !acc.m30) return Error{"cnav", "need message types 10, 11 and 30"};
  KeplerEph e;
  e.sat = {gnss::System::Gps, acc.m10->prn};
  FieldReader a(acc.m10->bits, 38), b(acc.m11->bits, 38), c(acc.m30->bits, 38);
  e.week = static_cast<int>(a.u(13));
  e.health = static_cast<int>(a.u(3));
  a.skip(11 + 5);
  const double toe = a.su(11, 300);
  const double da = a.ss(26, p2(-9));
  a.skip(25);
  e.delta_n_radps = a.ss(17, p2(-44)) * kSc;
  a.skip(23);
  e.m0_rad = a.ss(33, p2(-32)) * kSc;
  e.e = a.su(33, p2(-34));
  e.omega_rad = a.ss(33, p2(-32)) * kSc;
  e.sqrt_a_sqrtm = std::sqrt(kCnavAref_m + da);
  const double toe11 = b.su(11, 300);
  e.omega0_rad = b.ss(33, p2(-32)) * kSc;
  e.i0_rad = b.ss(33, p2(-32)) * kSc;
  e.omega_dot_radps = (b.ss(17, p2(-44)) + kCnavOmegaDotRef_scps) * kSc;
  e.idot_radps = b.ss(15, p2(-44)) * kSc;
  e.cis_rad = b.ss(16, p2(-30));
  e.cic_rad = b.ss(16, p2(-30));
  e.crs_m = b.ss(24, p2(-8));
  e.crc_m = b.ss(24, p2(-8));
  e.cus_rad = b.ss(21, p2(-30));
  e.cuc_rad = b.ss(21, p2(-30));
  c.skip(11 + 5 + 3 + 3);
  const double toc = c.su(11, 300);
  e.af0_s = c.ss(26, p2(-35));
  e.af1_sps = c.ss(20, p2(-48));
  e.af2_sps2 = c.ss(10, p2(-60));
  e.tgd_s = c.ss(13, p2(-35));
  if (toe11 != toe) return Error{"cnav:" + e.sat.to_string(), "toe differs between types 10 and 11"};
  e.toe = GpsTime::from_week_tow(e.week, toe);
  e.toc = GpsTime::from_week_tow(e.week, toc);
  return e;
}

}  // namespace ldrn::nav::codecs
