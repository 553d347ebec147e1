#include "sim/run/run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/gnss/constants.hpp"
#include "common/nav/rinex_nav.hpp"
#include "sim/navsym/nav_symbols.hpp"
#include "sim/output/writers.hpp"

namespace ldrn::sim {
namespace {

uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

double max_distance_to_route(const gnss::Vec3& enu, const Route& r) {
  double m = 0;
  for (const auto& p : r.path()) m = std::max(m, std::hypot(p.x() - enu.x(), p.y() - enu.y()));
  return m;
}

std::vector<StationSpec> default_stations(const StationOptions& o, const Route& route) {
  std::vector<StationSpec> s;
  s.push_back({"MAST", "master", o.master_e_m, o.master_n_m, 30, true});
  // alternate: along alternate_azimuth_deg from the route centroid, at alternate_distance_m from
  // the route's farthest point
  gnss::Vec3 c(0, 0, 0);
  for (const auto& p : route.path()) c += p;
  c /= static_cast<double>(std::max<size_t>(1, route.path().size()));
  const double az = o.alternate_azimuth_deg * gnss::kDegToRad;
  double D = o.alternate_distance_m;
  gnss::Vec3 a;
  for (int it = 0; it < 6; ++it) {
    a = c + D * gnss::Vec3(std::sin(az), std::cos(az), 0);
    D -= max_distance_to_route(a, route) - o.alternate_distance_m;
  }
  a = c + D * gnss::Vec3(std::sin(az), std::cos(az), 0);
  s.push_back({"ALTM", "alternate", a.x(), a.y(), 25, true});
  const double net[6][2] = {{20, 6000}, {80, 9000}, {140, 5000}, {200, 22000}, {290, 7000}, {330, 12000}};
  for (int k = 0; k < 6; ++k) {
    const double b = net[k][0] * gnss::kDegToRad;
    s.push_back({fmt::format("NW{:02d}", k + 1), "network", c.x() + net[k][1] * std::sin(b), c.y() + net[k][1] * std::cos(b),
                 20, o.write_network});
  }
  return s;
}

rinex::ObsHeader header_for(const World& w, const std::string& marker, const std::string& antenna,
                            const gnss::Vec3& approx) {
  rinex::ObsHeader h;
  h.program = "ldrn_sim";
  h.run_by = "LDRN";
  h.date = "20230708 000000 UTC";  // fixed: outputs are reproducible byte for byte
  h.marker_name = marker;
  h.marker_type = "GEODETIC";
  h.observer = "simulator";
  h.agency = "LDRN";
  h.receiver_number = "1";
  h.receiver_type = "LDRN_SIM";
  h.receiver_version = "0.1";
  h.antenna_number = "1";
  h.antenna_type = antenna;
  h.approx_position_ecef_m = approx;
  h.obs_types = obs_types_for(w.sc.sky.signals);
  h.interval_s = 1.0 / w.sc.output.obs_rate_hz;
  h.time_first_obs = w.sc.start_time;
  h.leap_seconds = 18;
  h.comments.push_back(fmt::format("scenario {} ({}), seed {}", w.sc.name, to_string(w.sc.length), w.seed));
  return h;
}

std::string antenna_field(const std::string& type, const std::string& radome) {
  std::string t = type;
  t.resize(16, ' ');
  return t + radome;
}

}  // namespace

ReceiverModel World::rover_model() const {
  ReceiverModel r;
  r.id = "ROVR";
  r.rover = true;
  r.behaviour = rover_behaviour ? &*rover_behaviour : nullptr;
  return r;
}

ReceiverModel World::station_model(const StationInfo& s) const {
  ReceiverModel r;
  r.id = s.spec.id;
  r.rover = false;
  r.fixed_enu_m = {s.spec.e_m, s.spec.n_m, s.spec.up_m};
  r.antex = station_antenna;
  r.antenna_model = sc.stations.antenna_model;
  r.behaviour = station_behaviour ? &*station_behaviour : nullptr;
  return r;
}

const StationInfo& World::master() const {
  for (const auto& s : stations)
    if (s.spec.role == "master") return s;
  return stations.front();
}

gnss::Result<std::unique_ptr<World>> build_world(const Scenario& sc, std::optional<uint64_t> seed) {
  auto w = std::make_unique<World>();
  w->sc = sc;
  w->seed = seed.value_or(sc.seed);
  std::mt19937_64 rng_city(mix(w->seed ^ 0xc17));
  std::mt19937_64 rng_route(mix(w->seed ^ 0x207e));
  std::mt19937_64 rng_sky(mix(w->seed ^ 0x5c1));
  w->city = City::generate(w->sc.city, rng_city);
  auto route = Route::build(w->sc.route, w->sc.length_opts, w->city, rng_route);
  if (!route) return route.error();
  w->route = std::move(*route);
  w->duration_s = w->route->duration_s();
  w->epochs = static_cast<long>(std::floor(w->duration_s * w->sc.output.obs_rate_hz + 1e-9)) + 1;
  auto sky = Sky::load(w->sc.sky, w->sc.orbit, w->sc.iono, w->sc.start_time, w->duration_s + 1.0, rng_sky);
  if (!sky) return sky.error();
  w->sky.emplace(std::move(*sky));
  if (w->sc.stations.antenna_model != "none") {
    auto ax = antex::read_antex(w->sc.stations.antex_file);
    if (!ax) return gnss::Error{"stations.antex_file", ax.error().message()};
    w->antex.emplace(std::move(*ax));
    w->station_antenna = w->antex->find(w->sc.stations.antenna_type, w->sc.stations.radome);
    if (!w->station_antenna)
      return gnss::Error{"stations.antenna_type", fmt::format("{} {} is not in {}", w->sc.stations.antenna_type,
                                                              w->sc.stations.radome, w->sc.stations.antex_file)};
  }
  if (w->sc.receiver.model == ReceiverModelKind::kIdeal) {
    w->rover_behaviour = w->station_behaviour = ReceiverBehaviour::ideal(w->sc.noise, w->sc.channel.reacquisition_s);
  } else {
    auto cal = load_receiver_calibration(w->sc.receiver.calibration_file);
    if (!cal) return cal.error();
    w->calibration = std::make_shared<const ReceiverCalibration>(std::move(*cal));
    auto rb = ReceiverBehaviour::calibrated(w->calibration, w->sc.receiver.rover_mode(), w->sc.sky.signals,
                                            w->sc.receiver.calibration_file);
    if (!rb) return rb.error();
    // The stations: the rows measured on the static stations where the file has them
    // (receiver_calibration.hpp "site"), not the moving rover's.
    auto sb = ReceiverBehaviour::calibrated(w->calibration, w->sc.receiver.station_mode(), w->sc.sky.signals,
                                            w->sc.receiver.calibration_file, CalibrationSite::kStation);
    if (!sb) return sb.error();
    rb->set_polarity_flag(w->sc.receiver.half_cycle_polarity_flag);
    sb->set_polarity_flag(w->sc.receiver.half_cycle_polarity_flag);
    w->rover_behaviour = std::move(*rb);
    w->station_behaviour = std::move(*sb);
  }
  w->geo = std::make_unique<GeometryModel>(w->sc, *w->sky, w->city, mix(w->seed ^ 0x9e0));
  const auto specs = w->sc.stations.stations.empty() ? default_stations(w->sc.stations, *w->route) : w->sc.stations.stations;
  for (const auto& sp : specs) {
    StationInfo si;
    si.spec = sp;
    si.r_ecef_m = w->geo->ecef_from_enu({sp.e_m, sp.n_m, sp.up_m});
    si.max_distance_to_route_m = max_distance_to_route({sp.e_m, sp.n_m, sp.up_m}, *w->route);
    w->stations.push_back(si);
  }
  return w;
}

NavDataOptions nav_data_options(const World& w) {
  NavDataOptions nd;
  nav::NavFile header;  // the nav file's UTC parameters for LNAV SF4 page 18
  header.gps_utc = w.sky->gps_utc();
  header.leap_seconds = w.sky->leap_seconds();
  nd.lnav_utc = lnav_utc_from_header(header);
  if (w.sc.output.lnav_upload_after_s) nd.upload_at = w.sc.start_time + *w.sc.output.lnav_upload_after_s;
  return nd;
}

gnss::Result<std::vector<ManifestEntry>> run_observations(World& w, const RunOptions& opt) {
  namespace fs = std::filesystem;
  std::vector<ManifestEntry> files;
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) return gnss::Error{opt.out_dir, "cannot create directory: " + ec.message()};
  const auto path = [&](const std::string& f) { return (fs::path(opt.out_dir) / f).string(); };
  // navigation file
  {
    const nav::NavFile nf = w.sky->used_nav();
    if (auto st = nav::write_nav(path("nav.rnx"), nf); !st) return st.error();
    files.push_back({"nav", "nav.rnx", "", "", std::nullopt});
  }
  // truth
  if (auto st = write_truth_csv(path("truth.csv"), *w.route, *w.geo, w.sc.start_time, w.sc.output.obs_rate_hz, w.duration_s); !st)
    return st.error();
  files.push_back({"truth", "truth.csv", "", "", std::nullopt});
  if (auto st = write_truth_csv(path("truth_100hz.csv"), *w.route, *w.geo, w.sc.start_time, w.sc.output.truth_rate_hz,
                                w.duration_s);
      !st)
    return st.error();
  files.push_back({"truth_100hz", "truth_100hz.csv", "", "", std::nullopt});
  {
    std::string s = "id,role,x_ecef_m,y_ecef_m,z_ecef_m,lat_deg,lon_deg,h_m,max_distance_to_route_m\n";
    for (const auto& st : w.stations) {
      const gnss::Geodetic g = gnss::geodetic_from_ecef(st.r_ecef_m);
      s += fmt::format("{},{},{:.4f},{:.4f},{:.4f},{:.9f},{:.9f},{:.4f},{:.1f}\n", st.spec.id, st.spec.role, st.r_ecef_m.x(),
                       st.r_ecef_m.y(), st.r_ecef_m.z(), g.lat_rad * gnss::kRadToDeg, g.lon_rad * gnss::kRadToDeg, g.h_m,
                       st.max_distance_to_route_m);
    }
    if (auto st = write_text_file(path("stations.csv"), s); !st) return st.error();
    files.push_back({"stations", "stations.csv", "", "", std::nullopt});
    if (auto st = write_text_file(path("rover_pcv.csv"), rover_pcv_csv(w.sc.antenna)); !st) return st.error();
    files.push_back({"rover_pcv", "rover_pcv.csv", "", "", std::nullopt});
  }
  // transmitted data symbols (the stations publish the SBAS ones "as observed")
  if (!w.sc.output.nav_symbols->empty()) {
    const gnss::GpsTime t0 = w.sc.start_time, t1 = w.sc.start_time + w.duration_s + 1.0;
    std::vector<TransmittedSymbols> streams;
    const NavDataOptions nd = nav_data_options(w);
    for (const SignalKind k : *w.sc.output.nav_symbols)
      for (const auto& sat : w.sky->sats()) {
        gnss::Signal sig;
        if (k == SignalKind::kGpsL1CA && sat.sys == gnss::System::Gps) sig = gnss::signals::kGpsL1CA;
        else if (k == SignalKind::kSbasL1 && sat.sys == gnss::System::Sbas) sig = gnss::signals::kSbasL1;
        else if (k == SignalKind::kGalE1 && sat.sys == gnss::System::Galileo) sig = gnss::signals::kGalE1B;
        else if (k == SignalKind::kGpsL2C && sat.sys == gnss::System::Gps && w.sky->has_l2c(sat)) sig = gnss::signals::kGpsL2CM;
        else continue;
        auto st = make_symbol_stream(w.sky->store(), sat, sig, t0, t1, nd);
        if (!st) return st.error();
        streams.push_back(std::move(*st));
      }
    // Subframes/messages that could not be encoded (a value outside its field, no ephemeris) are
    // zeros in the log: say how many and the first few, never silently.
    size_t n_warn = 0;
    for (const auto& st : streams) {
      for (const auto& m : st.warnings)
        if (++n_warn <= 5) std::fprintf(stderr, "ldrn_sim: nav_symbols %s %s: %s (symbols zero)\n", st.stream.sat().to_string().c_str(),
                                        st.stream.sig().code().c_str(), m.c_str());
    }
    if (n_warn > 0) std::fprintf(stderr, "ldrn_sim: nav_symbols: %zu subframes/messages not encoded\n", n_warn);
    std::vector<const nav::SymbolStream*> ptrs;
    for (const auto& st : streams) ptrs.push_back(&st.stream);
    if (auto st = write_symbol_log(path("nav_symbols.txt"), ptrs, t0, t1); !st) return st.error();
    files.push_back({"nav_symbols", "nav_symbols.txt", "", "", std::nullopt});
  }
  if (!opt.obs) return files;
  // receivers
  struct Rx {
    std::string id;
    std::unique_ptr<Observer> obs;
    std::unique_ptr<RinexObsStream> out;
    std::vector<gnss::ObsEpoch> chunk;
  };
  std::vector<Rx> rxs;
  const RouteState s0 = w.rover_at(0);
  {
    Rx r;
    r.id = "ROVR";
    r.obs = std::make_unique<Observer>(*w.geo, w.sc, w.rover_model(), mix(w.seed ^ 0x20ae));
    r.out = std::make_unique<RinexObsStream>();
    if (auto st = r.out->open(path("rover.obs"), header_for(w, "ROVR", antenna_field("LDRN_SIM_PATCH", "NONE"), w.geo->ecef_from_enu(s0.p_enu_m)));
        !st)
      return st.error();
    files.push_back({"rover_obs", "rover.obs", "ROVR", "rover", std::nullopt});
    rxs.push_back(std::move(r));
  }
  for (const auto& st : w.stations) {
    if (!st.spec.write_obs) continue;
    Rx r;
    r.id = st.spec.id;
    r.obs = std::make_unique<Observer>(*w.geo, w.sc, w.station_model(st), mix(w.seed ^ fnv1a(st.spec.id)));
    r.out = std::make_unique<RinexObsStream>();
    const std::string f = st.spec.id + ".obs";
    if (auto s = r.out->open(path(f), header_for(w, st.spec.id, antenna_field(w.sc.stations.antenna_type, w.sc.stations.radome),
                                                 st.r_ecef_m));
        !s)
      return s.error();
    files.push_back({"station_obs", f, st.spec.id, st.spec.role, st.max_distance_to_route_m});
    rxs.push_back(std::move(r));
  }
  VisibilityCsv vis;
  if (auto st = vis.open(path("visibility.csv")); !st) return st.error();
  files.push_back({"visibility", "visibility.csv", "ROVR", "rover", std::nullopt});
  const long vis_every = std::max(1L, std::lround(w.sc.output.visibility_interval_s * w.sc.output.obs_rate_hz));
  std::vector<VisibilityRow> rows;
  // The true integer ambiguities: one row per lock event (sim/obs/observer.hpp LockEvent).
  std::string amb = "receiver,gps_week,gps_tow_s,sat,signal,ambiguity_cyc,path\n";
  for (long k = 0; k < w.epochs; ++k) {
    const double t = static_cast<double>(k) / w.sc.output.obs_rate_hz;
    const gnss::GpsTime tt = w.sc.start_time + t;
    const RouteState rs = w.rover_at(t);
    for (size_t i = 0; i < rxs.size(); ++i) {
      rows.clear();
      rxs[i].chunk.push_back(rxs[i].obs->step(tt, rs.p_enu_m, rs.v_enu_mps, i == 0 ? &rows : nullptr));
      for (const auto& e : rxs[i].obs->take_lock_events())
        amb += fmt::format("{},{},{:.3f},{},{},{:.0f},{}\n", rxs[i].id, e.t.week(), e.t.tow_s(), e.sat.to_string(),
                           e.sig.code(), e.ambiguity_cyc, to_string(e.mode));
      if (i == 0 && k % vis_every == 0) vis.write("ROVR", rows);
      if (rxs[i].chunk.size() >= 500 || k + 1 == w.epochs) {
        if (auto st = rxs[i].out->write(rxs[i].chunk); !st) return st.error();
        rxs[i].chunk.clear();
      }
    }
    if (opt.progress && w.epochs > 50 && k % (w.epochs / 10) == 0)
      std::fprintf(stderr, "ldrn_sim: %3ld%%\r", 100 * k / w.epochs);
  }
  for (auto& r : rxs)
    if (auto st = r.out->close(); !st) return st.error();
  if (auto st = write_text_file(path("ambiguities.csv"), amb); !st) return st.error();
  files.push_back({"ambiguities", "ambiguities.csv", "", "", std::nullopt});
  if (auto st = vis.close(); !st) return st.error();
  return files;
}

