#include "proto/convert.hpp"

#include <cmath>
#include <algorithm>
#include <cstring>
#include <fmt/format.h>
#include <set>
#include <type_traits>

namespace ldrn::proto {

namespace {

constexpr int64_t kNsPerS = 1'000'000'000;
constexpr int64_t kWeekS = 604800;
constexpr int64_t kWeekNs = kWeekS * kNsPerS;

template <class T>
Decoded<T> bad(RejectReason r, const std::string& where, std::string what) {
  return Decoded<T>::bad(r, gnss::Error{where, std::move(what)});
}

// Copies s into a char[N] field; a string that does not fit is written unterminated so that
// the validation of the wire sample rejects it (never silently truncated).
template <size_t N>
void put_chars(char (&dst)[N], const std::string& s) {
  std::memset(dst, 0, N);
  std::memcpy(dst, s.data(), std::min(s.size(), N));
}

bool id_char_ok(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
         c == '-';
}

// Reads a NUL-terminated char[N]; nullopt when unterminated.
template <size_t N>
std::optional<std::string> get_chars(const char (&src)[N]) {
  const void* z = std::memchr(src, 0, N);
  if (!z) return std::nullopt;
  return std::string(src, static_cast<const char*>(z));
}

template <size_t N>
Decoded<std::string> get_id(const char (&src)[N], const std::string& field, bool allow_empty = false) {
  auto s = get_chars(src);
  if (!s) return bad<std::string>(RejectReason::kBadId, field, "identifier not NUL-terminated");
  if (s->empty() && allow_empty) return Decoded<std::string>::good("");
  if (auto st = check_id(*s, field); !st) return bad<std::string>(RejectReason::kBadId, field, st.error().what);
  return Decoded<std::string>::good(*s);
}

template <size_t N>
Decoded<std::string> get_text(const char (&src)[N], const std::string& field) {
  auto s = get_chars(src);
  if (!s) return bad<std::string>(RejectReason::kBadLength, field, "text not NUL-terminated");
  for (char c : *s)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e)
      return bad<std::string>(RejectReason::kBadEnum, field, "non-printable character");
  return Decoded<std::string>::good(*s);
}

bool prn_ok(gnss::System s, int prn) {
  switch (s) {
    case gnss::System::Gps: return prn >= 1 && prn <= 32;
    case gnss::System::Galileo: return prn >= 1 && prn <= 36;
    case gnss::System::Sbas: return prn >= 120 && prn <= 158;
    case gnss::System::Glonass: return prn >= 1 && prn <= 27;
    case gnss::System::Beidou: return prn >= 1 && prn <= 63;
    case gnss::System::Qzss: return prn >= 193 && prn <= 202;
    case gnss::System::Irnss: return prn >= 1 && prn <= 14;
  }
  return false;
}

// A field's name for an error: a string, or a callable that builds it only when an error needs it
// (the happy path of a 40-signal epoch would otherwise format ~160 strings: a measured share of the
// server's CPU at 1000 stations, bench/load/README.md).
template <class F>
std::string field_name(const F& field) {
  if constexpr (std::is_invocable_v<const F&>) return field();
  else return std::string(field);
}

template <class F>
Decoded<gnss::SatId> get_sat(uint8_t sys, uint8_t prn, const F& field) {
  if (sys >= gnss::kNumSystems)
    return bad<gnss::SatId>(RejectReason::kBadEnum, field_name(field), fmt::format("system {} unknown", sys));
  const auto s = static_cast<gnss::System>(sys);
  if (!prn_ok(s, prn))
    return bad<gnss::SatId>(RejectReason::kOutOfRange, field_name(field),
                            fmt::format("PRN {} out of range for {}", prn, gnss::to_string(s)));
  return Decoded<gnss::SatId>::good(gnss::SatId{s, prn});
}

template <class F>
Decoded<gnss::Signal> get_signal(const ldrn_v1_SignalId& w, const F& field) {
  if (w.sys >= gnss::kNumSystems)
    return bad<gnss::Signal>(RejectReason::kBadEnum, field_name(field), fmt::format("system {} unknown", w.sys));
  if (w.band < '1' || w.band > '9') return bad<gnss::Signal>(RejectReason::kBadEnum, field_name(field), "band not a RINEX digit");
  if (w.attr < 'A' || w.attr > 'Z')
    return bad<gnss::Signal>(RejectReason::kBadEnum, field_name(field), "attribute not a RINEX letter");
  return Decoded<gnss::Signal>::good(gnss::Signal{static_cast<gnss::System>(w.sys), w.band, w.attr});
}

ldrn_v1_SignalId put_signal(const gnss::Signal& s) {
  ldrn_v1_SignalId w{};
  w.sys = static_cast<uint8_t>(s.sys);
  w.band = s.band;
  w.attr = s.attr;
  return w;
}

// Checks a value for finiteness and range; returns an empty optional when good.
std::optional<std::pair<RejectReason, std::string>> check_value(double v, double lo, double hi) {
  if (!std::isfinite(v)) return std::make_pair(RejectReason::kNonFinite, std::string("not finite"));
  if (v < lo || v > hi) return std::make_pair(RejectReason::kOutOfRange, fmt::format("{} outside [{}, {}]", v, lo, hi));
  return std::nullopt;
}

std::optional<std::pair<RejectReason, std::string>> check_finite(const double* v, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return std::make_pair(RejectReason::kNonFinite, fmt::format("element {} not finite", i));
  return std::nullopt;
}

std::optional<std::pair<RejectReason, std::string>> check_surface(const double (&r)[3]) {
  if (auto e = check_finite(r, 3)) return e;
  const double n = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  if (n < 6.0e6 || n > 7.0e6) return std::make_pair(RejectReason::kOutOfRange, fmt::format("|r| = {:.1f} m is not near the Earth's surface", n));
  return std::nullopt;
}

template <class T, class W>
gnss::Result<W> checked(W&& w, const Decoded<T>& d) {
  if (!d.ok()) return d.error;
  return std::move(w);
}

gnss::Vec3 vec3(const double (&a)[3]) { return {a[0], a[1], a[2]}; }
void put_vec3(double (&a)[3], const gnss::Vec3& v) {
  a[0] = v.x();
  a[1] = v.y();
  a[2] = v.z();
}

template <class E>
bool enum_ok(E v, int count) {
  const int i = static_cast<int>(v);
  return i >= 0 && i < count;
}

}  // namespace

