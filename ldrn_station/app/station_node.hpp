#pragma once
// ldrn_station node: replays a station's RINEX observations in real time (or N x faster) and
// publishes StationInfo, ObservationEpoch (at the file's rate), Ephemeris (from the nav file)
// and Heartbeat over DDS, and BitStream LNAV predictions: when an epoch at time t is published,
// the subframe starting at the next 6 s edge after t is predicted for every GPS satellite of the
// epoch, i.e. 0-6 s ahead of its transmission, valid over that subframe: with the software
// receiver as source, from the last copy of that subframe or page the station received
// (common/nav/codecs/lnav_prediction.hpp; a new IODE/IODC or page replaces the copy as soon as it
// is received); for a satellite with no received copy yet and for RINEX replay, encoded from the
// nav store (pipeline/lnav_prediction.hpp, SF4/5 content invented).
// Navigation symbols as observed (SBAS by default: they cannot be predicted) are published from
// a symbol log ([symbols] log or --symbols: the simulator's nav_symbols.txt) for the satellites
// the station tracks, with its C/N0's symbol errors (pipeline/observed_symbols.hpp), one
// BitStream per satellite signal and second, once that second has been received. With the
// software receiver as source they are its demodulated SBAS symbols, in batches of a few tens of
// ms published as soon as due (frontend/receiver_source.hpp, pipeline/sbas_batches.hpp).
// Observations, ephemerides and observed symbols reach the node through the observation-source
// seam (frontend/observation_source.hpp): RINEX replay (frontend/rinex_replay_source.hpp), which
// also does the pacing (--speed/--start/--loop/--sync-wall), or the software receiver
// (frontend/receiver_source.hpp), which forms epochs as fast as its samples come; with --start
// (GPST), --speed, --sync-wall or --sync-wall-file its epochs are published on the same replay
// clock (frontend/paced_source.hpp: warm-up epochs before --start unpublished, lateness counted).
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "common/source/observation_source.hpp"
#include "ldrn_station/config/station_config.hpp"

namespace ldrn::station {

struct StationArgs {
  std::string config_path;
  std::string rinex_path;
  std::vector<std::string> nav_paths;
  std::string symbols_path;           // overrides [symbols] log ("" = the config's)
  double speed = 1.0;                 // > 0
  std::string start;                  // "" = file start; seconds from file start, or GPST time
                                      // (receiver source: GPST of the first published epoch)
  std::optional<double> sync_wall_s;  // UNIX time at which the first replayed epoch plays
  // Receiver source only (frontend/paced_source.hpp): the UNIX time of --start read from this
  // file once the receiver is warm (waited for), and the file written when it is.
  std::string sync_wall_file;
  std::string ready_file;
  bool loop = false;                  // at end of file start over (times shifted by the file span)
  std::optional<uint32_t> domain_id;  // overrides [dds] domain_id
  std::optional<size_t> max_epochs;   // stop after publishing this many epochs
  bool quiet = false;
};

struct StationSummary {
  size_t epochs_published = 0;
  size_t ephemerides_published = 0;
  size_t ephemerides_received = 0;          // distinct records from the source (receiver: decoded from the air)
  size_t bitstreams_published = 0;          // LNAV predictions
  size_t lnav_prediction_errors = 0;        // subframes not predicted: a value did not fit its LNAV field
  size_t lnav_predictions_observed = 0;     // ... of bitstreams_published: from the subframes this station received
  size_t lnav_predictions_from_nav_store = 0;  // ... encoded from the nav store (no observed copy of the satellite yet)
  size_t lnav_predictions_withheld = 0;     // observed satellite, but no copy of that subframe/page yet or a stale one
  size_t lnav_content_changes = 0;          // received subframes whose content differed from the copy held
  size_t observed_streams_published = 0;    // observed symbols (a log: one per satellite signal and second; the receiver: its batches)
  size_t sbas_streams_published = 0;        // ... of those, the receiver's SBAS batches (and corrected messages)
  size_t sbas_symbols_published = 0;
  // Latency from an SBAS symbol's last sample to its publication (the write's return).
  std::optional<double> sbas_latency_p50_s, sbas_latency_p99_s, sbas_latency_max_s;  // raw decisions
  std::optional<double> sbas_corrected_latency_p50_s, sbas_corrected_latency_p99_s;    // re-encoded messages
  size_t write_errors = 0;
  // A paced receiver source's strict-real-time figures (also in every heartbeat's detail).
  std::optional<source::RealtimeStatus> realtime;
};

// Runs until end of file (or forever with --loop) or until stop becomes true. 0 on success.
int run_station(const StationArgs& a, const std::atomic<bool>& stop, StationSummary* summary = nullptr);

}  // namespace ldrn::station
