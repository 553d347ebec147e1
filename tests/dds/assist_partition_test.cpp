// Per-station assistance partitions (issue 9, label dds): the server writes each station's
// assistance epochs (ldrn_v2_assist_observation) in the partition "assist/<ID>" (proto/dds.hpp),
// so a rover reading station A's partition receives A's epochs and none of B's, and B's once it
// switched (a reader in "assist/B", as rover/live does: Cyclone 0.10 cannot change a
// subscriber's partitions); a reader of "assist/*" receives every station. A copy in the default
// partition goes out only while a reader there exists (a rover older than the partitions; status
// assist_default_copy). Bounded: every wait at most 10 s.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "proto/dds.hpp"
#include "tests/dds/harness.hpp"

namespace ldrn::testing {
namespace {

using namespace std::chrono_literals;
using namespace proto;

ObservationMsg epoch(const std::string& id, int i) {
  ObservationMsg m;
  m.source_id = id;
  m.seq = static_cast<uint32_t>(i);
  m.epoch.time = gnss::GpsTime::from_week_tow(2320, 116400.0 + 0.2 * i);
  gnss::SatObs s{{gnss::System::Gps, 5}, {}};
  gnss::SignalObs a;
  a.sig = gnss::signals::kGpsL1CA;
  a.pseudorange_m = 2.1e7 + i;
  a.carrier_cyc = 1.1e8 + i;
  a.cn0_dbhz = 45;
  a.lock_stat = 0.9;
  a.tracking = gnss::TrackingFlags{true, gnss::Wipeoff::kNone};
  s.signals = {a};
  m.epoch.sats.push_back(s);
  return m;
}

StationInfoMsg info(const std::string& id, double dx_m) {
  StationInfoMsg s;
  s.station_id = id;
  s.arp_ecef_m = {-3817680.727 + dx_m, 3562839.5216, 3650159.2407};
  return s;
}

// Two stations as ldrn_station writes them: each in its own partition "station/<ID>".
struct TwoStations {
  static std::optional<TwoStations> create(const Participant& p) {
    auto ia = MsgWriter<StationInfoMsg>::create(p, topics::kStationInfo, QosProfile::kState, {partitions::station("A")});
    auto ib = MsgWriter<StationInfoMsg>::create(p, topics::kStationInfo, QosProfile::kState, {partitions::station("B")});
    auto oa = ObservationWriterV2::create(p, topics::kObservationV2, QosProfile::kArchive, {partitions::station("A")});
    auto ob = ObservationWriterV2::create(p, topics::kObservationV2, QosProfile::kArchive, {partitions::station("B")});
    if (!ia || !ib || !oa || !ob) return std::nullopt;
    return TwoStations{std::move(*ia), std::move(*ib), std::move(*oa), std::move(*ob)};
  }
  bool start() {
    if (oa.wait_matched(1, 10s) < 1 || ob.wait_matched(1, 10s) < 1) return false;
    return ia.write(info("A", 0)).ok() && ib.write(info("B", 3)).ok();
  }
  // Epochs i0..i1-1 of both stations.
  bool publish(int i0, int i1) {
    for (int i = i0; i < i1; ++i)
      if (!oa.write(epoch("A", i)).ok() || !ob.write(epoch("B", i)).ok()) return false;
    return true;
  }
  MsgWriter<StationInfoMsg> ia, ib;
  ObservationWriterV2 oa, ob;
};

// Station id -> the seqs a reader received.
using Got = std::map<std::string, std::set<uint32_t>>;
void take_into(ObservationReaderV2& r, Got& got) {
  r.take([&](Decoded<ObservationMsg>&& m) {
    ASSERT_TRUE(m.ok()) << m.error.message();
    got[m.value->source_id].insert(m.value->seq);
  });
}
std::set<uint32_t> range(int i0, int i1) {
  std::set<uint32_t> s;
  for (int i = i0; i < i1; ++i) s.insert(static_cast<uint32_t>(i));
  return s;
}

TEST(AssistPartition, RoverReceivesOnlyItsStationAndTheOtherAfterSwitching) {
  const DomainLease lease;
  const uint32_t kDomain = lease.domain();
  TempDir d("assist_partition");
  Server srv(d, kDomain, d / "a.sqlite");
  ASSERT_GT(srv.port(), 0) << srv.proc->log();
  auto p = Participant::create(kDomain);
  ASSERT_TRUE(p.ok()) << p.error().message();
  auto st = TwoStations::create(*p);
  ASSERT_TRUE(st && st->start()) << srv.proc->log();
  auto rp = Participant::create(kDomain);  // the rover
  auto mp = Participant::create(kDomain);  // a monitor of every station
  ASSERT_TRUE(rp.ok() && mp.ok());
  std::optional<ObservationReaderV2> on_a;
  {
    auto r = ObservationReaderV2::create(*rp, topics::kAssistObservationV2, QosProfile::kAssist, {partitions::assist("A")});
    ASSERT_TRUE(r.ok()) << r.error().message();
    on_a.emplace(std::move(*r));
  }
  auto all = ObservationReaderV2::create(*mp, topics::kAssistObservationV2, QosProfile::kAssist, {partitions::kAllAssist});
  ASSERT_TRUE(all.ok());
  // The server creates a station's writer on its first epoch: epoch 0 of both, then wait until
  // the readers matched the per-station writers (A's: 1, every station's: 2).
  ASSERT_TRUE(st->publish(0, 1));
  ASSERT_TRUE(wait_for([&] { return on_a->matched() >= 1 && all->matched() >= 2; }, 10s)) << srv.proc->log();
  std::this_thread::sleep_for(300ms);
  Got rover, monitor;
  take_into(*on_a, rover);
  take_into(*all, monitor);
  rover.clear(), monitor.clear();
  ASSERT_TRUE(st->publish(1, 6));
  ASSERT_TRUE(wait_for([&] {
    take_into(*on_a, rover);
    take_into(*all, monitor);
    return rover["A"].size() >= 5 && monitor["A"].size() >= 5 && monitor["B"].size() >= 5;
  }, 10s)) << srv.proc->log();
  std::this_thread::sleep_for(300ms);  // B's epochs, if they came, would be here by now
  take_into(*on_a, rover);
  EXPECT_EQ(rover["A"], range(1, 6));
  EXPECT_EQ(rover.count("B"), 0u) << "the rover on A received B's epochs";
  EXPECT_EQ(monitor["A"], range(1, 6));
  EXPECT_EQ(monitor["B"], range(1, 6));

  // Switch to B: a reader in "assist/B" first, then A's deleted (as rover/live).
  auto on_b = ObservationReaderV2::create(*rp, topics::kAssistObservationV2, QosProfile::kAssist, {partitions::assist("B")});
  ASSERT_TRUE(on_b.ok());
  ASSERT_TRUE(wait_for([&] { return on_b->matched() >= 1; }, 10s)) << srv.proc->log();
  std::this_thread::sleep_for(300ms);
  on_a.reset();  // A's reader deleted
  Got after;
  ASSERT_TRUE(st->publish(6, 11));
  ASSERT_TRUE(wait_for([&] {
    take_into(*on_b, after);
    return after["B"].size() >= 5;
  }, 10s)) << srv.proc->log();
  std::this_thread::sleep_for(300ms);
  take_into(*on_b, after);
  EXPECT_EQ(after["B"], range(6, 11));
  EXPECT_EQ(after.count("A"), 0u);
  auto j = srv.status();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["assist_station_writers"].get<int>(), 2) << j->dump();
  EXPECT_FALSE((*j)["assist_default_copy"].get<bool>()) << j->dump();
  EXPECT_FALSE((*j)["assist_v1_copy"].get<bool>()) << j->dump();
  EXPECT_EQ((*j)["rejected_total"].get<int>(), 0) << j->dump();
}

// The default-partition copy: none while nobody reads there, every station's epochs while a
// reader there exists (an older rover), none again once it is gone.
TEST(AssistPartition, DefaultPartitionCopyOnlyWhileAReaderThereExists) {
  const DomainLease lease;
  const uint32_t kDomain = lease.domain();
  TempDir d("assist_default");
  Server srv(d, kDomain, d / "a.sqlite");
  ASSERT_GT(srv.port(), 0) << srv.proc->log();
  auto p = Participant::create(kDomain);
  ASSERT_TRUE(p.ok()) << p.error().message();
  auto st = TwoStations::create(*p);
  ASSERT_TRUE(st && st->start()) << srv.proc->log();
  const auto default_copy = [&] {
    auto j = srv.status();
    return j && (*j)["assist_default_copy"].get<bool>();
  };
  ASSERT_TRUE(st->publish(0, 1));
  ASSERT_TRUE(wait_for([&] { return !default_copy(); }, 10s)) << srv.proc->log();  // the first check ran
  std::this_thread::sleep_for(1500ms);
  EXPECT_FALSE(default_copy());

  auto op = Participant::create(kDomain);  // an older rover: the default partition
  ASSERT_TRUE(op.ok());
  std::optional<ObservationReaderV2> old;
  {
    auto r = ObservationReaderV2::create(*op, topics::kAssistObservationV2, QosProfile::kAssist);
    ASSERT_TRUE(r.ok());
    old.emplace(std::move(*r));
  }
  ASSERT_TRUE(wait_for(default_copy, 10s)) << srv.proc->log();
  Got got;
  ASSERT_TRUE(st->publish(1, 4));
  ASSERT_TRUE(wait_for([&] {
    take_into(*old, got);
    return got["A"].size() >= 3 && got["B"].size() >= 3;
  }, 10s)) << srv.proc->log();
  EXPECT_EQ(got["A"], range(1, 4));
  EXPECT_EQ(got["B"], range(1, 4));

  old.reset();  // the older rover leaves
  ASSERT_TRUE(wait_for([&] { return !default_copy(); }, 10s)) << srv.proc->log();
  auto j = srv.status();
  ASSERT_TRUE(j);
  EXPECT_FALSE((*j)["assist_v1_copy"].get<bool>()) << j->dump();
}

}  // namespace
}  // namespace ldrn::testing
