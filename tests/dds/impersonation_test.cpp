// A station publishes under its own id only (docs/security.md; label dds): the server archives a
// station sample only when its id is that of the partition its writer is in ("station/<ID>",
// proto/dds.hpp partitions). Plain: a writer in base1's partition putting "base2" in its samples
// is rejected (wrong_partition), base1's own samples and an older station's (default partition)
// are archived. Secured (deploy/security/make-pki.sh, secure.xml): base1's certificate cannot
// even create a writer in base2's partition or the default one, and what it writes as "base2" in
// its own partition is rejected by the server as in the plain case. Both fail when the server's
// check is off (the "base2" epochs are archived then).
#include <gtest/gtest.h>

#include <cstdlib>

#include "ldrn_server/archive/archive.hpp"
#include "proto/dds.hpp"
#include "tests/dds/harness.hpp"

namespace ldrn::testing {
namespace {

using namespace std::chrono_literals;
using namespace proto;

constexpr int kEpochs = 5;

ObservationMsg epoch_of(const std::string& id, int i) {
  ObservationMsg m;
  m.source_id = id;
  m.seq = static_cast<uint32_t>(i);
  m.epoch.time = gnss::GpsTime::from_week_tow(2320, 116400.0 + i);
  gnss::SatObs s{{gnss::System::Gps, 5}, {}};
  gnss::SignalObs o;
  o.sig = gnss::signals::kGpsL1CA;
  o.pseudorange_m = 2.1e7;
  o.carrier_cyc = 1.1e8;
  o.cn0_dbhz = 45;
  s.signals.push_back(o);
  m.epoch.sats.push_back(s);
  return m;
}

StationInfoMsg info_of(const std::string& id) {
  StationInfoMsg s;
  s.station_id = id;
  s.arp_ecef_m = {-3817680.727, 3562839.5216, 3650159.2407};
  return s;
}

// A station's two writers (StationInfo, v2 observations) in the given partitions.
struct StationWriters {
  MsgWriter<StationInfoMsg> info;
  ObservationWriterV2 obs;
  static gnss::Result<StationWriters> create(const Participant& p, const Partitions& parts) {
    auto info = MsgWriter<StationInfoMsg>::create(p, topics::kStationInfo, QosProfile::kState, parts);
    if (!info) return info.error();
    auto obs = ObservationWriterV2::create(p, topics::kObservationV2, QosProfile::kArchive, parts);
    if (!obs) return obs.error();
    return StationWriters{std::move(*info), std::move(*obs)};
  }
  // StationInfo of `id`, then kEpochs epochs of `id` starting at epoch index i0.
  void publish_as(const std::string& id, int i0) {
    ASSERT_TRUE(info.write(info_of(id)).ok());
    std::this_thread::sleep_for(200ms);
    for (int i = 0; i < kEpochs; ++i) ASSERT_TRUE(obs.write(epoch_of(id, i0 + i)).ok());
  }
};

// Waits until the server has accepted or rejected n_samples station samples (StationInfo +
// observations), stops it and returns the status seen last.
nlohmann::json settle(Server& srv, int n_rejected) {
  std::optional<nlohmann::json> j;
  wait_for([&] {
    j = srv.status();
    return j && (*j)["rejected"]["wrong_partition"].get<int>() >= n_rejected &&
           (*j)["archive"]["epochs_archived_this_run"].get<int>() >= 2 * kEpochs;
  }, 20s);
  std::this_thread::sleep_for(500ms);  // anything later would show in the counts
  j = srv.status();
  srv.proc->signal(SIGTERM);
  EXPECT_EQ(srv.proc->wait(10s), 0) << srv.proc->log();
  return j ? *j : nlohmann::json::object();
}

TEST(Network, StationSamplesOnlyFromTheirOwnPartition) {
  const DomainLease lease;
  TempDir d("impersonation");
  const std::string archive = d / "a.sqlite";
  Server srv(d, lease.domain(), archive);
  ASSERT_GT(srv.port(), 0) << srv.proc->log();
  auto p = Participant::create(lease.domain());
  ASSERT_TRUE(p.ok()) << p.error().message();
  auto base1 = StationWriters::create(*p, {partitions::station("base1")});
  auto older = StationWriters::create(*p, {});  // a station older than the partitions
  ASSERT_TRUE(base1.ok() && older.ok());
  ASSERT_GE(base1->obs.wait_matched(1, 10s), 1);
  ASSERT_GE(older->obs.wait_matched(1, 10s), 1);

  base1->publish_as("base1", 0);
  base1->publish_as("base2", 100);  // base1 publishing as base2
  older->publish_as("base3", 200);
  const auto j = settle(srv, 1 + kEpochs);
  EXPECT_EQ(j["rejected"]["wrong_partition"], 1 + kEpochs) << j.dump(1);
  EXPECT_EQ(j["rejected_total"], 1 + kEpochs) << j.dump(1);
  EXPECT_EQ(j["station_samples_default_partition"], 1 + kEpochs) << j.dump(1);
  auto a = server::Archive::open(archive, {true, 0});
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->seqs_of("base1").size(), static_cast<size_t>(kEpochs));
  EXPECT_TRUE(a->seqs_of("base2").empty()) << "the impersonated station's epochs were archived";
  EXPECT_EQ(a->seqs_of("base3").size(), static_cast<size_t>(kEpochs));
  EXPECT_NE(srv.proc->log().find("rejected (wrong_partition): StationInfo(base2)"), std::string::npos) << srv.proc->log();
}

// Sets an environment variable for the scope, restoring the old value after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* v = std::getenv(name)) old_ = v;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_) ::setenv(name_, old_->c_str(), 1);
    else ::unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(Network, SecuredStationCannotPublishAsAnother) {
  if (std::system("command -v openssl > /dev/null") != 0) GTEST_SKIP() << "openssl not installed";
  const DomainLease lease;
  TempDir d("impersonation_secure");
  const std::string pki = d / "pki";
  const std::string make = "bash deploy/security/make-pki.sh " + pki + " --stations base1,base2 > " + d / "pki.log" + " 2>&1";
  ASSERT_EQ(std::system(make.c_str()), 0) << read_file(d / "pki.log");
  const std::string secure = "file://" + std::filesystem::absolute("deploy/security/secure.xml").string();
  // Cyclone reads the configuration (and expands LDRN_PKI / LDRN_NODE) when a domain is created:
  // the server process inherits the environment at spawn, this process's participant after.
  const ScopedEnv uri("CYCLONEDDS_URI", std::string(LDRN_DDS_URI) + "," + secure);
  const ScopedEnv dir("LDRN_PKI", pki);
  std::optional<ScopedEnv> node;
  node.emplace("LDRN_NODE", "server");
  const std::string archive = d / "a.sqlite";
  Server srv(d, lease.domain(), archive);
  ASSERT_GT(srv.port(), 0) << srv.proc->log();
  node.emplace("LDRN_NODE", "station_base1");
  auto p = Participant::create(lease.domain());
  ASSERT_TRUE(p.ok()) << p.error().message();

  // Access control: base1's grant allows its own partition only.
  auto as_base2 = StationWriters::create(*p, {partitions::station("base2")});
  ASSERT_FALSE(as_base2.ok());
  EXPECT_NE(as_base2.error().message().find("Not Allowed By Security"), std::string::npos) << as_base2.error().message();
  auto in_default = StationWriters::create(*p, {});
  ASSERT_FALSE(in_default.ok());
  EXPECT_NE(in_default.error().message().find("Not Allowed By Security"), std::string::npos) << in_default.error().message();

  // The server: "base2" in samples written in base1's own partition.
  auto base1 = StationWriters::create(*p, {partitions::station("base1")});
  ASSERT_TRUE(base1.ok()) << base1.error().message();
  ASSERT_GE(base1->obs.wait_matched(1, 30s), 1) << srv.proc->log();
  ASSERT_GE(base1->info.wait_matched(1, 30s), 1) << srv.proc->log();
  base1->publish_as("base1", 0);
  base1->publish_as("base2", 100);
  base1->publish_as("base1", 10);  // base1 itself is still archived after
  const auto j = settle(srv, 1 + kEpochs);
  EXPECT_EQ(j["rejected"]["wrong_partition"], 1 + kEpochs) << j.dump(1);
  auto a = server::Archive::open(archive, {true, 0});
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->seqs_of("base1").size(), static_cast<size_t>(2 * kEpochs));
  EXPECT_TRUE(a->seqs_of("base2").empty()) << "the impersonated station's epochs were archived";
}

}  // namespace
}  // namespace ldrn::testing
