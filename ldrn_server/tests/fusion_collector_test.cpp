#include "ldrn_server/aggregate/fusion_collector.hpp"

#include <gtest/gtest.h>

namespace ldrn::server {
namespace {

constexpr int64_t kMs = 1'000'000;

proto::BitStreamMsg span(const std::string& src, double tow, nav::SymbolKind kind = nav::SymbolKind::kObserved,
                         size_t flip = 0) {
  nav::SymbolStreamFields f;
  f.sat = {gnss::System::Sbas, 131};
  f.sig = gnss::signals::kSbasL1;
  f.t_first = gnss::GpsTime::from_week_tow(2320, tow);
  f.symbol_period_ns = 2'000'000;
  f.symbols = std::vector<uint8_t>(50, 1);
  for (size_t i = 0; i < flip; ++i) f.symbols[i] = 0;  // the first `flip` symbols demodulated wrong
  f.kind = kind;
  f.validity = nav::GpsInterval{f.t_first, f.t_first + 0.1};
  return proto::BitStreamMsg{src, *nav::SymbolStream::make(std::move(f)), {src}, 1};
}

TEST(FusionCollector, VotesAsSoonAsEveryRegularStationHasSent) {
  FusionCollector c({.window_ms = 1000, .expect_recent_s = 10});
  // For the first window_ms of a signal nobody is known to be missing: spans wait the window.
  c.add(span("A", 100.0), 0);
  c.add(span("B", 100.0), 30 * kMs);
  c.add(span("A", 100.1), 100 * kMs);  // B has sent before: still waits (hold-off)
  c.add(span("C", 100.0), 600 * kMs);  // C starts late
  EXPECT_TRUE(c.take_due(999 * kMs).empty());
  auto d = c.take_due(1000 * kMs);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].size(), 3u);
  EXPECT_EQ(c.closed_complete() + c.closed_by_window(), 1u);  // at 1000 ms both rules hold
  const uint64_t complete0 = c.closed_complete();
  // After the hold-off: A, B and C are regular; span 100.1 is due the moment B's and C's arrive,
  // before its window (it started at 100 ms) ends.
  c.add(span("B", 100.1), 1020 * kMs);
  EXPECT_TRUE(c.take_due(1030 * kMs).empty());
  c.add(span("C", 100.1), 1040 * kMs);
  d = c.take_due(1040 * kMs);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].size(), 3u);
  EXPECT_EQ(d[0][0].source_id, "A");  // arrival order kept
  EXPECT_EQ(c.closed_complete(), complete0 + 1);
  // The next span: due when the third arrives.
  c.add(span("C", 100.2), 1100 * kMs);
  c.add(span("A", 100.2), 1110 * kMs);
  EXPECT_TRUE(c.take_due(1115 * kMs).empty());
  c.add(span("B", 100.2), 1120 * kMs);
  EXPECT_EQ(c.take_due(1120 * kMs).size(), 1u);
  EXPECT_EQ(c.closed_complete(), complete0 + 2);
  EXPECT_EQ(c.pending(), 0u);
}

TEST(FusionCollector, AStreamOfAVotedSpanIsLateNotVotedAgainAndItsStationIsWaitedForNext) {
  FusionCollector c({.window_ms = 500, .expect_recent_s = 10});
  c.add(span("A", 100.0), 0);
  c.add(span("B", 100.0), 10 * kMs);
  ASSERT_EQ(c.take_due(500 * kMs).size(), 1u);
  c.add(span("A", 100.1), 600 * kMs);
  c.add(span("B", 100.1), 610 * kMs);
  ASSERT_EQ(c.take_due(610 * kMs).size(), 1u);  // complete: A and B are the regular ones
  // C appears, its first stream for a span already voted: dropped and counted.
  EXPECT_FALSE(c.add(span("C", 100.1), 650 * kMs));
  EXPECT_EQ(c.late(), 1u);
  EXPECT_EQ(c.pending(), 0u);
  EXPECT_TRUE(c.take_due(2000 * kMs).empty());
  // From now on the spans wait for C too.
  c.add(span("A", 100.2), 2100 * kMs);
  c.add(span("B", 100.2), 2110 * kMs);
  EXPECT_TRUE(c.take_due(2110 * kMs).empty());
  EXPECT_TRUE(c.add(span("C", 100.2), 2150 * kMs));
  auto d = c.take_due(2150 * kMs);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].size(), 3u);
}

