#pragma once
// GPS CNAV on L2C CM (IS-GPS-200 30.3.3): 300-bit messages, 12 s at 25 bps, sent through the K=7
// rate-1/2 encoder (fec.hpp, continuous) as 50 sps. Message: preamble 10001011, PRN (6), message
// type (6), 17-bit TOW count of the start of the next message (units of 6 s), alert flag, 238
// payload bits, CRC-24Q over the first 276 bits.
// Types implemented (minimal): 10 (ephemeris 1: WN, health, top, URA_ED, toe, dA wrt
// A_REF = 26 559 710 m, A-dot, dn0, dn0-dot, M0, e, omega), 11 (ephemeris 2: toe, Omega0, i0,
// dOmega-dot wrt -2.6e-9 semicircles/s, i0-dot, harmonics), 30 (clock, TGD/ISCs, Klobuchar).
// Messages start at GPS times that are multiples of 12 s; the type cycles 10, 11, 30.
#include <optional>

#include "common/gnss/result.hpp"
#include "common/nav/codecs/bits.hpp"
#include "common/nav/ephemeris.hpp"

namespace ldrn::nav::codecs {

inline constexpr double kCnavAref_m = 26559710.0;
inline constexpr double kCnavOmegaDotRef_scps = -2.6e-9;

// Message type sent at the 12-s epoch starting at tow_start_s.
int cnav_type_at(int tow_start_s);
// 300 bits of the message of the given type starting at tow_start_s (multiple of 12).
gnss::Result<Bits> encode_cnav_message(const KeplerEph& e, int type, int tow_start_s, const KlobucharCoeffs& iono = {});

struct CnavMessage {
  int prn = 0, type = 0, tow_next_s = 0;
  bool alert = false;
  Bits bits;  // the whole 300 bits
};
// Checks preamble and CRC.
gnss::Result<CnavMessage> decode_cnav_message(const Bits& bits, size_t off = 0);

struct CnavEphAccumulator {
  std::optional<CnavMessage> m10, m11, m30;
};
// Ephemeris from types 10, 11 and 30 (same toe/toc); full week from type 10.
gnss::Result<KeplerEph> cnav_ephemeris(const CnavEphAccumulator& acc);

}  // namespace ldrn::nav::codecs
