#include "rover/live/live_config.hpp"

#include <filesystem>

#include "common/config/toml_table.hpp"
#include "common/sdr/io/sample_format.hpp"
#include "proto/convert.hpp"
#include "rover/config/rtk_config.hpp"

namespace ldrn::rover {

namespace {

// The [source] table's combinations, and its paths resolved against the file's directory.
gnss::Status check_source(LiveOptions& o, const std::string& name) {
  auto& c = o.streams;
  if (c.kind != "rinex" && c.kind != "sigmf" && c.kind != "pipe" && c.kind != "tcp")
    return gnss::Error{name + ":source.kind", "\"" + c.kind + "\": expected rinex, sigmf, pipe or tcp"};
  if (c.kind == "rinex") return {};
  if ((c.kind == "sigmf" || c.kind == "pipe") && (c.paths.empty() || c.paths.size() > 2))
    return gnss::Error{name + ":source.paths", "kind " + c.kind + " takes one path per band (L1, optionally L2)"};
  if (c.kind == "tcp" && (c.host.empty() || c.port == 0))
    return gnss::Error{name + ":source.host", "kind tcp needs host and port"};
  if ((c.kind == "pipe" || c.kind == "tcp") && !(c.sample_rate_hz > 0))
    return gnss::Error{name + ":source.sample_rate_hz", "kind " + c.kind + " needs the sample rate"};
  if (!c.start_gpst.empty())
    if (auto t = gnss::parse_gps_time(c.start_gpst); !t) return gnss::Error{name + ":source.start_gpst", t.error().what};
  if (c.kind == "pipe" || c.kind == "tcp")
    if (auto t = sdr::io::sample_type_from_string(c.datatype, name + ":source.datatype"); !t) return t.error();
  const auto dir = std::filesystem::path(name).parent_path();
  for (auto& p : c.paths)
    if (p != "-" && std::filesystem::path(p).is_relative()) p = (dir / p).string();
  if (!o.receiver_config.empty() && std::filesystem::path(o.receiver_config).is_relative())
    o.receiver_config = (dir / o.receiver_config).string();
  return {};
}

}  // namespace

sdr::ReceiverOptions rover_receiver_defaults() {
  // The paper's rover receiver (Table 1 row 1): data wipeoff from the network's symbols (LNAV
  // predicted, SBAS observed; E1-B and L2 CM from the receiver's own decisions), hybrid vector
  // tracking with the adaptive B_θ tiers; plus the assisted anchor and hot re-acquisition. A
  // receiver config can turn each off ([wipeoff] enabled, vector, [channel] carrier_adaptive).
  sdr::ReceiverOptions o;
  o.wipeoff.enabled = true;
  o.wipeoff.own_decisions = true;
  o.vector = true;
  o.channel.carrier_adaptive = true;
  o.assisted_anchor.enabled = true;
  o.reacquisition.enabled = true;
  return o;
}

gnss::Result<LiveOptions> parse_live_options(const std::string& text, const std::string& name,
                                             const std::vector<std::string>& overrides) {
  LiveOptions o;
  config::TomlFields f(text, name, {"rtk"});
  f.get("live", "rover_id", o.rover_id);
  std::array<double, 3> v{};
  bool has = false;
  f.get3("live", "approx_ecef_m", v, has);
  if (has) o.approx_ecef_m = v;
  f.get("live", "station_silent_s", o.station_silent_s, 0.1, 10);
  f.get("live", "request_period_s", o.request_period_s, 0.1, 60);
  f.get("live", "nearer_switch_ratio", o.nearer_switch_ratio, 0, 1);
  f.get("live", "start_timeout_s", o.start_timeout_s, 0, 600);
  f.get("live", "base_wait_ms", o.base_wait_ms, 0, 5000);
  f.get("live", "max_base_age_s", o.max_base_age_s, 0.05, 30);
  f.get("live", "assist_candidates", o.assist_candidates, 0, 8);
  f.get("dds", "domain_id", o.domain_id, 0, 230);
  auto& c = o.streams;
  f.get("source", "kind", c.kind);
  bool has_paths = false;
  f.get_strings("source", "paths", c.paths, has_paths);
  f.get("source", "host", c.host);
  f.get("source", "port", c.port, 0, 65535);
  int port_l2 = 0;
  f.get("source", "port_l2", port_l2, 0, 65535);
  if (port_l2 > 0) c.port_l2 = port_l2;
  f.get("source", "datatype", c.datatype);
  f.get("source", "sample_rate_hz", c.sample_rate_hz, 0.0, 1e9);
  f.get("source", "center_frequency_hz", c.center_frequency_hz, 0.0, 1e10);
  f.get("source", "center_frequency_l2_hz", c.center_frequency_l2_hz, 0.0, 1e10);
  f.get("source", "start_gpst", c.start_gpst);
  f.get("source", "realtime", o.realtime);
  f.get("source", "samples_on_network_clock", o.samples_on_network_clock);
  f.get("source", "receiver_config", o.receiver_config);
  if (auto s = f.finish(); !s) return s.error();
  if (auto s = check_source(o, name); !s) return s.error();
  if (auto s = proto::check_id(o.rover_id, name + ":live.rover_id"); !s) return s.error();
  // The [rtk] table goes to the RTK option reader (the only reader of its keys).
  auto rtk = f.table("rtk");
  auto r = parse_rtk_table(rtk, overrides);
  if (!r) return r.error();
  o.rtk = *r;
  return o;
}

gnss::Result<LiveOptions> load_live_options(const std::string& path, const std::vector<std::string>& overrides) {
  if (path.empty()) return parse_live_options("", "<defaults>", overrides);
  auto text = config::TomlFields::read_file(path);
  if (!text) return text.error();
  return parse_live_options(*text, path, overrides);
}

}  // namespace ldrn::rover
