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
//   fusion_window_ms   = 200          # collect stations' streams of one span this long, then vote (1..10000)
//   [http]
//   enabled            = true
//   bind               = "127.0.0.1"  # loopback by default
//   port               = 8470         # 0 = any free port (printed at start-up)
#include <string>

#include "common/gnss/result.hpp"

namespace ldrn::server {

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
  int fusion_window_ms = 200;
  bool http_enabled = true;
  std::string http_bind = "127.0.0.1";
  int http_port = 8470;
};

gnss::Result<ServerConfig> parse_server_config(const std::string& toml_text, const std::string& name);
gnss::Result<ServerConfig> load_server_config(const std::string& path);  // "" = defaults

}  // namespace ldrn::server
