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
  f.get("http", "enabled", c.http_enabled);
  f.get("http", "bind", c.http_bind);
  f.get("http", "port", c.http_port, 0, 65535);
  if (auto s = f.finish(); !s) return s.error();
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
