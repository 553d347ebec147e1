#pragma once
// ldrn_server node: subscribes to every station, validates and archives everything (SQLite),
// republishes assistance (ephemerides, station infos, each station's observations with an
// optional added age of data, fused bit streams), answers rovers' StationRequests, and serves
// an HTTP status page + JSON API. --replay publishes an archived time range as if live.
#include <atomic>
#include <optional>
#include <string>

#include "ldrn_server/config/server_config.hpp"

namespace ldrn::server {

struct ServerArgs {
  std::string config_path;            // "" = defaults
  std::optional<uint32_t> domain_id;  // overrides
  std::optional<std::string> archive_path;
  std::optional<int> http_port;
  std::optional<int> ntrip_port;      // overrides [ntrip] port (0 = off)
  std::optional<int> age_of_data_ms;
  std::optional<std::string> replay_from, replay_to;  // GPST times (gnss::parse_gps_time)
  double speed = 1.0;
  std::optional<double> sync_wall_s;  // replay: UNIX time at which replay_from plays
  std::string port_file;              // write the HTTP port here once listening (tests)
  bool quiet = false;
};

int run_server(const ServerArgs& a, const std::atomic<bool>& stop);

}  // namespace ldrn::server
