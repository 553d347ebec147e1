// RinexReplaySource on the bundled RTKLIB static pair (tests/data/matrtklib_static/base.obs:
// 180 epochs at 1 s, 2024-06-24 08:20:00 .. 08:22:59 GPST, Septentrio mosaic-X5).
#include "ldrn_station/frontend/rinex_replay_source.hpp"

#include <gtest/gtest.h>

#include <chrono>

namespace ldrn::station {
namespace {

const std::string kObs = "tests/data/matrtklib_static/base.obs";
const std::string kNav = "tests/data/matrtklib_static/base.nav";
constexpr double kWall0UnixS = 1.0e9;  // a fixed --sync-wall: due times are pure arithmetic

RinexReplayOptions opts() {
  RinexReplayOptions o;
  o.rinex_path = kObs;
  o.speed = 4.0;
  o.sync_wall_s = kWall0UnixS;
  return o;
}

std::unique_ptr<RinexReplaySource> open_ok(RinexReplayOptions o) {
  auto s = RinexReplaySource::open(std::move(o));
  if (!s) ADD_FAILURE() << s.error().message();
  return s ? std::move(*s) : nullptr;
}

std::vector<SourceEpoch> drain(ObservationSource& s, size_t at_most) {
  std::vector<SourceEpoch> out;
  while (out.size() < at_most) {
    auto r = s.next();
    EXPECT_TRUE(r) << (r ? "" : r.error().message());
    if (!r || !*r) break;
    out.push_back(std::move(**r));
  }
  return out;
}

double wall_offset_s(const SourceEpoch& e) {
  return std::chrono::duration<double>(e.due_wall - gnss::wall_from_unix_s(kWall0UnixS)).count();
}

TEST(RinexReplaySource, MetadataFromTheHeader) {
  auto s = open_ok(opts());
  ASSERT_TRUE(s);
  const auto& m = s->metadata();
  EXPECT_EQ(m.origin, kObs);
  EXPECT_EQ(m.marker_name, "SEPT");
  EXPECT_EQ(m.receiver_type, "SEPT MOSAIC-X5");
  ASSERT_TRUE(m.approx_arp_ecef_m);
  EXPECT_NEAR((*m.approx_arp_ecef_m)[0], -3817680.7270, 1e-4);
  EXPECT_NEAR((*m.approx_arp_ecef_m)[1], 3562839.5216, 1e-4);
  EXPECT_NEAR((*m.approx_arp_ecef_m)[2], 3650159.2407, 1e-4);
  const gnss::Signal g1c{gnss::System::Gps, '1', 'C'};
  EXPECT_NE(std::find(m.signals.begin(), m.signals.end(), g1c), m.signals.end());
}

TEST(RinexReplaySource, AllEpochsInOrderPacedBySpeed) {
  auto s = open_ok(opts());
  ASSERT_TRUE(s);
  const gnss::GpsTime t0 = s->start_time();
  const auto eps = drain(*s, 1000);
  ASSERT_EQ(eps.size(), 180u);
  for (size_t k = 0; k < eps.size(); ++k) {
    EXPECT_NEAR(eps[k].epoch.time - t0, static_cast<double>(k), 1e-6) << k;
    EXPECT_NEAR(wall_offset_s(eps[k]), static_cast<double>(k) / 4.0, 1e-6) << k;  // speed 4
    EXPECT_FALSE(eps[k].epoch.sats.empty()) << k;
  }
  // End of stream stays the end of stream.
  auto r = s->next();
  ASSERT_TRUE(r);
  EXPECT_FALSE(*r);
}

TEST(RinexReplaySource, StartSkipsBySecondsOrGpsTime) {
  auto o = opts();
  o.start = "10";
  auto s = open_ok(o);
  ASSERT_TRUE(s);
  const auto eps = drain(*s, 1000);
  ASSERT_EQ(eps.size(), 170u);
  EXPECT_EQ(eps.front().epoch.time, s->start_time());
  EXPECT_NEAR(wall_offset_s(eps.front()), 0.0, 1e-9);  // the start epoch plays at --sync-wall

  auto whole = open_ok(opts());
  ASSERT_TRUE(whole);
  o.start = "2024/06/24 08:21:00";
  auto g = open_ok(o);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->start_time() - whole->start_time(), 60.0, 1e-6);
  EXPECT_EQ(drain(*g, 1000).size(), 120u);
}

TEST(RinexReplaySource, StartErrors) {
  auto o = opts();
  o.start = "1000";
  auto late = RinexReplaySource::open(o);
  ASSERT_FALSE(late);
  EXPECT_NE(late.error().message().find("after the last epoch of " + kObs), std::string::npos)
      << late.error().message();
  o.start = "yesterday";
  auto bad = RinexReplaySource::open(o);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message().rfind("--start: ", 0), 0u) << bad.error().message();
  o.start = "";
  o.speed = 0;
  EXPECT_FALSE(RinexReplaySource::open(o));
}

