#pragma once
// NMEA 0183 GGA sentences from solution records (NMEA 0183 v4.10, GGA: "Global Positioning
// System Fix Data").
//
//   $GPGGA,hhmmss.ss,ddmm.mmmmmmm,N|S,dddmm.mmmmmmm,E|W,q,nn,h.h,alt.aaa,M,0.000,M,age,ref*CS
//
// * time: UTC from GPST via the leap-second table (gnss::utc_from_gps), rounded to 0.01 s.
// * q (fix quality): 4 RTK fixed, 5 RTK float, 1 single, 2 DGPS/SBAS, 5 PPP (float-grade).
// * altitude: WGS-84 ellipsoidal height, and the geoid separation field is 0.000 (no geoid
//   model in LDRN), so alt + sep = ellipsoidal height as NMEA requires.
// * age of differential data (s, one decimal) and reference station id (0000) are written
//   only for fixed/float/DGPS records; otherwise the fields are empty.
// * CS: XOR of every character between '$' and '*', two upper-case hex digits.
#include <cstdint>
#include <string>
#include <string_view>

#include "common/solution/pos_file.hpp"

namespace ldrn::solution {

// XOR checksum of the characters between '$' and '*' (pass the body without either).
uint8_t nmea_checksum(std::string_view body);
// Full sentence including "$", "*CS" and no line ending.
std::string nmea_gga(const PosRecord& rec, int num_sats, double hdop);
int nmea_fix_quality(Quality q);

}  // namespace ldrn::solution
