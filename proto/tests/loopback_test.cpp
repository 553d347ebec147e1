// Loopback publish/subscribe through Cyclone DDS (label dds; CYCLONEDDS_URI set by dds_test_env.cpp;
// each test on a DDS domain of its own, DomainLease).
#include <gtest/gtest.h>

#include <dds/ddsi/ddsi_serdata.h>

#include <cstdio>
#include <map>
#include <thread>

#include "proto/dds.hpp"
#include "proto/tests/domain_lease.hpp"

namespace ldrn::proto {
namespace {

using ldrn::testing::DomainLease;

TEST(ProtoDds, ObservationPubSubArchiveProfile) {
  const DomainLease lease;  // this test's own DDS domain
  auto p = Participant::create(lease.domain());
  ASSERT_TRUE(p.ok()) << p.error().message();
  auto w = MsgWriter<ObservationMsg>::create(*p, "test_obs", QosProfile::kArchive);
  ASSERT_TRUE(w.ok()) << w.error().message();
  auto r = MsgReader<ObservationMsg>::create(*p, "test_obs", QosProfile::kArchive);
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_GE(w->wait_matched(1, std::chrono::seconds(5)), 1);
  auto ws = WaitSet::create(*p);
  ASSERT_TRUE(ws.ok());
  ASSERT_TRUE(ws->attach(r->handle()).ok());

  constexpr int kN = 300;
  for (int i = 0; i < kN; ++i) {
    ObservationMsg m;
    m.source_id = "S1";
    m.seq = static_cast<uint32_t>(i);
    m.epoch.time = gnss::GpsTime::from_week_tow(2320, 100.0 + 0.2 * i);
    gnss::SatObs s{{gnss::System::Gps, 1 + i % 32}, {}};
    gnss::SignalObs o;
    o.sig = gnss::signals::kGpsL1CA;
    o.pseudorange_m = 2e7 + i;
    s.signals.push_back(o);
    m.epoch.sats.push_back(s);
    ASSERT_TRUE(w->write(m).ok());
  }
  std::vector<uint32_t> seqs;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (seqs.size() < kN && std::chrono::steady_clock::now() < deadline) {
    ws->wait(std::chrono::milliseconds(100));
    r->take([&](Decoded<ObservationMsg>&& d) {
      ASSERT_TRUE(d.ok()) << d.error.message();
      EXPECT_DOUBLE_EQ(*d.value->epoch.sats[0].signals[0].pseudorange_m, 2e7 + d.value->seq);
      seqs.push_back(d.value->seq);
    });
  }
  ASSERT_EQ(seqs.size(), static_cast<size_t>(kN));  // KEEP_ALL: nothing overwritten
  for (int i = 0; i < kN; ++i) EXPECT_EQ(seqs[i], static_cast<uint32_t>(i));
}

// An epoch of n GPS L1 signals with every field present and, for v2, tracking flags.
ObservationMsg full_epoch(int n) {
  ObservationMsg m;
  m.source_id = "STATION-01";
  m.epoch.time = gnss::GpsTime::from_week_tow(2320, 100.0);
  m.epoch.rx_clock_offset_s = 1e-7;
  for (int i = 0; i < n; ++i) {
    gnss::SatObs s{{gnss::System::Gps, 1 + i % 32}, {}};
    gnss::SignalObs o;
    o.sig = i < 32 ? gnss::signals::kGpsL1CA : gnss::signals::kGpsL2CL;
    o.pseudorange_m = 2e7 + i;
    o.carrier_cyc = 1e8 + i;
    o.doppler_hz = -1000.0 + i;
    o.cn0_dbhz = 45;
    o.lock_stat = 0.9;
    o.lli = gnss::kLliHalfCycle;
    o.tracking = gnss::TrackingFlags{true, gnss::Wipeoff::kObserved};
    s.signals.push_back(o);
    bool merged = false;
    for (auto& x : m.epoch.sats)
      if (x.sat == s.sat) x.signals.push_back(o), merged = true;
    if (!merged) m.epoch.sats.push_back(s);
  }
  return m;
}

// Serialized size (bytes, CDR with its 4-byte encapsulation header: the RTPS DATA payload) of
// the first sample a reader takes.
template <class R>
int64_t take_cdr_size(R& r) {
  struct ddsi_serdata* sd = nullptr;
  dds_sample_info_t info;
  int64_t size = -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline) {
    if (dds_takecdr(r.handle(), &sd, 1, &info, DDS_ANY_STATE) == 1) {
      size = ddsi_serdata_size(sd);
      ddsi_serdata_unref(sd);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return size;
}

// The message-size cost of the v2 flags, measured on the serialized samples: the tracking octet
// takes a padding byte of v1's SignalObs (6 octets then 8-byte-aligned doubles), so a signal costs
// the same 40 bytes in both versions. Printed for docs/binaries/network.md "Protocol versions".
TEST(ProtoDds, ObservationWireSizeV1AgainstV2) {
  const DomainLease lease;
  auto p = Participant::create(lease.domain());
  ASSERT_TRUE(p.ok()) << p.error().message();
  auto w1 = ObservationWriterV1::create(*p, "size_v1", QosProfile::kArchive);
  auto r1 = ObservationReaderV1::create(*p, "size_v1", QosProfile::kArchive);
  auto w2 = ObservationWriterV2::create(*p, "size_v2", QosProfile::kArchive);
  auto r2 = ObservationReaderV2::create(*p, "size_v2", QosProfile::kArchive);
  ASSERT_TRUE(w1.ok() && r1.ok() && w2.ok() && r2.ok());
  ASSERT_GE(w1->wait_matched(1, std::chrono::seconds(5)), 1);
  ASSERT_GE(w2->wait_matched(1, std::chrono::seconds(5)), 1);
  std::map<int, std::pair<int64_t, int64_t>> size;  // signals -> (v1, v2) bytes
  for (int n : {0, 1, 40}) {
    ASSERT_TRUE(w1->write(full_epoch(n)).ok());
    ASSERT_TRUE(w2->write(full_epoch(n)).ok());
    size[n] = {take_cdr_size(*r1), take_cdr_size(*r2)};
    ASSERT_GT(size[n].first, 0);
    ASSERT_GT(size[n].second, 0);
    std::printf("observation epoch, %2d signals: v1 %4lld bytes, v2 %4lld bytes\n", n,
                static_cast<long long>(size[n].first), static_cast<long long>(size[n].second));
  }
  const double per_v1 = static_cast<double>(size[40].first - size[1].first) / 39.0;
  const double per_v2 = static_cast<double>(size[40].second - size[1].second) / 39.0;
  std::printf("per signal: v1 %.1f bytes, v2 %.1f bytes; epoch header v1 %lld, v2 %lld bytes\n", per_v1, per_v2,
              static_cast<long long>(size[0].first), static_cast<long long>(size[0].second));
  EXPECT_EQ(per_v1, 40.0);
  EXPECT_EQ(per_v2, per_v1);
  EXPECT_EQ(size[0].second, size[0].first);
}

TEST(ProtoDds, StateProfileDeliversLatestToLateJoiner) {
  const DomainLease lease;  // this test's own DDS domain
  auto p = Participant::create(lease.domain());
  ASSERT_TRUE(p.ok()) << p.error().message();
  auto w = MsgWriter<StationInfoMsg>::create(*p, "test_info", QosProfile::kState);
  ASSERT_TRUE(w.ok());
  StationInfoMsg s;
  s.station_id = "A";
  s.arp_ecef_m = {-3817680.0, 3562839.0, 3650159.0};
  ASSERT_TRUE(w->write(s).ok());
  s.name = "second";
  ASSERT_TRUE(w->write(s).ok());
  auto r = MsgReader<StationInfoMsg>::create(*p, "test_info", QosProfile::kState);
  ASSERT_TRUE(r.ok());
  std::vector<StationInfoMsg> got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (got.empty() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    r->take([&](Decoded<StationInfoMsg>&& d) {
      if (d.ok()) got.push_back(*d.value);
    });
  }
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].name, "second");
}

TEST(ProtoDds, InvalidMessageIsNotWritten) {
  const DomainLease lease;  // this test's own DDS domain
  auto p = Participant::create(lease.domain());
  ASSERT_TRUE(p.ok()) << p.error().message();
  auto w = MsgWriter<SolutionMsg>::create(*p, "test_sol", QosProfile::kEvent);
  ASSERT_TRUE(w.ok());
  SolutionMsg s;
  s.rover_id = "bad id with spaces";
  EXPECT_FALSE(w->write(s).ok());
}

// Partitions: a reader of {"", "station/*"} gets a station's samples written in "station/<id>"
// and an older station's in the default partition, and WriterPartitions tells them apart by the
// sample's writer; a reader of the default partition only does not see the partitioned writer.
TEST(ProtoDds, StationPartitionsAttributeTheWriter) {
  const DomainLease lease;
  auto p = Participant::create(lease.domain());
  ASSERT_TRUE(p.ok()) << p.error().message();
  const std::string topic = "test_partition_obs";
  auto w_own = MsgWriter<ObservationMsg>::create(*p, topic, QosProfile::kArchive, {partitions::station("base1")});
  auto w_old = MsgWriter<ObservationMsg>::create(*p, topic, QosProfile::kArchive);
  auto r_all = MsgReader<ObservationMsg>::create(*p, topic, QosProfile::kArchive,
                                                 {partitions::kDefault, partitions::kAllStations});
  auto r_default = MsgReader<ObservationMsg>::create(*p, topic, QosProfile::kArchive);
  ASSERT_TRUE(w_own.ok() && w_old.ok() && r_all.ok() && r_default.ok());
  ASSERT_GE(w_own->wait_matched(1, std::chrono::seconds(5)), 1);
  ASSERT_GE(w_old->wait_matched(2, std::chrono::seconds(5)), 2);
  EXPECT_EQ(w_own->matched(), 1);  // r_all only
  auto epoch = [](const std::string& id, uint32_t seq) {
    ObservationMsg m;
    m.source_id = id;
    m.seq = seq;
    m.epoch.time = gnss::GpsTime::from_week_tow(2320, 100.0 + seq);
    gnss::SignalObs o;
    o.sig = gnss::signals::kGpsL1CA;
    o.pseudorange_m = 2e7;
    m.epoch.sats.push_back({{gnss::System::Gps, 1}, {o}});
    return m;
  };
  ASSERT_TRUE(w_own->write(epoch("base1", 1)).ok());
  ASSERT_TRUE(w_own->write(epoch("base2", 2)).ok());  // another station's id in base1's partition
  ASSERT_TRUE(w_old->write(epoch("base3", 3)).ok());
  WriterPartitions wp;
  std::map<uint32_t, PartitionCheck> got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (got.size() < 3 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    r_all->take_from([&](Decoded<ObservationMsg>&& d, dds_instance_handle_t writer) {
      ASSERT_TRUE(d.ok());
      const auto parts = wp.of(r_all->handle(), writer);
      ASSERT_TRUE(parts.has_value());
      got[d.value->seq] = check_station_partition(*parts, d.value->source_id);
    });
  }
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[1], PartitionCheck::kOwn);
  EXPECT_EQ(got[2], PartitionCheck::kOther);
  EXPECT_EQ(got[3], PartitionCheck::kDefault);
  std::vector<std::string> seen;
  r_default->take([&](Decoded<ObservationMsg>&& d) { seen.push_back(d.value->source_id); });
  EXPECT_EQ(seen, std::vector<std::string>{"base3"});
}

}  // namespace
}  // namespace ldrn::proto
