#pragma once
// The archive's packed record of one station-epoch's signal observations (archive schema 2,
// column epochs.obs). Pure code: no SQLite. Used by the archive (write and read), by the table-
// valued SQL function obs_signals(blob) (obs_sql.hpp) and by `ldrn_server export`.
//
// Resolutions (each value is stored as round(value / resolution), an integer; |error| <= res/2):
//   pseudorange_m  1 mm      RINEX F14.3. Code noise is >= 0.1 m (DLL, 1 chip C/A = 293 m),
//                            so the 0.29 mm rms quantisation is >300x below it.
//   carrier_cyc    1e-4 cyc  10x finer than RINEX (0.001 cyc, ~0.2 mm on L1) and finer than RTCM
//                            MSM7 (2^-31 ms = 0.14 mm = 7.3e-4 L1 cycles); carrier noise is
//                            ~1 mm (0.005 cyc). Values on the RINEX grid come back bit-exact.
//   doppler_hz     1 mHz     RINEX F14.3. A 5 Hz tracking loop's Doppler noise is ~0.03 Hz
//                            (phase noise 0.005 cyc x sqrt 2 / 0.2 s).
//   cn0_dbhz       1e-3 dB-Hz  RINEX F14.3 (RTCM MSM7 gives 1/16 dB-Hz); estimator noise >= 0.1 dB.
//   lock_stat      1e-3      s_theta in [-1, 1]; a lock statistic over 20 ms fluctuates by ~0.01.
//   lli            exact     RINEX loss-of-lock bits (0..255 kept).
//   tracking       exact     a software receiver's tracking flags (gnss::TrackingFlags: coherent
//                            code, wipeoff), version 2 records only.
// Values on these grids (every RINEX 3 F14.3 value; phases on the 1e-4 grid) decode to the same
// double they were parsed as: value = n / 10^k is the correctly rounded nearest double.
// Out of range: a non-finite value, or one whose scaled integer exceeds 2^52, is an error naming
// the satellite, signal and field (never clamped).
//
// Layout: byte 0 = codec version (1: no signal has tracking flags; 2: some have), then a
// little-endian bit stream:
//   code table  K signal codes (band, attribute chars) of this epoch, sorted; K uvar + 16 bits each
//   satellites  N (uvar), then the (system * 256 + prn) keys ascending as frame-of-reference (FOR)
//               packed first differences; per satellite a K-bit mask of its codes
//   presence    per field (pr, phase, Doppler, C/N0, lock; version 2: then tracking flags): 2 bits:
//               none / all / per-signal bitmap
//   values      FOR-packed integer streams (min as zigzag uvar, 7-bit width, then width bits per
//               value): LLI; pseudorange of each satellite's first signal, the others as
//               differences to it; carrier phase as the difference to the signal's own
//               pseudorange in cycles (pr_mm * 10 / wavelength, rounded; 0 without pseudorange
//               or for a band with no wavelength); Doppler of the satellite's first signal, the
//               others as differences to it scaled by the carrier frequency ratio; C/N0; lock;
//               version 2: tracking code (coherent | wipeoff << 1, 0..7).
// The encoder writes version 1 when no signal has tracking flags (a RINEX-replay station's
// records, readable by builds that know only version 1), version 2 otherwise; both decode. The
// archive schema (its SQL tables) is unchanged: the codec version is in each record.
//   A uvar is a 7-bit bit count followed by that many bits.
// Each record decodes on its own (no state across epochs). The decoded order is canonical:
// satellites by (system, PRN), signals by (band, attribute); satellites without signals are
// not stored. Decoding checks every length against the blob and fails with an error, never
// reading past it (fuzz-safe).
//
// Size: 10.2 bytes per signal on a real multi-GNSS station (obs_codec_test prints it), where the
// receiver starts its phase at the pseudorange; a phase far from it costs up to 4 bytes more.
#include <cstdint>
#include <string>
#include <vector>

#include "common/gnss/observation.hpp"
#include "common/gnss/result.hpp"

namespace ldrn::server::obs_codec {

inline constexpr uint8_t kCodecVersion = 2;            // with tracking flags
inline constexpr uint8_t kCodecVersionNoTracking = 1;  // without (the only version before issue 8)
inline constexpr double kPseudorangeRes_m = 1e-3;
inline constexpr double kCarrierRes_cyc = 1e-4;
inline constexpr double kDopplerRes_hz = 1e-3;
inline constexpr double kCn0Res_dbhz = 1e-3;
inline constexpr double kLockStatRes = 1e-3;

// Errors: a non-finite or out-of-range value, a PRN outside 0..255, the same signal twice on one
// satellite, more than 64 signal codes in one epoch. `where` prefixes the error location.
gnss::Result<std::vector<uint8_t>> encode(const std::vector<gnss::SatObs>& sats, const std::string& where = "epoch");
// Errors: a truncated or malformed record, an unknown codec version.
gnss::Result<std::vector<gnss::SatObs>> decode(const uint8_t* data, size_t size, const std::string& where = "epoch");

// The canonical form of an epoch's observations as the archive returns them: sorted as above,
// empty satellites dropped, every value rounded to its resolution (tests compare with this).
std::vector<gnss::SatObs> canonical(const std::vector<gnss::SatObs>& sats);

}  // namespace ldrn::server::obs_codec
