#include "common/sdr/io/sigmf_meta.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace ldrn::sdr::io {
namespace {

using nlohmann::json;

gnss::Error field_error(const std::string& meta_path, const std::string& field, const std::string& what) {
  return gnss::Error{meta_path + ":" + field, what};
}

gnss::Result<const json*> find_object(const json& j, const char* key, const std::string& meta_path) {
  auto it = j.find(key);
  if (it == j.end()) return field_error(meta_path, key, "missing");
  if (!it->is_object()) return field_error(meta_path, key, "must be an object");
  return &*it;
}

gnss::Result<const json*> first_capture(const json& j, const std::string& meta_path) {
  auto it = j.find("captures");
  if (it == j.end()) return static_cast<const json*>(nullptr);
  if (!it->is_array()) return field_error(meta_path, "captures", "must be an array");
  if (it->empty()) return static_cast<const json*>(nullptr);
  if (!(*it)[0].is_object()) return field_error(meta_path, "captures[0]", "must be an object");
  return &(*it)[0];
}

gnss::Result<std::optional<double>> optional_number(const json& obj, const char* key, const std::string& field,
                                                    const std::string& meta_path) {
  auto it = obj.find(key);
  if (it == obj.end()) return std::optional<double>{};
  if (!it->is_number()) return field_error(meta_path, field, "must be a number");
  return std::optional<double>{it->get<double>()};
}

gnss::Status read_global(const json& g, const std::string& meta_path, SigmfMeta& m) {
  auto dt = g.find("core:datatype");
  if (dt == g.end()) return field_error(meta_path, "global.core:datatype", "missing");
  if (!dt->is_string()) return field_error(meta_path, "global.core:datatype", "must be a string");
  auto type = sample_type_from_string(dt->get<std::string>(), meta_path + ":global.core:datatype");
  if (!type) return type.error();
  m.format.type = *type;
  auto rate = optional_number(g, "core:sample_rate", "global.core:sample_rate", meta_path);
  if (!rate) return rate.error();
  if (!rate->has_value()) return field_error(meta_path, "global.core:sample_rate", "missing");
  if (!(**rate > 0.0)) return field_error(meta_path, "global.core:sample_rate", "must be positive");
  m.format.sample_rate_hz = **rate;
  return {};
}

gnss::Status read_start_gpst(const json& g, const std::string& meta_path, SigmfMeta& m) {
  auto week = optional_number(g, "ldrn:start_gpst_week", "global.ldrn:start_gpst_week", meta_path);
  if (!week) return week.error();
  auto tow = optional_number(g, "ldrn:start_gpst_tow_s", "global.ldrn:start_gpst_tow_s", meta_path);
  if (!tow) return tow.error();
  if (week->has_value() != tow->has_value())
    return field_error(meta_path, week->has_value() ? "global.ldrn:start_gpst_tow_s" : "global.ldrn:start_gpst_week",
                       "missing (ldrn:start_gpst_week and ldrn:start_gpst_tow_s come together)");
  if (!week->has_value()) return {};
  if (**week < 0 || **week != static_cast<int>(**week))
    return field_error(meta_path, "global.ldrn:start_gpst_week", "must be a non-negative integer");
  if (**tow < 0 || **tow >= 604800.0)
    return field_error(meta_path, "global.ldrn:start_gpst_tow_s", "must be in [0, 604800)");
  m.start_gpst = gnss::GpsTime::from_week_tow(static_cast<int>(**week), **tow);
  return {};
}

gnss::Status read_capture(const json& c, const std::string& meta_path, SigmfMeta& m) {
  auto f = optional_number(c, "core:frequency", "captures[0].core:frequency", meta_path);
  if (!f) return f.error();
  m.center_frequency_hz = *f;
  auto dt = c.find("core:datetime");
  if (dt == c.end()) return {};
  if (!dt->is_string()) return field_error(meta_path, "captures[0].core:datetime", "must be a string");
  auto t = gps_from_iso8601_utc(dt->get<std::string>(), meta_path + ":captures[0].core:datetime");
  if (!t) return t.error();
  m.datetime_utc = dt->get<std::string>();
  return {};
}

gnss::Result<std::string> data_path_for(const json& g, const std::string& meta_path) {
  const std::filesystem::path meta(meta_path);
  auto ds = g.find("core:dataset");
  if (ds != g.end()) {
    if (!ds->is_string()) return field_error(meta_path, "global.core:dataset", "must be a string");
    return (meta.parent_path() / ds->get<std::string>()).string();
  }
  auto p = meta;
  return p.replace_extension(".sigmf-data").string();
}

}  // namespace

gnss::Result<SigmfMeta> parse_sigmf_meta(const std::string& json_text, const std::string& meta_path) {
  json j = json::parse(json_text, nullptr, false);
  if (j.is_discarded()) return gnss::Error{meta_path, "not valid JSON"};
  if (!j.is_object()) return gnss::Error{meta_path, "top level must be a JSON object"};
  SigmfMeta m;
  m.meta_path = meta_path;
  auto g = find_object(j, "global", meta_path);
  if (!g) return g.error();
  if (auto st = read_global(**g, meta_path, m); !st) return st.error();
  if (auto st = read_start_gpst(**g, meta_path, m); !st) return st.error();
  auto cap = first_capture(j, meta_path);
  if (!cap) return cap.error();
  if (*cap != nullptr)
    if (auto st = read_capture(**cap, meta_path, m); !st) return st.error();
  auto data = data_path_for(**g, meta_path);
  if (!data) return data.error();
  m.data_path = *data;
  return m;
}

gnss::Result<SigmfMeta> read_sigmf_meta(const std::string& meta_path) {
  std::ifstream in(meta_path);
  if (!in) return gnss::Error{meta_path, "cannot open"};
  std::ostringstream text;
  text << in.rdbuf();
  auto m = parse_sigmf_meta(text.str(), meta_path);
  if (!m) return m;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(m->data_path, ec))
    return gnss::Error{m->data_path, "data file missing (for " + meta_path + ")"};
  return m;
}

gnss::Result<gnss::GpsTime> gps_from_iso8601_utc(const std::string& text, const std::string& where) {
  gnss::CalendarTime c;
  char zone = 0;
  int consumed = 0;
  const int n = std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%c%n", &c.year, &c.month, &c.day, &c.hour,
                            &c.minute, &c.second, &zone, &consumed);
  if (n != 7 || zone != 'Z' || static_cast<size_t>(consumed) != text.size())
    return gnss::Error{where, "\"" + text + "\" is not an ISO 8601 UTC time (YYYY-MM-DDTHH:MM:SS[.fff]Z)"};
  if (c.month < 1 || c.month > 12 || c.day < 1 || c.day > 31 || c.hour > 23 || c.minute > 59 || c.second < 0 ||
      c.second >= 61)
    return gnss::Error{where, "\"" + text + "\" has a field out of range"};
  return gnss::gps_from_utc(c);
}

gnss::Result<gnss::GpsTime> start_gpst_of(const SigmfMeta& meta) {
  if (meta.start_gpst) return *meta.start_gpst;
  if (meta.datetime_utc) return gps_from_iso8601_utc(*meta.datetime_utc, meta.meta_path + ":captures[0].core:datetime");
  return gnss::Error{meta.meta_path + ":global.ldrn:start_gpst_week",
                     "no start time (neither ldrn:start_gpst_week/tow_s nor captures[0].core:datetime)"};
}

}  // namespace ldrn::sdr::io