std::string to_string(SourceKind k) {
  switch (k) {
    case SourceKind::kStation: return "station";
    case SourceKind::kRover: return "rover";
    case SourceKind::kServer: return "server";
  }
  return "?";
}
std::string to_string(FixKind k) {
  switch (k) {
    case FixKind::kNone: return "none";
    case FixKind::kSingle: return "single";
    case FixKind::kFloat: return "float";
    case FixKind::kFixed: return "fixed";
  }
  return "?";
}
std::string to_string(Health h) {
  switch (h) {
    case Health::kOk: return "ok";
    case Health::kDegraded: return "degraded";
    case Health::kFailed: return "failed";
  }
  return "?";
}
std::string to_string(RejectReason r) {
  switch (r) {
    case RejectReason::kBadId: return "bad_id";
    case RejectReason::kBadEnum: return "bad_enum";
    case RejectReason::kBadTime: return "bad_time";
    case RejectReason::kNonFinite: return "non_finite";
    case RejectReason::kOutOfRange: return "out_of_range";
    case RejectReason::kBadLength: return "bad_length";
    case RejectReason::kDuplicateSignal: return "duplicate_signal";
    case RejectReason::kUnknownStation: return "unknown_station";
    case RejectReason::kTimeFarOff: return "time_far_off";
    case RejectReason::kDuplicateEpoch: return "duplicate_epoch";
    case RejectReason::kWrongPartition: return "wrong_partition";
    case RejectReason::kCount: break;
  }
  return "?";
}

// ---------------------------------------------------------------- time
ldrn_v1_GpsTimeNs to_wire_time(const gnss::GpsTime& t) {
  const int64_t ns = gps_ns(t);
  ldrn_v1_GpsTimeNs w{};
  int64_t week = ns / kWeekNs, tow = ns % kWeekNs;
  if (tow < 0) {
    tow += kWeekNs;
    --week;
  }
  w.week = static_cast<int32_t>(week);
  w.tow_ns = tow;
  return w;
}
Decoded<gnss::GpsTime> from_wire_time(const ldrn_v1_GpsTimeNs& t, const std::string& field) {
  if (t.week < 0 || t.week > 9999) return bad<gnss::GpsTime>(RejectReason::kBadTime, field, fmt::format("week {} out of range", t.week));
  if (t.tow_ns < 0 || t.tow_ns >= kWeekNs)
    return bad<gnss::GpsTime>(RejectReason::kBadTime, field, fmt::format("tow_ns {} out of range", t.tow_ns));
  return Decoded<gnss::GpsTime>::good(gnss::gps_from_ns(static_cast<int64_t>(t.week) * kWeekNs + t.tow_ns));
}

gnss::Status check_id(const std::string& id, const std::string& field) {
  if (id.empty()) return gnss::Error{field, "identifier empty"};
  if (id.size() > kMaxIdChars) return gnss::Error{field, fmt::format("identifier longer than {} characters", kMaxIdChars)};
  for (char c : id)
    if (!id_char_ok(c)) return gnss::Error{field, fmt::format("character '{}' not allowed (use A-Z a-z 0-9 _ . -)", c)};
  return {};
}

// ---------------------------------------------------------------- holders
const ldrn_v1_StationInfo* WireStationInfo::get() {
  msg.signals._buffer = signals.data();
  msg.signals._length = msg.signals._maximum = static_cast<uint32_t>(signals.size());
  msg.signals._release = false;
  return &msg;
}
const ldrn_v1_ObservationEpoch* WireObservation::get() {
  msg.obs._buffer = obs.data();
  msg.obs._length = msg.obs._maximum = static_cast<uint32_t>(obs.size());
  msg.obs._release = false;
  return &msg;
}
const ldrn_v2_ObservationEpoch* WireObservationV2::get() {
  msg.obs._buffer = obs.data();
  msg.obs._length = msg.obs._maximum = static_cast<uint32_t>(obs.size());
  msg.obs._release = false;
  return &msg;
}
const ldrn_v1_Ephemeris* WireEphemeris::get() {
  msg.kepler._buffer = kepler.data();
  msg.kepler._length = msg.kepler._maximum = static_cast<uint32_t>(kepler.size());
  msg.kepler._release = false;
  msg.sbas._buffer = sbas.data();
  msg.sbas._length = msg.sbas._maximum = static_cast<uint32_t>(sbas.size());
  msg.sbas._release = false;
  return &msg;
}
const ldrn_v1_BitStream* WireBitStream::get() {
  msg.packed._buffer = packed.data();
  msg.packed._length = msg.packed._maximum = static_cast<uint32_t>(packed.size());
  msg.packed._release = false;
  msg.sources._buffer = reinterpret_cast<char(*)[32]>(sources.data());
  msg.sources._length = msg.sources._maximum = static_cast<uint32_t>(sources.size());
  msg.sources._release = false;
  return &msg;
}
const ldrn_v1_StationAssignment* WireStationAssignment::get() {
  msg.candidates._buffer = candidates.data();
  msg.candidates._length = msg.candidates._maximum = static_cast<uint32_t>(candidates.size());
  msg.candidates._release = false;
  return &msg;
}

// ---------------------------------------------------------------- StationInfo
gnss::Result<WireStationInfo> to_wire(const StationInfoMsg& m) {
  WireStationInfo w;
  put_chars(w.msg.station_id, m.station_id);
  put_chars(w.msg.name, m.name);
  put_vec3(w.msg.arp_ecef_m, m.arp_ecef_m);
  put_chars(w.msg.antenna_type, m.antenna_type);
  put_chars(w.msg.receiver_type, m.receiver_type);
  for (const auto& s : m.signals) w.signals.push_back(put_signal(s));
  w.msg.proto_version = m.proto_version;
  if (w.signals.size() > kMaxStationSignals) return gnss::Error{"StationInfo.signals", "more than 64 signals"};
  return checked(std::move(w), from_wire(*w.get()));
}