TEST(RinexReplaySource, LoopWrapsWithTimesShiftedByTheSpan) {
  auto o = opts();
  o.loop = true;
  o.start = "170";  // the first pass is short; later passes start at the file start
  auto s = open_ok(o);
  ASSERT_TRUE(s);
  const gnss::GpsTime t0 = s->start_time();
  const auto eps = drain(*s, 10 + 180 + 20);
  ASSERT_EQ(eps.size(), 210u);
  // One continuous 1 s timeline across both wraps (INTERVAL 1.000 after the last epoch).
  for (size_t k = 0; k < eps.size(); ++k) {
    EXPECT_NEAR(eps[k].epoch.time - t0, static_cast<double>(k), 1e-6) << k;
    EXPECT_NEAR(wall_offset_s(eps[k]), static_cast<double>(k) / 4.0, 1e-6) << k;
  }
  // The wrapped epoch carries the file's first epoch's satellites.
  auto first = open_ok(opts());
  ASSERT_TRUE(first);
  const auto one = drain(*first, 1);
  ASSERT_EQ(one.size(), 1u);
  ASSERT_EQ(eps[10].epoch.sats.size(), one[0].epoch.sats.size());
  for (size_t i = 0; i < one[0].epoch.sats.size(); ++i)
    EXPECT_EQ(eps[10].epoch.sats[i].sat, one[0].epoch.sats[i].sat) << i;
}

TEST(RinexReplaySource, BadPathsAreNamed) {
  auto o = opts();
  o.rinex_path = "tests/data/matrtklib_static/no_such.obs";
  auto s = RinexReplaySource::open(o);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("no_such.obs"), std::string::npos) << s.error().message();
  o = opts();
  o.nav_paths = {"tests/data/matrtklib_static/no_such.nav"};
  auto n = RinexReplaySource::open(o);
  ASSERT_FALSE(n);
  EXPECT_NE(n.error().message().find("no_such.nav"), std::string::npos) << n.error().message();
  o = opts();
  o.symbols_path = "tests/data/matrtklib_static/no_such_symbols.txt";
  auto y = RinexReplaySource::open(o);
  ASSERT_FALSE(y);
  EXPECT_NE(y.error().message().find("no_such_symbols.txt"), std::string::npos) << y.error().message();
}

TEST(RinexReplaySource, EphemeridesHandedOverOnce) {
  auto o = opts();
  o.nav_paths = {kNav};
  auto s = open_ok(o);
  ASSERT_TRUE(s);
  ASSERT_TRUE(s->next());
  const auto u = s->take_navigation();
  EXPECT_FALSE(u.ephemerides.empty());
  EXPECT_TRUE(s->take_navigation().empty());
  // No symbol log: no observed symbols, no summary.
  const auto eps = drain(*s, 1);
  ASSERT_EQ(eps.size(), 1u);
  EXPECT_TRUE(s->take_symbols(eps[0].epoch).empty());
  EXPECT_TRUE(s->summary_lines(0).empty());
}

}  // namespace
}  // namespace ldrn::station
