#include "proto/fuzz/dds_fuzz_body.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/q_protocol.h>

#include <cstring>
#include <fmt/format.h>

#include "proto/convert.hpp"
#include "proto/dds.hpp"

namespace ldrn::proto {

namespace {

// CDR bytes of an IDL sample (native byte order).
std::vector<uint8_t> serialise(const void* sample, const dds_topic_descriptor_t* desc, uint32_t xcdr) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, xcdr);
  dds_stream_write(&os, static_cast<const char*>(sample), desc->m_ops);
  std::vector<uint8_t> out(os.m_buffer, os.m_buffer + os.m_index);
  dds_ostream_fini(&os);
  return out;
}

template <class Msg, class ToWire>
std::optional<std::string> fixed_point(const Msg& v, const dds_topic_descriptor_t* desc, uint32_t xcdr, ToWire to_wire_fn) {
  auto w1 = to_wire_fn(v);
  if (!w1) return "an accepted sample fails to_wire: " + w1.error().message();
  const auto c1 = serialise(w1->get(), desc, xcdr);
  auto d2 = from_wire(*w1->get());
  if (!d2.ok()) return "from_wire(to_wire(v)) rejected: " + d2.error.message();
  auto w2 = to_wire_fn(*d2.value);
  if (!w2) return "to_wire(from_wire(to_wire(v))) failed: " + w2.error().message();
  if (serialise(w2->get(), desc, xcdr) != c1) return "from_wire(to_wire(v)) is not a fixed point";
  return std::nullopt;
}

template <class Idl, class ToWire>
std::optional<std::string> check_type(std::span<const uint8_t> payload, uint32_t xcdr, bool bswap, ToWire to_wire_fn) {
  const dds_topic_descriptor_t* desc = IdlTraits<Idl>::desc();
  // An aligned, mutable copy: normalisation swaps bytes in place, as on receipt. kSlack zero bytes
  // follow the sample: Cyclone 0.10.2's dds_stream_normalize_data reads (and, byte-swapping, writes)
  // past `size` on some malformed samples (found by this fuzzer; valgrind: "Invalid read of size 1
  // ... 0 bytes after a block" in a Heartbeat sample, "of size 4" in a Solution sample; ASan: heap
  // metadata overwritten; deploy/fuzz/README.md). That is Cyclone's (a system library, not
  // instrumented); on receipt those bytes are the rest of its receive buffer. Here they are slack,
  // so that the fuzzer goes on testing our validation.
  constexpr size_t kSlack = 4096;
  std::vector<uint64_t> buf((payload.size() + kSlack) / 8 + 1, 0);
  const auto size = static_cast<uint32_t>(payload.size());
  uint32_t off = 0;
  if (!dds_stream_normalize_data(reinterpret_cast<char*>(buf.data()), &off, size, bswap, xcdr, desc->m_ops))
    return std::nullopt;  // Cyclone drops such a sample before anyone sees it
  Idl sample{};
  dds_istream_t is;
  dds_istream_init(&is, size, buf.data(), xcdr);
  dds_stream_read(&is, reinterpret_cast<char*>(&sample), desc->m_ops);
  dds_istream_fini(&is);
  std::optional<std::string> failed;
  auto d = from_wire(sample);
  if (d.ok()) failed = fixed_point(*d.value, desc, xcdr, to_wire_fn);
  else if (d.error.message().empty()) failed = "a rejection without a message";
  dds_stream_free_sample(&sample, desc->m_ops);
  return failed;
}

constexpr auto kV1 = [](const auto& m) { return to_wire(m); };
constexpr auto kV2 = [](const ObservationMsg& m) { return to_wire_v2(m); };

}  // namespace

std::optional<std::string> dds_fuzz_check(std::span<const uint8_t> data) {
  if (data.size() < 2) return std::nullopt;
  const size_t type = data[0] % kNumDdsFuzzTypes;
  const uint32_t xcdr = (data[1] & 1) ? CDR_ENC_VERSION_2 : CDR_ENC_VERSION_1;
  const bool bswap = (data[1] & 2) != 0;
  const auto p = data.subspan(2);
  switch (type) {
    case 0: return check_type<ldrn_v1_StationInfo>(p, xcdr, bswap, kV1);
    case 1: return check_type<ldrn_v1_ObservationEpoch>(p, xcdr, bswap, kV1);
    case 2: return check_type<ldrn_v2_ObservationEpoch>(p, xcdr, bswap, kV2);
    case 3: return check_type<ldrn_v1_Ephemeris>(p, xcdr, bswap, kV1);
    case 4: return check_type<ldrn_v1_BitStream>(p, xcdr, bswap, kV1);
    case 5: return check_type<ldrn_v1_Solution>(p, xcdr, bswap, kV1);
    case 6: return check_type<ldrn_v1_Heartbeat>(p, xcdr, bswap, kV1);
    case 7: return check_type<ldrn_v1_StationRequest>(p, xcdr, bswap, kV1);
    case 8: return check_type<ldrn_v1_StationAssignment>(p, xcdr, bswap, kV1);
    default: return std::nullopt;
  }
}

