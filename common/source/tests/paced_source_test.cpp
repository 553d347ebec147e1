// PacedSource (frontend/paced_source.hpp): warm-up epochs dropped, due times on the replay clock,
// the ready file, the sync file waited for and read, lateness counted, a bad sync file refused.
#include "common/source/paced_source.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>
#include <unistd.h>

namespace ldrn::source {
namespace {

// Epochs every 0.2 s from t0, as fast as asked (a receiver on a pipe that keeps up).
class FakeReceiver final : public ObservationSource {
 public:
  FakeReceiver(gnss::GpsTime t0, int n) : t0_(t0), n_(n) { meta_.origin = "fake"; }
  const SourceMetadata& metadata() const override { return meta_; }
  gnss::Result<std::optional<SourceEpoch>> next() override {
    if (i_ >= n_) return std::optional<SourceEpoch>{};
    SourceEpoch e;
    e.epoch.time = t0_ + 0.2 * i_++;
    e.due_wall = std::chrono::system_clock::now();
    return std::optional<SourceEpoch>{std::move(e)};
  }
  NavigationUpdate take_navigation() override { return {}; }
  std::vector<nav::SymbolStream> take_symbols(const gnss::ObsEpoch&) override { return {}; }
  std::vector<std::string> summary_lines(size_t) const override { return {"fake"}; }
  std::string describe() const override { return "fake receiver"; }

 private:
  SourceMetadata meta_;
  gnss::GpsTime t0_;
  int n_, i_ = 0;
};

const gnss::GpsTime kT0 = gnss::GpsTime::from_week_tow(2269, 534600.0);

std::string tmp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("ldrn_paced_" + std::to_string(::getpid()) + "_" + name)).string();
}

std::vector<SourceEpoch> drain(ObservationSource& s) {
  std::vector<SourceEpoch> out;
  for (;;) {
    auto r = s.next();
    EXPECT_TRUE(r) << (r ? "" : r.error().message());
    if (!r || !*r) break;
    out.push_back(std::move(**r));
  }
  return out;
}

TEST(PacedSource, PassesThroughWhenInactive) {
  PacedSource s(std::make_unique<FakeReceiver>(kT0, 5), PacingOptions{});
  EXPECT_EQ(drain(s).size(), 5u);
  EXPECT_EQ(s.describe(), "fake receiver");
  EXPECT_EQ(s.summary_lines(0).size(), 1u);
}

// A formation lag (the rover's SBAS lag on the network's clock) moves every due time by lag / speed.
TEST(PacedSource, AFormationLagMovesEveryDueTime) {
  PacingOptions o;
  o.start = kT0;
  o.speed = 2.0;
  o.sync_wall_s = 1.0e9;
  PacedSource s(std::make_unique<FakeReceiver>(kT0, 5), o);
  s.set_formation_lag_s(0.12);
  const auto v = drain(s);
  ASSERT_EQ(v.size(), 5u);
  for (const auto& e : v) {
    const double due_s = std::chrono::duration<double>(e.due_wall - gnss::wall_from_unix_s(1.0e9)).count();
    EXPECT_NEAR(due_s, (e.epoch.time - kT0 + 0.12) / 2.0, 1e-6);
  }
}

TEST(PacedSource, WarmUpEpochsAreNotPublishedAndDueTimesFollowTheClock) {
  PacingOptions o;
  o.start = kT0 + 4.0;  // the first 20 epochs are warm-up
  o.speed = 4.0;
  o.sync_wall_s = 1.0e9;  // in the past: every epoch is late, due times are pure arithmetic
  PacedSource s(std::make_unique<FakeReceiver>(kT0, 50), o);
  const auto v = drain(s);
  ASSERT_EQ(v.size(), 30u);
  EXPECT_NEAR(v.front().epoch.time - (kT0 + 4.0), 0.0, 1e-9);
  for (const auto& e : v) {
    const double due_s = std::chrono::duration<double>(e.due_wall - gnss::wall_from_unix_s(1.0e9)).count();
    EXPECT_NEAR(due_s, (e.epoch.time - (kT0 + 4.0)) / 4.0, 1e-6);
  }
  EXPECT_EQ(s.stats().warmup_epochs, 20);
  EXPECT_EQ(s.stats().paced_epochs, 30);
  EXPECT_EQ(s.stats().late_epochs, 30);
  EXPECT_GT(s.stats().max_late_s, 1.0e8);
  const auto lines = s.summary_lines(0);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[1].find("20 warm-up epochs"), std::string::npos) << lines[1];
  EXPECT_NE(lines[1].find("30 formed after their due time"), std::string::npos) << lines[1];
}

