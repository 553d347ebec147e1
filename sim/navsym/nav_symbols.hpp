#pragma once
// The data symbols each simulated satellite transmits, built from the broadcast ephemerides with
// the codecs of common/nav/codecs, and their compact text log.
//
//   GPS L1 C/A: LNAV, 50 sps, subframes at GPS TOW multiples of 6 s (ephemeris of NavStore::select
//               at the subframe time). Subframes 4/5: the almanac of every GPS satellite of the
//               store at one reference time for all (lnav_almanac_reference: toa the multiple of
//               4096 s at or before the earliest GPS toe; each entry from the satellite's record
//               with the toe nearest toa, propagated to it), health page with that toa/WNa; SF4 page 18 the store's
//               Klobuchar and NavDataOptions::lnav_utc (the nav header's GPUT and leap seconds:
//               lnav_utc_from_header). A data upload (NavDataOptions::upload_at): from the first
//               subframe 1 at or after that time every satellite sends a reissued ephemeris
//               (reissued_ephemeris: new IODE/IODC, toe/toc at the upload, the same orbit and
//               clock) in subframes 1-3; the store (the simulator's truth and output nav file)
//               keeps the original.
//   SBAS L1:    one 250-bit message per GPS second, preamble part = second mod 3, K=7 FEC ->
//               500 sps: MT9 from the GEO record on even seconds (MT63 when it has none), fast
//               corrections on odd ones (MT2 when second mod 4 = 1, MT3 when 3:
//               sbas_simulated_fast_corrections), so the content changes every message, as the
//               real ones' does (a receiver cannot predict it; ../shared/notes/bit-prediction.md)
//   Galileo E1-B: I/NAV nominal pages at even GST seconds, 250 sps (E1-C carries no data)
//   GPS L2C CM: CNAV types 10/11/30 at 12-s epochs, K=7 FEC -> 50 sps (CL carries no data)
// The symbols are a nav::SymbolStream (common/nav/symbol_stream.hpp: 0/1, bit 1 sent as level -1,
// symbol k from t_first + k*period) of kind observed (what the satellite sent), valid over its span.
//
// Text log (write_symbol_log), one line per satellite signal and GPS second:
//   <gps_week> <tow_s> <sat> <rinex_signal_code> <symbol_period_s> <hex>
// e.g. "2270 3600 G05 1C 0.02 4A3F..." : the symbols sent during [tow, tow+1) in transmit (satellite)
// time, packed MSB first into hex digits, the last digit padded with zero bits (50 symbols -> 13
// digits, 250 -> 63, 500 -> 125). Lines sorted by time, then satellite, then signal.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"
#include "common/nav/codecs/bits.hpp"
#include "common/nav/codecs/lnav.hpp"
#include "common/nav/codecs/sbas.hpp"
#include "common/nav/nav_store.hpp"
#include "common/nav/rinex_nav.hpp"
#include "common/nav/symbol_stream.hpp"

namespace ldrn::sim {

struct NavDataOptions {
  std::optional<nav::codecs::LnavUtc> lnav_utc;  // SF4 page 18 UTC; nullopt: LnavUtc{} (A0 = A1 = 0, dt_LS 18)
  std::optional<gnss::GpsTime> upload_at;        // LNAV upload time; nullopt: none
};

// UTC parameters from a nav file header: A0, A1, tot, WNt of TIME SYSTEM CORR GPUT and dt_LS of
// LEAP SECONDS; no leap second scheduled (dt_LSF = dt_LS, WN_LSF = WNt, DN = 7). nullopt
// without GPUT.
std::optional<nav::codecs::LnavUtc> lnav_utc_from_header(const nav::NavFile& f);
// The almanac reference time of the LNAV subframes 4/5 (see above); nullopt without GPS records.
std::optional<gnss::GpsTime> lnav_almanac_reference(const nav::NavStore& nav);
// The ephemeris a control segment would upload at t: IODE + 1 (mod 256), IODC the next value
// with those 8 LSBs, toe = toc = t rounded up to 16 s; M0, Ω0, i0 and the clock af0/af1 carried
// to the new toe (M0 + n·Δ, Ω0 + Ω̇·Δ, i0 + IDOT·Δ, af0 + af1·Δ + af2·Δ², af1 + 2·af2·Δ) so the
// orbit and clock are the same functions of time (IS-GPS-200 Table 20-IV).
nav::KeplerEph reissued_ephemeris(const nav::KeplerEph& e, const gnss::GpsTime& t);

// The fast corrections the simulated GEOs send in type `type` (2 or 3) at second t: IODF = (t/4)
// mod 3 (so each message of a type differs from the last), IODP 0, per mask slot j a correction
// 4 sin(2πt/300 s + 0.7 j) + 0.6 sin(2πt/17 s + 1.3 j) m rounded to 0.125 m, UDREI 4 + j mod 3.
// Not a model of any real correction: content that changes and decodes.
nav::codecs::SbasFastCorrections sbas_simulated_fast_corrections(int type, const gnss::GpsTime& t);

struct TransmittedSymbols {
  nav::SymbolStream stream;           // sig: the data-carrying component (1C, 1B, 2S)
  std::vector<std::string> warnings;  // e.g. a field that did not encode (symbols then zero)
};

// Symbols of sat on sig (any of the project signals; L1 C/A, SBAS, E1-B/E1-BC, L2C CM/CML) for
// transmit times [t_begin, t_end). Error for signals without data (E1-C, L2C CL).
gnss::Result<TransmittedSymbols> make_symbol_stream(const nav::NavStore& nav, const gnss::SatId& sat, const gnss::Signal& sig,
                                              const gnss::GpsTime& t_begin, const gnss::GpsTime& t_end,
                                              const NavDataOptions& opt = {});

// Writes the log lines of streams for the whole seconds within [t_begin, t_end); an error when a
// stream does not cover one of those seconds.
gnss::Status write_symbol_log(const std::string& path, const std::vector<const nav::SymbolStream*>& streams,
                              const gnss::GpsTime& t_begin, const gnss::GpsTime& t_end);
// The line of the second [t_second, t_second + 1) of s.
gnss::Result<std::string> format_symbol_line(const nav::SymbolStream& s, const gnss::GpsTime& t_second);

}  // namespace ldrn::sim
