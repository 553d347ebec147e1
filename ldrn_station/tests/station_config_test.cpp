#include <gtest/gtest.h>

#include "ldrn_station/config/station_config.hpp"

namespace ldrn::station {
namespace {

TEST(StationConfig, ParsesEveryKey) {
  auto c = parse_station_config(R"(
[station]
id = "base1"
name = "roof"
arp_ecef_m = [-3817680.727, 3562839.5216, 3650159.2407]
antenna_type = "TRM59800.00     NONE"
receiver_type = "SEPT"
[dds]
domain_id = 7
station_partition = false
[publish]
heartbeat_period_s = 0.5
ephemeris_period_s = 60
station_info_period_s = 5
wait_subscribers = 1
wait_timeout_s = 3
lnav_predictions = false
[symbols]
log = "sim/nav_symbols.txt"
signals = ["S1C", "G1C"]
error_model = "none"
extra_error_rate = 0.01
seed = 9
)", "cfg/s.toml");
  ASSERT_TRUE(c.ok()) << c.error().message();
  EXPECT_EQ(c->id, "base1");
  EXPECT_EQ(c->domain_id, 7u);
  EXPECT_FALSE(c->station_partition);
  EXPECT_DOUBLE_EQ((*c->arp_ecef_m)[0], -3817680.727);
  EXPECT_EQ(c->wait_subscribers, 1);
  EXPECT_DOUBLE_EQ(c->heartbeat_period_s, 0.5);
  EXPECT_FALSE(c->lnav_predictions);
  EXPECT_EQ(c->symbols_log, "cfg/sim/nav_symbols.txt");  // relative to the config file
  ASSERT_EQ(c->symbol_signals.size(), 2u);
  EXPECT_EQ(c->symbol_signals[0], gnss::signals::kSbasL1);
  EXPECT_EQ(c->symbol_signals[1], gnss::signals::kGpsL1CA);
  EXPECT_FALSE(c->symbol_errors_cn0);
  EXPECT_DOUBLE_EQ(c->symbol_extra_error_rate, 0.01);
  EXPECT_EQ(c->symbol_seed, 9u);
  // Defaults: SBAS L1, C/N0 errors, no log.
  auto d = parse_station_config("[station]\nid = \"a\"\n", "s.toml");
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(d->symbols_log.empty());
  EXPECT_TRUE(d->symbol_errors_cn0);
  ASSERT_EQ(d->symbol_signals.size(), 1u);
  EXPECT_EQ(d->symbol_signals[0], gnss::signals::kSbasL1);
}

TEST(StationConfig, Rejects) {
  EXPECT_FALSE(parse_station_config("[station]\nname = \"x\"\n", "s.toml").ok());  // id required
  auto u = parse_station_config("[station]\nid = \"a\"\ncolour = 1\n", "s.toml");
  ASSERT_FALSE(u.ok());
  EXPECT_NE(u.error().where.find("s.toml:3:station.colour"), std::string::npos) << u.error().message();
  EXPECT_FALSE(parse_station_config("[station]\nid = \"a b\"\n", "s.toml").ok());
  EXPECT_FALSE(parse_station_config("[station]\nid = \"a\"\n[dds]\ndomain_id = 300\n", "s.toml").ok());
  EXPECT_FALSE(parse_station_config("[station]\nid = \"a\"\narp_ecef_m = [1, 2]\n", "s.toml").ok());
  EXPECT_FALSE(parse_station_config("[station]\nid = \"a\"\n[publish]\nheartbeat_period_s = \"x\"\n", "s.toml").ok());
  EXPECT_FALSE(parse_station_config("[station\n", "s.toml").ok());
  auto m = parse_station_config("[station]\nid = \"a\"\n[symbols]\nerror_model = \"awgn\"\n", "s.toml");
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message().find("symbols.error_model"), std::string::npos) << m.error().message();
  EXPECT_FALSE(parse_station_config("[station]\nid = \"a\"\n[symbols]\nsignals = [\"X1C\"]\n", "s.toml").ok());
  EXPECT_FALSE(parse_station_config("[station]\nid = \"a\"\n[symbols]\nsignals = \"S1C\"\n", "s.toml").ok());
  EXPECT_FALSE(parse_station_config("[station]\nid = \"a\"\n[symbols]\nextra_error_rate = 0.7\n", "s.toml").ok());
}

// The documented example (deploy/network/config/station.toml) is a valid config with the defaults.
TEST(StationConfig, DocumentedExampleLoads) {
  auto c = load_station_config("deploy/network/config/station.toml");
  ASSERT_TRUE(c.ok()) << c.error().message();
  const StationConfig d;
  EXPECT_EQ(c->id, "base1");
  EXPECT_EQ(c->heartbeat_period_s, d.heartbeat_period_s);
  EXPECT_EQ(c->lnav_predictions, d.lnav_predictions);
  EXPECT_TRUE(c->station_partition);
  EXPECT_TRUE(c->symbols_log.empty());
  EXPECT_EQ(c->symbol_signals, d.symbol_signals);
  EXPECT_EQ(c->symbol_errors_cn0, d.symbol_errors_cn0);
}

TEST(StationConfig, SourceKindsAndTheirRequiredKeys) {
  const std::string head = "[station]\nid = \"s1\"\n[source]\n";
  auto c = parse_station_config(head + "kind = \"sigmf\"\npaths = [\"l1.sigmf-meta\", \"/abs/l2.sigmf-meta\"]\n"
                                "receiver_config = \"rx.toml\"\nrealtime = true\n", "/etc/ldrn/station.toml");
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_EQ(c->source_kind, "sigmf");
  ASSERT_EQ(c->source_paths.size(), 2u);
  EXPECT_EQ(c->source_paths[0], "/etc/ldrn/l1.sigmf-meta");  // relative to the config file
  EXPECT_EQ(c->source_paths[1], "/abs/l2.sigmf-meta");
  EXPECT_EQ(c->receiver_config, "/etc/ldrn/rx.toml");
  EXPECT_TRUE(c->source_realtime);
  auto p = parse_station_config(head + "kind = \"pipe\"\npaths = [\"-\"]\nsample_rate_hz = 4e6\n", "x.toml");
  ASSERT_TRUE(p) << p.error().message();
  EXPECT_EQ(p->source_paths[0], "-");
  const auto err = [&](const std::string& body) {
    auto r = parse_station_config(head + body, "x.toml");
    return r ? std::string() : r.error().message();
  };
  EXPECT_NE(err("kind = \"usrp\"\n").find("source.kind"), std::string::npos);
  EXPECT_NE(err("kind = \"sigmf\"\n").find("source.paths"), std::string::npos);
  EXPECT_NE(err("kind = \"pipe\"\npaths = [\"-\"]\n").find("source.sample_rate_hz"), std::string::npos);
  EXPECT_NE(err("kind = \"tcp\"\nsample_rate_hz = 4e6\n").find("source.host"), std::string::npos);
  EXPECT_NE(err("kind = \"rinex\"\nbogus = 1\n").find("bogus"), std::string::npos);
}

TEST(StationConfig, SbasBatchKeys) {
  const std::string head = "[station]\nid = \"st1\"\n[symbols]\n";
  auto c = parse_station_config(head + "batch_symbols = 50\nmax_latency_s = 0.2\ncorrected = true\npublished_log = \"pub.txt\"\n",
                                "cfg/s.toml");
  ASSERT_TRUE(c.ok()) << c.error().message();
  EXPECT_EQ(c->symbol_batch_symbols, 50);
  EXPECT_DOUBLE_EQ(c->symbol_max_latency_s, 0.2);
  EXPECT_TRUE(c->symbol_corrected);
  EXPECT_EQ(c->symbols_published_log, "cfg/pub.txt");
  auto d = parse_station_config(head + "batch_symbols = 30\n", "s.toml");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message().find("s.toml:symbols.batch_symbols"), std::string::npos) << d.error().message();
  auto e = parse_station_config(head + "batch_symbols = 50\nmax_latency_s = 0.05\n", "s.toml");
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message().find("symbols.max_latency_s"), std::string::npos) << e.error().message();
}

}  // namespace
}  // namespace ldrn::station

