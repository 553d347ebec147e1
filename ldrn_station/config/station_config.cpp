#include "ldrn_station/config/station_config.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "common/config/toml_table.hpp"
#include "proto/convert.hpp"

namespace ldrn::station {

gnss::Result<StationConfig> parse_station_config(const std::string& text, const std::string& name) {
  StationConfig c;
  config::TomlFields f(text, name, {"ntrip_push"});
  f.get("station", "id", c.id);
  f.get("station", "name", c.name);
  std::array<double, 3> v{};
  bool has = false;
  f.get3("station", "arp_ecef_m", v, has);
  if (has) c.arp_ecef_m = v;
  f.get3("station", "arp_llh", v, has);
  if (has) c.arp_llh = v;
  f.get("station", "antenna_type", c.antenna_type);
  f.get("station", "receiver_type", c.receiver_type);
  f.get("dds", "domain_id", c.domain_id, 0, 230);
  f.get("dds", "station_partition", c.station_partition);
  f.get("publish", "heartbeat_period_s", c.heartbeat_period_s, 0.05, 60);
  f.get("publish", "ephemeris_period_s", c.ephemeris_period_s, 1, 3600);
  f.get("publish", "station_info_period_s", c.station_info_period_s, 1, 3600);
  f.get("publish", "wait_subscribers", c.wait_subscribers, 0, 1000);
  f.get("publish", "wait_timeout_s", c.wait_timeout_s, 0.1, 3600);
  f.get("publish", "lnav_predictions", c.lnav_predictions);
  f.get("symbols", "log", c.symbols_log);
  std::vector<std::string> sigs;
  bool has_sigs = false;
  f.get_strings("symbols", "signals", sigs, has_sigs);
  std::string model = "cn0";
  f.get("symbols", "error_model", model);
  f.get("symbols", "extra_error_rate", c.symbol_extra_error_rate, 0.0, 0.5);
  int64_t seed = 1;
  f.get("symbols", "seed", seed, 0, 9.0e15);
  c.symbol_seed = static_cast<uint64_t>(seed);
  f.get("symbols", "batch_symbols", c.symbol_batch_symbols, 1, 250);
  f.get("symbols", "max_latency_s", c.symbol_max_latency_s, 0.002, 2.0);
  f.get("symbols", "corrected", c.symbol_corrected);
  f.get("symbols", "published_log", c.symbols_published_log);
  f.get("source", "kind", c.source_kind);
  bool has_paths = false;
  f.get_strings("source", "paths", c.source_paths, has_paths);
  f.get("source", "host", c.source_host);
  f.get("source", "port", c.source_port, 0, 65535);
  f.get("source", "datatype", c.source_datatype);
  f.get("source", "sample_rate_hz", c.source_sample_rate_hz, 0.0, 1e9);
  f.get("source", "center_frequency_hz", c.source_center_frequency_hz, 0.0, 1e10);
  f.get("source", "start_gpst", c.source_start_gpst);
  f.get("source", "realtime", c.source_realtime);
  f.get("source", "receiver_config", c.receiver_config);
  for (auto& t : f.tables("ntrip_push")) {
    NtripPushConfig p;
    t.get("host", p.host);
    t.get("port", p.port, 1, 65535);
    t.get("mountpoint", p.mountpoint);
    t.get("version", p.version, 1, 2);
    t.get("user", p.user);
    t.get("password", p.password);
    t.get("msm", p.msm, 4, 7);
    t.get("rtcm_station_id", p.rtcm_station_id, 0, 4095);
    t.get("msm_interval_s", p.msm_interval_s, 0.0, 3600.0);
    t.get("arp_interval_s", p.arp_interval_s, 1e-3, 3600.0);
    t.get("descriptor_interval_s", p.descriptor_interval_s, 1e-3, 3600.0);
    t.get("ephemeris_interval_s", p.ephemeris_interval_s, 1e-3, 3600.0);
    t.get("reconnect_interval_s", p.reconnect_interval_s, 0.1, 3600.0);
    t.get("queue_max_bytes", p.queue_max_bytes, 1024, int64_t{64} << 20);
    if (p.host.empty()) t.fail("host", "required");
    if (p.msm != 4 && p.msm != 7) t.fail("msm", "expected 4 or 7");
    const auto mount_char = [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.' || ch == '-'; };
    if (!std::all_of(p.mountpoint.begin(), p.mountpoint.end(), mount_char)) t.fail("mountpoint", "a character outside [A-Za-z0-9_.-]");
    if (p.version == 1 && p.password.find(' ') != std::string::npos) t.fail("password", "a v1 SOURCE password cannot contain a space");
    t.finish();
    c.ntrip_push.push_back(std::move(p));
  }
  if (auto s = f.finish(); !s) return s.error();
  for (auto& p : c.ntrip_push)
    if (p.mountpoint.empty()) p.mountpoint = c.id;
  if (c.source_kind != "rinex" && c.source_kind != "sigmf" && c.source_kind != "pipe" && c.source_kind != "tcp")
    return gnss::Error{name + ":source.kind", "\"" + c.source_kind + "\": expected rinex, sigmf, pipe or tcp"};
  if ((c.source_kind == "sigmf" || c.source_kind == "pipe") && c.source_paths.empty())
    return gnss::Error{name + ":source.paths", "kind " + c.source_kind + " needs at least one path"};
  if (c.source_kind == "pipe" && c.source_paths.size() != 1)
    return gnss::Error{name + ":source.paths", "kind pipe takes one path"};
  if (c.source_kind == "tcp" && (c.source_host.empty() || c.source_port == 0))
    return gnss::Error{name + ":source.host", "kind tcp needs host and port"};
  if ((c.source_kind == "pipe" || c.source_kind == "tcp") && !(c.source_sample_rate_hz > 0))
    return gnss::Error{name + ":source.sample_rate_hz", "kind " + c.source_kind + " needs the sample rate"};
  const auto dir = std::filesystem::path(name).parent_path();
  for (auto& p : c.source_paths)
    if (p != "-" && std::filesystem::path(p).is_relative()) p = (dir / p).string();
  if (!c.receiver_config.empty() && std::filesystem::path(c.receiver_config).is_relative())
    c.receiver_config = (dir / c.receiver_config).string();
  if (model != "cn0" && model != "none")
    return gnss::Error{name + ":symbols.error_model", "\"" + model + "\": expected \"cn0\" or \"none\""};
  c.symbol_errors_cn0 = model == "cn0";
  if (has_sigs) {
    c.symbol_signals.clear();
    for (const auto& x : sigs) {
      const auto sys = x.size() == 3 ? gnss::system_from_rinex_char(x[0]) : std::nullopt;
      if (!sys) return gnss::Error{name + ":symbols.signals", "\"" + x + "\": expected system letter + RINEX code, e.g. S1C"};
      c.symbol_signals.push_back(gnss::Signal{*sys, x[1], x[2]});
    }
  }
  if (!c.symbols_log.empty() && std::filesystem::path(c.symbols_log).is_relative())
    c.symbols_log = (std::filesystem::path(name).parent_path() / c.symbols_log).string();
  if (!c.symbols_published_log.empty() && std::filesystem::path(c.symbols_published_log).is_relative())
    c.symbols_published_log = (std::filesystem::path(name).parent_path() / c.symbols_published_log).string();
  if (500 % c.symbol_batch_symbols != 0)
    return gnss::Error{name + ":symbols.batch_symbols", std::to_string(c.symbol_batch_symbols) + " does not divide 500"};
  if (c.symbol_max_latency_s < c.symbol_batch_symbols * 0.002 - 1e-12)
    return gnss::Error{name + ":symbols.max_latency_s", "shorter than a batch (batch_symbols x 2 ms)"};
  if (auto s = proto::check_id(c.id, name + ":station.id"); !s) return s.error();
  if (c.name.size() > proto::kMaxNameChars) return gnss::Error{name + ":station.name", "longer than 63 characters"};
  if (c.arp_ecef_m && c.arp_llh) return gnss::Error{name + ":station.arp_llh", "give arp_ecef_m or arp_llh, not both"};
  if (c.arp_llh && (std::abs((*c.arp_llh)[0]) > 90 || std::abs((*c.arp_llh)[1]) > 360))
    return gnss::Error{name + ":station.arp_llh", "latitude/longitude out of range"};
  if (c.antenna_type.size() > proto::kMaxIdChars) return gnss::Error{name + ":station.antenna_type", "longer than 31 characters"};
  if (c.receiver_type.size() > proto::kMaxIdChars) return gnss::Error{name + ":station.receiver_type", "longer than 31 characters"};
  return c;
}

gnss::Result<StationConfig> load_station_config(const std::string& path) {
  auto text = config::TomlFields::read_file(path);
  if (!text) return text.error();
  return parse_station_config(*text, path);
}

}  // namespace ldrn::station
