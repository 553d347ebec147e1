#include "ldrn_server/config/server_config.hpp"

#include "common/config/toml_table.hpp"
#include "proto/convert.hpp"

namespace ldrn::server {

gnss::Result<ServerConfig> parse_server_config(const std::string& text, const std::string& name) {
  ServerConfig c;
  config::TomlFields f(text, name);
  f.get("server", "id", c.id);
  f.get("dds", "domain_id", c.domain_id, 0, 230);
  f.get("archive", "path", c.archive_path);
  f.get("archive", "commit_period_ms", c.commit_period_ms, 1, 10000);
  f.get("archive", "retention_hours", c.retention_hours, 0, 1e6);
  f.get("assist", "age_of_data_ms", c.age_of_data_ms, 0, 1000);
  f.get("assist", "silent_after_s", c.silent_after_s, 0.1, 60);
  f.get("validation", "max_time_offset_s", c.max_time_offset_s, 1, 1e6);
  f.get("validation", "unknown_station_grace_s", c.unknown_station_grace_s, 0, 60);
  f.get("bits", "fusion_window_ms", c.fusion_window_ms, 1, 10000);
  f.get("bits", "fusion_expect_recent_s", c.fusion_expect_recent_s, 0.1, 3600);
  f.get("bits", "fusion_observed_quorum", c.fusion_observed_quorum, 0, 1000);
  f.get("http", "enabled", c.http_enabled);
  f.get("http", "bind", c.http_bind);
  f.get("http", "port", c.http_port, 0, 65535);
  auto& n = c.ntrip;
  f.get("ntrip", "port", n.port, 0, 65535);
  f.get("ntrip", "bind", n.bind);
  f.get("ntrip", "users_file", n.users_file);
  f.get("ntrip", "tls_cert", n.tls_cert);
  f.get("ntrip", "tls_key", n.tls_key);
  f.get("ntrip", "msm_interval_s", n.msm_interval_s, 0, 3600);
  f.get("ntrip", "arp_interval_s", n.arp_interval_s, 0.1, 3600);
  f.get("ntrip", "descriptor_interval_s", n.descriptor_interval_s, 0.1, 3600);
  f.get("ntrip", "ephemeris_interval_s", n.ephemeris_interval_s, 1, 3600);
  f.get("ntrip", "max_clients", n.max_clients, 1, 100000);
  f.get("ntrip", "max_clients_per_address", n.max_clients_per_address, 1, 100000);
  f.get("ntrip", "max_uploads", n.max_uploads, 0, 10000);
  f.get("ntrip", "client_queue_max_bytes", n.client_queue_max_bytes, 4096, 1000000000);
  f.get("ntrip", "request_timeout_s", n.request_timeout_s, 0.1, 600);
  f.get("ntrip", "near_gga_timeout_s", n.near_gga_timeout_s, 1, 3600);
  f.get("ntrip", "near_switch_margin_m", n.near_switch_margin_m, 0, 1e6);
  f.get("ntrip", "upload_mount_keep_s", n.upload_mount_keep_s, 0, 86400);
  if (auto s = f.finish(); !s) return s.error();
  if (n.tls_cert.empty() != n.tls_key.empty())
    return gnss::Error{name + ":ntrip." + (n.tls_cert.empty() ? "tls_cert" : "tls_key"), "tls_cert and tls_key go together"};
  if (auto s = proto::check_id(c.id, name + ":server.id"); !s) return s.error();
  if (c.archive_path.empty()) return gnss::Error{name + ":archive.path", "empty"};
  return c;
}

gnss::Result<ServerConfig> load_server_config(const std::string& path) {
  if (path.empty()) return parse_server_config("", "<defaults>");
  auto text = config::TomlFields::read_file(path);
  if (!text) return text.error();
  return parse_server_config(*text, path);
}

}  // namespace ldrn::server
