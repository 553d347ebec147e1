#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fmt/format.h>
#include <thread>
#include <unistd.h>

#include "common/nav/rinex_nav.hpp"
#include "ldrn_server/archive/archive_writer.hpp"
#include "ldrn_server/tests/archive_fixtures.hpp"
#include "proto/convert.hpp"

namespace ldrn::server {
namespace {

std::string tmp_path(const std::string& name) { return testing::tmp_archive_path("w_" + name); }
proto::ObservationMsg epoch(const std::string& st, int i) { return testing::test_epoch(st, i); }

Archive open_rw(const std::string& path) {
  auto a = Archive::open(path);
  EXPECT_TRUE(a.ok()) << a.error().message();
  return std::move(*a);
}

TEST(ArchiveWriter, EveryPushedEpochOnceAfterStop) {
  const auto path = tmp_path("n.sqlite");
  constexpr int kStations = 5, kPerStation = 200;
  {
    // A small queue: the pusher blocks often and nothing may be lost.
    ArchiveWriter w(open_rw(path), ArchiveWriterOptions{8, 5, 50});
    for (int i = 0; i < kPerStation; ++i)
      for (int s = 0; s < kStations; ++s) ASSERT_TRUE(w.push_epoch(epoch(fmt::format("S{}", s), i), 7).ok());
    w.stop();
    const auto st = w.stats();
    EXPECT_EQ(st.epochs_archived, uint64_t{kStations * kPerStation});
    EXPECT_EQ(st.epochs_duplicate, 0u);
    EXPECT_EQ(st.errors, 0u);
    EXPECT_EQ(st.queued, 0u);
    EXPECT_LE(st.max_queued_seen, 8u);
    EXPECT_GE(st.commits, 1u);
    EXPECT_EQ(st.counts.epochs, kStations * kPerStation);
    EXPECT_EQ(st.counts.observations, 3 * kStations * kPerStation);
    EXPECT_FALSE(w.push_epoch(epoch("S0", 999), 7).ok());  // stopped
  }
  auto a = Archive::open(path, {true, 0});
  ASSERT_TRUE(a.ok()) << a.error().message();
  const auto c = a->counts();
  EXPECT_EQ(c.epochs, kStations * kPerStation);
  EXPECT_EQ(c.observations, 3 * kStations * kPerStation);
  for (int s = 0; s < kStations; ++s) {
    const auto seqs = a->seqs_of(fmt::format("S{}", s));
    ASSERT_EQ(seqs.size(), size_t{kPerStation});
    for (int i = 0; i < kPerStation; ++i) EXPECT_EQ(seqs[static_cast<size_t>(i)], static_cast<uint32_t>(i));
  }
  EXPECT_EQ(a->integrity_check(), "ok");
}

TEST(ArchiveWriter, DuplicatesRefused) {
  const auto path = tmp_path("dup.sqlite");
  ArchiveWriter w(open_rw(path));
  ASSERT_TRUE(w.push_epoch(epoch("A", 1), 1).ok());
  ASSERT_TRUE(w.push_epoch(epoch("A", 2), 1).ok());
  ASSERT_TRUE(w.push_epoch(epoch("A", 1), 1).ok());  // queued duplicate: counted, not written
  // The synchronous put_epoch sees everything queued before it.
  auto r = w.put_epoch(epoch("A", 2), 1);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_FALSE(*r);
  auto r3 = w.put_epoch(epoch("A", 0), 1);  // older but new
  ASSERT_TRUE(r3.ok());
  EXPECT_TRUE(*r3);
  const auto st = w.stats();
  EXPECT_EQ(st.epochs_archived, 3u);
  EXPECT_EQ(st.epochs_duplicate, 2u);
  EXPECT_EQ(st.counts.epochs, 3);
}

TEST(ArchiveWriter, StopDrainsAnOpenTransaction) {
  const auto path = tmp_path("drain.sqlite");
  {
    // Nothing would be committed by period or count before stop().
    ArchiveWriter w(open_rw(path), ArchiveWriterOptions{100000, 100000, 1000000});
    for (int i = 0; i < 300; ++i) ASSERT_TRUE(w.push_epoch(epoch("A", i), 1).ok());
    proto::SolutionMsg sol;
    sol.rover_id = "R";
    sol.time = epoch("A", 3).epoch.time;
    ASSERT_TRUE(w.put_solution(sol).ok());
  }  // destructor: stop
  auto a = Archive::open(path, {true, 0});
  ASSERT_TRUE(a.ok()) << a.error().message();
  EXPECT_EQ(a->counts().epochs, 300);
  EXPECT_EQ(a->counts().solutions, 1);
}

TEST(ArchiveWriter, CommitsByPeriodWithoutStop) {
  const auto path = tmp_path("period.sqlite");
  ArchiveWriter w(open_rw(path), ArchiveWriterOptions{1000, 20, 1000000});
  ASSERT_TRUE(w.push_epoch(epoch("A", 1), 1).ok());
  const auto t0 = std::chrono::steady_clock::now();
  while (w.stats().commits == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_GE(w.stats().commits, 1u);
  EXPECT_EQ(w.stats().epochs_archived, 1u);
  EXPECT_TRUE(w.commit().ok());
}

TEST(ArchiveWriter, TwoPushingThreadsAndRetention) {
  const auto path = tmp_path("mt.sqlite");
  ArchiveWriter w(open_rw(path), ArchiveWriterOptions{16, 10, 100});
  auto pusher = [&](const std::string& st) {
    for (int i = 0; i < 200; ++i) EXPECT_TRUE(w.push_epoch(epoch(st, i), 1).ok());
  };
  std::thread a(pusher, "A"), b(pusher, "B");
  a.join(), b.join();
  ASSERT_TRUE(w.commit().ok());
  EXPECT_EQ(w.stats().counts.epochs, 400);
  ASSERT_TRUE(w.delete_before(gnss::gps_ns(epoch("A", 50).epoch.time)).ok());
  ASSERT_TRUE(w.commit().ok());  // waits for the delete
  const auto st = w.stats();
  EXPECT_EQ(st.counts.epochs, 300);
  EXPECT_EQ(st.counts.observations, 900);
  EXPECT_EQ(st.errors, 0u);
  EXPECT_TRUE(w.take_errors().empty());
}

TEST(ArchiveWriter, QueuedErrorsAreCollected) {
  const auto path = tmp_path("err.sqlite");
  {
    auto a = Archive::open(path);
    ASSERT_TRUE(a.ok());
    ASSERT_TRUE(a->put_epoch(epoch("A", 0), 1).ok());
  }
  auto ro = Archive::open(path, {true, 0});
  ASSERT_TRUE(ro.ok());
  ArchiveWriter w(std::move(*ro));  // read-only: every write fails
  ASSERT_TRUE(w.push_epoch(epoch("A", 1), 1).ok());
  ASSERT_FALSE(w.put_epoch(epoch("A", 2), 1).ok());
  EXPECT_EQ(w.stats().errors, 1u);
  EXPECT_EQ(w.take_errors().size(), 1u);
  EXPECT_TRUE(w.take_errors().empty());
}

TEST(ArchiveWriter, NewEphemeridesComeBackOnce) {
  auto nf = nav::read_nav("tests/data/matrtklib_static/base.nav");
  ASSERT_TRUE(nf.ok()) << nf.error().message();
  const auto path = tmp_path("eph.sqlite");
  ArchiveWriter w(open_rw(path));
  for (const auto& e : nf->ephemerides) {
    ASSERT_TRUE(w.push_ephemeris({"A", e}, 1).ok());
    ASSERT_TRUE(w.push_ephemeris({"B", e}, 2).ok());  // the same set from another station
  }
  ASSERT_TRUE(w.commit().ok());  // after every queued ephemeris
  const auto back = w.take_new_ephemerides();
  EXPECT_GT(back.size(), 10u);
  EXPECT_EQ(static_cast<int64_t>(back.size()), w.stats().counts.ephemerides);
  for (const auto& e : back) EXPECT_EQ(e.source_id, "A");
  EXPECT_TRUE(w.take_new_ephemerides().empty());
  auto again = w.put_ephemeris({"C", nf->ephemerides.front()}, 3);
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(*again);
}

TEST(Archive, TrackedCountsFollowInsertsAndDeletes) {
  const auto path = tmp_path("tracked.sqlite");
  auto a = Archive::open(path);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(a->put_epoch(epoch("A", 0), 1).ok());
  EXPECT_EQ(a->tracked_counts().epochs, 1);  // first call: counts()
  for (int i = 1; i < 10; ++i) ASSERT_TRUE(a->put_epoch(epoch("A", i), 1).ok());
  ASSERT_TRUE(a->put_epoch(epoch("A", 4), 1).ok());  // duplicate
  proto::StationInfoMsg s;
  s.station_id = "A";
  ASSERT_TRUE(a->put_station(s, 1).ok());
  ASSERT_TRUE(a->put_station(s, 2).ok());
  ASSERT_TRUE(a->delete_before(gnss::gps_ns(epoch("A", 3).epoch.time)).ok());
  const auto t = a->tracked_counts(), c = a->counts();
  EXPECT_EQ(t.epochs, 7);
  EXPECT_EQ(t.epochs, c.epochs);
  EXPECT_EQ(t.observations, c.observations);
  EXPECT_EQ(t.stations, 1);
  EXPECT_EQ(t.stations, c.stations);
}

}  // namespace
}  // namespace ldrn::server
