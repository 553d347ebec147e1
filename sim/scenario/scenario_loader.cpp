// TOML -> Scenario. The only code of the simulator that reads TOML.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include "common/config/toml_table.hpp"
#include "sim/scenario/scenario.hpp"

namespace ldrn::sim {

std::string to_string(LengthMode m) { return m == LengthMode::kShort ? "short" : "full"; }

std::string to_string(ReceiverModelKind k) { return k == ReceiverModelKind::kCalibrated ? "calibrated" : "ideal"; }
std::string to_string(WipeoffMode m) { return m == WipeoffMode::kNone ? "none" : "data"; }
std::string to_string(CarrierTracking c) {
  switch (c) {
    case CarrierTracking::kScalarFixed: return "scalar_fixed";
    case CarrierTracking::kScalarAdaptive: return "scalar_adaptive";
    case CarrierTracking::kVectorAdaptive: return "vector_adaptive";
  }
  return "?";
}
std::string to_string(L2cTracking l) { return l == L2cTracking::kJoint ? "cm_cl" : "cl"; }
std::string to_string(const ReceiverMode& m) {
  return "wipeoff " + to_string(m.wipeoff) + ", carrier " + to_string(m.carrier) + ", l2c " + to_string(m.l2c);
}

std::string to_string(SignalKind k) {
  switch (k) {
    case SignalKind::kGpsL1CA: return "gps_l1ca";
    case SignalKind::kGpsL2C: return "gps_l2c";
    case SignalKind::kGalE1: return "gal_e1";
    case SignalKind::kSbasL1: return "sbas_l1";
  }
  return "?";
}

namespace {

struct KeyError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The scenario's reading vocabulary over the shared strict reader (common/config/toml_table.hpp):
// type, range and unknown-key errors are recorded there with file:line:key; the cross-key checks
// below throw KeyError (key path, no line), caught in parse_scenario.
class Tab {
 public:
  explicit Tab(config::Table t) : t_(std::move(t)) {}
  std::string key(const std::string& k) const { return t_.key_path(k); }
  bool has(const std::string& k) const { return t_.has(k); }

  void num(const std::string& k, double& v, double lo, double hi) { t_.get(k, v, lo, hi); }
  void opt_num(const std::string& k, std::optional<double>& v, double lo, double hi) { t_.get(k, v, lo, hi); }
  void integer(const std::string& k, int& v, int lo, int hi) { t_.get(k, v, lo, hi); }
  void boolean(const std::string& k, bool& v) { t_.get(k, v); }
  void str(const std::string& k, std::string& v) { t_.get(k, v); }
  void opt_str(const std::string& k, std::optional<std::string>& v) { t_.get(k, v); }
  const toml::array* arr(const std::string& k) {
    const toml::node* n = t_.node(k);
    if (!n) return nullptr;
    if (!n->is_array()) throw KeyError(key(k) + ": expected an array");
    return n->as_array();
  }
  void num_list(const std::string& k, std::vector<double>& v, size_t n_req) { t_.get(k, v, n_req); }
  void int_list(const std::string& k, std::vector<int>& v) { t_.get(k, v); }
  void str_list(const std::string& k, std::vector<std::string>& v) { t_.get(k, v); }
  Tab sub(const std::string& k) { return Tab(t_.sub(k)); }
  // Array of tables: each element as a Tab named key[i].
  std::vector<Tab> subs(const std::string& k) {
    std::vector<Tab> out;
    for (auto& t : t_.subs(k)) out.emplace_back(std::move(t));
    return out;
  }
  void finish() { t_.finish(); }