Decoded<StationInfoMsg> from_wire(const ldrn_v1_StationInfo& w) {
  using D = Decoded<StationInfoMsg>;
  StationInfoMsg m;
  auto id = get_id(w.station_id, "StationInfo.station_id");
  if (!id.ok()) return D::bad(id.reason, id.error);
  m.station_id = *id.value;
  const std::string at = "StationInfo(" + m.station_id + ").";
  auto name = get_text(w.name, at + "name");
  if (!name.ok()) return D::bad(name.reason, name.error);
  m.name = *name.value;
  if (auto e = check_surface(w.arp_ecef_m)) return bad<StationInfoMsg>(e->first, at + "arp_ecef_m", e->second);
  m.arp_ecef_m = vec3(w.arp_ecef_m);
  auto ant = get_text(w.antenna_type, at + "antenna_type");
  if (!ant.ok()) return D::bad(ant.reason, ant.error);
  m.antenna_type = *ant.value;
  auto rcv = get_text(w.receiver_type, at + "receiver_type");
  if (!rcv.ok()) return D::bad(rcv.reason, rcv.error);
  m.receiver_type = *rcv.value;
  if (w.signals._length > kMaxStationSignals || (w.signals._length > 0 && !w.signals._buffer))
    return bad<StationInfoMsg>(RejectReason::kBadLength, at + "signals", "bad length");
  for (uint32_t i = 0; i < w.signals._length; ++i) {
    auto s = get_signal(w.signals._buffer[i], fmt::format("{}signals[{}]", at, i));
    if (!s.ok()) return D::bad(s.reason, s.error);
    m.signals.push_back(*s.value);
  }
  if (w.proto_version != kProtoVersion)
    return bad<StationInfoMsg>(RejectReason::kBadEnum, at + "proto_version", fmt::format("version {} not supported", w.proto_version));
  m.proto_version = w.proto_version;
  return D::good(std::move(m));
}

