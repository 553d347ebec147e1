#include <gtest/gtest.h>

#include "ldrn_server/aggregate/aggregate.hpp"

namespace ldrn::server {
namespace {

constexpr int64_t kS = 1'000'000'000;

proto::ObservationMsg ep(const std::string& st, double tow) {
  proto::ObservationMsg m;
  m.source_id = st;
  m.epoch.time = gnss::GpsTime::from_week_tow(2320, tow);
  return m;
}

TEST(AgeOfData, ZeroAgeReleasesAtOnce) {
  AgeOfDataQueue q(0.0);
  q.push(ep("A", 100), 10 * kS);
  auto d = q.pop_due(10 * kS);
  ASSERT_EQ(d.size(), 1u);
}

TEST(AgeOfData, HoldsUntilNetworkTimeReachesTPlusAge) {
  AgeOfDataQueue q(0.5);
  // 1 Hz data in real time.
  q.push(ep("A", 100), 10 * kS);
  EXPECT_TRUE(q.pop_due(10 * kS).empty());
  q.push(ep("A", 101), 11 * kS);
  auto d = q.pop_due(11 * kS);  // 100 <= 101 - 0.5
  ASSERT_EQ(d.size(), 1u);
  EXPECT_DOUBLE_EQ(d[0].epoch.time.tow_s(), 100);
  EXPECT_TRUE(q.pop_due(11 * kS + kS / 4).empty());   // network time 101.25 < 101.5
  auto d2 = q.pop_due(11 * kS + 6 * kS / 10);          // extrapolated 101.6 >= 101.5
  ASSERT_EQ(d2.size(), 1u);
  EXPECT_DOUBLE_EQ(d2[0].epoch.time.tow_s(), 101);
}

TEST(AgeOfData, TimeOrderPerStation) {
  AgeOfDataQueue q(0.0);
  q.push(ep("A", 100), 1 * kS);
  q.push(ep("B", 100), 1 * kS);
  q.push(ep("A", 101), 2 * kS);
  auto d = q.pop_due(2 * kS);
  ASSERT_EQ(d.size(), 3u);
}

TEST(Registry, NearestSkipsSilentAndUnknown) {
  Registry r;
  proto::StationInfoMsg a, b, c;
  a.station_id = "A", a.arp_ecef_m = {6.4e6, 0, 0};
  b.station_id = "B", b.arp_ecef_m = {6.4e6, 1000, 0};
  c.station_id = "C", c.arp_ecef_m = {6.4e6, 10, 0};
  r.on_info(a), r.on_info(b), r.on_info(c);
  r.on_epoch(ep("A", 1), 10 * kS);
  r.on_epoch(ep("B", 1), 10 * kS);
  r.on_epoch(ep("C", 1), 5 * kS);  // silent
  auto n = r.nearest({6.4e6, 900, 0}, 10 * kS, kS, 16);
  ASSERT_EQ(n.size(), 2u);
  EXPECT_EQ(n[0].station_id, "B");
  EXPECT_EQ(n[1].station_id, "A");
  EXPECT_NEAR(n[0].distance_m, 100, 1e-6);
  EXPECT_FALSE(r.known("D"));
}

proto::BitStreamMsg bits(const std::string& src, std::vector<uint8_t> s, double valid_from_s = 0, double valid_to_s = 6) {
  nav::SymbolStreamFields f;
  f.sat = {gnss::System::Gps, 5};
  f.sig = gnss::signals::kGpsL1CA;
  f.t_first = gnss::GpsTime::from_week_tow(2320, 6);
  f.symbol_period_ns = 20'000'000;
  f.symbols = std::move(s);
  f.kind = nav::SymbolKind::kPredicted;
  f.validity = nav::GpsInterval{f.t_first + valid_from_s, f.t_first + valid_to_s};
  return proto::BitStreamMsg{src, *nav::SymbolStream::make(std::move(f)), {src}, 1};
}

TEST(BitFusion, MajorityMakesOneBadStationHarmless) {
  const std::vector<uint8_t> truth = {1, 0, 1, 1, 0, 0, 1, 0};
  auto bad = truth;
  bad[2] ^= 1u, bad[5] ^= 1u;
  auto f = fuse_bits({bits("A", truth), bits("B", bad), bits("C", truth)}, "srv");
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->stream.symbols(), truth);
  EXPECT_EQ(f->n_agree, 2);
  EXPECT_EQ(f->stream.kind(), nav::SymbolKind::kFused);
  EXPECT_EQ(f->source_id, "srv");
  EXPECT_EQ(f->sources, (std::vector<std::string>{"A", "B", "C"}));
  EXPECT_EQ(f->stream.t_first(), gnss::GpsTime::from_week_tow(2320, 6));
  EXPECT_EQ(f->stream.validity(), bits("A", truth).stream.validity());
  FusionReport rep;
  ASSERT_TRUE(fuse_bits({bits("A", truth), bits("B", bad), bits("C", truth)}, "srv", &rep).ok());
  EXPECT_EQ(rep.symbols, truth.size());
  EXPECT_EQ(rep.disagreeing_symbols, 2u);
  EXPECT_EQ(rep.tied_symbols, 0u);
  EXPECT_EQ(rep.outvoted.at("B"), 2u);
  EXPECT_EQ(rep.outvoted.at("A"), 0u);
  // Two streams that differ: a tie, the first stream's symbol is kept; nobody is outvoted.
  ASSERT_TRUE(fuse_bits({bits("B", bad), bits("A", truth)}, "srv", &rep).ok());
  EXPECT_EQ(rep.tied_symbols, 2u);
  EXPECT_EQ(rep.outvoted.at("A"), 0u);
  EXPECT_EQ(rep.outvoted.at("B"), 0u);
  // Two bad of four at one symbol (a tie) and three against one at another.
  auto bad2 = truth;
  bad2[2] ^= 1u, bad2[6] ^= 1u;
  auto bad3 = truth;
  bad3[6] ^= 1u;
  ASSERT_TRUE(fuse_bits({bits("A", truth), bits("B", bad), bits("C", bad2), bits("D", bad3)}, "srv", &rep).ok());
  EXPECT_EQ(rep.tied_symbols, 2u);         // symbols 2 (B, C against A, D) and 6 (C, D against A, B)
  EXPECT_EQ(rep.outvoted.at("B"), 1u);     // symbol 5: three against B
  EXPECT_EQ(rep.outvoted.at("A"), 0u);
  FusionStats st;
  st.add(rep, 4);
  st.add(rep, 4);
  EXPECT_EQ(st.fused_streams, 2u);
  EXPECT_EQ(st.input_streams, 8u);
  EXPECT_EQ(st.outvoted.at("B"), 2u);
  auto mismatch = bits("D", {1, 0});
  EXPECT_FALSE(fuse_bits({bits("A", truth), mismatch}, "srv").ok());
  EXPECT_FALSE(fuse_bits({}, "srv").ok());
}

TEST(BitFusion, WindowIsTheIntersectionOfTheInputs) {
  const std::vector<uint8_t> s = {1, 0, 1, 1};
  auto f = fuse_bits({bits("A", s, 0, 6), bits("B", s, 1, 5), bits("C", s, 2, 9)}, "srv");
  ASSERT_TRUE(f.ok());
  const gnss::GpsTime t0 = gnss::GpsTime::from_week_tow(2320, 6);
  EXPECT_EQ(f->stream.validity(), (nav::GpsInterval{t0 + 2.0, t0 + 5.0}));
  EXPECT_FALSE(f->stream.symbol_at(t0 + 0.03));  // symbol 1: before the fused window
  // Windows that do not meet: an empty window at the latest start, no symbol usable.
  auto g = fuse_bits({bits("A", s, 0, 1), bits("B", s, 2, 3)}, "srv");
  ASSERT_TRUE(g.ok());
  EXPECT_TRUE(g->stream.validity().empty());
  EXPECT_EQ(g->stream.validity().begin, t0 + 2.0);
}

}  // namespace
}  // namespace ldrn::server
