#pragma once
// Run drivers: build the world of a scenario (city, route, stations, sky, geometry model), write
// the observation-level outputs and the manifest (`ldrn_sim run`), or compute the route
// statistics (`ldrn_sim stats`). Seeded: the same scenario, length and seed give identical bytes.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/antex/antex.hpp"
#include "common/gnss/result.hpp"
#include "sim/city/city.hpp"
#include "sim/obs/observer.hpp"
#include "sim/route/route.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/navsym/nav_symbols.hpp"
#include "sim/receiver_model/receiver_behaviour.hpp"
#include "sim/sky/sky.hpp"

namespace ldrn::sim {

struct StationInfo {
  StationSpec spec;
  gnss::Vec3 r_ecef_m{0, 0, 0};
  double max_distance_to_route_m = 0;
};

// Everything a run needs; not movable (the geometry model refers to its members).
struct World {
  Scenario sc;
  uint64_t seed = 1;
  City city;
  std::optional<Route> route;
  std::optional<Sky> sky;
  std::optional<antex::AntexFile> antex;
  const antex::Antenna* station_antenna = nullptr;
  std::unique_ptr<GeometryModel> geo;
  // The receivers' behaviour ([receiver]: calibrated from the file, or ideal), by role.
  std::shared_ptr<const ReceiverCalibration> calibration;
  std::optional<ReceiverBehaviour> rover_behaviour, station_behaviour;
  std::vector<StationInfo> stations;
  double duration_s = 0;
  long epochs = 0;  // observation epochs
  World() = default;
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  ReceiverModel rover_model() const;
  ReceiverModel station_model(const StationInfo& s) const;
  const StationInfo& master() const;
  // Rover ENU state at seconds since the start.
  RouteState rover_at(double t_s) const { return route->at(t_s); }
};

gnss::Result<std::unique_ptr<World>> build_world(const Scenario& sc, std::optional<uint64_t> seed);

struct RunOptions {
  std::string out_dir;
  bool obs = true;
  bool progress = false;
};

struct ManifestEntry {
  std::string kind, path;  // path relative to out_dir
  std::string id, role;
  std::optional<double> max_distance_to_route_m;
};

// Writes the observation-level files (when opt.obs) and returns what was written.
gnss::Result<std::vector<ManifestEntry>> run_observations(World& w, const RunOptions& opt);
// What the satellites' navigation data carries beyond the store: LNAV UTC from the nav file's
// header, the scenario's upload ([output] lnav_upload_after_s).
NavDataOptions nav_data_options(const World& w);
// manifest.json: scenario, length, seed, time span and every file written.
gnss::Status write_manifest(const World& w, const std::string& out_dir, const std::vector<ManifestEntry>& files);

struct RouteStats {
  long epochs = 0;
  int ndd_min = 0, ndd_max = 0;
  double ndd_mean = 0;
  double share_below5 = 0;
  long blockage_intervals = 0;
  double blockage_median_s = 0, blockage_p95_s = 0, blockage_max_s = 0;
  long low_ndd_runs = 0;
  double low_ndd_longest_s = 0;
  double share_los = 0, share_reflected = 0, share_blocked = 0;  // of rover signals above 15 deg
  double route_length_m = 0, duration_s = 0, max_master_distance_m = 0;
};
// N_DD as the engine counts it: signals with C/N0 >= 37.5 dB-Hz and elevation >= 15 deg at both
// rover and master, per frequency group (GPS L1, GPS L2, Galileo E1, SBAS L1), minus one
// reference per group.
RouteStats compute_stats(World& w);
std::string format_stats(const RouteStats& s);

}  // namespace ldrn::sim
