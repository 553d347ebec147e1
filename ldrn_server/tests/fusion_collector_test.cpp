#include "ldrn_server/aggregate/fusion_collector.hpp"

#include <gtest/gtest.h>

namespace ldrn::server {
namespace {

constexpr int64_t kMs = 1'000'000;

proto::BitStreamMsg span(const std::string& src, double tow) {
  nav::SymbolStreamFields f;
  f.sat = {gnss::System::Sbas, 131};
  f.sig = gnss::signals::kSbasL1;
  f.t_first = gnss::GpsTime::from_week_tow(2320, tow);
  f.symbol_period_ns = 2'000'000;
  f.symbols = std::vector<uint8_t>(50, 1);
  f.kind = nav::SymbolKind::kObserved;
  f.validity = nav::GpsInterval{f.t_first, f.t_first + 0.1};
  return proto::BitStreamMsg{src, *nav::SymbolStream::make(std::move(f)), {src}, 1};
}

TEST(FusionCollector, VotesAsSoonAsEveryRegularStationHasSent) {
  FusionCollector c({.window_ms = 1000, .expect_recent_s = 10});
  // First span: nobody is expected yet, so it waits for the window (three stations arrive).
  c.add(span("A", 100.0), 0);
  c.add(span("B", 100.0), 30 * kMs);
  c.add(span("C", 100.0), 60 * kMs);
  EXPECT_TRUE(c.take_due(999 * kMs).empty());
  auto d = c.take_due(1000 * kMs);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].size(), 3u);
  EXPECT_EQ(c.closed_by_window(), 1u);
  // Next span: A, B and C are expected; due the moment C's arrives, long before the window.
  c.add(span("B", 100.1), 1100 * kMs);
  c.add(span("A", 100.1), 1120 * kMs);
  EXPECT_TRUE(c.take_due(1130 * kMs).empty());
  c.add(span("C", 100.1), 1140 * kMs);
  d = c.take_due(1140 * kMs);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].size(), 3u);
  EXPECT_EQ(d[0][0].source_id, "B");  // arrival order kept
  EXPECT_EQ(c.closed_complete(), 1u);
  EXPECT_EQ(c.pending(), 0u);
}

TEST(FusionCollector, AStationThatStopsIsWaitedForOnlyUntilTheWindowThenForgotten) {
  FusionCollector c({.window_ms = 500, .expect_recent_s = 2});
  c.add(span("A", 100.0), 0);
  c.add(span("B", 100.0), 10 * kMs);
  ASSERT_EQ(c.take_due(500 * kMs).size(), 1u);
  // B stops tracking the satellite: A's spans wait the window while B is still "recent" ...
  c.add(span("A", 100.1), 600 * kMs);
  EXPECT_TRUE(c.take_due(1000 * kMs).empty());
  ASSERT_EQ(c.take_due(1100 * kMs).size(), 1u);
  // ... and once B has not been heard for expect_recent_s, A's span is complete on arrival.
  c.add(span("A", 100.2), 2100 * kMs);
  EXPECT_EQ(c.take_due(2100 * kMs).size(), 1u);
  EXPECT_EQ(c.closed_complete(), 1u);
  EXPECT_EQ(c.closed_by_window(), 2u);
}

TEST(FusionCollector, SpansOfOtherSatellitesOrKindsAreSeparate) {
  FusionCollector c({.window_ms = 1000, .expect_recent_s = 10});
  auto p = span("A", 100.0);
  c.add(span("A", 100.0), 0);
  ASSERT_EQ(c.take_due(1000 * kMs).size(), 1u);
  // A predicted stream of the same span from B: not expected by A's observed spans.
  nav::SymbolStreamFields f{p.stream.sat(), p.stream.sig(), p.stream.t_first(), p.stream.symbol_period_ns(),
                            p.stream.symbols(), nav::SymbolKind::kPredicted, p.stream.validity()};
  c.add(proto::BitStreamMsg{"B", *nav::SymbolStream::make(std::move(f)), {"B"}, 1}, 1100 * kMs);
  c.add(span("A", 100.1), 1100 * kMs);
  auto d = c.take_due(1100 * kMs);
  ASSERT_EQ(d.size(), 1u);  // A's observed span (only A expected); B's predicted one waits
  EXPECT_EQ(d[0][0].source_id, "A");
  EXPECT_EQ(c.pending(), 1u);
}

}  // namespace
}  // namespace ldrn::server