// ---------------------------------------------------------------- ObservationEpoch
// One implementation for both versions: v2 differs only by the SignalObs.tracking octet (and
// its presence bit 5).
namespace {
constexpr uint8_t kPresentTracking = 0x20;
constexpr uint8_t kTrackingCoherent = 0x01;
constexpr int kTrackingWipeoffShift = 1;
constexpr uint8_t kTrackingWipeoffMask = 0x06;

template <class Sig>
constexpr bool kHasTracking = requires(Sig s) { s.tracking; };

uint8_t pack_tracking(const gnss::TrackingFlags& t) {
  return static_cast<uint8_t>((t.coherent_code ? kTrackingCoherent : 0) |
                              (static_cast<unsigned>(t.wipeoff) << kTrackingWipeoffShift));
}

// Fills the wire sample without validation (to_wire and validate check it with from_wire).
template <class W, class Sig>
W fill_observation_as(const ObservationMsg& m) {
  W w;
  put_chars(w.msg.source_id, m.source_id);
  w.msg.source_kind = static_cast<ldrn_v1_SourceKind>(m.kind);
  w.msg.time = to_wire_time(m.epoch.time);
  w.msg.seq = m.seq;
  w.msg.epoch_flag = static_cast<uint8_t>(std::clamp(m.epoch.flag, 0, 255));
  w.msg.has_rx_clock = m.epoch.rx_clock_offset_s.has_value();
  w.msg.rx_clock_offset_s = m.epoch.rx_clock_offset_s.value_or(0.0);
  w.msg.publish_wall_ns = m.publish_wall_ns;
  size_t n_signals = 0;
  for (const auto& sat : m.epoch.sats) n_signals += sat.signals.size();
  w.obs.reserve(n_signals);
  for (const auto& sat : m.epoch.sats) {
    for (const auto& so : sat.signals) {
      Sig o{};
      o.prn = static_cast<uint8_t>(std::clamp(sat.sat.prn, 0, 255));
      o.sig = put_signal(so.sig);
      o.sig.sys = so.sig.sys == sat.sat.sys ? static_cast<uint8_t>(sat.sat.sys) : uint8_t{255};  // mismatch: rejected
      unsigned p = 0;
      if (so.pseudorange_m) p |= 1u, o.pseudorange_m = *so.pseudorange_m;
      if (so.carrier_cyc) p |= 2u, o.carrier_cyc = *so.carrier_cyc;
      if (so.doppler_hz) p |= 4u, o.doppler_hz = *so.doppler_hz;
      if (so.cn0_dbhz) p |= 8u, o.cn0_dbhz = static_cast<float>(*so.cn0_dbhz);
      if (so.lock_stat) p |= 16u, o.lock_stat = static_cast<float>(*so.lock_stat);
      if constexpr (kHasTracking<Sig>) {
        if (so.tracking) p |= kPresentTracking, o.tracking = pack_tracking(*so.tracking);
      }
      o.present = static_cast<uint8_t>(p);
      o.lli = so.lli;
      w.obs.push_back(o);
    }
  }
  return w;
}

template <class W>
gnss::Status precheck_observation(const ObservationMsg& m, const W& w, RejectReason* reason) {
  if (m.epoch.flag < 0 || m.epoch.flag > 255) {
    if (reason) *reason = RejectReason::kBadEnum;
    return gnss::Error{"ObservationEpoch(" + m.source_id + ").epoch_flag", "flag out of range"};
  }
  if (w.obs.size() > kMaxSignalsPerEpoch) {
    if (reason) *reason = RejectReason::kBadLength;
    return gnss::Error{"ObservationEpoch(" + m.source_id + ").obs",
                       fmt::format("{} signals > {}", w.obs.size(), kMaxSignalsPerEpoch)};
  }
  return {};
}

template <class W, class Sig>
gnss::Result<W> to_wire_observation(const ObservationMsg& m) {
  W w = fill_observation_as<W, Sig>(m);
  if (auto st = precheck_observation(m, w, nullptr); !st) return st.error();
  return checked(std::move(w), from_wire(*w.get()));
}

template <class Epoch>
Decoded<ObservationMsg> observation_from_wire(const Epoch& w) {
  using D = Decoded<ObservationMsg>;
  using Sig = std::remove_cvref_t<decltype(*w.obs._buffer)>;
  ObservationMsg m;
  auto id = get_id(w.source_id, "ObservationEpoch.source_id");
  if (!id.ok()) return D::bad(id.reason, id.error);
  m.source_id = *id.value;
  const std::string at = "ObservationEpoch(" + m.source_id + ").";
  if (!enum_ok(w.source_kind, 3)) return bad<ObservationMsg>(RejectReason::kBadEnum, at + "source_kind", "unknown kind");
  m.kind = static_cast<SourceKind>(w.source_kind);
  auto t = from_wire_time(w.time, at + "time");
  if (!t.ok()) return D::bad(t.reason, t.error);
  m.epoch.time = *t.value;
  m.seq = w.seq;
  m.epoch.flag = w.epoch_flag;
  if (w.epoch_flag > 6) return bad<ObservationMsg>(RejectReason::kBadEnum, at + "epoch_flag", "RINEX flag > 6");
  if (w.has_rx_clock) {
    if (auto e = check_value(w.rx_clock_offset_s, -1.0, 1.0)) return bad<ObservationMsg>(e->first, at + "rx_clock_offset_s", e->second);
    m.epoch.rx_clock_offset_s = w.rx_clock_offset_s;
  }
  m.publish_wall_ns = w.publish_wall_ns;
  if (w.obs._length > kMaxSignalsPerEpoch || (w.obs._length > 0 && !w.obs._buffer))
    return bad<ObservationMsg>(RejectReason::kBadLength, at + "obs", fmt::format("length {} > {}", w.obs._length, kMaxSignalsPerEpoch));
  constexpr uint8_t kPresentMax = kHasTracking<Sig> ? 0x3F : 0x1F;
  // Each signal's (system, PRN, band, attribute) packed into one key; a repeat is found by a linear
  // search over the keys so far (at most kMaxSignalsPerEpoch, one allocation per epoch).
  std::vector<uint32_t> seen;
  seen.reserve(w.obs._length);
  m.epoch.sats.reserve(std::min<uint32_t>(w.obs._length, 64));
  for (uint32_t i = 0; i < w.obs._length; ++i) {
    const auto& o = w.obs._buffer[i];
    const auto f = [&] { return fmt::format("{}obs[{}]", at, i); };
    auto sat = get_sat(o.sig.sys, o.prn, [&] { return f() + ".prn"; });
    if (!sat.ok()) return D::bad(sat.reason, sat.error);
    auto sig = get_signal(o.sig, [&] { return f() + ".sig"; });
    if (!sig.ok()) return D::bad(sig.reason, sig.error);
    const uint32_t key = (static_cast<uint32_t>(o.sig.sys) << 24) | (static_cast<uint32_t>(o.prn) << 16) |
                         (static_cast<uint32_t>(static_cast<uint8_t>(o.sig.band)) << 8) |
                         static_cast<uint32_t>(static_cast<uint8_t>(o.sig.attr));
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      return bad<ObservationMsg>(RejectReason::kDuplicateSignal, f(), sat.value->to_string() + " " + sig.value->code() + " repeated");
    seen.push_back(key);
    if (o.present > kPresentMax) return bad<ObservationMsg>(RejectReason::kOutOfRange, f() + ".present", "unknown presence bits");
    gnss::SignalObs so;
    so.sig = *sig.value;
    so.lli = o.lli;
    if constexpr (kHasTracking<Sig>) {
      if (o.present & kPresentTracking) {
        if (o.tracking & ~(kTrackingCoherent | kTrackingWipeoffMask))
          return bad<ObservationMsg>(RejectReason::kBadEnum, f() + ".tracking", fmt::format("unknown bits in 0x{:02x}", o.tracking));
        so.tracking = gnss::TrackingFlags{(o.tracking & kTrackingCoherent) != 0,
                                          static_cast<gnss::Wipeoff>((o.tracking & kTrackingWipeoffMask) >> kTrackingWipeoffShift)};
      } else if (o.tracking != 0) {
        return bad<ObservationMsg>(RejectReason::kOutOfRange, f() + ".tracking", "set without its presence bit");
      }
    }
    struct Field {
      uint8_t bit;
      double v;
      double lo, hi;
      const char* name;
      std::optional<double>* out;
    };
    const Field fields[] = {{1, o.pseudorange_m, -1e6, 1e8, "pseudorange_m", &so.pseudorange_m},
                            {2, o.carrier_cyc, -1e12, 1e12, "carrier_cyc", &so.carrier_cyc},
                            {4, o.doppler_hz, -1e5, 1e5, "doppler_hz", &so.doppler_hz},
                            {8, static_cast<double>(o.cn0_dbhz), 0.0, 100.0, "cn0_dbhz", &so.cn0_dbhz},
                            {16, static_cast<double>(o.lock_stat), -1.0, 1.0, "lock_stat", &so.lock_stat}};
    for (const auto& fd : fields) {
      if (!(o.present & fd.bit)) continue;
      if (auto e = check_value(fd.v, fd.lo, fd.hi)) return bad<ObservationMsg>(e->first, f() + "." + fd.name, e->second);
      *fd.out = fd.v;
    }
    // C/N0 travels as a float: back to the nearest 0.001 dB-Hz (RINEX's resolution), so a value
    // read from RINEX arrives as the same double (a float 39.781 is below the double 39.781:
    // a C/N0 mask at a recorded value would screen the signal only on the network).
    if (so.cn0_dbhz) so.cn0_dbhz = std::round(*so.cn0_dbhz * 1e3) / 1e3;
    if (m.epoch.sats.empty() || m.epoch.sats.back().sat != *sat.value) {
      gnss::SatObs* found = nullptr;
      for (auto& s : m.epoch.sats)
        if (s.sat == *sat.value) found = &s;
      if (!found) {
        m.epoch.sats.push_back(gnss::SatObs{*sat.value, {}});
        found = &m.epoch.sats.back();
      }
      found->signals.push_back(so);
    } else {
      m.epoch.sats.back().signals.push_back(so);
    }
  }
  return D::good(std::move(m));
}
}  // namespace

gnss::Status validate(const ObservationMsg& m, RejectReason* reason) {
  // The v2 form: it carries every field of the domain message (v1 drops the tracking flags).
  WireObservationV2 w = fill_observation_as<WireObservationV2, ldrn_v2_SignalObs>(m);
  if (auto st = precheck_observation(m, w, reason); !st) return st;
  auto d = from_wire(*w.get());
  if (d.ok()) return {};
  if (reason) *reason = d.reason;
  return d.error;
}

gnss::Result<WireObservation> to_wire(const ObservationMsg& m) {
  return to_wire_observation<WireObservation, ldrn_v1_SignalObs>(m);
}
gnss::Result<WireObservationV2> to_wire_v2(const ObservationMsg& m) {
  return to_wire_observation<WireObservationV2, ldrn_v2_SignalObs>(m);
}

Decoded<ObservationMsg> from_wire(const ldrn_v1_ObservationEpoch& w) { return observation_from_wire(w); }
Decoded<ObservationMsg> from_wire(const ldrn_v2_ObservationEpoch& w) { return observation_from_wire(w); }

