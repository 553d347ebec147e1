#pragma once
// ldrn_server configuration (TOML). Every key (see deploy/config/server.toml):
//
//   [server]
//   id                 = "server"     # node id in heartbeats and fused bit streams
//   [dds]
//   domain_id          = 0            # 0..230
//   [archive]
//   path               = "ldrn_archive.sqlite"  # SQLite file (created; WAL mode)
//   commit_period_ms   = 100          # batch writes into one transaction per period (1..10000)
//   retention_hours    = 0            # delete data older than this behind the network time (0 = keep)
//   [assist]
//   age_of_data_ms     = 0            # added age of data of republished observations (0..1000)
//   silent_after_s     = 1.0          # a station with no epoch for this long is not offered (0.1..60)
//   [validation]
//   max_time_offset_s  = 300          # reject epochs further than this from the network time (1..1e6)
//   unknown_station_grace_s = 2.0     # hold epochs of a station without StationInfo this long (0..60)
//   [bits]
//   fusion_window_ms   = 1000         # vote a span when every regular station has sent it, at the latest
//                                   # this long after its first stream (1..10000; fusion_collector.hpp)
//   fusion_expect_recent_s = 10      # "regular": sent a stream of the satellite/signal within this (0.1..3600)
//   fusion_observed_quorum = 3       # vote an observed (SBAS) span as soon as this many stations sent it
//                                   # and agree on every symbol (0 = off: wait as above; 0..1000)
//   [http]
//   enabled            = true
//   bind               = "127.0.0.1"  # loopback by default
//   port               = 8470         # 0 = any free port (printed at start-up)
//   [ntrip]                           # the NTRIP caster (ldrn_server/ntrip/caster.hpp)
//   port               = 0            # TCP port, 0 = off (2101 is NTRIP's usual port)
//   bind               = "127.0.0.1"  # loopback by default
//   users_file         = "users.txt"  # absent = open mountpoints and uploads (loopback demos);
//                                     # written by `ldrn_ntrip adduser` (ldrn_server/ntrip/users.hpp)
//   tls_cert           = "cert.pem"   # PEM certificate chain and key: both or neither (TLS only)
//   tls_key            = "key.pem"
//   msm_interval_s     = 1            # MSM7 (1077/1097/1107) period in data time, 0 = every epoch (0..3600)
//   arp_interval_s     = 10           # 1006 station position (0.1..3600)
//   descriptor_interval_s = 30        # 1033 antenna/receiver descriptors (0.1..3600)
//   ephemeris_interval_s  = 60        # 1019/1045/1046, every current record (1..3600)
//   max_clients        = 1000         # streaming clients in all (1..100000)
//   max_clients_per_address = 1000    # from one IP address (1..100000)
//   max_uploads        = 100          # concurrent station uploads (0..10000)
//   client_queue_max_bytes = 524288   # a client further behind than this is evicted (4096..1e9)
//   request_timeout_s  = 10           # the request head must arrive within this (0.1..600)
//   near_gga_timeout_s = 20           # NEAR clients without a GGA for this long are dropped (1..3600)
//   near_switch_margin_m = 200        # NEAR switches when another station is closer by this (0..1e6)
//   upload_mount_keep_s = 60          # a finished upload's mountpoint stays this long (wall s) for its
//                                     # source to come back, then leaves the sourcetable (0..86400)
#include <string>

#include "common/gnss/result.hpp"

namespace ldrn::server {

struct NtripConfig {
  int port = 0;  // 0 = off
  std::string bind = "127.0.0.1";
  std::string users_file;  // "" = open
  std::string tls_cert, tls_key;
  double msm_interval_s = 1.0;
  double arp_interval_s = 10.0;
  double descriptor_interval_s = 30.0;
  double ephemeris_interval_s = 60.0;
  int64_t max_clients = 1000;
  int64_t max_clients_per_address = 1000;
  int64_t max_uploads = 100;
  int64_t client_queue_max_bytes = 512 * 1024;
  double request_timeout_s = 10.0;
  double near_gga_timeout_s = 20.0;
  double near_switch_margin_m = 200.0;
  double upload_mount_keep_s = 60.0;  // a finished upload's mountpoint stays this long (wall), 0 = removed at once
};

struct ServerConfig {
  std::string id = "server";
  uint32_t domain_id = 0;
  std::string archive_path = "ldrn_archive.sqlite";
  int commit_period_ms = 100;
  double retention_hours = 0;
  int age_of_data_ms = 0;
  double silent_after_s = 1.0;
  double max_time_offset_s = 300;
  double unknown_station_grace_s = 2.0;
  int fusion_window_ms = 1000;
  double fusion_expect_recent_s = 10.0;
  int fusion_observed_quorum = 3;
  bool http_enabled = true;
  std::string http_bind = "127.0.0.1";
  int http_port = 8470;
  NtripConfig ntrip;
};

gnss::Result<ServerConfig> parse_server_config(const std::string& toml_text, const std::string& name);
gnss::Result<ServerConfig> load_server_config(const std::string& path);  // "" = defaults

}  // namespace ldrn::server
