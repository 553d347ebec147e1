#pragma once
// `ldrn_rover live`: the rover on the network. Its own observations come from a RoverSource
// (rover_source.hpp): the rover's RINEX replayed in real time or N x faster
// (rinex_rover_source.hpp; [source] kind = "rinex", the default), or its software receiver on IF
// ([source] kind = sigmf | pipe | tcp: receiver_rover_source.hpp; the network's ephemerides
// assist its acquisition, the network's symbols are its wipeoff source, it writes its RINEX to
// <out>.obs). It subscribes to the server's assistance for the chosen station (reference
// observations, station infos, ephemerides), runs the RTK engine epoch by epoch, and publishes
// Solution; writes what `ldrn_rover rtk` writes (rover/output: the .pos file, <out>.diag.csv,
// NMEA GGA <out>.nmea; from the same epochs the same .pos records), per epoch the age of data it
// used (<out>.age.csv: gps_week,gps_tow_s,station,age_s,status,n_dd,note), and the server's fused
// navigation symbols it received (<out>.navbits.txt, symbol log format; held in a NavBitStore
// for the receiver's data wipe-off). Invalid samples received and failed writes are counted
// (RoverLiveSummary, the final summary line); the first of each kind is logged.
//
// Station choice: --station ID asks the server for station ID, --nearest (default) for the
// station nearest to [live] approx_ecef_m (or the RINEX APPROX POSITION). The server answers
// with a ranked candidate list. The rover reads the assistance epochs of the current station and
// of the next [live] assist_candidates of that list only (the server writes each station's in its
// partition "assist/<ID>"; a reader per station, created when wanted, deleted 5 s after it no
// longer is), so it knows which of them are live. Until the first v2 epoch arrives there it also
// reads the v1 topic in the default partition (an older server writes every station there; it
// does not write per-station partitions, so with it the rover uses the v1 copies, without the
// tracking flags). When the current station sends nothing for station_silent_s
// (wall time), the rover switches to the next live candidate and says so on stderr. When the
// list's front is markedly nearer than the current station ([live] nearer_switch_ratio;
// station_choice.hpp: at start-up the first station to publish may be a distant one), it
// switches to it.
//
// Without assistance it says so and computes no RTK solution (base = none: no fixed or float
// solutions, only what the engine gives without a base), never using a base epoch older than
// [live] max_base_age_s (or [rtk] max_age_s when smaller).
//
// Clock: with --sync-wall the rover plays its first epoch at that UNIX time; otherwise it
// waits (start_timeout_s) for the first assistance epoch and aligns its replay to the
// network's data time (a receiver source's earlier epochs are its warm-up). A receiver source
// with --start and --sync-wall or --sync-wall-file is paced like a receiver station
// (common/source/paced_source.hpp): epochs before --start are warm-up, the epoch at --start is
// due at the sync wall time (the file's speed replaces --speed), --ready-file is written when
// the receiver formed that epoch; the rover plays on that clock.
// While a receiver source runs (warm-up included) the rover keeps polling the network from
// inside it (RoverSource::set_poll_hook), so assistance reaches the receiver as it arrives.
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "rover/live/rover_source.hpp"

namespace ldrn::rover {

struct RoverLiveArgs {
  std::string config_path;  // "" = defaults
  std::vector<std::string> sets;
  std::string rinex_path;
  std::vector<std::string> nav_paths;
  std::optional<std::string> station;  // --station ID (else nearest)
  double speed = 1.0;
  std::string out_pos;
  std::string out_diag;     // "" = <out>.diag.csv
  std::string out_nmea;     // "" = <out>.nmea
  std::string out_age_csv;  // "" = <out>.age.csv
  std::string out_bits_log; // "" = <out>.navbits.txt
  std::string out_rinex;    // receiver source: its RINEX observations ("" = <out>.obs)
  std::optional<uint32_t> domain_id;
  std::optional<double> sync_wall_s;
  // Receiver source only (paced on the network's clock, as a receiver station):
  std::string start;           // "" = none; GPS time ("WEEK:TOW" or a GPST date) of the first epoch used
  std::string sync_wall_file;  // "<UNIX s> [speed]", waited for once the epoch at start is formed
  std::string ready_file;      // written when the epoch at start is formed
  bool quiet = false;
};

struct RoverLiveSummary {
  size_t epochs = 0, fixed = 0, floats = 0, single = 0, none = 0;
  size_t without_assistance = 0;
  size_t switches = 0;
  // Readers of a station's assistance partition created ("assist/<ID>": the current station and
  // the next [live] assist_candidates of the server's list), and the ones Cyclone refused.
  size_t station_subscriptions = 0, subscription_errors = 0;
  double mean_age_s = 0;
  size_t bit_streams = 0, sbas_bit_streams = 0;  // fused navigation bit streams received
  // Valid base epochs received by observation topic version (a server during the version change
  // sends each on both: the v2 copy is used, with the base's tracking flags).
  size_t observations_v2 = 0, observations_v1 = 0;
  // Invalid DDS samples discarded, per topic (the first of each is logged with its field).
  size_t invalid_station_info = 0, invalid_observation = 0, invalid_ephemeris = 0, invalid_bit_stream = 0,
         invalid_heartbeat = 0, invalid_assignment = 0;
  // Failed DDS writes (the first of each kind is logged).
  size_t solution_write_errors = 0, heartbeat_write_errors = 0, request_write_errors = 0;
};

int run_rover_live(const RoverLiveArgs& a);
// The same with a stop flag (signal handler) and a summary.
int run_rover_live(const RoverLiveArgs& a, const std::atomic<bool>& stop, RoverLiveSummary* summary);
// The same on any source of the rover's own observations (rover_source.hpp; the two above open a
// RinexRoverSource on a.rinex_path and a.nav_paths, or a ReceiverRoverSource on the [source]
// streams): epochs are played on the clock aligned to the network, never before they are due at
// the source, with the navigation data the source hands over. a.rinex_path is not read here
// (a.nav_paths are named in the .pos header's input files).
int run_rover_live(const RoverLiveArgs& a, RoverSource& src, const std::atomic<bool>& stop, RoverLiveSummary* summary);

}  // namespace ldrn::rover
