#include <gtest/gtest.h>

#include "ldrn_server/config/server_config.hpp"

namespace ldrn::server {
namespace {

TEST(ServerConfig, DefaultsAndKeys) {
  auto d = parse_server_config("", "s.toml");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->age_of_data_ms, 0);
  auto c = parse_server_config(R"(
[server]
id = "srv1"
[dds]
domain_id = 3
[archive]
path = "/tmp/x.sqlite"
commit_period_ms = 50
retention_hours = 24
[assist]
age_of_data_ms = 200
silent_after_s = 1.5
[validation]
max_time_offset_s = 60
unknown_station_grace_s = 1
[bits]
fusion_window_ms = 100
[http]
enabled = false
bind = "127.0.0.1"
port = 0
)", "s.toml");
  ASSERT_TRUE(c.ok()) << c.error().message();
  EXPECT_EQ(c->age_of_data_ms, 200);
  EXPECT_EQ(c->archive_path, "/tmp/x.sqlite");
  EXPECT_FALSE(c->http_enabled);
}

TEST(ServerConfig, NtripSection) {
  auto d = parse_server_config("", "s.toml");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->ntrip.port, 0);  // off by default
  EXPECT_TRUE(d->ntrip.users_file.empty());
  auto c = parse_server_config(R"(
[ntrip]
port = 2101
users_file = "u.txt"
tls_cert = "c.pem"
tls_key = "k.pem"
msm_interval_s = 0
arp_interval_s = 5
descriptor_interval_s = 60
ephemeris_interval_s = 30
max_clients = 300
client_queue_max_bytes = 65536
near_switch_margin_m = 500
)", "s.toml");
  ASSERT_TRUE(c.ok()) << c.error().message();
  EXPECT_EQ(c->ntrip.port, 2101);
  EXPECT_EQ(c->ntrip.users_file, "u.txt");
  EXPECT_EQ(c->ntrip.msm_interval_s, 0);
  EXPECT_EQ(c->ntrip.arp_interval_s, 5);
  EXPECT_EQ(c->ntrip.max_clients, 300);
  EXPECT_EQ(c->ntrip.client_queue_max_bytes, 65536);
  auto e = parse_server_config("[ntrip]\ntls_cert = \"c.pem\"\n", "s.toml");
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().where, "s.toml:ntrip.tls_key");
  EXPECT_FALSE(parse_server_config("[ntrip]\narp_interval_s = 0\n", "s.toml").ok());
  EXPECT_FALSE(parse_server_config("[ntrip]\nport = -1\n", "s.toml").ok());
  EXPECT_FALSE(parse_server_config("[ntrip]\nrate = 1\n", "s.toml").ok());
}

TEST(ServerConfig, Rejects) {
  EXPECT_FALSE(parse_server_config("[assist]\nage_of_data_ms = 1500\n", "s.toml").ok());
  EXPECT_FALSE(parse_server_config("[assist]\nage_ms = 15\n", "s.toml").ok());
  EXPECT_FALSE(parse_server_config("[http]\nport = 70000\n", "s.toml").ok());
  EXPECT_FALSE(parse_server_config("[archive]\npath = 3\n", "s.toml").ok());
}

}  // namespace
}  // namespace ldrn::server