namespace ldrn::station {
namespace {

TEST(StationConfig, NtripPushTables) {
  auto c = parse_station_config(R"([station]
id = "base1"
[[ntrip_push]]
host = "127.0.0.1"
port = 2102
version = 1
password = "pw"
msm = 4
rtcm_station_id = 12
msm_interval_s = 0
arp_interval_s = 5
descriptor_interval_s = 20
ephemeris_interval_s = 30
reconnect_interval_s = 1
queue_max_bytes = 65536
[[ntrip_push]]
host = "caster.example"
mountpoint = "LDRN_B1"
user = "st"
password = "secret"
)", "s.toml");
  ASSERT_TRUE(c.ok()) << c.error().message();
  ASSERT_EQ(c->ntrip_push.size(), 2u);
  const auto& a = c->ntrip_push[0];
  EXPECT_EQ(a.port, 2102);
  EXPECT_EQ(a.version, 1);
  EXPECT_EQ(a.mountpoint, "base1");  // default: the station id
  EXPECT_EQ(a.msm, 4);
  EXPECT_EQ(a.rtcm_station_id, 12);
  EXPECT_EQ(a.msm_interval_s, 0.0);
  EXPECT_EQ(a.queue_max_bytes, 65536);
  const auto& b = c->ntrip_push[1];
  EXPECT_EQ(b.version, 2);
  EXPECT_EQ(b.port, 2101);
  EXPECT_EQ(b.mountpoint, "LDRN_B1");
  EXPECT_EQ(b.msm, 7);
  EXPECT_TRUE(parse_station_config("[station]\nid = \"a\"\n", "s.toml")->ntrip_push.empty());
  // Errors name the table element and key.
  auto e = parse_station_config("[station]\nid = \"a\"\n[[ntrip_push]]\nhost = \"h\"\nmsm = 5\n", "s.toml");
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().where.find("ntrip_push[0].msm"), std::string::npos) << e.error().message();
  EXPECT_FALSE(parse_station_config("[station]\nid = \"a\"\n[[ntrip_push]]\nport = 2101\n", "s.toml").ok());  // host required
  EXPECT_FALSE(parse_station_config("[station]\nid = \"a\"\n[[ntrip_push]]\nhost = \"h\"\ncolour = 1\n", "s.toml").ok());
  EXPECT_FALSE(parse_station_config("[station]\nid = \"a\"\n[[ntrip_push]]\nhost = \"h\"\nmountpoint = \"a b\"\n", "s.toml").ok());
  EXPECT_FALSE(parse_station_config("[station]\nid = \"a\"\n[[ntrip_push]]\nhost = \"h\"\nversion = 3\n", "s.toml").ok());
}

}  // namespace
}  // namespace ldrn::station