 private:
  config::Table t_;
};

constexpr double kBig = 1e12;

void read_site(Tab t, SiteOptions& s) {
  t.num("origin_lat_deg", s.origin_lat_deg, -85, 85);
  t.num("origin_lon_deg", s.origin_lon_deg, -180, 180);
  t.num("origin_h_m", s.origin_h_m, -500, 9000);
  t.finish();
}

void read_city(Tab t, CityOptions& c) {
  t.boolean("enabled", c.enabled);
  t.num("block_pitch_m", c.block_pitch_m, 20, 2000);
  t.num("street_width_m", c.street_width_m, 4, 200);
  if (c.street_width_m >= c.block_pitch_m) throw KeyError(t.key("street_width_m") + ": must be less than block_pitch_m");
  t.integer("blocks_e", c.blocks_e, 1, 400);
  t.integer("blocks_n", c.blocks_n, 1, 400);
  t.integer("lots_per_side", c.lots_per_side, 1, 10);
  t.num("core_e_m", c.core_e_m, -1e5, 1e5);
  t.num("core_n_m", c.core_n_m, -1e5, 1e5);
  t.num("tree_canopy_bottom_m", c.tree_canopy_bottom_m, 0, 100);
  t.num("tree_canopy_top_m", c.tree_canopy_top_m, 0, 100);
  if (c.tree_canopy_top_m <= c.tree_canopy_bottom_m) throw KeyError(t.key("tree_canopy_top_m") + ": must exceed tree_canopy_bottom_m");
  t.num("tree_depth_m", c.tree_depth_m, 0.5, 50);
  t.num("tree_attenuation_db_per_m", c.tree_attenuation_db_per_m, 0, 20);
  t.num("tree_attenuation_max_db", c.tree_attenuation_max_db, 0, 60);
  t.num("gantry_prob", c.gantry_prob, 0, 1);
  t.num("gantry_height_m", c.gantry_height_m, 2.5, 30);
  t.num("gantry_thickness_m", c.gantry_thickness_m, 0.05, 5);
  t.num("gantry_attenuation_db", c.gantry_attenuation_db, 0, 60);
  t.num("grid_cell_m", c.grid_cell_m, 1, 500);
  if (t.has("district")) c.districts.clear();
  double prev = 0;
  for (Tab d : t.subs("district")) {
    District x;
    d.str("name", x.name);
    d.num("outer_radius_m", x.outer_radius_m, 0, 1e6);
    if (x.outer_radius_m <= prev) throw KeyError(d.key("outer_radius_m") + ": districts must be listed inside out with growing radii");
    prev = x.outer_radius_m;
    d.num("lot_fill_prob", x.lot_fill_prob, 0, 1);
    d.num("height_median_m", x.height_median_m, 1, 1000);
    d.num("height_sigma_log", x.height_sigma_log, 0, 3);
    d.num("height_min_m", x.height_min_m, 1, 1000);
    d.num("height_max_m", x.height_max_m, 1, 1000);
    if (x.height_max_m < x.height_min_m) throw KeyError(d.key("height_max_m") + ": must be >= height_min_m");
    d.num("setback_min_m", x.setback_min_m, 0, 100);
    d.num("setback_max_m", x.setback_max_m, 0, 100);
    if (x.setback_max_m < x.setback_min_m) throw KeyError(d.key("setback_max_m") + ": must be >= setback_min_m");
    d.num("tree_prob", x.tree_prob, 0, 1);
    d.finish();
    c.districts.push_back(x);
  }
  for (Tab b : t.subs("bridge")) {
    Bridge x;
    b.num("e_m", x.e_m, -1e5, 1e5);
    b.num("n_m", x.n_m, -1e5, 1e5);
    b.num("length_e_m", x.length_e_m, 1, 5000);
    b.num("length_n_m", x.length_n_m, 1, 5000);
    b.num("deck_bottom_m", x.deck_bottom_m, 2.5, 100);
    b.num("deck_top_m", x.deck_top_m, 2.6, 120);
    if (x.deck_top_m <= x.deck_bottom_m) throw KeyError(b.key("deck_top_m") + ": must exceed deck_bottom_m");
    b.finish();
    c.bridges.push_back(x);
  }
  t.finish();
}

void read_waypoints(Tab& t, std::vector<std::pair<int, int>>& out) {
  if (const toml::array* a = t.arr("waypoints_ij")) {
    out.clear();
    for (size_t i = 0; i < a->size(); ++i) {
      const toml::array* p = (*a)[i].as_array();
      if (!p || p->size() != 2 || !(*p)[0].is_integer() || !(*p)[1].is_integer())
        throw KeyError(fmt::format("{}[{}]: expected [i, j] integers", t.key("waypoints_ij"), i));
      out.emplace_back(static_cast<int>(*(*p)[0].value<int64_t>()), static_cast<int>(*(*p)[1].value<int64_t>()));
    }
  }
}

void read_route(Tab t, RouteOptions& r) {
  read_waypoints(t, r.waypoints_ij);
  t.num("antenna_height_m", r.antenna_height_m, 0.1, 10);
  t.num("cruise_speed_mps", r.cruise_speed_mps, 0.5, 40);
  t.num("turn_speed_mps", r.turn_speed_mps, 0.5, 40);
  t.num("accel_mps2", r.accel_mps2, 0.1, 10);
  t.num("decel_mps2", r.decel_mps2, 0.1, 10);
  t.num("turn_radius_m", r.turn_radius_m, 0, 50);
  t.num("light_stop_prob", r.light_stop_prob, 0, 1);
  t.num("light_stop_min_s", r.light_stop_min_s, 0, 600);
  t.num("light_stop_max_s", r.light_stop_max_s, 0, 600);
  if (r.light_stop_max_s < r.light_stop_min_s) throw KeyError(t.key("light_stop_max_s") + ": must be >= light_stop_min_s");
  t.num("lane_offset_m", r.lane_offset_m, 0, 20);
  t.finish();
}

void read_length(Tab t, LengthOptions& l) {
  t.num("start_static_s", l.start_static_s, 0, 86400);
  t.num("end_static_s", l.end_static_s, 0, 86400);
  t.integer("loops", l.loops, 0, 1000);
  t.opt_num("drive_max_s", l.drive_max_s, 0, 86400);
  t.opt_str("start_time_gpst", l.start_time_gpst);
  if (t.has("waypoints_ij")) {
    std::vector<std::pair<int, int>> w;
    read_waypoints(t, w);
    l.waypoints_ij = w;
  }
  t.finish();
}

void read_stations(Tab t, StationOptions& s) {
  t.num("master_e_m", s.master_e_m, -1e6, 1e6);
  t.num("master_n_m", s.master_n_m, -1e6, 1e6);
  t.num("alternate_distance_m", s.alternate_distance_m, 0, 1e6);
  t.num("alternate_azimuth_deg", s.alternate_azimuth_deg, 0, 360);
  t.str("antenna_type", s.antenna_type);
  t.str("radome", s.radome);
  t.str("antex_file", s.antex_file);
  t.str("antenna_model", s.antenna_model);
  if (s.antenna_model != "pco_pcv" && s.antenna_model != "pcv_only" && s.antenna_model != "none")
    throw KeyError(t.key("antenna_model") + ": expected \"pco_pcv\", \"pcv_only\" or \"none\"");
  t.boolean("write_network", s.write_network);
  std::set<std::string> ids;
  for (Tab st : t.subs("station")) {
    StationSpec x;
    st.str("id", x.id);
    if (x.id.empty() || x.id.size() > 9) throw KeyError(st.key("id") + ": 1-9 characters required");
    if (!ids.insert(x.id).second) throw KeyError(st.key("id") + ": duplicate station id " + x.id);
    st.str("role", x.role);
    if (x.role != "master" && x.role != "alternate" && x.role != "network")
      throw KeyError(st.key("role") + ": expected \"master\", \"alternate\" or \"network\"");
    st.num("e_m", x.e_m, -1e6, 1e6);
    st.num("n_m", x.n_m, -1e6, 1e6);
    st.num("up_m", x.up_m, -500, 9000);
    st.boolean("write_obs", x.write_obs);
    st.finish();
    s.stations.push_back(x);
  }
  if (!s.stations.empty()) {
    int masters = 0;
    for (const auto& x : s.stations) masters += x.role == "master";
    if (masters != 1) throw KeyError(t.key("station") + ": exactly one station must have role \"master\"");
  }
  t.finish();
}

// A list of signal names (gps_l1ca, gps_l2c, gal_e1, sbas_l1) at key k, when present.
void read_signal_list(Tab& t, const std::string& k, std::vector<SignalKind>& out) {
  std::vector<std::string> sigs;
  t.str_list(k, sigs);
  if (!t.has(k)) return;
  out.clear();
  for (const auto& x : sigs) {
    bool ok = false;
    for (auto kind : {SignalKind::kGpsL1CA, SignalKind::kGpsL2C, SignalKind::kGalE1, SignalKind::kSbasL1})
      if (to_string(kind) == x) {
        out.push_back(kind);
        ok = true;
      }
    if (!ok) throw KeyError(t.key(k) + ": unknown signal \"" + x + "\" (gps_l1ca, gps_l2c, gal_e1, sbas_l1)");
  }
}

void read_sky(Tab t, SkyOptions& s) {
  t.str("nav_file", s.nav_file);
  t.str("start_time_gpst", s.start_time_gpst);
  read_signal_list(t, "signals", s.signals);
  t.int_list("gps_l2c_prns", s.gps_l2c_prns);
  t.str_list("exclude_sats", s.exclude_sats);
  t.num("elevation_min_deg", s.elevation_min_deg, -5, 60);
  t.boolean("extend_sbas", s.extend_sbas);
  t.boolean("sbas_force_healthy", s.sbas_force_healthy);
  t.finish();
}

void read_iono(Tab t, IonoOptions& o) {
  t.num("klobuchar_scale", o.klobuchar_scale, 0, 10);
  t.num_list("klobuchar_alpha", o.klobuchar_alpha, 4);
  t.num_list("klobuchar_beta", o.klobuchar_beta, 4);
  t.integer("residual_wave_count", o.residual_wave_count, 0, 100);
  t.num("residual_amplitude_m", o.residual_amplitude_m, 0, 20);
  t.num("residual_wavelength_min_m", o.residual_wavelength_min_m, 1e3, 1e7);
  t.num("residual_wavelength_max_m", o.residual_wavelength_max_m, 1e3, 1e7);
  t.num("residual_speed_mps", o.residual_speed_mps, 0, 2000);
  t.num("shell_height_m", o.shell_height_m, 5e4, 2e6);
  t.finish();
}

void read_tropo(Tab t, TropoOptions& o) {
  t.num("rel_humidity", o.rel_humidity, 0, 1);
  t.num("residual_zenith_m", o.residual_zenith_m, 0, 1);
  t.integer("residual_wave_count", o.residual_wave_count, 0, 100);
  t.num("residual_wavelength_m", o.residual_wavelength_m, 1e3, 1e7);
  t.finish();
}

void read_orbit(Tab t, OrbitOptions& o) {
  t.num("orbit_error_m", o.orbit_error_m, 0, 100);
  t.num("clock_error_s", o.clock_error_s, 0, 1e-6);
  t.num("error_period_min_s", o.error_period_min_s, 60, 1e6);
  t.num("error_period_max_s", o.error_period_max_s, 60, 1e6);
  t.finish();
}

void read_clock(Tab t, ClockOptions& c) {
  t.num("drift_init_sps", c.drift_init_sps, -1e-4, 1e-4);
  t.num("drift_rw_sps_per_sqrt_s", c.drift_rw_sps_per_sqrt_s, 0, 1e-6);
  t.num("bias_rw_s_per_sqrt_s", c.bias_rw_s_per_sqrt_s, 0, 1e-6);
  t.num("steering_time_constant_s", c.steering_time_constant_s, 0, 1e6);
  t.finish();
}

void read_antenna(Tab t, AntennaOptions& a) {
  t.num("rover_cn0_zenith_dbhz", a.rover_cn0_zenith_dbhz, 20, 60);
  t.num("station_cn0_zenith_dbhz", a.station_cn0_zenith_dbhz, 20, 60);
  t.num("rover_gain_rolloff_db", a.rover_gain_rolloff_db, 0, 40);
  t.num("station_gain_rolloff_db", a.station_gain_rolloff_db, 0, 40);
  t.num("rover_pcv_l1_m", a.rover_pcv_l1_m, -0.1, 0.1);
  t.num("rover_pcv_l2_m", a.rover_pcv_l2_m, -0.1, 0.1);
  t.num("cn0_offset_gps_l2c_db", a.cn0_offset_gps_l2c_db, -20, 20);
  t.num("cn0_offset_gal_e1_db", a.cn0_offset_gal_e1_db, -20, 20);
  t.num("cn0_offset_sbas_db", a.cn0_offset_sbas_db, -20, 20);
  t.num("cn0_fluct_db", a.cn0_fluct_db, 0, 10);
  t.finish();
}

void read_noise(Tab t, NoiseOptions& n) {
  t.num("dll_bandwidth_hz", n.dll_bandwidth_hz, 0.01, 50);
  t.num("correlator_spacing_chips", n.correlator_spacing_chips, 0.01, 1);
  t.num("pll_bandwidth_hz", n.pll_bandwidth_hz, 0.5, 100);
  t.num("pll_integration_s", n.pll_integration_s, 0.001, 0.1);
  t.num("fll_bandwidth_hz", n.fll_bandwidth_hz, 0.1, 50);
  t.num("fll_integration_s", n.fll_integration_s, 0.001, 0.1);
  t.finish();
}

void read_channel(Tab t, ChannelOptions& c) {
  t.num("track_threshold_dbhz", c.track_threshold_dbhz, 10, 50);
  t.boolean("nlos_enabled", c.nlos_enabled);
  t.boolean("los_multipath_enabled", c.los_multipath_enabled);
  t.num("reflection_loss_min_db", c.reflection_loss_min_db, 0, 40);
  t.num("reflection_loss_max_db", c.reflection_loss_max_db, 0, 40);
  if (c.reflection_loss_max_db < c.reflection_loss_min_db) throw KeyError(t.key("reflection_loss_max_db") + ": must be >= reflection_loss_min_db");
  t.num("wall_search_range_m", c.wall_search_range_m, 1, 500);
  t.num("reacquisition_s", c.reacquisition_s, 0, 60);
  t.num("diffraction_block_nu", c.diffraction_block_nu, 0, 20);
  t.boolean("diffraction_errors", c.diffraction_errors);
  t.num("foliage_scatter_amplitude", c.foliage_scatter_amplitude, 0, 1);
  t.finish();
}

WipeoffMode read_wipeoff(Tab& t, const std::string& k, WipeoffMode def) {
  std::string v = to_string(def);
  t.str(k, v);
  if (v == "none") return WipeoffMode::kNone;
  if (v == "data") return WipeoffMode::kData;
  throw KeyError(t.key(k) + ": expected \"none\" or \"data\"");
}

CarrierTracking read_carrier(Tab& t, const std::string& k, CarrierTracking def) {
  std::string v = to_string(def);
  t.str(k, v);
  for (auto c : {CarrierTracking::kScalarFixed, CarrierTracking::kScalarAdaptive, CarrierTracking::kVectorAdaptive})
    if (v == to_string(c)) return c;
  throw KeyError(t.key(k) + ": expected \"scalar_fixed\", \"scalar_adaptive\" or \"vector_adaptive\"");
}

L2cTracking read_l2c(Tab& t, const std::string& k, L2cTracking def) {
  std::string v = to_string(def);
  t.str(k, v);
  for (auto c : {L2cTracking::kJoint, L2cTracking::kPilotOnly})
    if (v == to_string(c)) return c;
  throw KeyError(t.key(k) + ": expected \"cm_cl\" or \"cl\"");
}

void read_receiver(Tab t, ReceiverOptions& r) {
  std::string model = to_string(r.model);
  t.str("model", model);
  if (model == "calibrated") r.model = ReceiverModelKind::kCalibrated;
  else if (model == "ideal") r.model = ReceiverModelKind::kIdeal;
  else throw KeyError(t.key("model") + ": expected \"calibrated\" or \"ideal\"");
  t.str("calibration_file", r.calibration_file);
  r.rover_wipeoff = read_wipeoff(t, "rover_wipeoff", r.rover_wipeoff);
  r.station_wipeoff = read_wipeoff(t, "station_wipeoff", r.station_wipeoff);
  r.rover_carrier = read_carrier(t, "rover_carrier", r.rover_carrier);
  r.rover_l2c = read_l2c(t, "rover_l2c", r.rover_l2c);
  t.boolean("half_cycle_polarity_flag", r.half_cycle_polarity_flag);
  t.num("rover_phase_min_cn0_dbhz", r.rover_phase_min_cn0_dbhz, 0, 80);
  t.num("rover_phase_relock_s", r.rover_phase_relock_s, 0, 600);
  t.finish();
}

void read_output(Tab t, OutputOptions& o) {
  t.num("obs_rate_hz", o.obs_rate_hz, 0.1, 100);
  t.num("truth_rate_hz", o.truth_rate_hz, 0.1, 1000);
  t.num("visibility_interval_s", o.visibility_interval_s, 0.01, 3600);
  if (t.has("nav_symbols")) {
    o.nav_symbols.emplace();
    read_signal_list(t, "nav_symbols", *o.nav_symbols);
  }
  if (t.has("lnav_upload_after_s")) {
    double v = 0;
    t.num("lnav_upload_after_s", v, 0, 604800);
    o.lnav_upload_after_s = v;
  }
  t.finish();
}

// "2023-07-08 04:00:00" or "2023-07-08T04:00:00" (GPST).
gnss::GpsTime parse_time(const std::string& s, const std::string& key) {
  gnss::CalendarTime c;
  char sep = 0;
  std::istringstream in(s);
  char d1 = 0, d2 = 0, c1 = 0, c2 = 0;
  in >> c.year >> d1 >> c.month >> d2 >> c.day;
  in.get(sep);
  in >> c.hour >> c1 >> c.minute >> c2 >> c.second;
  if (!in || d1 != '-' || d2 != '-' || c1 != ':' || c2 != ':' || (sep != ' ' && sep != 'T') || c.month < 1 ||
      c.month > 12 || c.day < 1 || c.day > 31 || c.hour > 23 || c.minute > 59 || c.second >= 60)
    throw KeyError(key + ": expected \"YYYY-MM-DD hh:mm:ss\" (GPST), got \"" + s + "\"");
  return gnss::GpsTime::from_calendar(c);
}

}  // namespace

std::string expand_path(const std::string& p, const std::string& base_dir) {
  std::string out = p;
  const std::string var = "${LDRN_SHARED_DATA}";
  if (auto pos = out.find(var); pos != std::string::npos) {
    const char* env = std::getenv("LDRN_SHARED_DATA");
    out.replace(pos, var.size(), env && *env ? env : "/work/shared/data");
  }
  // ${LDRN_SIM_DATA}: the data bundled with the simulator (sim/data: the real nav file and ANTEX entry).
  const std::string sim_var = "${LDRN_SIM_DATA}";
  if (auto pos = out.find(sim_var); pos != std::string::npos) out.replace(pos, sim_var.size(), LDRN_SIM_DATA_DIR);
  if (!out.empty() && out[0] != '/' && !base_dir.empty()) out = (std::filesystem::path(base_dir) / out).string();
  return out;
}

std::string resolve_scenario_path(const std::string& name_or_path, const std::string& scenario_dir) {
  if (name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".toml")) return name_or_path;
  return (std::filesystem::path(scenario_dir) / (name_or_path + ".toml")).string();
}

