#include <gtest/gtest.h>

#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <unistd.h>

#include "common/nav/rinex_nav.hpp"
#include "ldrn_server/archive/archive.hpp"
#include "ldrn_server/tests/archive_fixtures.hpp"
#include "proto/convert.hpp"

namespace ldrn::server {
namespace {

std::string tmp_path(const std::string& name) { return testing::tmp_archive_path("" + name); }
proto::ObservationMsg epoch(const std::string& st, int i) { return testing::test_epoch(st, i); }

TEST(Archive, EpochsOnceAndReadBack) {
  const auto path = tmp_path("a.sqlite");
  {
    auto a = Archive::open(path);
    ASSERT_TRUE(a.ok()) << a.error().message();
    proto::StationInfoMsg s;
    s.station_id = "A";
    s.arp_ecef_m = {-3817680.0, 3562839.0, 3650159.0};
    s.signals = {gnss::signals::kGpsL1CA, gnss::signals::kGalE1C};
    ASSERT_TRUE(a->put_station(s, 1).ok());
    for (int i = 0; i < 10; ++i) {
      auto r = a->put_epoch(epoch("A", i), 5);
      ASSERT_TRUE(r.ok());
      EXPECT_TRUE(*r);
    }
    auto dup = a->put_epoch(epoch("A", 3), 5);
    ASSERT_TRUE(dup.ok());
    EXPECT_FALSE(*dup);
    ASSERT_TRUE(a->commit().ok());
    const auto c = a->counts();
    EXPECT_EQ(c.epochs, 10);
    EXPECT_EQ(c.observations, 30);
    EXPECT_EQ(a->integrity_check(), "ok");
    EXPECT_EQ(a->seqs_of("A").size(), 10u);
  }
  auto a = Archive::open(path, {true, 0});
  ASSERT_TRUE(a.ok()) << a.error().message();
  auto st = a->read_stations();
  ASSERT_TRUE(st.ok());
  ASSERT_EQ(st->size(), 1u);
  EXPECT_EQ((*st)[0].signals.size(), 2u);
  std::vector<proto::ObservationMsg> got;
  ASSERT_TRUE(a->read_epochs(gnss::gps_ns(epoch("A", 2).epoch.time), gnss::gps_ns(epoch("A", 5).epoch.time),
                             [&](proto::ObservationMsg&& m) {
                               got.push_back(std::move(m));
                               return true;
                             })
                  .ok());
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].seq, 2u);
  ASSERT_EQ(got[0].epoch.sats.size(), 3u);
  EXPECT_DOUBLE_EQ(*got[0].epoch.sats[1].signals[0].pseudorange_m, 2e7 + 2 + 2);
  EXPECT_FALSE(got[0].epoch.sats[1].signals[0].doppler_hz.has_value());
}

TEST(Archive, EphemerisOnceAcrossStations) {
  const auto path = tmp_path("e.sqlite");
  auto nf = nav::read_nav("tests/data/matrtklib_static/base.nav");
  ASSERT_TRUE(nf.ok());
  auto a = Archive::open(path);
  ASSERT_TRUE(a.ok());
  size_t added = 0;
  for (const auto& e : nf->ephemerides) {
    auto r1 = a->put_ephemeris({"A", e}, 1);
    auto r2 = a->put_ephemeris({"B", e}, 2);
    ASSERT_TRUE(r1.ok() && r2.ok());
    added += *r1 ? 1 : 0;
    EXPECT_FALSE(*r2);
  }
  ASSERT_TRUE(a->commit().ok());
  auto back = a->read_ephemerides();
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->size(), added);
  EXPECT_GT(added, 10u);
}

TEST(Archive, CorruptFileIsAClearError) {
  const auto path = tmp_path("bad.sqlite");
  std::ofstream(path) << std::string(8192, 'x');
  auto a = Archive::open(path);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().what.find("corrupt"), std::string::npos) << a.error().message();
}

TEST(Archive, LockedFileIsAClearError) {
  const auto path = tmp_path("lock.sqlite");
  auto a = Archive::open(path);
  ASSERT_TRUE(a.ok()) << a.error().message();
  ASSERT_TRUE(a->put_epoch(epoch("A", 0), 1).ok());
  ASSERT_TRUE(a->commit().ok());
  auto b = Archive::open(path);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().what.find("locked"), std::string::npos) << b.error().message();
}

TEST(Archive, Retention) {
  const auto path = tmp_path("ret.sqlite");
  auto a = Archive::open(path);
  ASSERT_TRUE(a.ok());
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(a->put_epoch(epoch("A", i), 1).ok());
  auto n = a->delete_before(gnss::gps_ns(epoch("A", 5).epoch.time));
  ASSERT_TRUE(n.ok());
  ASSERT_TRUE(a->commit().ok());
  EXPECT_EQ(a->counts().epochs, 5);
  EXPECT_EQ(a->counts().observations, 15);
}

}  // namespace
}  // namespace ldrn::server