// ---------------------------------------------------------------- Ephemeris
ldrn_v1_EphKind eph_kind(const nav::Ephemeris& e) {
  if (std::holds_alternative<nav::SbasGeoEph>(e)) return ldrn_v1_EPH_SBAS_GEO;
  const auto& k = std::get<nav::KeplerEph>(e);
  if (k.sat.sys == gnss::System::Galileo) return nav::is_inav(k) ? ldrn_v1_EPH_GAL_INAV : ldrn_v1_EPH_GAL_FNAV;
  return ldrn_v1_EPH_GPS_LNAV;
}

gnss::Result<WireEphemeris> to_wire(const EphemerisMsg& m) {
  WireEphemeris w;
  put_chars(w.msg.source_id, m.source_id);
  w.msg.kind = eph_kind(m.eph);
  if (const auto* k = std::get_if<nav::KeplerEph>(&m.eph)) {
    w.msg.sys = static_cast<uint8_t>(k->sat.sys);
    w.msg.prn = static_cast<uint8_t>(std::clamp(k->sat.prn, 0, 255));
    ldrn_v1_KeplerEph e{};
    e.toc = to_wire_time(k->toc);
    e.toe = to_wire_time(k->toe);
    e.af0_s = k->af0_s, e.af1_sps = k->af1_sps, e.af2_sps2 = k->af2_sps2;
    e.sqrt_a_sqrtm = k->sqrt_a_sqrtm, e.e = k->e, e.i0_rad = k->i0_rad, e.omega0_rad = k->omega0_rad;
    e.omega_rad = k->omega_rad, e.m0_rad = k->m0_rad, e.delta_n_radps = k->delta_n_radps;
    e.omega_dot_radps = k->omega_dot_radps, e.idot_radps = k->idot_radps;
    e.cuc_rad = k->cuc_rad, e.cus_rad = k->cus_rad, e.crc_m = k->crc_m, e.crs_m = k->crs_m;
    e.cic_rad = k->cic_rad, e.cis_rad = k->cis_rad, e.tgd_s = k->tgd_s, e.bgd_e5b_s = k->bgd_e5b_s;
    e.iode = k->iode, e.iodc = k->iodc, e.week = k->week, e.health = k->health;
    e.accuracy_m = k->accuracy_m, e.data_sources = k->data_sources, e.fit_interval_h = k->fit_interval_h;
    e.transmit_tow_s = k->transmit_tow_s, e.l2_codes = k->l2_codes, e.l2p_flag = k->l2p_flag;
    w.kepler.push_back(e);
  } else {
    const auto& s = std::get<nav::SbasGeoEph>(m.eph);
    w.msg.sys = static_cast<uint8_t>(s.sat.sys);
    w.msg.prn = static_cast<uint8_t>(std::clamp(s.sat.prn, 0, 255));
    ldrn_v1_SbasGeoEph e{};
    e.t0 = to_wire_time(s.t0);
    put_vec3(e.r_ecef_m, s.r_ecef_m);
    put_vec3(e.v_ecef_mps, s.v_ecef_mps);
    put_vec3(e.a_ecef_mps2, s.a_ecef_mps2);
    e.agf0_s = s.agf0_s, e.agf1_sps = s.agf1_sps, e.ura_m = s.ura_m;
    e.health = s.health, e.iodn = s.iodn, e.transmit_tow_s = s.transmit_tow_s;
    w.sbas.push_back(e);
  }
  return checked(std::move(w), from_wire(*w.get()));
}

