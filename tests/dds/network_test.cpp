// Cross-process network tests (label dds): stations -> server -> rover over Cyclone DDS on the
// loopback configuration, each test on a DDS domain of its own (DomainLease).
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <map>
#include <set>

#include "ldrn_server/archive/archive.hpp"
#include "tests/dds/harness.hpp"

namespace ldrn::testing {
namespace {

using namespace std::chrono_literals;

size_t count_status(const std::string& age_csv, const std::string& status, const std::string& station = "") {
  size_t n = 0;
  for (const auto& r : read_csv(age_csv))
    if (r.size() >= 5 && r[4] == status && (station.empty() || r[2] == station)) ++n;
  return n;
}

// The fix of the rover's last solution as the server saw it ("" before the first).
std::string rover_fix(const nlohmann::json& status) {
  for (const auto& r : status.value("rovers", nlohmann::json::array()))
    if (r.contains("fix")) return r["fix"].get<std::string>();
  return "";
}

// Every ObservationEpoch each station published is archived exactly once.
TEST(Network, ArchiveCompleteness) {
  const DomainLease lease;  // this test's own DDS domain
  const uint32_t kDomain = lease.domain();
  TempDir d("complete");
  const std::string archive = d / "a.sqlite";
  Server srv(d, kDomain, archive);
  ASSERT_GT(srv.port(), 0) << srv.proc->log();
  std::vector<std::unique_ptr<Proc>> st;
  const std::vector<std::string> ids = {"s1", "s2", "s3"};
  for (const auto& id : ids) {
    write_file(d / (id + ".toml"), station_toml(id, kDomain));
    st.push_back(std::make_unique<Proc>(station_argv(d / (id + ".toml"), 60), d / (id + ".log")));
  }
  for (auto& p : st) EXPECT_EQ(p->wait(30s), 0) << p->log();
  ASSERT_TRUE(wait_for([&] {
    auto j = srv.status();
    return j && (*j)["archive"]["epochs_archived_this_run"].get<int>() >= 540;
  }, 10s));
  auto j = srv.status();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["rejected_total"].get<int>(), 0) << j->dump();
  srv.proc->signal(SIGTERM);
  ASSERT_EQ(srv.proc->wait(10s), 0) << srv.proc->log();