namespace {

ObservationMsg seed_epoch(int n) {
  ObservationMsg m;
  m.source_id = "base1";
  m.seq = 7;
  m.epoch.time = gnss::GpsTime::from_week_tow(2320, 100000.2);
  m.epoch.rx_clock_offset_s = 1e-7;
  m.publish_wall_ns = 1'700'000'000'000'000'000;
  for (int i = 0; i < n; ++i) {
    gnss::SatObs s{{i % 2 ? gnss::System::Galileo : gnss::System::Gps, 1 + i}, {}};
    gnss::SignalObs o;
    o.sig = i % 2 ? gnss::signals::kGalE1C : gnss::signals::kGpsL1CA;
    o.pseudorange_m = 2.1e7 + 1000.0 * i;
    o.carrier_cyc = 1.1e8 + i;
    o.doppler_hz = -1200.5 + i;
    o.cn0_dbhz = 44.25;
    o.lock_stat = 0.9;
    o.tracking = gnss::TrackingFlags{true, gnss::Wipeoff::kObserved};
    s.signals.push_back(o);
    m.epoch.sats.push_back(s);
  }
  return m;
}

template <class Idl, class Msg, class ToWire>
void add_seed(std::vector<DdsFuzzSeed>& out, uint8_t type, const Msg& m, ToWire to_wire_fn) {
  auto w = to_wire_fn(m);
  if (!w) return;
  for (uint32_t xcdr : {CDR_ENC_VERSION_1, CDR_ENC_VERSION_2}) {
    DdsFuzzSeed s;
    s.name = fmt::format("{}_{}_xcdr{}", kDdsFuzzTypes[type], out.size(), xcdr);
    s.bytes = {type, static_cast<uint8_t>(xcdr == CDR_ENC_VERSION_2 ? 1 : 0)};
    const auto c = serialise(w->get(), IdlTraits<Idl>::desc(), xcdr);
    s.bytes.insert(s.bytes.end(), c.begin(), c.end());
    out.push_back(std::move(s));
  }
}

}  // namespace

std::vector<DdsFuzzSeed> dds_fuzz_seeds(const std::vector<nav::Ephemeris>& ephemerides) {
  std::vector<DdsFuzzSeed> out;
  StationInfoMsg si;
  si.station_id = "base1";
  si.name = "Matera";
  si.arp_ecef_m = {4641949.5, 1393045.4, 4133287.5};
  si.antenna_type = "TRM29659.00     NONE";
  si.receiver_type = "LDRN";
  si.signals = {gnss::signals::kGpsL1CA, gnss::signals::kGalE1C};
  add_seed<ldrn_v1_StationInfo>(out, 0, si, kV1);
  add_seed<ldrn_v1_ObservationEpoch>(out, 1, seed_epoch(6), kV1);
  add_seed<ldrn_v2_ObservationEpoch>(out, 2, seed_epoch(6), kV2);
  add_seed<ldrn_v2_ObservationEpoch>(out, 2, seed_epoch(0), kV2);
  nav::SbasGeoEph geo;  // an SBAS GEO ephemeris (the Kepler ones: from the corpus the fuzzer grows)
  geo.sat = {gnss::System::Sbas, 123};
  geo.t0 = gnss::GpsTime::from_week_tow(2320, 100000);
  geo.r_ecef_m = {-3.4e7, 2.49e7, 0};
  add_seed<ldrn_v1_Ephemeris>(out, 3, EphemerisMsg{"base1", nav::Ephemeris{geo}}, kV1);
  for (const auto& e : ephemerides) add_seed<ldrn_v1_Ephemeris>(out, 3, EphemerisMsg{"base1", e}, kV1);
  nav::SymbolStreamFields bf;
  bf.sat = {gnss::System::Gps, 5};
  bf.sig = gnss::signals::kGpsL1CA;
  bf.t_first = gnss::GpsTime::from_week_tow(2320, 100002);
  bf.symbol_period_ns = 20'000'000;
  bf.symbols.assign(300, 1);
  for (size_t i = 0; i < bf.symbols.size(); i += 3) bf.symbols[i] = 0;
  if (auto st = nav::SymbolStream::make(bf)) add_seed<ldrn_v1_BitStream>(out, 4, BitStreamMsg{"base1", *st, {"base1", "base2"}, 2}, kV1);
  SolutionMsg sol;
  sol.rover_id = "rover";
  sol.time = gnss::GpsTime::from_week_tow(2320, 100000);
  sol.r_ecef_m = {4641949.5, 1393045.4, 4133287.5};
  sol.cov_r_m2 = gnss::Mat3::Identity() * 1e-4;
  sol.fix = FixKind::kFixed;
  sol.n_dd = 12;
  sol.n_sats = 7;
  sol.ratio = 5.5;
  sol.reference_station = "base1";
  add_seed<ldrn_v1_Solution>(out, 5, sol, kV1);
  HeartbeatMsg hb;
  hb.node_id = "base1";
  hb.seq = 3;
  hb.wall_ns = 1'700'000'000'000'000'000;
  hb.last_data_time = gnss::GpsTime::from_week_tow(2320, 100000);
  hb.published = 42;
  hb.detail = "ok";
  add_seed<ldrn_v1_Heartbeat>(out, 6, hb, kV1);
  StationRequestMsg rq;
  rq.rover_id = "rover";
  rq.r_ecef_m = {4641949.5, 1393045.4, 4133287.5};
  add_seed<ldrn_v1_StationRequest>(out, 7, rq, kV1);
  StationAssignmentMsg as;
  as.rover_id = "rover";
  as.candidates = {{"base1", 12.5, {4641949.5, 1393045.4, 4133287.5}}, {"base2", 900.0, {4641000.0, 1393000.0, 4134000.0}}};
  add_seed<ldrn_v1_StationAssignment>(out, 8, as, kV1);
  return out;
}

}  // namespace ldrn::proto
