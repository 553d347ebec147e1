#pragma once
// The observation-source seam shared by the station and the rover: where a node's own
// observations, navigation data and observed navigation symbols come from. The station node
// (ldrn_station/app/station_node.cpp) and the live rover (rover/live/rover_live.cpp) see only this
// interface; RINEX replay is one implementation (ldrn_station/frontend/rinex_replay_source.hpp:
// paced at a replay speed, optionally looping, with symbols observed from a log;
// rover/live/rinex_rover_source.hpp: unpaced, the rover paces it by the network's time), the
// software receiver of issue 8 will be another.
//
// Contract:
//   - metadata() is known once the source is open (before the first epoch).
//   - next() gives the epochs in time order, each with the wall time at which it is due
//     (a paced replay: its place on the replay clock; a live receiver: the time it was
//     produced; an unpaced file: the time it was read), std::nullopt at the end of the stream,
//     or an Error naming what failed.
//   - take_navigation() hands over the ephemerides (and ionosphere) that became known since the
//     last call, and (a receiver) the LNAV subframes decoded since then; a node calls it after every next(), before it uses the epoch.
//   - epoch_published(t): the node says the epoch at time t (one next() gave) is now published;
//     a paced receiver measures its latency then. realtime_status(): what a paced source measured
//     and shed (none for sources that are not paced receivers).
//   - take_symbols(e) hands over the navigation symbols received by the time of epoch e (the
//     epoch next() just returned), as symbol streams of kind observed (the station publishes them
//     as its BitStream messages; the rover receives its symbols from the network instead).
//   - set_symbol_sink(f): a source whose symbols are due between epochs (the software receiver:
//     its demodulated SBAS symbols in batches of a few tens of ms) calls f from inside next() as
//     soon as they are due, each stream with the wall time at which each symbol's last sample
//     arrived (for the latency to publication). Sources without such symbols ignore it.
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/frames.hpp"
#include "common/gnss/ids.hpp"
#include "common/gnss/observation.hpp"
#include "common/gnss/result.hpp"
#include "common/nav/codecs/lnav.hpp"
#include "common/nav/ephemeris.hpp"
#include "common/nav/symbol_stream.hpp"

namespace ldrn::source {

// What the source knows about the receiver it observes with (a RINEX header; a receiver's own
// settings). Empty strings / nullopt: the source does not know.
struct SourceMetadata {
  std::string origin;  // what the source reads (a file path), for messages
  std::string marker_name;
  std::string receiver_type;
  std::string antenna_type;
  std::optional<gnss::Vec3> approx_arp_ecef_m;    // antenna reference point, WGS-84 ECEF
  std::optional<gnss::Vec3> antenna_delta_hen_m;  // ARP - marker: height, east, north (m)
  std::vector<gnss::Signal> signals;              // signals it observes (code observables)
};

struct SourceEpoch {
  gnss::ObsEpoch epoch;
  std::chrono::system_clock::time_point due_wall;  // use not before this wall time
};

// A GPS LNAV subframe as a receiver decoded it (all parities good), for predictions made from
// what was observed (common/nav/codecs/lnav_prediction.hpp).
struct ObservedLnavSubframe {
  gnss::SatId sat;
  nav::codecs::LnavSubframe subframe;  // data words, inversion removed
  gnss::GpsTime t_start;               // transmit time of its first bit (HOW TOW − 6 s)
};

struct NavigationUpdate {
  std::vector<nav::Ephemeris> ephemerides;
  std::optional<nav::KlobucharCoeffs> klobuchar;
  std::vector<ObservedLnavSubframe> lnav_subframes;  // received since the last update (a receiver source)
  bool empty() const { return ephemerides.empty() && !klobuchar && lnav_subframes.empty(); }
};

// Observed symbols due now (set_symbol_sink).
struct DueSymbols {
  nav::SymbolStream stream;
  std::vector<std::chrono::system_clock::time_point> last_sample_wall;  // one per symbol
  bool corrected = false;  // decoded and re-encoded (error-corrected, later) rather than raw decisions
};
using SymbolSink = std::function<void(std::vector<DueSymbols>)>;
// Strict real time of a paced receiver source (common/sdr/receiver/realtime.hpp has the
// definitions): latency from an epoch's last sample to its publication, ms (p50/p99 over the
// recent epochs, max over the run), the processing real-time factor, source overruns and what
// was shed.
struct RealtimeStatus {
  int64_t epochs_measured = 0;
  std::optional<double> latency_ms_p50, latency_ms_p99, latency_ms_max;
  std::optional<double> processing_rtf;  // data seconds / busy seconds
  int64_t overruns = 0;                  // blocks delivered > 10 ms after their due time
  // The overruns by cause (common/sdr/io/pacing.hpp: our processing / the source's reads / the
  // platform not running the thread), when the pacing clock knows the thread's CPU time.
  struct OverrunCauses {
    int64_t ours = 0, source = 0, platform = 0;
  };
  std::optional<OverrunCauses> overrun_causes;
  int64_t search_rounds_skipped = 0;     // shed 1: acquisition search rounds not run
  int64_t channels_released = 0;         // shed 2: channels released by the channel cap
  bool searches_paused = false;          // shedding now
  std::optional<int> channel_cap;        // shedding now
};

class ObservationSource {
 public:
  virtual ~ObservationSource() = default;
  virtual const SourceMetadata& metadata() const = 0;
  // The next epoch; std::nullopt at the end of the stream.
  virtual gnss::Result<std::optional<SourceEpoch>> next() = 0;
  virtual NavigationUpdate take_navigation() = 0;
  virtual std::vector<nav::SymbolStream> take_symbols(const gnss::ObsEpoch& e) = 0;
  virtual void set_symbol_sink(SymbolSink) {}
  virtual void epoch_published(const gnss::GpsTime& /*t*/) {}
  virtual std::optional<RealtimeStatus> realtime_status() const { return std::nullopt; }
  // Lines for the end-of-run summary on stderr (counts, skipped input); may be empty.
  // symbol_streams_published: how many of take_symbols()' streams the node published.
  virtual std::vector<std::string> summary_lines(size_t symbol_streams_published) const = 0;
  // One line saying what the source does, for the start-up message.
  virtual std::string describe() const = 0;
};

}  // namespace ldrn::source