Decoded<EphemerisMsg> from_wire(const ldrn_v1_Ephemeris& w) {
  using D = Decoded<EphemerisMsg>;
  EphemerisMsg m;
  auto id = get_id(w.source_id, "Ephemeris.source_id");
  if (!id.ok()) return D::bad(id.reason, id.error);
  m.source_id = *id.value;
  auto sat = get_sat(w.sys, w.prn, "Ephemeris(" + m.source_id + ").prn");
  if (!sat.ok()) return D::bad(sat.reason, sat.error);
  const std::string at = "Ephemeris(" + m.source_id + "," + sat.value->to_string() + ").";
  if (!enum_ok(w.kind, 4)) return bad<EphemerisMsg>(RejectReason::kBadEnum, at + "kind", "unknown kind");
  const bool want_sbas = w.kind == ldrn_v1_EPH_SBAS_GEO;
  const gnss::System want_sys = want_sbas ? gnss::System::Sbas
                                : w.kind == ldrn_v1_EPH_GPS_LNAV ? gnss::System::Gps
                                                                : gnss::System::Galileo;
  if (sat.value->sys != want_sys) return bad<EphemerisMsg>(RejectReason::kBadEnum, at + "kind", "kind does not match the system");
  if (w.kepler._length != (want_sbas ? 0u : 1u) || w.sbas._length != (want_sbas ? 1u : 0u) ||
      (w.kepler._length && !w.kepler._buffer) || (w.sbas._length && !w.sbas._buffer))
    return bad<EphemerisMsg>(RejectReason::kBadLength, at + (want_sbas ? "sbas" : "kepler"), "exactly one record required");
  if (!want_sbas) {
    const auto& e = w.kepler._buffer[0];
    nav::KeplerEph k;
    k.sat = *sat.value;
    auto toc = from_wire_time(e.toc, at + "toc");
    if (!toc.ok()) return D::bad(toc.reason, toc.error);
    auto toe = from_wire_time(e.toe, at + "toe");
    if (!toe.ok()) return D::bad(toe.reason, toe.error);
    k.toc = *toc.value, k.toe = *toe.value;
    const double vals[] = {e.af0_s, e.af1_sps, e.af2_sps2, e.sqrt_a_sqrtm, e.e, e.i0_rad, e.omega0_rad, e.omega_rad,
                           e.m0_rad, e.delta_n_radps, e.omega_dot_radps, e.idot_radps, e.cuc_rad, e.cus_rad, e.crc_m,
                           e.crs_m, e.cic_rad, e.cis_rad, e.tgd_s, e.bgd_e5b_s, e.accuracy_m, e.fit_interval_h,
                           e.transmit_tow_s};
    if (auto er = check_finite(vals, std::size(vals))) return bad<EphemerisMsg>(er->first, at + "kepler", er->second);
    if (auto er = check_value(e.sqrt_a_sqrtm, 1000.0, 10000.0)) return bad<EphemerisMsg>(er->first, at + "sqrt_a_sqrtm", er->second);
    if (auto er = check_value(e.e, 0.0, 0.99)) return bad<EphemerisMsg>(er->first, at + "e", er->second);
    if (auto er = check_value(e.af0_s, -1.0, 1.0)) return bad<EphemerisMsg>(er->first, at + "af0_s", er->second);
    k.af0_s = e.af0_s, k.af1_sps = e.af1_sps, k.af2_sps2 = e.af2_sps2;
    k.sqrt_a_sqrtm = e.sqrt_a_sqrtm, k.e = e.e, k.i0_rad = e.i0_rad, k.omega0_rad = e.omega0_rad;
    k.omega_rad = e.omega_rad, k.m0_rad = e.m0_rad, k.delta_n_radps = e.delta_n_radps;
    k.omega_dot_radps = e.omega_dot_radps, k.idot_radps = e.idot_radps;
    k.cuc_rad = e.cuc_rad, k.cus_rad = e.cus_rad, k.crc_m = e.crc_m, k.crs_m = e.crs_m;
    k.cic_rad = e.cic_rad, k.cis_rad = e.cis_rad, k.tgd_s = e.tgd_s, k.bgd_e5b_s = e.bgd_e5b_s;
    k.iode = e.iode, k.iodc = e.iodc, k.week = e.week, k.health = e.health;
    k.accuracy_m = e.accuracy_m, k.data_sources = e.data_sources, k.fit_interval_h = e.fit_interval_h;
    k.transmit_tow_s = e.transmit_tow_s, k.l2_codes = e.l2_codes, k.l2p_flag = e.l2p_flag;
    if (k.sat.sys == gnss::System::Galileo && nav::is_inav(k) != (w.kind == ldrn_v1_EPH_GAL_INAV))
      return bad<EphemerisMsg>(RejectReason::kBadEnum, at + "data_sources", "does not match kind");
    m.eph = k;
  } else {
    const auto& e = w.sbas._buffer[0];
    nav::SbasGeoEph s;
    s.sat = *sat.value;
    auto t0 = from_wire_time(e.t0, at + "t0");
    if (!t0.ok()) return D::bad(t0.reason, t0.error);
    s.t0 = *t0.value;
    const double vals[] = {e.r_ecef_m[0], e.r_ecef_m[1], e.r_ecef_m[2], e.v_ecef_mps[0], e.v_ecef_mps[1],
                           e.v_ecef_mps[2], e.a_ecef_mps2[0], e.a_ecef_mps2[1], e.a_ecef_mps2[2], e.agf0_s,
                           e.agf1_sps, e.ura_m, e.transmit_tow_s};
    if (auto er = check_finite(vals, std::size(vals))) return bad<EphemerisMsg>(er->first, at + "sbas", er->second);
    const double rn = vec3(e.r_ecef_m).norm();
    if (rn < 3.0e7 || rn > 5.0e7) return bad<EphemerisMsg>(RejectReason::kOutOfRange, at + "r_ecef_m", "not a GEO radius");
    s.r_ecef_m = vec3(e.r_ecef_m), s.v_ecef_mps = vec3(e.v_ecef_mps), s.a_ecef_mps2 = vec3(e.a_ecef_mps2);
    s.agf0_s = e.agf0_s, s.agf1_sps = e.agf1_sps, s.ura_m = e.ura_m;
    s.health = e.health, s.iodn = e.iodn, s.transmit_tow_s = e.transmit_tow_s;
    m.eph = s;
  }
  return D::good(std::move(m));
}

// ---------------------------------------------------------------- BitStream
std::vector<uint8_t> pack_symbols(const std::vector<uint8_t>& symbols) {
  std::vector<uint8_t> out((symbols.size() + 7) / 8, 0);
  for (size_t i = 0; i < symbols.size(); ++i)
    if (symbols[i]) out[i / 8] = static_cast<uint8_t>(out[i / 8] | (0x80u >> (i % 8)));
  return out;
}
std::vector<uint8_t> unpack_symbols(const std::vector<uint8_t>& packed, size_t n) {
  std::vector<uint8_t> out(n, 0);
  for (size_t i = 0; i < n && i / 8 < packed.size(); ++i) out[i] = (packed[i / 8] >> (7 - i % 8)) & 1u;
  return out;
}

gnss::Result<WireBitStream> to_wire(const BitStreamMsg& m) {
  static_assert(static_cast<int>(nav::SymbolKind::kPredicted) == ldrn_v1_BITS_PREDICTED &&
                static_cast<int>(nav::SymbolKind::kObserved) == ldrn_v1_BITS_OBSERVED &&
                static_cast<int>(nav::SymbolKind::kFused) == ldrn_v1_BITS_FUSED);
  const nav::SymbolStream& s = m.stream;
  WireBitStream w;
  put_chars(w.msg.source_id, m.source_id);
  w.msg.sys = static_cast<uint8_t>(s.sat().sys);
  w.msg.prn = static_cast<uint8_t>(std::clamp(s.sat().prn, 0, 255));
  w.msg.sig = put_signal(s.sig());
  w.msg.t_first = to_wire_time(s.t_first());
  w.msg.symbol_period_ns = static_cast<uint32_t>(s.symbol_period_ns());  // (0, 1e9] by SymbolStream
  w.msg.n_symbols = static_cast<uint32_t>(s.size());
  w.packed = pack_symbols(s.symbols());
  w.msg.kind = static_cast<ldrn_v1_BitKind>(s.kind());
  w.msg.valid_from = to_wire_time(s.validity().begin);
  w.msg.valid_to = to_wire_time(s.validity().end);
  for (const auto& src : m.sources) {
    std::array<char, 32> a{};
    std::memcpy(a.data(), src.data(), std::min<size_t>(src.size(), 32));
    w.sources.push_back(a);
  }
  w.msg.n_agree = static_cast<uint16_t>(std::clamp(m.n_agree, 0, 65535));
  if (w.packed.size() > kMaxBitOctets) return gnss::Error{"BitStream.packed", "more than 4096 octets"};
  if (w.sources.size() > kMaxBitSources) return gnss::Error{"BitStream.sources", "more than 32 sources"};
  return checked(std::move(w), from_wire(*w.get()));
}

