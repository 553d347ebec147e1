// Loopback publish/subscribe through Cyclone DDS (label dds; CYCLONEDDS_URI set by dds_test_env.cpp;
// each test on a DDS domain of its own, DomainLease).
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace ldrn::proto