gnss::Result<Scenario> parse_scenario(const std::string& toml_text, const std::string& name, LengthMode length) {
  config::Table root = config::Table::parse(toml_text, name);
  if (auto st = root.status(); !st) return st.error();
  Scenario s;
  s.source_path = name;
  s.length = length;
  const std::string base_dir = std::filesystem::path(name).parent_path().string();
  try {
    Tab t(root);
    {
      Tab sc = t.sub("scenario");
      sc.str("name", s.name);
      sc.str("description", s.description);
      int seed = 1;
      sc.integer("seed", seed, 0, 2147483647);
      s.seed = static_cast<uint64_t>(seed);
      sc.finish();
    }
    read_site(t.sub("site"), s.site);
    read_city(t.sub("city"), s.city);
    read_route(t.sub("route"), s.route);
    {
      Tab len = t.sub("length");
      Tab sh = len.sub("short");
      Tab fu = len.sub("full");
      LengthOptions lshort, lfull;
      lshort.start_static_s = 30;
      lshort.end_static_s = 10;
      lshort.drive_max_s = 80.0;
      lfull.start_static_s = 600;
      lfull.end_static_s = 240;
      read_length(sh, lshort);
      read_length(fu, lfull);
      len.finish();
      s.length_opts = length == LengthMode::kShort ? lshort : lfull;
      if (s.length_opts.waypoints_ij) s.route.waypoints_ij = *s.length_opts.waypoints_ij;
    }
    read_stations(t.sub("stations"), s.stations);
    read_sky(t.sub("sky"), s.sky);
    read_iono(t.sub("iono"), s.iono);
    read_tropo(t.sub("tropo"), s.tropo);
    read_orbit(t.sub("orbit"), s.orbit);
    read_clock(t.sub("rover_clock"), s.rover_clock);
    read_clock(t.sub("station_clock"), s.station_clock);
    read_antenna(t.sub("antenna"), s.antenna);
    read_noise(t.sub("noise"), s.noise);
    read_channel(t.sub("channel"), s.channel);
    read_receiver(t.sub("receiver"), s.receiver);
    read_output(t.sub("output"), s.output);
    t.finish();
    if (s.output.nav_symbols) {
      for (auto k : *s.output.nav_symbols)
        if (std::find(s.sky.signals.begin(), s.sky.signals.end(), k) == s.sky.signals.end())
          throw KeyError("output.nav_symbols: " + to_string(k) + " is not among sky.signals");
    } else {  // default: the symbols no station can predict (SBAS), when simulated
      s.output.nav_symbols.emplace();
      if (std::find(s.sky.signals.begin(), s.sky.signals.end(), SignalKind::kSbasL1) != s.sky.signals.end())
        s.output.nav_symbols->push_back(SignalKind::kSbasL1);
    }
    if (s.city.enabled && s.route.waypoints_ij.empty() && s.length_opts.loops > 0 &&
        (!s.length_opts.drive_max_s || *s.length_opts.drive_max_s > 0))
      throw KeyError("route.waypoints_ij: a drive needs at least one waypoint");
    for (const auto& [i, j] : s.route.waypoints_ij)
      if (i < 0 || j < 0 || i > s.city.blocks_e || j > s.city.blocks_n)
        throw KeyError(fmt::format("route.waypoints_ij: [{}, {}] is outside the grid [0..{}] x [0..{}]", i, j,
                                   s.city.blocks_e, s.city.blocks_n));
    const std::string start = s.length_opts.start_time_gpst.value_or(s.sky.start_time_gpst);
    s.start_time = parse_time(start, s.length_opts.start_time_gpst ? "length." + to_string(length) + ".start_time_gpst"
                                                                    : "sky.start_time_gpst");
    s.sky.nav_file = expand_path(s.sky.nav_file, base_dir);
    s.stations.antex_file = expand_path(s.stations.antex_file, base_dir);
    s.receiver.calibration_file = expand_path(s.receiver.calibration_file, base_dir);
  } catch (const KeyError& e) {
    if (auto st = root.status(); !st) return st.error();  // a type/range error read earlier comes first
    const std::string m = e.what();
    const auto colon = m.find(": ");
    return gnss::Error{name + ":" + m.substr(0, colon), colon == std::string::npos ? m : m.substr(colon + 2)};
  }
  if (auto st = root.status(); !st) return st.error();
  return s;
}

