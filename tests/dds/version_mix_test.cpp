// Observation topic versions side by side (issue 8, label dds): during the change to ldrn_v2 the
// server reads stations on both ldrn_v1_observation and ldrn_v2_observation, archives the v2
// tracking flags, and relays every station on ldrn_v2_assist_observation, and on the v1 assist
// topic too while a node reads v1 but not v2 (an older rover); the rover reads both assist topics
// (an older server writes v1 only) until a v2 epoch arrives in its station's partition. Bounded: every wait is at most 10 s, the rover's 4 s.
#include <gtest/gtest.h>

#include <map>

#include "ldrn_server/archive/archive.hpp"
#include "proto/dds.hpp"
#include "tests/dds/harness.hpp"

namespace ldrn::testing {
namespace {

using namespace std::chrono_literals;
using namespace proto;

const gnss::TrackingFlags kFlags{true, gnss::Wipeoff::kPredicted};

// Two signals on G05; `flags`: L1 with tracking flags (coherent, predicted wipeoff) and the
// half-cycle bit, L2 with flags (non-coherent, no wipeoff) and loss of lock.
ObservationMsg epoch(const std::string& id, int i, bool flags) {
  ObservationMsg m;
  m.source_id = id;
  m.seq = static_cast<uint32_t>(i);
  m.epoch.time = gnss::GpsTime::from_week_tow(2320, 116400.0 + i);
  gnss::SatObs s{{gnss::System::Gps, 5}, {}};
  gnss::SignalObs a;
  a.sig = gnss::signals::kGpsL1CA;
  a.pseudorange_m = 2.1e7 + i;
  a.carrier_cyc = 1.1e8 + i;
  a.cn0_dbhz = 45;
  a.lock_stat = 0.9;
  a.lli = gnss::kLliHalfCycle;
  gnss::SignalObs b = a;
  b.sig = gnss::signals::kGpsL2CL;
  b.lli = gnss::kLliLossOfLock;
  if (flags) a.tracking = kFlags, b.tracking = gnss::TrackingFlags{false, gnss::Wipeoff::kNone};
  s.signals = {a, b};
  m.epoch.sats.push_back(s);
  return m;
}

StationInfoMsg info(const std::string& id) {
  StationInfoMsg s;
  s.station_id = id;
  s.arp_ecef_m = {-3817680.727, 3562839.5216, 3650159.2407};
  return s;
}

// What a received epoch says of its flags: "v2" (both signals' tracking flags as sent), "none"
// (neither has flags), "bad" otherwise; lli must cross either way.
std::string flags_of(const ObservationMsg& m) {
  const auto& s = m.epoch.sats.at(0).signals;
  if (s.size() != 2 || s[0].lli != gnss::kLliHalfCycle || s[1].lli != gnss::kLliLossOfLock) return "bad";
  if (!s[0].tracking && !s[1].tracking) return "none";
  if (s[0].tracking == kFlags && s[1].tracking == gnss::TrackingFlags{false, gnss::Wipeoff::kNone}) return "v2";
  return "bad";
}

TEST(VersionMix, ServerArchivesAndRelaysV1AndV2Stations) {
  const DomainLease lease;
  const uint32_t kDomain = lease.domain();
  TempDir d("version_mix");
  const std::string archive = d / "a.sqlite";
  Server srv(d, kDomain, archive);
  ASSERT_GT(srv.port(), 0) << srv.proc->log();

  auto p = Participant::create(kDomain);
  ASSERT_TRUE(p.ok()) << p.error().message();
  auto w_info = MsgWriter<StationInfoMsg>::create(*p, topics::kStationInfo, QosProfile::kState);
  auto w_old = ObservationWriterV1::create(*p, topics::kObservation, QosProfile::kArchive);    // an older station
  auto w_new = ObservationWriterV2::create(*p, topics::kObservationV2, QosProfile::kArchive);  // a new one
  auto r_v2 = ObservationReaderV2::create(*p, topics::kAssistObservationV2, QosProfile::kAssist);  // a new rover
  auto p_old = Participant::create(kDomain);  // an older rover: v1 only
  ASSERT_TRUE(p_old.ok()) << p_old.error().message();
  auto r_v1 = ObservationReaderV1::create(*p_old, topics::kAssistObservation, QosProfile::kAssist);
  ASSERT_TRUE(w_info.ok() && w_old.ok() && w_new.ok() && r_v2.ok() && r_v1.ok());
  ASSERT_GE(w_old->wait_matched(1, 10s), 1) << srv.proc->log();
  ASSERT_GE(w_new->wait_matched(1, 10s), 1) << srv.proc->log();
  ASSERT_TRUE(w_info->write(info("old")).ok());
  ASSERT_TRUE(w_info->write(info("new")).ok());
  // The server sees the v1-only reader within its once-a-second check.
  ASSERT_TRUE(wait_for([&] {
    auto j = srv.status();
    return j && j->value("assist_v1_copy", false);
  }, 10s)) << srv.proc->log();
  constexpr int kN = 5;
  for (int i = 0; i < kN; ++i) {
    ASSERT_TRUE(w_old->write(epoch("old", i, true)).ok());  // v1 drops the flags on the way out
    ASSERT_TRUE(w_new->write(epoch("new", i, true)).ok());
  }
  // (topic version, station) -> what its epochs carried.
  std::map<std::pair<int, std::string>, std::vector<std::string>> got;
  auto take = [&] {
    r_v2->take([&](Decoded<ObservationMsg>&& m) {
      ASSERT_TRUE(m.ok()) << m.error.message();
      got[{2, m.value->source_id}].push_back(flags_of(*m.value));
    });
    r_v1->take([&](Decoded<ObservationMsg>&& m) {
      ASSERT_TRUE(m.ok()) << m.error.message();
      got[{1, m.value->source_id}].push_back(flags_of(*m.value));
    });
    size_t n = 0;
    for (const auto& [k, v] : got) n += v.size();
    return n >= 4 * kN;
  };
  ASSERT_TRUE(wait_for(take, 10s)) << srv.proc->log();
  const std::vector<std::string> v2(kN, "v2"), none(kN, "none");
  EXPECT_EQ((got[{2, "new"}]), v2);
  EXPECT_EQ((got[{2, "old"}]), none);
  EXPECT_EQ((got[{1, "new"}]), none);
  EXPECT_EQ((got[{1, "old"}]), none);
  auto j = srv.status();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["rejected_total"].get<int>(), 0) << j->dump();
  srv.proc->signal(SIGTERM);
  ASSERT_EQ(srv.proc->wait(10s), 0) << srv.proc->log();