gnss::Status write_manifest(const World& w, const std::string& out_dir, const std::vector<ManifestEntry>& files) {
  nlohmann::ordered_json j;
  j["scenario"] = w.sc.name;
  j["scenario_file"] = w.sc.source_path;
  j["length"] = to_string(w.sc.length);
  if (w.sc.static_session_s) j["static_session_s"] = *w.sc.static_session_s;
  j["seed"] = w.seed;
  j["start_gpst"] = w.sc.start_time.to_string();
  j["gps_week"] = w.sc.start_time.week();
  j["start_tow_s"] = w.sc.start_time.tow_s();
  j["duration_s"] = w.duration_s;
  j["obs_rate_hz"] = w.sc.output.obs_rate_hz;
  j["epochs"] = w.epochs;
  j["route_length_m"] = w.route->length_m();
  j["synthetic_sbas_records"] = w.sky->synthetic_sbas_records();
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const auto& f : files) {
    nlohmann::ordered_json e;
    e["kind"] = f.kind;
    e["path"] = f.path;
    if (!f.id.empty()) e["id"] = f.id;
    if (!f.role.empty()) e["role"] = f.role;
    if (f.max_distance_to_route_m) e["max_distance_to_route_m"] = std::round(*f.max_distance_to_route_m * 10) / 10;
    arr.push_back(e);
  }
  j["files"] = arr;
  nlohmann::ordered_json st = nlohmann::ordered_json::array();
  for (const auto& s : w.stations) {
    nlohmann::ordered_json e;
    e["id"] = s.spec.id;
    e["role"] = s.spec.role;
    e["ecef_m"] = {s.r_ecef_m.x(), s.r_ecef_m.y(), s.r_ecef_m.z()};
    e["max_distance_to_route_m"] = std::round(s.max_distance_to_route_m * 10) / 10;
    e["antenna_type"] = w.sc.stations.antenna_type + " " + w.sc.stations.radome;
    st.push_back(e);
  }
  j["stations"] = st;
  return write_text_file((std::filesystem::path(out_dir) / "manifest.json").string(), j.dump(2) + "\n");
}

