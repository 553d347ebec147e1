#include "common/nav/codecs/sbas.hpp"

#include <cmath>
#include <string>

#include "common/nav/codecs/fec.hpp"

namespace ldrn::nav::codecs {
using gnss::Error;

Bits sbas_frame(const SbasMessage& m) {
  Bits b(250, 0);
  put_u(b, 0, 8, kSbasPreambles[static_cast<size_t>(m.preamble_index % 3)]);
  put_u(b, 8, 6, static_cast<uint64_t>(m.type & 63));
  for (size_t i = 0; i < 212 && i < m.data.size(); ++i) b[14 + i] = m.data[i] & 1u;
  put_u(b, 226, 24, crc24q(b, 0, 226));
  return b;
}

gnss::Result<SbasMessage> sbas_parse(const Bits& frame, size_t off) {
  if (frame.size() < off + 250) return Error{"sbas", "fewer than 250 bits"};
  auto pre = get_u(frame, off, 8);
  SbasMessage m;
  m.preamble_index = -1;
  for (int i = 0; i < 3; ++i)
    if (pre == kSbasPreambles[static_cast<size_t>(i)]) m.preamble_index = i;
  if (m.preamble_index < 0) return Error{"sbas:preamble", "not a preamble part"};
  if (crc24q(frame, off, 226) != get_u(frame, off + 226, 24)) return Error{"sbas:crc", "CRC-24Q mismatch"};
  m.type = static_cast<int>(get_u(frame, off + 8, 6));
  m.data.assign(frame.begin() + static_cast<long>(off) + 14, frame.begin() + static_cast<long>(off) + 226);
  return m;
}

SbasMessage sbas_null_message() { return SbasMessage{}; }

gnss::Result<SbasMessage> sbas_mt9(const SbasGeoEph& e) {
  SbasMessage m;
  m.type = 9;
  FieldWriter w(m.data);
  w.u(8, static_cast<uint64_t>(e.iodn & 0xFF));
  const double tod = std::fmod(e.t0.tow_s(), 86400.0);
  w.scaled(13, tod, 16.0, false, "t0");
  int ura = 15;
  static const double kUra[15] = {2, 2.8, 4, 5.7, 8, 11.3, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096};
  for (int i = 0; i < 15; ++i)
    if (e.ura_m <= kUra[i]) { ura = i; break; }
  w.u(4, static_cast<uint64_t>(ura));
  w.scaled(30, e.r_ecef_m.x(), 0.08, true, "x");
  w.scaled(30, e.r_ecef_m.y(), 0.08, true, "y");
  w.scaled(25, e.r_ecef_m.z(), 0.4, true, "z");
  w.scaled(17, e.v_ecef_mps.x(), 0.000625, true, "vx");
  w.scaled(17, e.v_ecef_mps.y(), 0.000625, true, "vy");
  w.scaled(18, e.v_ecef_mps.z(), 0.004, true, "vz");
  w.scaled(10, e.a_ecef_mps2.x(), 0.0000125, true, "ax");
  w.scaled(10, e.a_ecef_mps2.y(), 0.0000125, true, "ay");
  w.scaled(10, e.a_ecef_mps2.z(), 0.0000625, true, "az");
  w.scaled(12, e.agf0_s, std::ldexp(1.0, -31), true, "agf0");
  w.scaled(8, e.agf1_sps, std::ldexp(1.0, -40), true, "agf1");
  if (w.bad_field()) return Error{"sbas:mt9:" + e.sat.to_string(), std::string("field out of range: ") + w.bad_field()};
  return m;
}

gnss::Result<SbasGeoEph> sbas_parse_mt9(const SbasMessage& m, const GpsTime& reference, int prn) {
  if (m.type != 9 || m.data.size() != 212) return Error{"sbas:mt9", "not a type 9 message"};
  FieldReader r(m.data);
  SbasGeoEph e;
  e.sat = {gnss::System::Sbas, prn};
  e.iodn = static_cast<int>(r.u(8));
  const double tod = r.su(13, 16.0);
  static const double kUra[16] = {2, 2.8, 4, 5.7, 8, 11.3, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 6144};
  e.ura_m = kUra[r.u(4)];
  double x = r.ss(30, 0.08), y = r.ss(30, 0.08), z = r.ss(25, 0.4);
  double vx = r.ss(17, 0.000625), vy = r.ss(17, 0.000625), vz = r.ss(18, 0.004);
  double ax = r.ss(10, 0.0000125), ay = r.ss(10, 0.0000125), az = r.ss(10, 0.0000625);
  e.agf0_s = r.ss(12, std::ldexp(1.0, -31));
  e.agf1_sps = r.ss(8, std::ldexp(1.0, -40));
  e.r_ecef_m = {x, y, z};
  e.v_ecef_mps = {vx, vy, vz};
  e.a_ecef_mps2 = {ax, ay, az};
  // t0: time of day nearest the reference
  const double ref_tod = std::fmod(reference.tow_s(), 86400.0);
  double d = std::remainder(tod - ref_tod, 86400.0);
  e.t0 = reference + d;
  e.t0 = e.t0.rounded(1.0);
  return e;
}

gnss::Result<SbasMessage> sbas_fast_corrections(const SbasFastCorrections& fc) {
  if (fc.type < 2 || fc.type > 5) return Error{"sbas:fast_corrections.type", std::to_string(fc.type) + " not 2..5"};
  if (fc.iodf < 0 || fc.iodf > 3) return Error{"sbas:fast_corrections.iodf", std::to_string(fc.iodf) + " not 0..3"};
  if (fc.iodp < 0 || fc.iodp > 3) return Error{"sbas:fast_corrections.iodp", std::to_string(fc.iodp) + " not 0..3"};
  SbasMessage m;
  m.type = fc.type;
  FieldWriter w(m.data);
  w.u(2, static_cast<uint64_t>(fc.iodf));
  w.u(2, static_cast<uint64_t>(fc.iodp));
  for (double prc : fc.prc_m) w.scaled(12, prc, 0.125, true, "prc");
  for (int u : fc.udrei) {
    if (u < 0 || u > 15) w.fail("udrei");
    w.u(4, static_cast<uint64_t>(u & 15));
  }
  if (w.bad_field()) return Error{"sbas:fast_corrections", std::string("field out of range: ") + w.bad_field()};
  return m;
}

gnss::Result<SbasFastCorrections> sbas_parse_fast_corrections(const SbasMessage& m) {
  if (m.type < 2 || m.type > 5 || m.data.size() != 212) return Error{"sbas:fast_corrections", "not a type 2-5 message"};
  FieldReader r(m.data);
  SbasFastCorrections fc;
  fc.type = m.type;
  fc.iodf = static_cast<int>(r.u(2));
  fc.iodp = static_cast<int>(r.u(2));
  for (double& prc : fc.prc_m) prc = r.ss(12, 0.125);
  for (int& u : fc.udrei) u = static_cast<int>(r.u(4));
  return fc;
}

}  // namespace ldrn::nav::codecs