  auto a = server::Archive::open(archive, {true, 0});
  ASSERT_TRUE(a.ok()) << a.error().message();
  EXPECT_EQ(a->integrity_check(), "ok");
  for (const auto& id : ids) {
    const auto seqs = a->seqs_of(id);
    ASSERT_EQ(seqs.size(), 180u) << id;
    for (uint32_t i = 0; i < 180; ++i) EXPECT_EQ(seqs[i], i) << id;
  }
  const auto c = a->counts();
  EXPECT_EQ(c.epochs, 540);
  EXPECT_EQ(c.stations, 3);
  EXPECT_GT(c.ephemerides, 10);
}

// Station -> server -> rover over DDS on the bundled data produces fixed solutions.
TEST(Network, EndToEndFixed) {
  const DomainLease lease;  // this test's own DDS domain
  const uint32_t kDomain = lease.domain();
  TempDir d("e2e");
  Server srv(d, kDomain, d / "a.sqlite");
  ASSERT_GT(srv.port(), 0);
  Proc rover(rover_argv(d / "sol.pos", kDomain, 20), d / "rover.log");
  write_file(d / "base1.toml", station_toml("base1", kDomain));
  Proc station(station_argv(d / "base1.toml", 20), d / "base1.log");
  ASSERT_EQ(station.wait(30s), 0) << station.log();
  ASSERT_EQ(rover.wait(30s), 0) << rover.log();
  const size_t fixed = count_status(d / "sol.pos.age.csv", "fixed", "base1");
  EXPECT_GE(fixed, 150u) << rover.log();
  EXPECT_EQ(count_status(d / "sol.pos.age.csv", "float"), 0u);
  // Assisted epochs used age 0 (no added age); on a loaded machine an epoch may come too late
  // for its rover epoch (the rover waits base_wait_ms), then the previous one is used.
  size_t assisted = 0, age0 = 0;
  for (const auto& r : read_csv(d / "sol.pos.age.csv"))
    if (r.size() >= 4 && !r[3].empty()) {
      ++assisted;
      age0 += r[3] == "0.000" ? 1 : 0;
    }
  EXPECT_GE(age0, assisted * 9 / 10) << rover.log();
  // .pos has the fixed rows (Q = 1), NMEA one GGA per solution.
  const std::string pos = read_file(d / "sol.pos");
  EXPECT_NE(pos.find("   1  "), std::string::npos);
  EXPECT_NE(read_file(d / "sol.pos.nmea").find("$GPGGA"), std::string::npos);
  auto j = srv.status();
  ASSERT_TRUE(j);
  ASSERT_EQ((*j)["rovers"].size(), 1u) << j->dump();
  EXPECT_EQ((*j)["rovers"][0]["reference_station"], "base1");
  EXPECT_GT((*j)["archive"]["solutions"].get<int>(), 0);
  // The station's LNAV predictions were fused (one station: n_agree 1) and republished.
  EXPECT_GT((*j)["fused_bitstreams"].get<int>(), 100) << j->dump();
}

// With an added age of data the rover uses epochs that old (and still fixes at 1 Hz / 0.5 s).
TEST(Network, AddedAgeOfData) {
  const DomainLease lease;  // this test's own DDS domain
  const uint32_t kDomain = lease.domain();
  TempDir d("age");
  Server srv(d, kDomain, d / "a.sqlite", {"--age-ms", "1000"});
  ASSERT_GT(srv.port(), 0);
  Proc rover(rover_argv(d / "sol.pos", kDomain, 20), d / "rover.log");
  write_file(d / "base1.toml", station_toml("base1", kDomain));
  Proc station(station_argv(d / "base1.toml", 20), d / "base1.log");
  ASSERT_EQ(station.wait(30s), 0);
  ASSERT_EQ(rover.wait(30s), 0) << rover.log();
  std::map<std::string, int> ages;
  for (const auto& r : read_csv(d / "sol.pos.age.csv"))
    if (r.size() >= 4 && !r[3].empty()) ++ages[r[3]];
  ASSERT_FALSE(ages.empty()) << rover.log();
  // 1 Hz data, 1 s added age: the rover differences against the previous second's epoch.
  EXPECT_GT(ages["1.000"], 140) << rover.log();
  EXPECT_EQ(ages["0.000"], 0);
  EXPECT_GT(count_status(d / "sol.pos.age.csv", "fixed", "base1"), 140u);
}

// The rover switches to the next-nearest station within 2 s when its station goes silent.
TEST(Network, SwitchesWhenStationGoesSilent) {
  const DomainLease lease;  // this test's own DDS domain
  const uint32_t kDomain = lease.domain();
  TempDir d("switch");
  Server srv(d, kDomain, d / "a.sqlite");
  ASSERT_GT(srv.port(), 0);
  // Both replay the base file; B claims a position 3 m further from the rover.
  write_file(d / "A.toml", station_toml("A", kDomain));
  write_file(d / "B.toml", station_toml("B", kDomain, 1, "arp_ecef_m = [-3817679.9494, 3562837.8667, 3650161.6191]\n"));
  Proc a(station_argv(d / "A.toml", 10), d / "A.log");
  Proc b(station_argv(d / "B.toml", 10), d / "B.log");
  // The rover starts once the server knows both stations' positions and epochs (observed state):
  // else its first assignment may hold only B, and the nearest station it picks depends on which
  // station the server heard from first.
  ASSERT_TRUE(wait_for([&] {
    auto j = srv.status();
    if (!j) return false;
    int ready = 0;
    for (const auto& s : (*j)["stations"]) ready += s["has_info"].get<bool>() && s["epochs"].get<int>() > 0;
    return ready == 2;
  }, 15s)) << a.log() << b.log();
  Proc rover(rover_argv(d / "sol.pos", kDomain, 10), d / "rover.log");
  ASSERT_TRUE(wait_for([&] { return rover.log().find("using station A") != std::string::npos; }, 15s)) << rover.log();
  std::this_thread::sleep_for(3s);
  a.signal(SIGKILL);
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_TRUE(wait_for([&] { return rover.log().find("switching to B") != std::string::npos; }, 5s)) << rover.log();
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_LT(dt, 2.0) << rover.log();
  ASSERT_EQ(rover.wait(30s), 0) << rover.log();
  EXPECT_GT(count_status(d / "sol.pos.age.csv", "fixed", "A"), 20u);
  EXPECT_GT(count_status(d / "sol.pos.age.csv", "fixed", "B"), 50u) << rover.log();
  // No stale solutions: no epoch used a base older than [live] max_base_age_s (2 s).
  for (const auto& r : read_csv(d / "sol.pos.age.csv"))
    if (r.size() >= 4 && !r[3].empty()) {
      EXPECT_LE(std::stod(r[3]), 2.0);
    }
}

// A frozen server (SIGSTOP for 6 s, shorter than the DDS lease) must not stall the stations: they
// keep publishing on time without write errors, and after SIGCONT reliable delivery completes the
// archive. (With a small writer-history mark in the DDS config every write blocks for 2 s here.)
TEST(Network, StationKeepsPublishingWhileServerFrozen) {
  const DomainLease lease;
  const uint32_t kDomain = lease.domain();
  TempDir d("frozen");
  const std::string archive = d / "a.sqlite";
  Server srv(d, kDomain, archive);
  ASSERT_GT(srv.port(), 0) << srv.proc->log();
  write_file(d / "base1.toml", station_toml("base1", kDomain));
  const auto t0 = std::chrono::steady_clock::now();
  Proc station(station_argv(d / "base1.toml", 12, {"--max-epochs", "150"}), d / "base1.log");
  ASSERT_TRUE(wait_for([&] {
    auto j = srv.status();
    return j && (*j)["archive"]["epochs_archived_this_run"].get<int>() >= 20;
  }, 10s));
  ::kill(srv.proc->pid(), SIGSTOP);
  std::this_thread::sleep_for(6s);
  ::kill(srv.proc->pid(), SIGCONT);
  ASSERT_EQ(station.wait(30s), 0);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // 150 epochs at 12x = 12.5 s of replay; a stalled station would take 2 s per blocked write longer.
  EXPECT_LT(wall_s, 16.0) << station.log();
  const std::string log = station.log();
  EXPECT_EQ(log.find("dds_write"), std::string::npos) << log;  // --quiet: only errors are printed
  ASSERT_TRUE(wait_for([&] {
    auto j = srv.status();
    return j && (*j)["archive"]["epochs_archived_this_run"].get<int>() >= 150;
  }, 10s));
  srv.proc->signal(SIGTERM);
  ASSERT_EQ(srv.proc->wait(10s), 0) << srv.proc->log();
  auto a = server::Archive::open(archive, {true, 0});
  ASSERT_TRUE(a.ok()) << a.error().message();
  const auto seqs = a->seqs_of("base1");
  ASSERT_EQ(seqs.size(), 150u);
  for (uint32_t k = 0; k < 150; ++k) EXPECT_EQ(seqs[k], k);
}

// kill -9 the server mid-run and restart it: the archive passes integrity_check, the rover resumes.
// Paced by what the test observes, not by fixed sleeps: the kill waits until the first server has
// archived epochs and the rover fixes on its assistance, the restart until the rover has noticed
// the outage, and "after the restart" starts at the first epoch the second server archived.
TEST(Network, ServerKilledAndRestarted) {
  const DomainLease lease;  // this test's own DDS domain
  const uint32_t kDomain = lease.domain();
  TempDir d("kill");
  const std::string archive = d / "a.sqlite";
  auto srv = std::make_unique<Server>(d, kDomain, archive);
  ASSERT_GT(srv->port(), 0) << srv->proc->log();
  write_file(d / "base1.toml", station_toml("base1", kDomain));
  Proc rover(rover_argv(d / "sol.pos", kDomain, 12), d / "rover.log");
  Proc station(station_argv(d / "base1.toml", 12), d / "base1.log");
  std::optional<nlohmann::json> j;
  auto archiving_and_fixed = [&](Server& s, int min_archived) {
    j = s.status();
    return j && (*j)["archive"]["epochs_archived_this_run"].get<int>() >= min_archived && rover_fix(*j) == "fixed";
  };
  ASSERT_TRUE(wait_for([&] { return archiving_and_fixed(*srv, 10); }, 20s))
      << (j ? j->dump() : "no status") << rover.log() << station.log();
  const size_t rover_log_at_kill = rover.log().size();
  srv->proc->signal(SIGKILL);
  const auto killed_at = std::chrono::steady_clock::now();
  EXPECT_EQ(srv->proc->wait(5s), 128 + SIGKILL);
  // The outage is real: the rover runs out of assistance before the server comes back, which is
  // down for at least 1 s (12 s of data at 12x).
  ASSERT_TRUE(wait_for([&] { return rover.log().find("no assistance", rover_log_at_kill) != std::string::npos; }, 10s))
      << rover.log();
  std::this_thread::sleep_until(killed_at + 1s);
  auto srv2 = std::make_unique<Server>(d, kDomain, archive, std::vector<std::string>{}, "server2.log");
  ASSERT_GT(srv2->port(), 0) << srv2->proc->log();
  // The restarted server archives again, and the rover fixes on its assistance again.
  ASSERT_TRUE(wait_for([&] { return archiving_and_fixed(*srv2, 1); }, 20s))
      << (j ? j->dump() : "no status") << rover.log() << srv2->proc->log();
  ASSERT_EQ(station.wait(30s), 0) << station.log();
  ASSERT_EQ(rover.wait(30s), 0) << rover.log();
  srv2->proc->signal(SIGTERM);
  ASSERT_EQ(srv2->proc->wait(10s), 0) << srv2->proc->log();
  auto a = server::Archive::open(archive, {true, 0});
  ASSERT_TRUE(a.ok()) << a.error().message();
  EXPECT_EQ(a->integrity_check(), "ok");
  const auto seqs = a->seqs_of("base1");
  EXPECT_GT(seqs.size(), 60u);
  EXPECT_EQ(std::set<uint32_t>(seqs.begin(), seqs.end()).size(), seqs.size());  // each once
  // The restart: the first epoch after the largest gap in the archived sequence (the epochs the
  // first server had not committed when it was killed fall into the gap too).
  std::vector<std::pair<uint32_t, double>> archived;  // seq, TOW in time order
  ASSERT_TRUE(a->read_epochs(0, std::numeric_limits<int64_t>::max(), [&](proto::ObservationMsg&& m) {
                 if (m.source_id == "base1") archived.emplace_back(m.seq, m.epoch.time.tow_s());
                 return true;
               }).ok());
  size_t gap_at = 0;
  uint32_t gap = 0;
  for (size_t i = 1; i < archived.size(); ++i)
    if (archived[i].first - archived[i - 1].first > gap) {
      gap = archived[i].first - archived[i - 1].first;
      gap_at = i;
    }
  ASSERT_GE(gap, 3u) << "no outage in the archive";
  const double restart_tow = archived[gap_at].second;
  // The rover resumed: more than 30 fixed epochs after the restart, and fixed at the end of the
  // file. (When it resumes is not asserted: a station whose archive writer still waits for the
  // killed server's acknowledgements stalls until Cyclone drops that server's participant, after
  // its lease of 10 s; the station's log then shows dds_write timeouts.)
  std::vector<bool> fixed_after;  // rover epochs from the restart on
  for (const auto& r : read_csv(d / "sol.pos.age.csv"))
    if (r.size() >= 5 && std::stod(r[1]) >= restart_tow) fixed_after.push_back(r[4] == "fixed");
  const auto late_fixed = static_cast<size_t>(std::count(fixed_after.begin(), fixed_after.end(), true));
  const std::string what = "restart at TOW " + std::to_string(restart_tow) + ": " + std::to_string(late_fixed) +
                           " of " + std::to_string(fixed_after.size()) + " rover epochs fixed after it\n" +
                           rover.log() + station.log();
  EXPECT_GT(late_fixed, 30u) << what;
  ASSERT_GE(fixed_after.size(), 10u) << what;
  EXPECT_GE(std::count(fixed_after.end() - 10, fixed_after.end(), true), 9) << "the last 10 epochs\n" << what;
}

// --replay publishes an archived time range as if live; a rover fixes on it.
TEST(Network, ReplayArchivedRange) {
  const DomainLease lease;  // this test's own DDS domain
  const uint32_t kDomain = lease.domain();
  TempDir d("replay");
  const std::string archive = d / "a.sqlite";
  {
    Server srv(d, kDomain, archive);
    ASSERT_GT(srv.port(), 0);
    write_file(d / "base1.toml", station_toml("base1", kDomain));
    Proc station(station_argv(d / "base1.toml", 100), d / "base1.log");
    ASSERT_EQ(station.wait(20s), 0) << station.log();
    srv.proc->signal(SIGTERM);
    ASSERT_EQ(srv.proc->wait(10s), 0) << srv.proc->log();
  }
  Server rp(d, kDomain, archive, {"--replay", "2024/06/24 08:20:00", "2024/06/24 08:21:40", "--speed", "20"},
            "replay.log");
  ASSERT_GT(rp.port(), 0) << rp.proc->log();
  Proc rover(rover_argv(d / "sol.pos", kDomain, 20), d / "rover.log");
  ASSERT_EQ(rp.proc->wait(20s), 0) << rp.proc->log();
  ASSERT_EQ(rover.wait(20s), 0) << rover.log();
  size_t fixed = 0, after_end = 0;
  for (const auto& r : read_csv(d / "sol.pos.age.csv")) {
    if (r.size() < 5 || r[4] != "fixed") continue;
    ++fixed;
    if (std::stod(r[1]) > 116500.0 + 2.0) ++after_end;  // 08:21:40 = TOW 116500
  }
  EXPECT_GT(fixed, 60u) << rover.log();
  EXPECT_EQ(after_end, 0u);  // nothing fixed beyond the replayed range
}

}  // namespace
}  // namespace ldrn::testing
