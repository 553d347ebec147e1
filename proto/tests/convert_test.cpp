#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "proto/convert.hpp"

namespace ldrn::proto {
namespace {

using gnss::GpsTime;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Writes an out-of-range value into a C enum field (as a malformed sample would carry).
template <class E>
void poke(E& e, int32_t v) {
  static_assert(sizeof(E) == sizeof(int32_t));
  std::memcpy(&e, &v, sizeof v);
}

ObservationMsg sample_obs() {
  ObservationMsg m;
  m.source_id = "STA-1";
  m.seq = 42;
  m.publish_wall_ns = 123456789;
  m.epoch.time = GpsTime::from_week_tow(2320, 116400.2);
  m.epoch.rx_clock_offset_s = 1e-4;
  gnss::SatObs g5{{gnss::System::Gps, 5}, {}};
  gnss::SignalObs s;
  s.sig = gnss::signals::kGpsL1CA;
  s.pseudorange_m = 21e6 + 0.123;
  s.carrier_cyc = 110e6 + 0.456;
  s.doppler_hz = -1234.5;
  s.cn0_dbhz = 45.25;
  s.lock_stat = 0.75;
  s.lli = 1;
  g5.signals.push_back(s);
  gnss::SignalObs s2;
  s2.sig = gnss::signals::kGpsL2CL;
  s2.pseudorange_m = 21e6 + 3.5;
  g5.signals.push_back(s2);
  gnss::SatObs e11{{gnss::System::Galileo, 11}, {}};
  gnss::SignalObs s3;
  s3.sig = gnss::Signal{gnss::System::Galileo, '1', 'C'};
  s3.carrier_cyc = 1.0;
  e11.signals.push_back(s3);
  m.epoch.sats = {g5, e11};
  return m;
}

TEST(ProtoTime, RoundTripNs) {
  for (double tow : {0.0, 0.2, 116400.123456789, 604799.999999999}) {
    const GpsTime t = GpsTime::from_week_tow(2320, tow);
    auto w = to_wire_time(t);
    auto back = from_wire_time(w, "t");
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(gps_ns(*back.value), gps_ns(t)) << tow;
    EXPECT_EQ(w.week, t.week() + (w.tow_ns == 0 && tow > 604799 ? 1 : 0));
  }
}

TEST(ProtoTime, RejectsBadWeekAndTow) {
  ldrn_v1_GpsTimeNs w{2320, -1};
  EXPECT_EQ(from_wire_time(w, "t").reason, RejectReason::kBadTime);
  w = {2320, 604800LL * 1000000000LL};
  EXPECT_EQ(from_wire_time(w, "t").reason, RejectReason::kBadTime);
  w = {-1, 0};
  EXPECT_FALSE(from_wire_time(w, "t").ok());
}

TEST(ProtoObservation, RoundTrip) {
  const auto m = sample_obs();
  auto w = to_wire(m);
  ASSERT_TRUE(w.ok()) << w.error().message();
  auto d = from_wire(*w->get());
  ASSERT_TRUE(d.ok()) << d.error.message();
  const auto& r = *d.value;
  EXPECT_EQ(r.source_id, "STA-1");
  EXPECT_EQ(r.seq, 42u);
  EXPECT_EQ(r.publish_wall_ns, 123456789);
  EXPECT_EQ(gps_ns(r.epoch.time), gps_ns(m.epoch.time));
  ASSERT_EQ(r.epoch.sats.size(), 2u);
  ASSERT_EQ(r.epoch.sats[0].signals.size(), 2u);
  const auto& a = r.epoch.sats[0].signals[0];
  EXPECT_EQ(a.sig, gnss::signals::kGpsL1CA);
  EXPECT_DOUBLE_EQ(*a.pseudorange_m, 21e6 + 0.123);
  EXPECT_DOUBLE_EQ(*a.carrier_cyc, 110e6 + 0.456);
  EXPECT_DOUBLE_EQ(*a.doppler_hz, -1234.5);
  EXPECT_DOUBLE_EQ(*a.cn0_dbhz, 45.25);
  EXPECT_DOUBLE_EQ(*a.lock_stat, 0.75);
  EXPECT_EQ(a.lli, 1);
  EXPECT_FALSE(r.epoch.sats[0].signals[1].carrier_cyc.has_value());
  EXPECT_FALSE(r.epoch.sats[1].signals[0].pseudorange_m.has_value());
  EXPECT_DOUBLE_EQ(*r.epoch.rx_clock_offset_s, 1e-4);
}

// The sample with a software receiver's tracking flags on its first two signals (every wipeoff
// kind and both coherent values are covered by ProtoObservationV2.EveryTrackingFlagRoundTrips).
ObservationMsg sample_obs_flags() {
  auto m = sample_obs();
  m.epoch.sats[0].signals[0].tracking = gnss::TrackingFlags{true, gnss::Wipeoff::kPredicted};
  m.epoch.sats[0].signals[0].lli = gnss::kLliLossOfLock | gnss::kLliHalfCycle;
  m.epoch.sats[0].signals[1].tracking = gnss::TrackingFlags{false, gnss::Wipeoff::kNone};
  return m;
}

// Field-by-field equality of two epochs' signals (what the conversion must keep).
void expect_same_signals(const gnss::ObsEpoch& a, const gnss::ObsEpoch& b, bool with_tracking) {
  ASSERT_EQ(a.sats.size(), b.sats.size());
  for (size_t i = 0; i < a.sats.size(); ++i) {
    ASSERT_EQ(a.sats[i].sat, b.sats[i].sat);
    ASSERT_EQ(a.sats[i].signals.size(), b.sats[i].signals.size());
    for (size_t j = 0; j < a.sats[i].signals.size(); ++j) {
      const auto &x = a.sats[i].signals[j], &y = b.sats[i].signals[j];
      EXPECT_EQ(x.sig, y.sig);
      EXPECT_EQ(x.pseudorange_m, y.pseudorange_m);
      EXPECT_EQ(x.carrier_cyc, y.carrier_cyc);
      EXPECT_EQ(x.doppler_hz, y.doppler_hz);
      EXPECT_EQ(x.cn0_dbhz, y.cn0_dbhz);
      EXPECT_EQ(x.lock_stat, y.lock_stat);
      EXPECT_EQ(x.lli, y.lli);
      if (with_tracking) {
        EXPECT_EQ(x.tracking, y.tracking) << i << " " << j;
      } else {
        EXPECT_FALSE(y.tracking.has_value());
      }
    }
  }
}

TEST(ProtoObservationV2, RoundTripKeepsTrackingFlags) {
  const auto m = sample_obs_flags();
  auto w = to_wire_v2(m);
  ASSERT_TRUE(w.ok()) << w.error().message();
  EXPECT_EQ(w->get()->obs._buffer[0].present, 0x3F);
  EXPECT_EQ(w->get()->obs._buffer[0].tracking, 0x01 | (1 << 1));
  EXPECT_EQ(w->get()->obs._buffer[2].present & 0x20, 0);  // no flags: bit clear, octet zero
  EXPECT_EQ(w->get()->obs._buffer[2].tracking, 0);
  auto d = from_wire(*w->get());
  ASSERT_TRUE(d.ok()) << d.error.message();
  EXPECT_EQ(d.value->source_id, m.source_id);
  EXPECT_EQ(d.value->seq, m.seq);
  EXPECT_EQ(gps_ns(d.value->epoch.time), gps_ns(m.epoch.time));
  EXPECT_EQ(d.value->epoch.rx_clock_offset_s, m.epoch.rx_clock_offset_s);
  expect_same_signals(m.epoch, d.value->epoch, true);
  const auto& a = d.value->epoch.sats[0].signals[0];
  EXPECT_TRUE(a.loss_of_lock());
  EXPECT_FALSE(a.half_cycle_resolved());
  EXPECT_FALSE(d.value->epoch.sats[1].signals[0].tracking.has_value());
}

TEST(ProtoObservationV2, EveryTrackingFlagRoundTrips) {
  for (bool coherent : {false, true})
    for (auto wo : {gnss::Wipeoff::kNone, gnss::Wipeoff::kPredicted, gnss::Wipeoff::kObserved, gnss::Wipeoff::kOwnDecisions})
      for (uint8_t lli = 0; lli <= 9; ++lli) {
        auto m = sample_obs();
        m.epoch.sats[0].signals[0].tracking = gnss::TrackingFlags{coherent, wo};
        m.epoch.sats[0].signals[0].lli = lli;
        auto w = to_wire_v2(m);
        ASSERT_TRUE(w.ok()) << w.error().message();
        auto d = from_wire(*w->get());
        ASSERT_TRUE(d.ok()) << d.error.message();
        const auto& a = d.value->epoch.sats[0].signals[0];
        EXPECT_EQ(a.tracking, (gnss::TrackingFlags{coherent, wo})) << coherent << " " << gnss::to_string(wo);
        EXPECT_EQ(a.lli, lli);
      }
}

// v1 carries everything but the tracking flags; the loss-of-lock and half-cycle flags (lli)
// cross both versions. A v1 sample decodes as a v2 sample of the same message without flags.
TEST(ProtoObservationV2, V1DropsOnlyTrackingFlags) {
  const auto m = sample_obs_flags();
  auto w1 = to_wire(m);
  ASSERT_TRUE(w1.ok()) << w1.error().message();
  auto d1 = from_wire(*w1->get());
  ASSERT_TRUE(d1.ok()) << d1.error.message();
  expect_same_signals(m.epoch, d1.value->epoch, false);
  EXPECT_TRUE(d1.value->epoch.sats[0].signals[0].loss_of_lock());
  EXPECT_FALSE(d1.value->epoch.sats[0].signals[0].half_cycle_resolved());
  // v1 -> domain -> v2 -> domain: the same as v1 -> domain.
  auto w2 = to_wire_v2(*d1.value);
  ASSERT_TRUE(w2.ok()) << w2.error().message();
  auto d2 = from_wire(*w2->get());
  ASSERT_TRUE(d2.ok()) << d2.error.message();
  expect_same_signals(d1.value->epoch, d2.value->epoch, true);
  // v2 -> domain -> v1 -> domain: the flags drop, nothing else changes.
  auto w3 = to_wire_v2(m);
  ASSERT_TRUE(w3.ok());
  auto d3 = from_wire(*w3->get());
  ASSERT_TRUE(d3.ok());
  auto w4 = to_wire(*d3.value);
  ASSERT_TRUE(w4.ok());
  auto d4 = from_wire(*w4->get());
  ASSERT_TRUE(d4.ok());
  expect_same_signals(m.epoch, d4.value->epoch, false);
}

TEST(ProtoObservationV2, RejectsBadTrackingOctet) {
  auto w = to_wire_v2(sample_obs_flags());
  ASSERT_TRUE(w.ok());
  ldrn_v2_ObservationEpoch e = *w->get();
  std::vector<ldrn_v2_SignalObs> o(w->obs);
  e.obs._buffer = o.data();
  o[0].tracking = 0x08;  // a bit above the wipeoff field
  auto d = from_wire(e);
  EXPECT_EQ(d.reason, RejectReason::kBadEnum);
  EXPECT_NE(d.error.message().find("obs[0].tracking"), std::string::npos) << d.error.message();
  o[0].tracking = 0x01;
  o[0].present = 0x40;  // unknown presence bit
  EXPECT_EQ(from_wire(e).reason, RejectReason::kOutOfRange);
  o[0].present = 0x1F;  // flags without their presence bit
  d = from_wire(e);
  EXPECT_EQ(d.reason, RejectReason::kOutOfRange);
  EXPECT_NE(d.error.message().find("obs[0].tracking"), std::string::npos) << d.error.message();
  o[0].tracking = 0;
  EXPECT_TRUE(from_wire(e).ok());
}

// A v1 sample with v2's presence bit 5 (a publisher that mixed the versions) is refused.
TEST(ProtoObservationV2, V1RefusesTrackingPresenceBit) {
  auto w = to_wire(sample_obs());
  ASSERT_TRUE(w.ok());
  ldrn_v1_ObservationEpoch e = *w->get();
  std::vector<ldrn_v1_SignalObs> o(w->obs);
  e.obs._buffer = o.data();
  o[0].present |= 0x20;
  EXPECT_EQ(from_wire(e).reason, RejectReason::kOutOfRange);
}

// C/N0 values as the RINEX reader gives them (3 decimals, mantissa / 1000) arrive bit for bit,
// though the wire carries a float (float(39.781) < 39.781).
TEST(ProtoObservation, RinexCn0CrossesExactly) {
  for (const int64_t milli : {39781, 41531, 35100, 45250, 0, 99999, 12345, 57003}) {
    auto m = sample_obs();
    const double cn0 = static_cast<double>(milli) / 1e3;  // as rinex::parse_fixed computes "39.781"
    m.epoch.sats[0].signals[0].cn0_dbhz = cn0;
    auto w = to_wire(m);
    ASSERT_TRUE(w.ok()) << w.error().message();
    auto d = from_wire(*w->get());
    ASSERT_TRUE(d.ok()) << d.error.message();
    EXPECT_EQ(*d.value->epoch.sats[0].signals[0].cn0_dbhz, cn0) << milli;
  }
}

// Each bad field of an observation epoch is rejected with its reason and named.
TEST(ProtoObservation, RejectsEachBadField) {
  struct Case {
    const char* name;
    void (*mutate)(ldrn_v1_ObservationEpoch&, ldrn_v1_SignalObs&);
    RejectReason reason;
    const char* where;
  };
  const Case cases[] = {
      {"empty id", [](auto& e, auto&) { e.source_id[0] = 0; }, RejectReason::kBadId, "source_id"},
      {"unterminated id", [](auto& e, auto&) { std::memset(e.source_id, 'A', 32); }, RejectReason::kBadId, "source_id"},
      {"bad id char", [](auto& e, auto&) { e.source_id[0] = ' '; }, RejectReason::kBadId, "source_id"},
      {"bad kind", [](auto& e, auto&) { poke(e.source_kind, 7); }, RejectReason::kBadEnum, "source_kind"},
      {"bad tow", [](auto& e, auto&) { e.time.tow_ns = -5; }, RejectReason::kBadTime, "time"},
      {"bad flag", [](auto& e, auto&) { e.epoch_flag = 9; }, RejectReason::kBadEnum, "epoch_flag"},
      {"nan clock", [](auto& e, auto&) { e.rx_clock_offset_s = kNaN; }, RejectReason::kNonFinite, "rx_clock_offset_s"},
      {"bad system", [](auto&, auto& o) { o.sig.sys = 99; }, RejectReason::kBadEnum, "obs[0]"},
      {"bad prn", [](auto&, auto& o) { o.prn = 40; }, RejectReason::kOutOfRange, "obs[0].prn"},
      {"bad band", [](auto&, auto& o) { o.sig.band = 'x'; }, RejectReason::kBadEnum, "obs[0].sig"},
      {"bad attr", [](auto&, auto& o) { o.sig.attr = '1'; }, RejectReason::kBadEnum, "obs[0].sig"},
      {"nan pr", [](auto&, auto& o) { o.pseudorange_m = kNaN; }, RejectReason::kNonFinite, "obs[0].pseudorange_m"},
      {"inf cp", [](auto&, auto& o) { o.carrier_cyc = INFINITY; }, RejectReason::kNonFinite, "obs[0].carrier_cyc"},
      {"huge pr", [](auto&, auto& o) { o.pseudorange_m = 5e8; }, RejectReason::kOutOfRange, "obs[0].pseudorange_m"},
      {"huge doppler", [](auto&, auto& o) { o.doppler_hz = 2e5; }, RejectReason::kOutOfRange, "obs[0].doppler_hz"},
      {"cn0", [](auto&, auto& o) { o.cn0_dbhz = 120.f; }, RejectReason::kOutOfRange, "obs[0].cn0_dbhz"},
      {"nan cn0", [](auto&, auto& o) { o.cn0_dbhz = NAN; }, RejectReason::kNonFinite, "obs[0].cn0_dbhz"},
      {"lock", [](auto&, auto& o) { o.lock_stat = 1.5f; }, RejectReason::kOutOfRange, "obs[0].lock_stat"},
      {"present bits", [](auto&, auto& o) { o.present = 0x40; }, RejectReason::kOutOfRange, "obs[0].present"},
      {"too long", [](auto& e, auto&) { e.obs._length = 600; }, RejectReason::kBadLength, "obs"},
  };
  for (const auto& c : cases) {
    auto w = to_wire(sample_obs());
    ASSERT_TRUE(w.ok());
    ldrn_v1_ObservationEpoch e = *w->get();
    std::vector<ldrn_v1_SignalObs> obs(w->obs);
    e.obs._buffer = obs.data();
    c.mutate(e, obs[0]);
    auto d = from_wire(e);
    ASSERT_FALSE(d.ok()) << c.name;
    EXPECT_EQ(d.reason, c.reason) << c.name << ": " << d.error.message();
    EXPECT_NE(d.error.where.find(c.where), std::string::npos) << c.name << ": " << d.error.where;
  }
}

TEST(ProtoObservation, RejectsDuplicateSignalAndNanOnWrite) {
  auto m = sample_obs();
  m.epoch.sats.push_back(m.epoch.sats[0]);
  auto w = to_wire(m);
  ASSERT_FALSE(w.ok());
  RejectReason r{};
  EXPECT_FALSE(validate(m, &r).ok());
  EXPECT_EQ(r, RejectReason::kDuplicateSignal);

  auto n = sample_obs();
  n.epoch.sats[0].signals[0].doppler_hz = kNaN;
  EXPECT_FALSE(validate(n, &r).ok());
  EXPECT_EQ(r, RejectReason::kNonFinite);
  auto l = sample_obs();
  l.source_id = std::string(40, 'a');
  EXPECT_FALSE(validate(l, &r).ok());
  EXPECT_EQ(r, RejectReason::kBadId);
}

TEST(ProtoStationInfo, RoundTripAndRejects) {
  StationInfoMsg s;
  s.station_id = "base1";
  s.name = "Nagoya roof";
  s.arp_ecef_m = {-3817680.727, 3562839.5216, 3650159.2407};
  s.antenna_type = "TRM59800.00     NONE";
  s.receiver_type = "SEPT MOSAIC-X5";
  s.signals = {gnss::signals::kGpsL1CA, gnss::signals::kGalE1C};
  auto w = to_wire(s);
  ASSERT_TRUE(w.ok()) << w.error().message();
  auto d = from_wire(*w->get());
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.value->name, s.name);
  EXPECT_EQ(d.value->antenna_type, s.antenna_type);
  EXPECT_EQ(d.value->signals, s.signals);
  EXPECT_DOUBLE_EQ(d.value->arp_ecef_m.x(), s.arp_ecef_m.x());
  auto bad = s;
  bad.arp_ecef_m = {0, 0, 0};
  EXPECT_FALSE(to_wire(bad).ok());
  bad = s;
  bad.arp_ecef_m.x() = kNaN;
  EXPECT_FALSE(to_wire(bad).ok());
  bad = s;
  bad.proto_version = 2;
  EXPECT_FALSE(to_wire(bad).ok());
  bad = s;
  bad.name = std::string(80, 'n');
  EXPECT_FALSE(to_wire(bad).ok());
}

nav::KeplerEph sample_kepler(gnss::System sys) {
  nav::KeplerEph k;
  k.sat = {sys, 7};
  k.toc = k.toe = GpsTime::from_week_tow(2320, 115200);
  k.sqrt_a_sqrtm = 5153.6;
  k.e = 0.01;
  k.i0_rad = 0.95;
  k.af0_s = 1e-5;
  k.iode = 77;
  k.week = 2320;
  k.data_sources = sys == gnss::System::Galileo ? nav::kGalSrcInavE1B : 0;
  return k;
}

TEST(ProtoEphemeris, RoundTripKinds) {
  for (auto sys : {gnss::System::Gps, gnss::System::Galileo}) {
    EphemerisMsg m{"STA1", sample_kepler(sys)};
    auto w = to_wire(m);
    ASSERT_TRUE(w.ok()) << w.error().message();
    EXPECT_EQ(w->msg.kind, sys == gnss::System::Gps ? ldrn_v1_EPH_GPS_LNAV : ldrn_v1_EPH_GAL_INAV);
    auto d = from_wire(*w->get());
    ASSERT_TRUE(d.ok()) << d.error.message();
    const auto& k = std::get<nav::KeplerEph>(d.value->eph);
    EXPECT_EQ(k.sat, m.source_id == "" ? gnss::SatId{} : std::get<nav::KeplerEph>(m.eph).sat);
    EXPECT_EQ(k.iode, 77);
    EXPECT_DOUBLE_EQ(k.sqrt_a_sqrtm, 5153.6);
    EXPECT_EQ(gps_ns(k.toe), gps_ns(std::get<nav::KeplerEph>(m.eph).toe));
  }
  nav::SbasGeoEph s;
  s.sat = {gnss::System::Sbas, 129};
  s.t0 = GpsTime::from_week_tow(2320, 115200);
  s.r_ecef_m = {-3.0e7, 2.8e7, 1e5};
  auto w = to_wire(EphemerisMsg{"STA1", s});
  ASSERT_TRUE(w.ok()) << w.error().message();
  auto d = from_wire(*w->get());
  ASSERT_TRUE(d.ok());
  EXPECT_DOUBLE_EQ(std::get<nav::SbasGeoEph>(d.value->eph).r_ecef_m.x(), -3.0e7);
}

TEST(ProtoEphemeris, Rejects) {
  auto k = sample_kepler(gnss::System::Gps);
  k.e = kNaN;
  EXPECT_FALSE(to_wire(EphemerisMsg{"S", k}).ok());
  k = sample_kepler(gnss::System::Gps);
  k.sqrt_a_sqrtm = 10;
  EXPECT_FALSE(to_wire(EphemerisMsg{"S", k}).ok());
  auto w = to_wire(EphemerisMsg{"S", sample_kepler(gnss::System::Gps)});
  ASSERT_TRUE(w.ok());
  ldrn_v1_Ephemeris e = *w->get();
  e.kind = ldrn_v1_EPH_GAL_INAV;
  EXPECT_EQ(from_wire(e).reason, RejectReason::kBadEnum);
  e = *w->get();
  e.kepler._length = 0;
  EXPECT_EQ(from_wire(e).reason, RejectReason::kBadLength);
}

TEST(ProtoBitStream, RoundTripAndRejects) {
  nav::SymbolStreamFields f;
  f.sat = {gnss::System::Gps, 3};
  f.sig = gnss::signals::kGpsL1CA;
  f.t_first = GpsTime::from_week_tow(2320, 116400);
  f.symbol_period_ns = 20'000'000;
  for (int i = 0; i < 301; ++i) f.symbols.push_back(static_cast<uint8_t>((i * 7 + 3) % 5 < 2));
  f.kind = nav::SymbolKind::kFused;
  f.validity = nav::GpsInterval{f.t_first, f.t_first + 6.02};
  const BitStreamMsg b{"fused", *nav::SymbolStream::make(f), {"A", "B", "C"}, 3};
  auto w = to_wire(b);
  ASSERT_TRUE(w.ok()) << w.error().message();
  EXPECT_EQ(w->packed.size(), 38u);
  auto d = from_wire(*w->get());
  ASSERT_TRUE(d.ok()) << d.error.message();
  EXPECT_EQ(d.value->stream, b.stream);
  EXPECT_EQ(d.value->source_id, "fused");
  EXPECT_EQ(d.value->sources, b.sources);
  EXPECT_EQ(d.value->n_agree, 3);
  // Each bad field is rejected with its reason and named.
  const auto rejected = [&](auto mutate, RejectReason why, const std::string& field) {
    ldrn_v1_BitStream e = *w->get();
    mutate(e);
    const auto r = from_wire(e);
    ASSERT_FALSE(r.ok()) << field;
    EXPECT_EQ(r.reason, why) << field;
    EXPECT_EQ(r.error.where, "BitStream(fused)." + field) << r.error.message();
  };
  rejected([](ldrn_v1_BitStream& e) { e.n_symbols = 400; }, RejectReason::kBadLength, "packed");
  rejected([](ldrn_v1_BitStream& e) { e.symbol_period_ns = 0; }, RejectReason::kOutOfRange, "symbol_period_ns");
  rejected([](ldrn_v1_BitStream& e) { e.symbol_period_ns = 1'000'000'001u; }, RejectReason::kOutOfRange, "symbol_period_ns");
  rejected([](ldrn_v1_BitStream& e) { e.kind = static_cast<ldrn_v1_BitKind>(3); }, RejectReason::kBadEnum, "kind");
  rejected([](ldrn_v1_BitStream& e) { e.valid_to.week = 2319; }, RejectReason::kBadTime, "valid_to");
  rejected([](ldrn_v1_BitStream& e) { e.t_first.tow_ns = -1; }, RejectReason::kBadTime, "t_first");
  rejected([](ldrn_v1_BitStream& e) { e.prn = 0; }, RejectReason::kOutOfRange, "prn");
}

TEST(ProtoSolution, RoundTripAndRejects) {
  SolutionMsg s;
  s.rover_id = "rover1";
  s.time = GpsTime::from_week_tow(2320, 116400);
  s.r_ecef_m = {-3817680.0, 3562839.0, 3650159.0};
  s.cov_r_m2 << 1e-4, 2e-5, 3e-5, 2e-5, 2e-4, 1e-5, 3e-5, 1e-5, 3e-4;
  s.fix = FixKind::kFixed;
  s.n_dd = 14;
  s.n_sats = 9;
  s.test_statistic = 0.8;
  s.ratio = 12;
  s.age_of_data_s = 0.2;
  s.reference_station = "base1";
  auto w = to_wire(s);
  ASSERT_TRUE(w.ok()) << w.error().message();
  auto d = from_wire(*w->get());
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(d.value->cov_r_m2.isApprox(s.cov_r_m2));
  EXPECT_EQ(d.value->fix, FixKind::kFixed);
  EXPECT_EQ(d.value->reference_station, "base1");
  auto b = s;
  b.age_of_data_s = kNaN;
  EXPECT_FALSE(to_wire(b).ok());
  b = s;
  b.cov_r_m2(0, 0) = -1;
  EXPECT_FALSE(to_wire(b).ok());
  b = s;
  b.r_ecef_m = {1, 2, 3};
  EXPECT_FALSE(to_wire(b).ok());
}

TEST(ProtoRequest, RoundTripAndRejects) {
  StationRequestMsg r;
  r.rover_id = "rv";
  r.seq = 3;
  r.r_ecef_m = {-3817680.0, 3562839.0, 3650159.0};
  auto w = to_wire(r);
  ASSERT_TRUE(w.ok()) << w.error().message();
  EXPECT_TRUE(from_wire(*w->get()).ok());
  r.mode = RequestMode::kStation;
  r.station_id = "";
  EXPECT_FALSE(to_wire(r).ok());
  r.station_id = "base1";
  EXPECT_TRUE(to_wire(r).ok());

  StationAssignmentMsg a;
  a.rover_id = "rv";
  a.candidates = {{"base1", 12.5, {-3817680.0, 3562839.0, 3650159.0}}};
  auto wa = to_wire(a);
  ASSERT_TRUE(wa.ok()) << wa.error().message();
  auto da = from_wire(*wa->get());
  ASSERT_TRUE(da.ok());
  EXPECT_EQ(da.value->candidates[0].station_id, "base1");
  a.candidates[0].distance_m = kNaN;
  EXPECT_FALSE(to_wire(a).ok());
}

TEST(ProtoHeartbeat, RoundTrip) {
  HeartbeatMsg h;
  h.node_id = "srv";
  h.kind = SourceKind::kServer;
  h.seq = 9;
  h.last_data_time = GpsTime::from_week_tow(2320, 1);
  h.detail = "ok";
  auto w = to_wire(h);
  ASSERT_TRUE(w.ok());
  auto d = from_wire(*w->get());
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.value->detail, "ok");
  EXPECT_TRUE(d.value->last_data_time.has_value());
  ldrn_v1_Heartbeat e = *w->get();
  poke(e.health, 5);
  EXPECT_EQ(from_wire(e).reason, RejectReason::kBadEnum);
}

}  // namespace
}  // namespace ldrn::proto