gnss::Result<Scenario> load_scenario(const std::string& path, LengthMode length) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return gnss::Error{path, "cannot open scenario file"};
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_scenario(ss.str(), path, length);
}

void make_static_session(Scenario& sc, double seconds) {
  // The street intersection nearest to the master station: a short baseline, so that little
  // differential atmosphere and orbit error is left to be mistaken for antenna pattern.
  double e = sc.stations.master_e_m, n = sc.stations.master_n_m;
  for (const auto& st : sc.stations.stations)
    if (st.role == "master") {
      e = st.e_m;
      n = st.n_m;
    }
  const auto nearest = [](double x_m, double pitch_m, int blocks) {
    const long k = std::lround(x_m / pitch_m + 0.5 * blocks);
    return static_cast<int>(std::clamp<long>(k, 0, blocks));
  };
  sc.route.waypoints_ij = {{nearest(e, sc.city.block_pitch_m, sc.city.blocks_e),
                            nearest(n, sc.city.block_pitch_m, sc.city.blocks_n)}};
  sc.city.enabled = false;
  sc.length_opts.start_static_s = seconds;
  sc.length_opts.end_static_s = 0;
  sc.length_opts.loops = 1;  // one single-point "drive": no motion
  sc.length_opts.drive_max_s.reset();
  sc.static_session_s = seconds;
}

}  // namespace ldrn::sim
