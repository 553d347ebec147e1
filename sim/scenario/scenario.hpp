#pragma once
// A simulator scenario: every input of one run as plain structs with defaults. Read from one TOML
// file by load_scenario (scenario_loader.cpp); every key is documented in sim/README.md and in the
// shipped sim/scenarios/*.toml. Local coordinates are east/north/up metres about site.origin
// (a flat city at the origin's ellipsoidal height).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/gnss/time.hpp"

namespace ldrn::sim {

enum class LengthMode { kShort, kFull };
std::string to_string(LengthMode m);

struct SiteOptions {
  double origin_lat_deg = 35.1709;  // Nagoya, Japan: SEPT1890.23P (East Asia) satellites and GEOs in view
  double origin_lon_deg = 136.8815;
  double origin_h_m = 50.0;         // ellipsoidal height of the (flat) street level
};

// A district: a ring about the core centre, [previous outer radius, outer_radius_m).
struct District {
  std::string name;
  double outer_radius_m = 0;
  double lot_fill_prob = 0;         // probability that a lot carries a building
  double height_median_m = 10, height_sigma_log = 0.4, height_min_m = 3, height_max_m = 60;
  double setback_min_m = 0, setback_max_m = 3;
  double tree_prob = 0;             // probability of a tree canopy per lot frontage
};

struct Bridge {               // an overpass across the street grid: opaque box
  double e_m = 0, n_m = 0;    // centre
  double length_e_m = 30, length_n_m = 30;
  double deck_bottom_m = 6, deck_top_m = 7.5;
};

struct CityOptions {
  bool enabled = true;                // false: open sky (no obstacles at all)
  double block_pitch_m = 120;         // street centreline spacing (block + street)
  double street_width_m = 20;         // kerb to kerb incl. sidewalks
  int blocks_e = 12, blocks_n = 12;   // grid size; the grid is centred on the origin
  int lots_per_side = 2;              // each block is split into lots_per_side^2 lots
  double core_e_m = 0, core_n_m = 0;  // centre of the district rings
  std::vector<District> districts;    // inside out
  std::vector<Bridge> bridges;
  double tree_canopy_bottom_m = 4, tree_canopy_top_m = 11, tree_depth_m = 6;
  double tree_attenuation_db_per_m = 1.2, tree_attenuation_max_db = 12;
  double gantry_prob = 0.3;           // per intersection
  double gantry_height_m = 6.0, gantry_thickness_m = 0.6, gantry_attenuation_db = 10;
  double grid_cell_m = 10;            // ray-test acceleration grid cell
};

struct RouteOptions {
  std::vector<std::pair<int, int>> waypoints_ij;  // grid intersections (i east, j north), visited in order
  double antenna_height_m = 1.9;
  double cruise_speed_mps = 11, turn_speed_mps = 4, accel_mps2 = 1.2, decel_mps2 = 2.0;
  double turn_radius_m = 7;
  double light_stop_prob = 0.3, light_stop_min_s = 5, light_stop_max_s = 35;
  double lane_offset_m = 3.5;         // drive this far right of the centreline
};

struct LengthOptions {
  double start_static_s = 60, end_static_s = 30;
  int loops = 1;                      // times the waypoint list is driven
  std::optional<double> drive_max_s;  // truncate the drive
  std::optional<std::string> start_time_gpst;  // overrides sky.start_time_gpst
  std::optional<std::vector<std::pair<int, int>>> waypoints_ij;  // overrides route.waypoints_ij
};

struct StationSpec {
  std::string id;                     // 4 characters, e.g. "MAST"
  std::string role;                   // "master", "alternate", "network"
  double e_m = 0, n_m = 0, up_m = 30; // surveyed antenna (ARP) position, local ENU
  bool write_obs = true;
};

struct StationOptions {
  // empty: the default LDRN-like network of 8 (master near the core, alternate 15 km from the
  // route's farthest point, 6 more at 5-25 km).
  std::vector<StationSpec> stations;
  double master_e_m = 1200, master_n_m = 900, alternate_distance_m = 15000, alternate_azimuth_deg = 235;
  std::string antenna_type = "TRM57971.00", radome = "NONE";
  std::string antex_file = "${LDRN_SIM_DATA}/trm57971_igs05.atx";
  std::string antenna_model = "pco_pcv";  // "pco_pcv" | "pcv_only" | "none"
  bool write_network = true;              // write the 6 "network" stations' files
};

enum class SignalKind { kGpsL1CA, kGpsL2C, kGalE1, kSbasL1 };
std::string to_string(SignalKind k);

struct SkyOptions {
  std::string nav_file = "${LDRN_SIM_DATA}/SEPT1890.23P";
  std::string start_time_gpst = "2023-07-08 04:00:10";
  std::vector<SignalKind> signals{SignalKind::kGpsL1CA, SignalKind::kGpsL2C, SignalKind::kGalE1, SignalKind::kSbasL1};
  std::vector<int> gps_l2c_prns{1, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 15, 17, 18, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32};
  std::vector<std::string> exclude_sats;
  double elevation_min_deg = 5;
  bool sbas_force_healthy = true;  // mark SBAS records healthy (SEPT1890.23P's GEOs all carry health 63 / URA index 15)
  bool extend_sbas = true;  // synthesise SBAS GEO records beyond the file's window (fit to its records)
};

struct IonoOptions {
  double klobuchar_scale = 1.0;
  std::vector<double> klobuchar_alpha{1.3970e-08, 1.4901e-08, -1.1921e-07, 0.0};  // used when the nav file has none
  std::vector<double> klobuchar_beta{1.1264e+05, 9.8304e+04, -1.9661e+05, 0.0};
  int residual_wave_count = 8;
  double residual_amplitude_m = 0.02;      // vertical L1, per wave
  double residual_wavelength_min_m = 60e3, residual_wavelength_max_m = 250e3;
  double residual_speed_mps = 80;
  double shell_height_m = 350e3;
};

struct TropoOptions {
  double rel_humidity = 0.7;
  double residual_zenith_m = 0.005;        // amplitude per wave of the zenith wet residual
  int residual_wave_count = 4;
  double residual_wavelength_m = 60e3;
};

struct OrbitOptions {
  double orbit_error_m = 1.0;              // per axis amplitude of the broadcast orbit error
  double clock_error_s = 1e-9;
  double error_period_min_s = 3600, error_period_max_s = 14400;
};

struct ClockOptions {
  double drift_init_sps = 0;       // initial frequency offset
  double drift_rw_sps_per_sqrt_s = 0;  // frequency random walk
  double bias_rw_s_per_sqrt_s = 0;     // phase (white frequency) noise
  double steering_time_constant_s = 0; // 0 = free running
};

struct AntennaOptions {
  double rover_cn0_zenith_dbhz = 48, station_cn0_zenith_dbhz = 50;
  double rover_gain_rolloff_db = 14, station_gain_rolloff_db = 10;  // loss at the horizon vs zenith, (1-sin el)^2 shape
  double rover_pcv_l1_m = 0.012, rover_pcv_l2_m = 0.016;            // PCV at 0 deg elevation (0 at zenith)
  double cn0_offset_gps_l2c_db = -2.5, cn0_offset_gal_e1_db = -0.5, cn0_offset_sbas_db = -2.0;
  double cn0_fluct_db = 0.7;
};

struct NoiseOptions {
  double dll_bandwidth_hz = 1.0, correlator_spacing_chips = 0.2;
  double pll_bandwidth_hz = 10, pll_integration_s = 0.02;
  double fll_bandwidth_hz = 2, fll_integration_s = 0.01;
};

struct ChannelOptions {
  double track_threshold_dbhz = 30;     // below: not tracked (absent)
  bool nlos_enabled = true, los_multipath_enabled = true;
  double reflection_loss_min_db = 5, reflection_loss_max_db = 12;
  double wall_search_range_m = 60;
  double reacquisition_s = 0.2;         // ideal receiver only: present this long before it is output again
  double diffraction_block_nu = 2.5;    // Fresnel-Kirchhoff parameter beyond which an edge blocks
  // Diffraction and foliage add code and phase error (sim/obs/observer.hpp), not only C/N0 loss.
  bool diffraction_errors = true;
  double foliage_scatter_amplitude = 0.3;  // scattered wave per unit of removed coherent amplitude (0: off)
};

// The receiver the observation-level simulator plays (sim/receiver_model/receiver_behaviour.hpp).
enum class ReceiverModelKind { kCalibrated, kIdeal };
std::string to_string(ReceiverModelKind k);
enum class WipeoffMode { kNone, kData };  // none: Costas on data signals (the station); data: symbols wiped off
std::string to_string(WipeoffMode m);
// The carrier loop of the IF receiver a calibration row was measured with (common/sdr ChannelOptions
// carrier_adaptive, ReceiverOptions vector): the paper's Table 1 rows 1/3/4.
//   scalar_fixed:    a fixed-bandwidth scalar PLL per channel (the station channel's default);
//   scalar_adaptive: the three-tier B_theta, open loop below gamma0 holding its own frequency;
//   vector_adaptive: the three tiers around the central estimator's Doppler (hybrid vector tracking).
enum class CarrierTracking { kScalarFixed, kScalarAdaptive, kVectorAdaptive };
std::string to_string(CarrierTracking c);
// GPS L2C: CM + CL jointly (RINEX 2X; CM wiped by the receiver's own decisions with wipeoff on) or the
// CL pilot alone (2L): Table 1 row 5.
enum class L2cTracking { kJoint, kPilotOnly };
std::string to_string(L2cTracking l);  // "cm_cl" | "cl"
// Which receiver a calibration row describes, and which one the simulator plays.
struct ReceiverMode {
  WipeoffMode wipeoff = WipeoffMode::kNone;
  CarrierTracking carrier = CarrierTracking::kScalarFixed;
  L2cTracking l2c = L2cTracking::kJoint;
  bool operator==(const ReceiverMode&) const = default;
};
std::string to_string(const ReceiverMode& m);  // "wipeoff data, carrier vector_adaptive, l2c cm_cl"

struct ReceiverOptions {
  ReceiverModelKind model = ReceiverModelKind::kCalibrated;
  // Default: the committed calibration of the IF receiver (sim/data, its header says how it was made).
  std::string calibration_file = "${LDRN_SIM_DATA}/receiver_calibration.toml";
  // The rover receiver the product runs (rover::rover_receiver_defaults, the paper's Table 1 row 1):
  // data wipeoff, hybrid vector tracking with the adaptive B_θ, L2C CM + CL.
  WipeoffMode rover_wipeoff = WipeoffMode::kData;
  WipeoffMode station_wipeoff = WipeoffMode::kNone;  // stations decode their own symbols: no wipeoff
  // The rover receiver's carrier loop and L2C components (Table 1 rows 3-5); stations stay scalar_fixed, cm_cl.
  CarrierTracking rover_carrier = CarrierTracking::kVectorAdaptive;
  L2cTracking rover_l2c = L2cTracking::kJoint;
  // The receiver's telemetry compares each decoded frame's data polarity with the previous one
  // (common/sdr/receiver/receiver.cpp, apply: a change sets LLI loss of lock and the half cycle is
  // put back): an unflagged half-cycle slip is flagged at the end of the first whole frame after
  // it (LNAV subframe 6 s, SBAS message 1 s, CNAV message 12 s, I/NAV page 2 s), or earlier when
  // the row's measured slip_flag_delay_s draws earlier (ReceiverBehaviour::polarity_flag_delay_s).
  // false: only the row's measured flag delays (rows without them never flag: files before).
  bool half_cycle_polarity_flag = true;
  // A receiver that reports no carrier phase on weak signals (a u-blox F9P-class receiver in a
  // street: code and Doppler, no phase; issue 11). The rover's carrier phase is left out while its
  // C/N0 is below rover_phase_min_cn0_dbhz (0 = always reported, the default), and comes back
  // rover_phase_relock_s after the C/N0 is above it again with a new ambiguity and LLI loss of lock
  // (the carrier loop re-locked). Code and Doppler are reported as before.
  double rover_phase_min_cn0_dbhz = 0.0;
  double rover_phase_relock_s = 1.0;
  ReceiverMode rover_mode() const { return {rover_wipeoff, rover_carrier, rover_l2c}; }
  ReceiverMode station_mode() const { return {station_wipeoff, CarrierTracking::kScalarFixed, L2cTracking::kJoint}; }
};

struct OutputOptions {
  double obs_rate_hz = 5, truth_rate_hz = 100;
  double visibility_interval_s = 0.2;
  // Signals whose transmitted data symbols go to nav_symbols.txt (common/nav/codecs/symbol_log.hpp).
  // Absent in the file: [sbas_l1] when SBAS is simulated (the loader fills it in).
  std::optional<std::vector<SignalKind>> nav_symbols;
  // LNAV data upload this many seconds after the start: from the next frame every GPS satellite
  // sends a new IODE/IODC (sim/navsym/nav_symbols.hpp reissued_ephemeris); absent: none.
  std::optional<double> lnav_upload_after_s;
};

struct Scenario {
  std::string name, description;
  std::string source_path;  // file the scenario came from
  uint64_t seed = 1;
  LengthMode length = LengthMode::kShort;
  SiteOptions site;
  CityOptions city;
  RouteOptions route;
  LengthOptions length_opts;  // of the selected length
  StationOptions stations;
  SkyOptions sky;
  IonoOptions iono;
  TropoOptions tropo;
  OrbitOptions orbit;
  ClockOptions rover_clock{5e-8, 2e-10, 1e-10, 20.0};
  ClockOptions station_clock{1e-10, 1e-12, 1e-12, 0.0};
  AntennaOptions antenna;
  NoiseOptions noise;
  ChannelOptions channel;
  ReceiverOptions receiver;
  OutputOptions output;
  gnss::GpsTime start_time;  // resolved start time
  std::optional<double> static_session_s;  // set by make_static_session
};

// The scenario's static open-sky session, for calibrating the rover antenna from data
// (`ldrn_rover calibrate-pcv`, the paper's procedure): everything as loaded (sky, stations,
// rover antenna and clock, atmosphere, noise, start time) except that the city is removed and
// the rover stands still for `seconds` (no drive) at the street intersection nearest to the
// master station (a short baseline: little differential atmosphere to be mistaken for antenna
// pattern). Precondition: seconds > 0.
void make_static_session(Scenario& sc, double seconds);

// Loads `path` for the given length ("short"/"full" tables). Unknown keys, wrong types and
// out-of-range values are errors "path:key: why". ${LDRN_SHARED_DATA} in paths expands to the
// environment variable (default /work/shared/data); relative paths are relative to the file.
gnss::Result<Scenario> load_scenario(const std::string& path, LengthMode length);
gnss::Result<Scenario> parse_scenario(const std::string& toml_text, const std::string& name, LengthMode length);
// A scenario name ("urban-core-drive") resolves to <scenario_dir>/NAME.toml; a path is used as is.
std::string resolve_scenario_path(const std::string& name_or_path, const std::string& scenario_dir);
std::string expand_path(const std::string& p, const std::string& base_dir);

}  // namespace ldrn::sim