  auto a = server::Archive::open(archive, {true, 0});
  ASSERT_TRUE(a.ok()) << a.error().message();
  for (const std::string id : {"old", "new"}) {
    std::vector<std::string> archived;
    ASSERT_TRUE(a->read_station_epochs(id, 0, INT64_MAX, [&](ObservationMsg&& m) {
      archived.push_back(flags_of(m));
      return true;
    }).ok());
    EXPECT_EQ(archived, id == "new" ? v2 : none) << id;
  }
}

// A current rover reads both assist topics (for an older server): the server sends it v2 only,
// no v1 copy of the same epochs (which it would not use, and which doubled the server's cost).
TEST(VersionMix, ServerSendsNoV1CopyToARoverThatReadsV2) {
  const DomainLease lease;
  const uint32_t kDomain = lease.domain();
  TempDir d("version_mix_v2");
  Server srv(d, kDomain, d / "a.sqlite");
  ASSERT_GT(srv.port(), 0) << srv.proc->log();
  auto p = Participant::create(kDomain);
  ASSERT_TRUE(p.ok()) << p.error().message();
  auto w_info = MsgWriter<StationInfoMsg>::create(*p, topics::kStationInfo, QosProfile::kState);
  auto w_new = ObservationWriterV2::create(*p, topics::kObservationV2, QosProfile::kArchive);
  auto r_v2 = ObservationReaderV2::create(*p, topics::kAssistObservationV2, QosProfile::kAssist);
  auto r_v1 = ObservationReaderV1::create(*p, topics::kAssistObservation, QosProfile::kAssist);
  ASSERT_TRUE(w_info.ok() && w_new.ok() && r_v2.ok() && r_v1.ok());
  ASSERT_GE(w_new->wait_matched(1, 10s), 1) << srv.proc->log();
  ASSERT_TRUE(w_info->write(info("new")).ok());
  // Both assist readers matched and the server's check (once a second) has run since.
  ASSERT_TRUE(wait_for([&] { return r_v1->matched() >= 1 && r_v2->matched() >= 1; }, 10s));
  std::this_thread::sleep_for(2500ms);
  auto j0 = srv.status();
  ASSERT_TRUE(j0);
  EXPECT_FALSE(j0->value("assist_v1_copy", true)) << j0->dump();
  constexpr int kN = 5;
  for (int i = 0; i < kN; ++i) ASSERT_TRUE(w_new->write(epoch("new", i, true)).ok());
  int n_v2 = 0, n_v1 = 0;
  ASSERT_TRUE(wait_for([&] {
    r_v2->take([&](Decoded<ObservationMsg>&& m) { n_v2 += m.ok() ? 1 : 0; });
    return n_v2 >= kN;
  }, 10s)) << srv.proc->log();
  std::this_thread::sleep_for(300ms);  // a v1 copy would have been written with its v2 epoch
  r_v1->take([&](Decoded<ObservationMsg>&&) { ++n_v1; });
  EXPECT_EQ(n_v2, kN);
  EXPECT_EQ(n_v1, 0);
}

// A rover reads base epochs on both assist topics: an older server's v1 only (default partition),
// a new server's v2 in the station's partition "assist/<ID>"; once a v2 epoch came there the rover
// closes its v1 reader (the server's v1 copies, meant for older rovers, no longer reach it).
TEST(VersionMix, RoverReadsV1AndV2Assist) {
  const DomainLease lease;
  const uint32_t kDomain = lease.domain();
  TempDir d("version_mix_rover");
  write_file(d / "rover.toml", "[live]\nstart_timeout_s = 4\n");
  Proc rover({bin_dir() + "/ldrn_rover_live", "--config", d / "rover.toml", "--rinex", data_dir() + "/rover.obs", "--nav",
              data_dir() + "/base.nav", "--speed", "200", "--out", d / "sol.pos", "--domain", std::to_string(kDomain),
              "--station", "good"},
             d / "rover.log");
  auto p = Participant::create(kDomain);
  ASSERT_TRUE(p.ok()) << p.error().message();
  auto w1 = ObservationWriterV1::create(*p, topics::kAssistObservation, QosProfile::kAssist);
  auto w2 = ObservationWriterV2::create(*p, topics::kAssistObservationV2, QosProfile::kAssist, {partitions::assist("good")});
  ASSERT_TRUE(w1.ok() && w2.ok());
  ASSERT_GE(w1->wait_matched(1, 10s), 1) << rover.log();
  ASSERT_GE(w2->wait_matched(1, 10s), 1) << rover.log();
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(w1->write(epoch("good", i, false)).ok());  // older server
  ASSERT_EQ(dds_wait_for_acks(w1->handle(), DDS_SECS(5)), DDS_RETCODE_OK);  // in the rover's reader before any v2
  for (int i = 3; i < 7; ++i) ASSERT_TRUE(w2->write(epoch("good", i, true)).ok());    // new server
  // The rover (still waiting for the network time: start_timeout_s) closes its v1 reader.
  ASSERT_TRUE(wait_for([&] { return w1->matched() == 0; }, 3s)) << rover.log();
  for (int i = 3; i < 7; ++i) ASSERT_TRUE(w1->write(epoch("good", i, true)).ok());  // a v1 copy: not read
  ASSERT_EQ(rover.wait(60s), 0) << rover.log();
  const std::string log = rover.log();
  EXPECT_NE(log.find("v1 reader closed"), std::string::npos) << log;
  EXPECT_NE(log.find("base epochs received 4 v2, 3 v1"), std::string::npos) << log;
  EXPECT_NE(log.find("0 observation, "), std::string::npos) << log;  // none invalid
}

}  // namespace
}  // namespace ldrn::testing
