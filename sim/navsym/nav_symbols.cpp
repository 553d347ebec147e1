#include "sim/navsym/nav_symbols.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <fmt/format.h>

#include "common/nav/codecs/cnav.hpp"
#include "common/nav/codecs/fec.hpp"
#include "common/nav/codecs/inav.hpp"
#include "common/nav/codecs/lnav.hpp"
#include "common/nav/codecs/sbas.hpp"
#include "common/nav/codecs/symbol_log.hpp"
#include "common/gnss/constants.hpp"

namespace ldrn::sim {
namespace codecs = nav::codecs;
using gnss::GpsTime;

namespace {
// A stream being encoded.
struct Draft {
  gnss::SatId sat;
  GpsTime t_first;
  codecs::Bits symbols;
  std::vector<std::string> warnings;
};

// GPS time at the start of the GPS week containing t, plus an aligned period start <= t.
GpsTime floor_to(const GpsTime& t, int period_s) {
  const int64_t w = t.whole_s();
  int64_t s = w - ((w % period_s) + period_s) % period_s;
  return GpsTime::from_seconds(s, 0.0);
}
int tow_of(const GpsTime& t) { return static_cast<int>(std::lround(t.tow_s())) % 604800; }

const nav::KeplerEph* kepler(const nav::NavStore& nav, const gnss::SatId& sat, const GpsTime& t) {
  const nav::Ephemeris* e = nav.select(sat, t, true);
  return e ? std::get_if<nav::KeplerEph>(e) : nullptr;
}

// The record of sat whose toe is nearest t (an almanac entry is made from it even outside its fit
// interval: an almanac is a coarse long-term orbit).
const nav::KeplerEph* nearest_kepler(const nav::NavStore& nav, const gnss::SatId& sat, const GpsTime& t) {
  const nav::KeplerEph* best = nullptr;
  for (const auto& r : nav.records(sat))
    if (const auto* k = std::get_if<nav::KeplerEph>(&r); k && (!best || std::abs(k->toe - t) < std::abs(best->toe - t))) best = k;
  return best;
}

void lnav_stream(const nav::NavStore& nav, Draft& s, const GpsTime& t_end, const NavDataOptions& opt) {
  codecs::LnavContent c;
  if (const auto toa = lnav_almanac_reference(nav)) {
    for (const auto& other : nav.satellites()) {
      if (other.sys != gnss::System::Gps || other.prn > 32) continue;
      if (const auto* k = nearest_kepler(nav, other, *toa)) c.almanac.push_back(codecs::almanac_from_ephemeris(*k, *toa));
    }
    c.almanac_week = toa->week();
    c.almanac_toa_s = toa->tow_s();
  }
  c.iono = nav.klobuchar();
  if (opt.lnav_utc) c.utc = *opt.lnav_utc;
  // The upload takes effect at the first frame (subframe 1) starting at or after upload_at.
  std::optional<GpsTime> upload;
  if (opt.upload_at) {
    upload = floor_to(*opt.upload_at, 30);
    if (*upload < *opt.upload_at) *upload += 30.0;
  }
  for (GpsTime t = s.t_first; t < t_end; t += 6.0) {
    const auto* k = kepler(nav, s.sat, t);
    codecs::Bits sf(300, 0);
    if (k) {
      c.eph = upload && *upload <= t ? reissued_ephemeris(*k, *upload) : *k;
      auto r = codecs::encode_lnav_subframe(c, tow_of(t));
      if (r) sf = *r;
      else s.warnings.push_back(r.error().message());
    } else {
      s.warnings.push_back("no ephemeris at " + t.to_string());
    }
    s.symbols.insert(s.symbols.end(), sf.begin(), sf.end());
  }
}

}  // namespace

codecs::SbasFastCorrections sbas_simulated_fast_corrections(int type, const GpsTime& t) {
  codecs::SbasFastCorrections fc;
  fc.type = type;
  const int64_t sec = t.whole_s();
  fc.iodf = static_cast<int>((sec / 4) % 3);
  fc.iodp = 0;
  const double ts = static_cast<double>(sec % 86400);
  for (int i = 0; i < 13; ++i) {
    const int slot = 13 * (type - 2) + i;  // mask slot: a different phase per satellite
    const double x = 4.0 * std::sin(2 * M_PI * ts / 300.0 + 0.7 * slot) + 0.6 * std::sin(2 * M_PI * ts / 17.0 + 1.3 * slot);
    fc.prc_m[static_cast<size_t>(i)] = std::round(x / 0.125) * 0.125;
    fc.udrei[static_cast<size_t>(i)] = 4 + slot % 3;
  }
  return fc;
}

namespace {

void sbas_stream(const nav::NavStore& nav, Draft& s, const GpsTime& t_end) {
  codecs::ConvEncoder enc;
  for (GpsTime t = s.t_first; t < t_end; t += 1.0) {
    codecs::SbasMessage m = codecs::sbas_null_message();
    const int64_t sec = t.whole_s();
    if (sec % 2 == 0) {
      const nav::Ephemeris* e = nav.select(s.sat, t, true);
      if (const auto* g = e ? std::get_if<nav::SbasGeoEph>(e) : nullptr) {
        auto r = codecs::sbas_mt9(*g);
        if (r) m = *r;
        else s.warnings.push_back(r.error().message());
      }
    } else {
      auto r = codecs::sbas_fast_corrections(sbas_simulated_fast_corrections(sec % 4 == 1 ? 2 : 3, t));
      if (r) m = *r;
      else s.warnings.push_back(r.error().message());
    }
    m.preamble_index = static_cast<int>(sec % 3);
    for (auto b : codecs::sbas_frame(m)) enc.push(b, s.symbols);
  }
}

void inav_stream(const nav::NavStore& nav, Draft& s, const GpsTime& t_end) {
  for (GpsTime t = s.t_first; t < t_end; t += 2.0) {
    const auto* k = kepler(nav, s.sat, t);
    codecs::Bits sym(codecs::kInavPageSymbols, 0);
    if (k) {
      auto w = codecs::inav_word(*k, codecs::inav_word_type_at(tow_of(t)), t);
      if (w) sym = codecs::inav_page_symbols(*w);
      else s.warnings.push_back(w.error().message());
    }
    s.symbols.insert(s.symbols.end(), sym.begin(), sym.end());
  }
}

void cnav_stream(const nav::NavStore& nav, Draft& s, const GpsTime& t_end) {
  codecs::ConvEncoder enc;
  for (GpsTime t = s.t_first; t < t_end; t += 12.0) {
    const auto* k = kepler(nav, s.sat, t);
    codecs::Bits msg(300, 0);
    if (k) {
      const int tow = tow_of(t);
      auto r = codecs::encode_cnav_message(*k, codecs::cnav_type_at(tow), tow, nav.klobuchar());
      if (r) msg = *r;
      else s.warnings.push_back(r.error().message());
    }
    for (auto b : msg) enc.push(b, s.symbols);
  }
}
}  // namespace

std::optional<codecs::LnavUtc> lnav_utc_from_header(const nav::NavFile& f) {
  if (!f.gps_utc) return std::nullopt;
  codecs::LnavUtc u;
  u.a0_s = f.gps_utc->a0_s;
  u.a1_sps = f.gps_utc->a1_sps;
  u.tot_s = f.gps_utc->tot_s;
  u.wnt = f.gps_utc->wnt;
  u.dt_ls_s = u.dt_lsf_s = f.leap_seconds.value_or(18);
  u.wn_lsf = u.wnt;
  u.dn = 7;
  return u;
}

std::optional<GpsTime> lnav_almanac_reference(const nav::NavStore& nav) {
  std::optional<GpsTime> first;
  for (const auto& sat : nav.satellites()) {
    if (sat.sys != gnss::System::Gps) continue;
    for (const auto& r : nav.records(sat))
      if (const auto* k = std::get_if<nav::KeplerEph>(&r); k && (!first || k->toe < *first)) first = k->toe;
  }
  if (!first) return std::nullopt;
  const double tow = std::floor(first->tow_s() / 4096.0) * 4096.0;  // toa: 8 bits of 2^12 s
  return GpsTime::from_week_tow(first->week(), tow);
}

nav::KeplerEph reissued_ephemeris(const nav::KeplerEph& e, const GpsTime& t) {
  nav::KeplerEph n = e;
  const GpsTime toe = GpsTime::from_seconds(((t.whole_s() + 15) / 16) * 16, 0.0);
  const double dt = toe - e.toe, dtc = toe - e.toc;
  n.iode = (e.iode + 1) % 256;
  n.iodc = ((e.iodc & ~0xFF) + 256 * ((e.iodc & 0xFF) > n.iode ? 1 : 0)) % 1024 | n.iode;
  n.toe = toe;
  n.toc = toe;
  const double mean_motion = std::sqrt(gnss::kMuGps_m3ps2) / std::pow(e.sqrt_a_sqrtm, 3) + e.delta_n_radps;
  n.m0_rad = std::remainder(e.m0_rad + mean_motion * dt, 2 * gnss::kPi);
  n.omega0_rad = std::remainder(e.omega0_rad + e.omega_dot_radps * dt, 2 * gnss::kPi);
  n.i0_rad = e.i0_rad + e.idot_radps * dt;
  n.af0_s = e.af0_s + e.af1_sps * dtc + e.af2_sps2 * dtc * dtc;
  n.af1_sps = e.af1_sps + 2 * e.af2_sps2 * dtc;
  return n;
}

gnss::Result<TransmittedSymbols> make_symbol_stream(const nav::NavStore& nav, const gnss::SatId& sat, const gnss::Signal& sig,
                                                    const GpsTime& t_begin, const GpsTime& t_end, const NavDataOptions& opt) {
  Draft s;
  s.sat = sat;
  nav::SymbolStreamFields f;
  f.sat = sat;
  f.kind = nav::SymbolKind::kObserved;
  if (sat.sys == gnss::System::Gps && sig.band == '1') {
    f.sig = sig;
    f.symbol_period_ns = 20'000'000;
    s.t_first = floor_to(t_begin, 6);
    lnav_stream(nav, s, t_end, opt);
  } else if (sat.sys == gnss::System::Sbas) {
    f.sig = sig;
    f.symbol_period_ns = 2'000'000;
    s.t_first = floor_to(t_begin, 1) - 2.0;
    sbas_stream(nav, s, t_end);
  } else if (sat.sys == gnss::System::Galileo && sig.band == '1' && sig.attr != 'C') {
    f.sig = gnss::signals::kGalE1B;
    f.symbol_period_ns = 4'000'000;
    s.t_first = floor_to(t_begin, 2);
    inav_stream(nav, s, t_end);
  } else if (sat.sys == gnss::System::Gps && sig.band == '2' && sig.attr != 'L') {
    f.sig = gnss::signals::kGpsL2CM;
    f.symbol_period_ns = 20'000'000;
    s.t_first = floor_to(t_begin, 12) - 12.0;
    cnav_stream(nav, s, t_end);
  } else {
    return gnss::Error{"nav_symbols:" + sat.to_string(), "no data symbols on " + sig.to_string()};
  }
  f.t_first = s.t_first;
  f.symbols = std::move(s.symbols);
  auto st = nav::SymbolStream::make(std::move(f), "nav_symbols:" + sat.to_string());
  if (!st) return st.error();
  return TransmittedSymbols{std::move(*st), std::move(s.warnings)};
}

gnss::Result<std::string> format_symbol_line(const nav::SymbolStream& s, const GpsTime& t_second) {
  auto one = s.slice({t_second, t_second + 1.0});
  if (!one) return gnss::Error{"nav_symbols:" + s.sat().to_string(), "no symbols in the second from " + t_second.to_string()};
  return nav::codecs::format_symbol_log_line(*one);
}

gnss::Status write_symbol_log(const std::string& path, const std::vector<const nav::SymbolStream*>& streams,
                              const GpsTime& t_begin, const GpsTime& t_end) {
  std::ofstream out(path);
  if (!out) return gnss::Error{path, "cannot open for writing"};
  out << "# ldrn nav symbols: gps_week tow_s sat sig symbol_period_s hex (MSB first, bit 1 = level -1)\n";
  std::vector<const nav::SymbolStream*> sorted(streams);
  std::sort(sorted.begin(), sorted.end(), [](const nav::SymbolStream* a, const nav::SymbolStream* b) {
    return std::tie(a->sat(), a->sig()) < std::tie(b->sat(), b->sig());
  });
  for (GpsTime t = GpsTime::from_seconds(t_begin.whole_s() + (t_begin.frac_s() > 0 ? 1 : 0), 0.0); t < t_end; t += 1.0)
    for (const auto* s : sorted) {
      auto line = format_symbol_line(*s, t);
      if (!line) return gnss::Error{path, line.error().message()};
      out << *line << '\n';
    }
  if (!out) return gnss::Error{path, "write failed"};
  return {};
}

}  // namespace ldrn::sim
