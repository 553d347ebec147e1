#include "rover/live/live_config.hpp"

#include "common/config/toml_table.hpp"
#include "proto/convert.hpp"
#include "rover/config/rtk_config.hpp"

namespace ldrn::rover {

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
  f.get("dds", "domain_id", o.domain_id, 0, 230);
  if (auto s = f.finish(); !s) return s.error();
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