TEST(PacedSource, WritesReadyThenWaitsForTheSyncFile) {
  const std::string ready = tmp("ready"), sync = tmp("sync");
  std::filesystem::remove(ready);
  std::filesystem::remove(sync);
  PacingOptions o;
  o.start = kT0 + 1.0;
  o.sync_wall_file = sync;
  o.ready_file = ready;
  PacedSource s(std::make_unique<FakeReceiver>(kT0, 10), o);
  // A launcher: waits for the ready file, then names a wall time 0.3 s ahead.
  const double w = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() + 0.3;
  std::thread launcher([&] {
    while (!std::filesystem::exists(ready)) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::ofstream(sync + ".tmp") << std::to_string(w) << "\n";
    std::filesystem::rename(sync + ".tmp", sync);
  });
  auto r = s.next();
  launcher.join();
  ASSERT_TRUE(r && *r) << (r ? "end" : r.error().message());
  EXPECT_NEAR((*r)->epoch.time - o.start.value(), 0.0, 1e-9);
  EXPECT_NEAR(std::chrono::duration<double>((*r)->due_wall - gnss::wall_from_unix_s(w)).count(), 0.0, 1e-6);
  std::ifstream f(ready);
  std::string t;
  f >> t;
  EXPECT_FALSE(t.empty());
  EXPECT_EQ(s.stats().late_epochs, 0);
  std::filesystem::remove(ready);
  std::filesystem::remove(sync);
}

TEST(PacedSource, TheSyncFileCanSetTheSpeed) {
  const std::string sync = tmp("speed_sync");
  std::ofstream(sync) << "1000000000.5 0.25\n";
  PacingOptions o;
  o.start = kT0;
  o.speed = 1.0;
  o.sync_wall_file = sync;
  PacedSource s(std::make_unique<FakeReceiver>(kT0, 6), o);
  const auto v = drain(s);
  ASSERT_EQ(v.size(), 6u);
  // 0.2 s of data at 0.25x: 0.8 s of wall time per epoch.
  EXPECT_NEAR(std::chrono::duration<double>(v[5].due_wall - gnss::wall_from_unix_s(1000000000.5)).count(), 4.0, 1e-6);
  EXPECT_NE(s.describe().find("0.25x"), std::string::npos) << s.describe();
  std::filesystem::remove(sync);
}

TEST(PacedSource, RefusesAMalformedSyncFile) {
  const std::string sync = tmp("bad_sync");
  std::ofstream(sync) << "soon\n";
  PacingOptions o;
  o.sync_wall_file = sync;
  PacedSource s(std::make_unique<FakeReceiver>(kT0, 3), o);
  auto r = s.next();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find(sync + ":1"), std::string::npos) << r.error().message();
  for (const char* bad : {"1000000000 fast\n", "1000000000 0\n", "1000000000 1 2\n"}) {
    std::ofstream(sync) << bad;
    PacedSource t(std::make_unique<FakeReceiver>(kT0, 3), o);
    EXPECT_FALSE(t.next()) << bad;
  }
  std::filesystem::remove(sync);
}

TEST(PacedSource, StopEndsTheWaitForTheSyncFile) {
  std::atomic<bool> stop{true};
  PacingOptions o;
  o.sync_wall_file = tmp("never");
  PacedSource s(std::make_unique<FakeReceiver>(kT0, 3), o, &stop);
  auto r = s.next();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("stopped"), std::string::npos) << r.error().message();
}

}  // namespace
}  // namespace ldrn::source