TEST(FusionCollector, AStationThatStopsIsWaitedForOnlyUntilTheWindowThenForgotten) {
  FusionCollector c({.window_ms = 500, .expect_recent_s = 2});
  c.add(span("A", 100.0), 0);
  c.add(span("B", 100.0), 10 * kMs);
  ASSERT_EQ(c.take_due(500 * kMs).size(), 1u);
  // B stops tracking the satellite: A's spans wait the window while B is still regular ...
  c.add(span("A", 100.1), 600 * kMs);
  EXPECT_TRUE(c.take_due(1000 * kMs).empty());
  ASSERT_EQ(c.take_due(1100 * kMs).size(), 1u);
  // ... and once B has not been heard for expect_recent_s, A's span is complete on arrival.
  c.add(span("A", 100.2), 2100 * kMs);
  EXPECT_EQ(c.take_due(2100 * kMs).size(), 1u);
  EXPECT_EQ(c.closed_complete(), 2u);   // the first span (hold-off over at 500 ms) and this one
  EXPECT_EQ(c.closed_by_window(), 1u);  // the span B did not send
}

TEST(FusionCollector, SpansOfOtherSatellitesOrKindsAreSeparate) {
  FusionCollector c({.window_ms = 1000, .expect_recent_s = 10});
  auto p = span("A", 100.0);
  c.add(span("A", 100.0), 0);
  ASSERT_EQ(c.take_due(1000 * kMs).size(), 1u);
  // A predicted stream of the same span from B: B is not regular for A's observed spans, and the
  // predicted signal is in its hold-off.
  nav::SymbolStreamFields f{p.stream.sat(), p.stream.sig(), p.stream.t_first(), p.stream.symbol_period_ns(),
                            p.stream.symbols(), nav::SymbolKind::kPredicted, p.stream.validity()};
  EXPECT_TRUE(c.add(proto::BitStreamMsg{"B", *nav::SymbolStream::make(std::move(f)), {"B"}, 1}, 1100 * kMs));
  c.add(span("A", 100.1), 1100 * kMs);
  auto d = c.take_due(1100 * kMs);
  ASSERT_EQ(d.size(), 1u);  // A's observed span; B's predicted one waits
  EXPECT_EQ(d[0][0].source_id, "A");
  EXPECT_EQ(c.pending(), 1u);
}

TEST(FusionCollector, AnObservedSpanIsVotedOnceTheQuorumAgreesWithoutWaitingForTheSlowest) {
  FusionCollector c({.window_ms = 1000, .expect_recent_s = 10, .observed_quorum = 3});
  // Five regular stations (after the hold-off).
  for (const char* st : {"A", "B", "C", "D", "E"}) c.add(span(st, 100.0), 0);
  ASSERT_EQ(c.take_due(1000 * kMs).size(), 1u);
  // Span 100.1: A, B agree; not yet a quorum.
  c.add(span("A", 100.1), 1010 * kMs);
  c.add(span("B", 100.1), 1012 * kMs);
  EXPECT_TRUE(c.take_due(1013 * kMs).empty());
  // C agrees: due now, D and E not waited for.
  c.add(span("C", 100.1), 1015 * kMs);
  auto d = c.take_due(1015 * kMs);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].size(), 3u);
  EXPECT_EQ(c.closed_by_quorum(), 1u);
  // D's stream is late but compared with the vote: it demodulated 4 symbols wrong; E agrees.
  EXPECT_FALSE(c.add(span("D", 100.1, nav::SymbolKind::kObserved, 4), 1040 * kMs));
  EXPECT_FALSE(c.add(span("E", 100.1), 1050 * kMs));
  EXPECT_EQ(c.late(), 2u);
  EXPECT_EQ(c.late_disagreeing_symbols().at("D"), 4u);
  EXPECT_EQ(c.late_disagreeing_symbols().at("E"), 0u);
  // Span 100.2: the first three disagree (B flipped one): no early vote; due when all five sent.
  c.add(span("A", 100.2), 1110 * kMs);
  c.add(span("B", 100.2, nav::SymbolKind::kObserved, 1), 1111 * kMs);
  c.add(span("C", 100.2), 1112 * kMs);
  c.add(span("D", 100.2), 1113 * kMs);
  EXPECT_TRUE(c.take_due(1113 * kMs).empty());
  c.add(span("E", 100.2), 1114 * kMs);
  d = c.take_due(1114 * kMs);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].size(), 5u);
  EXPECT_EQ(c.closed_by_quorum(), 1u);
}

TEST(FusionCollector, PredictedSpansIgnoreTheQuorum) {
  FusionCollector c({.window_ms = 1000, .expect_recent_s = 10, .observed_quorum = 2});
  const auto kP = nav::SymbolKind::kPredicted;
  for (const char* st : {"A", "B", "C"}) c.add(span(st, 100.0, kP), 0);
  ASSERT_EQ(c.take_due(1000 * kMs).size(), 1u);
  c.add(span("A", 100.1, kP), 1010 * kMs);
  c.add(span("B", 100.1, kP), 1011 * kMs);
  EXPECT_TRUE(c.take_due(1012 * kMs).empty());  // waits for C (rule (a))
  c.add(span("C", 100.1, kP), 1013 * kMs);
  EXPECT_EQ(c.take_due(1013 * kMs).size(), 1u);
  EXPECT_EQ(c.closed_by_quorum(), 0u);
}

}  // namespace
}  // namespace ldrn::server