Decoded<BitStreamMsg> from_wire(const ldrn_v1_BitStream& w) {
  using D = Decoded<BitStreamMsg>;
  auto id = get_id(w.source_id, "BitStream.source_id");
  if (!id.ok()) return D::bad(id.reason, id.error);
  const std::string at = "BitStream(" + *id.value + ").";
  nav::SymbolStreamFields f;
  auto sat = get_sat(w.sys, w.prn, at + "prn");
  if (!sat.ok()) return D::bad(sat.reason, sat.error);
  f.sat = *sat.value;
  auto sig = get_signal(w.sig, at + "sig");
  if (!sig.ok()) return D::bad(sig.reason, sig.error);
  f.sig = *sig.value;
  gnss::GpsTime valid_from, valid_to;
  for (auto [src, dst, name] : {std::tuple{&w.t_first, &f.t_first, "t_first"}, std::tuple{&w.valid_from, &valid_from, "valid_from"},
                                std::tuple{&w.valid_to, &valid_to, "valid_to"}}) {
    auto t = from_wire_time(*src, at + name);
    if (!t.ok()) return D::bad(t.reason, t.error);
    *dst = *t.value;
  }
  if (w.symbol_period_ns == 0 || w.symbol_period_ns > 1'000'000'000u)
    return bad<BitStreamMsg>(RejectReason::kOutOfRange, at + "symbol_period_ns", "not in (0, 1 s]");
  if (w.packed._length > kMaxBitOctets || (w.packed._length && !w.packed._buffer) ||
      (static_cast<size_t>(w.n_symbols) + 7) / 8 != w.packed._length)
    return bad<BitStreamMsg>(RejectReason::kBadLength, at + "packed", "length does not match n_symbols");
  if (!enum_ok(w.kind, 3)) return bad<BitStreamMsg>(RejectReason::kBadEnum, at + "kind", "unknown kind");
  f.kind = static_cast<nav::SymbolKind>(w.kind);
  std::vector<std::string> sources;
  if (w.sources._length > kMaxBitSources || (w.sources._length && !w.sources._buffer))
    return bad<BitStreamMsg>(RejectReason::kBadLength, at + "sources", "too many");
  for (uint32_t i = 0; i < w.sources._length; ++i) {
    auto s = get_id(w.sources._buffer[i], fmt::format("{}sources[{}]", at, i));
    if (!s.ok()) return D::bad(s.reason, s.error);
    sources.push_back(*s.value);
  }
  if (valid_to < valid_from) return bad<BitStreamMsg>(RejectReason::kBadTime, at + "valid_to", "before valid_from");
  f.validity = nav::GpsInterval{valid_from, valid_to};
  f.symbol_period_ns = w.symbol_period_ns;
  f.symbols = unpack_symbols(std::vector<uint8_t>(w.packed._buffer, w.packed._buffer + w.packed._length), w.n_symbols);
  auto stream = nav::SymbolStream::make(std::move(f), "BitStream(" + *id.value + ")");
  if (!stream) return D::bad(RejectReason::kOutOfRange, stream.error());  // the checks above leave none
  return D::good(BitStreamMsg{*id.value, std::move(*stream), std::move(sources), w.n_agree});
}

// ---------------------------------------------------------------- Solution
gnss::Result<WireSolution> to_wire(const SolutionMsg& m) {
  WireSolution w;
  put_chars(w.msg.rover_id, m.rover_id);
  w.msg.time = to_wire_time(m.time);
  put_vec3(w.msg.r_ecef_m, m.r_ecef_m);
  put_vec3(w.msg.v_ecef_mps, m.v_ecef_mps);
  const auto& c = m.cov_r_m2;
  const double cv[6] = {c(0, 0), c(1, 1), c(2, 2), c(0, 1), c(1, 2), c(2, 0)};
  std::copy(cv, cv + 6, w.msg.cov_r_m2);
  w.msg.fix = static_cast<ldrn_v1_FixKind>(m.fix);
  w.msg.n_dd = static_cast<uint16_t>(std::clamp(m.n_dd, 0, 65535));
  w.msg.n_sats = static_cast<uint16_t>(std::clamp(m.n_sats, 0, 65535));
  w.msg.test_statistic = m.test_statistic;
  w.msg.ratio = m.ratio;
  w.msg.age_of_data_s = m.age_of_data_s;
  put_chars(w.msg.reference_station, m.reference_station);
  return checked(std::move(w), from_wire(*w.get()));
}

Decoded<SolutionMsg> from_wire(const ldrn_v1_Solution& w) {
  using D = Decoded<SolutionMsg>;
  SolutionMsg m;
  auto id = get_id(w.rover_id, "Solution.rover_id");
  if (!id.ok()) return D::bad(id.reason, id.error);
  m.rover_id = *id.value;
  const std::string at = "Solution(" + m.rover_id + ").";
  auto t = from_wire_time(w.time, at + "time");
  if (!t.ok()) return D::bad(t.reason, t.error);
  m.time = *t.value;
  if (!enum_ok(w.fix, 4)) return bad<SolutionMsg>(RejectReason::kBadEnum, at + "fix", "unknown fix kind");
  m.fix = static_cast<FixKind>(w.fix);
  if (m.fix != FixKind::kNone)
    if (auto e = check_surface(w.r_ecef_m)) return bad<SolutionMsg>(e->first, at + "r_ecef_m", e->second);
  if (auto e = check_finite(w.r_ecef_m, 3)) return bad<SolutionMsg>(e->first, at + "r_ecef_m", e->second);
  if (auto e = check_finite(w.v_ecef_mps, 3)) return bad<SolutionMsg>(e->first, at + "v_ecef_mps", e->second);
  if (auto e = check_finite(w.cov_r_m2, 6)) return bad<SolutionMsg>(e->first, at + "cov_r_m2", e->second);
  for (int i = 0; i < 3; ++i)
    if (w.cov_r_m2[i] < 0) return bad<SolutionMsg>(RejectReason::kOutOfRange, at + "cov_r_m2", "negative variance");
  const double scal[] = {w.test_statistic, w.ratio, w.age_of_data_s};
  if (auto e = check_finite(scal, 3)) return bad<SolutionMsg>(e->first, at + "test_statistic/ratio/age_of_data_s", e->second);
  if (auto e = check_value(w.age_of_data_s, -1.0, 3600.0)) return bad<SolutionMsg>(e->first, at + "age_of_data_s", e->second);
  auto ref = get_id(w.reference_station, at + "reference_station", true);
  if (!ref.ok()) return D::bad(ref.reason, ref.error);
  m.reference_station = *ref.value;
  m.r_ecef_m = vec3(w.r_ecef_m);
  m.v_ecef_mps = vec3(w.v_ecef_mps);
  const double* c = w.cov_r_m2;
  m.cov_r_m2 << c[0], c[3], c[5], c[3], c[1], c[4], c[5], c[4], c[2];
  m.n_dd = w.n_dd, m.n_sats = w.n_sats;
  m.test_statistic = w.test_statistic, m.ratio = w.ratio, m.age_of_data_s = w.age_of_data_s;
  return D::good(std::move(m));
}

// ---------------------------------------------------------------- Heartbeat
gnss::Result<WireHeartbeat> to_wire(const HeartbeatMsg& m) {
  WireHeartbeat w;
  put_chars(w.msg.node_id, m.node_id);
  w.msg.node_kind = static_cast<ldrn_v1_SourceKind>(m.kind);
  w.msg.seq = m.seq;
  w.msg.wall_ns = m.wall_ns;
  w.msg.has_last_data_time = m.last_data_time.has_value();
  if (m.last_data_time) w.msg.last_data_time = to_wire_time(*m.last_data_time);
  w.msg.published = m.published;
  w.msg.health = static_cast<ldrn_v1_Health>(m.health);
  put_chars(w.msg.detail, m.detail.substr(0, kMaxDetailChars));
  return checked(std::move(w), from_wire(*w.get()));
}

Decoded<HeartbeatMsg> from_wire(const ldrn_v1_Heartbeat& w) {
  using D = Decoded<HeartbeatMsg>;
  HeartbeatMsg m;
  auto id = get_id(w.node_id, "Heartbeat.node_id");
  if (!id.ok()) return D::bad(id.reason, id.error);
  m.node_id = *id.value;
  const std::string at = "Heartbeat(" + m.node_id + ").";
  if (!enum_ok(w.node_kind, 3)) return bad<HeartbeatMsg>(RejectReason::kBadEnum, at + "node_kind", "unknown kind");
  if (!enum_ok(w.health, 3)) return bad<HeartbeatMsg>(RejectReason::kBadEnum, at + "health", "unknown health");
  m.kind = static_cast<SourceKind>(w.node_kind);
  m.health = static_cast<Health>(w.health);
  m.seq = w.seq, m.wall_ns = w.wall_ns, m.published = w.published;
  if (w.has_last_data_time) {
    auto t = from_wire_time(w.last_data_time, at + "last_data_time");
    if (!t.ok()) return D::bad(t.reason, t.error);
    m.last_data_time = *t.value;
  }
  auto d = get_text(w.detail, at + "detail");
  if (!d.ok()) return D::bad(d.reason, d.error);
  m.detail = *d.value;
  return D::good(std::move(m));
}

// ---------------------------------------------------------------- StationRequest / Assignment
gnss::Result<WireStationRequest> to_wire(const StationRequestMsg& m) {
  WireStationRequest w;
  put_chars(w.msg.rover_id, m.rover_id);
  w.msg.seq = m.seq;
  w.msg.mode = static_cast<ldrn_v1_RequestMode>(m.mode);
  put_vec3(w.msg.r_ecef_m, m.r_ecef_m);
  put_chars(w.msg.station_id, m.station_id);
  return checked(std::move(w), from_wire(*w.get()));
}

Decoded<StationRequestMsg> from_wire(const ldrn_v1_StationRequest& w) {
  using D = Decoded<StationRequestMsg>;
  StationRequestMsg m;
  auto id = get_id(w.rover_id, "StationRequest.rover_id");
  if (!id.ok()) return D::bad(id.reason, id.error);
  m.rover_id = *id.value;
  const std::string at = "StationRequest(" + m.rover_id + ").";
  if (!enum_ok(w.mode, 2)) return bad<StationRequestMsg>(RejectReason::kBadEnum, at + "mode", "unknown mode");
  m.mode = static_cast<RequestMode>(w.mode);
  m.seq = w.seq;
  if (m.mode == RequestMode::kNearest) {
    if (auto e = check_surface(w.r_ecef_m)) return bad<StationRequestMsg>(e->first, at + "r_ecef_m", e->second);
    m.r_ecef_m = vec3(w.r_ecef_m);
  } else {
    auto s = get_id(w.station_id, at + "station_id");
    if (!s.ok()) return D::bad(s.reason, s.error);
    m.station_id = *s.value;
  }
  return D::good(std::move(m));
}

gnss::Result<WireStationAssignment> to_wire(const StationAssignmentMsg& m) {
  WireStationAssignment w;
  put_chars(w.msg.rover_id, m.rover_id);
  w.msg.request_seq = m.request_seq;
  if (m.candidates.size() > kMaxCandidates) return gnss::Error{"StationAssignment.candidates", "more than 16"};
  for (const auto& c : m.candidates) {
    ldrn_v1_StationCandidate wc{};
    put_chars(wc.station_id, c.station_id);
    wc.distance_m = c.distance_m;
    put_vec3(wc.arp_ecef_m, c.arp_ecef_m);
    w.candidates.push_back(wc);
  }
  return checked(std::move(w), from_wire(*w.get()));
}

Decoded<StationAssignmentMsg> from_wire(const ldrn_v1_StationAssignment& w) {
  using D = Decoded<StationAssignmentMsg>;
  StationAssignmentMsg m;
  auto id = get_id(w.rover_id, "StationAssignment.rover_id");
  if (!id.ok()) return D::bad(id.reason, id.error);
  m.rover_id = *id.value;
  m.request_seq = w.request_seq;
  const std::string at = "StationAssignment(" + m.rover_id + ").";
  if (w.candidates._length > kMaxCandidates || (w.candidates._length && !w.candidates._buffer))
    return bad<StationAssignmentMsg>(RejectReason::kBadLength, at + "candidates", "too many");
  for (uint32_t i = 0; i < w.candidates._length; ++i) {
    const auto& c = w.candidates._buffer[i];
    const std::string f = fmt::format("{}candidates[{}]", at, i);
    auto s = get_id(c.station_id, f + ".station_id");
    if (!s.ok()) return D::bad(s.reason, s.error);
    if (auto e = check_value(c.distance_m, 0.0, 1e8)) return bad<StationAssignmentMsg>(e->first, f + ".distance_m", e->second);
    if (auto e = check_surface(c.arp_ecef_m)) return bad<StationAssignmentMsg>(e->first, f + ".arp_ecef_m", e->second);
    m.candidates.push_back({*s.value, c.distance_m, vec3(c.arp_ecef_m)});
  }
  return D::good(std::move(m));
}

}  // namespace ldrn::proto