RouteStats compute_stats(World& w) {
  RouteStats r;
  Observer rover(*w.geo, w.sc, w.rover_model(), mix(w.seed ^ 0x20ae));
  const StationInfo& m = w.master();
  Observer master(*w.geo, w.sc, w.station_model(m), mix(w.seed ^ fnv1a(m.spec.id)));
  std::vector<VisibilityRow> rows;
  const double dt = 1.0 / w.sc.output.obs_rate_hz;
  const double el_min = 15.0 * gnss::kDegToRad, cn0_min = 37.5;
  std::vector<int> ndd;
  // per signal: epochs blocked since last tracked (above 15 deg)
  std::map<std::pair<int, char>, long> blocked_run;
  std::map<std::pair<int, char>, bool> was_tracked;
  std::vector<double> blockages;
  long n_los = 0, n_refl = 0, n_blk = 0;
  for (long k = 0; k < w.epochs; ++k) {
    const double t = static_cast<double>(k) * dt;
    const gnss::GpsTime tt = w.sc.start_time + t;
    const RouteState rs = w.rover_at(t);
    rows.clear();
    const gnss::ObsEpoch er = rover.step(tt, rs.p_enu_m, rs.v_enu_mps, &rows);
    const gnss::ObsEpoch eb = master.step(tt, rs.p_enu_m, rs.v_enu_mps, nullptr);
    std::map<std::pair<gnss::System, char>, int> groups;
    for (const auto& row : rows) {
      if (row.el_rad < el_min) continue;
      n_los += row.state == PathState::kLineOfSight;
      n_refl += row.state == PathState::kReflectedOnly;
      n_blk += row.state == PathState::kBlocked;
      const auto key = std::make_pair(row.sat.index(), row.sig.band);
      if (row.tracked) {
        if (was_tracked[key] && blocked_run[key] > 0) blockages.push_back(static_cast<double>(blocked_run[key]) * dt);
        blocked_run[key] = 0;
        was_tracked[key] = true;
      } else if (was_tracked[key]) {
        ++blocked_run[key];
      }
      if (!row.tracked) continue;
      const gnss::SatObs* a = er.find(row.sat);
      const gnss::SatObs* b = eb.find(row.sat);
      if (!a || !b) continue;
      const gnss::SignalObs* oa = a->find(row.sig);
      const gnss::SignalObs* ob = b->find(row.sig);
      if (!oa || !ob || !oa->cn0_dbhz || !ob->cn0_dbhz) continue;
      if (*oa->cn0_dbhz < cn0_min || *ob->cn0_dbhz < cn0_min) continue;
      ++groups[{row.sat.sys, row.sig.band}];
    }
    int n = 0;
    for (const auto& [g, c] : groups) n += std::max(0, c - 1);
    ndd.push_back(n);
  }
  r.epochs = static_cast<long>(ndd.size());
  if (ndd.empty()) return r;
  r.ndd_min = *std::min_element(ndd.begin(), ndd.end());
  r.ndd_max = *std::max_element(ndd.begin(), ndd.end());
  double sum = 0;
  long below = 0, run = 0;
  for (int n : ndd) {
    sum += n;
    if (n < 5) {
      ++below;
      ++run;
      r.low_ndd_longest_s = std::max(r.low_ndd_longest_s, static_cast<double>(run) * dt);
      if (run == 1) ++r.low_ndd_runs;
    } else {
      run = 0;
    }
  }
  r.ndd_mean = sum / static_cast<double>(ndd.size());
  r.share_below5 = static_cast<double>(below) / static_cast<double>(ndd.size());
  r.blockage_intervals = static_cast<long>(blockages.size());
  if (!blockages.empty()) {
    std::sort(blockages.begin(), blockages.end());
    r.blockage_median_s = blockages[blockages.size() / 2];
    r.blockage_p95_s = blockages[std::min(blockages.size() - 1, static_cast<size_t>(0.95 * static_cast<double>(blockages.size())))];
    r.blockage_max_s = blockages.back();
  }
  const double tot = static_cast<double>(std::max(1L, n_los + n_refl + n_blk));
  r.share_los = static_cast<double>(n_los) / tot;
  r.share_reflected = static_cast<double>(n_refl) / tot;
  r.share_blocked = static_cast<double>(n_blk) / tot;
  r.route_length_m = w.route->length_m();
  r.duration_s = w.duration_s;
  r.max_master_distance_m = m.max_distance_to_route_m;
  return r;
}

std::string format_stats(const RouteStats& s) {
  std::string o = fmt::format("N_DD min {} mean {:.2f} max {}\n", s.ndd_min, s.ndd_mean, s.ndd_max);
  o += fmt::format("epochs with N_DD < 5: {:.1f} % ({} runs, longest {:.1f} s)\n", 100 * s.share_below5, s.low_ndd_runs,
                   s.low_ndd_longest_s);
  o += fmt::format("blockage intervals (signal above 15 deg lost after tracking): {}, length median {:.1f} s, p95 {:.1f} s, max {:.1f} s\n",
                   s.blockage_intervals, s.blockage_median_s, s.blockage_p95_s, s.blockage_max_s);
  o += fmt::format("rover signals above 15 deg: line of sight {:.1f} %, reflected only {:.1f} %, blocked {:.1f} %\n",
                   100 * s.share_los, 100 * s.share_reflected, 100 * s.share_blocked);
  o += fmt::format("epochs {}, duration {:.1f} s, route {:.0f} m, master max distance to route {:.0f} m\n", s.epochs,
                   s.duration_s, s.route_length_m, s.max_master_distance_m);
  return o;
}

}  // namespace ldrn::sim
