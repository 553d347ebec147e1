#pragma once
// Configuration of the rover's live mode (TOML file shared with the RTK options):
//
//   [live]
//   rover_id          = "rover"   # 1-31 chars [A-Za-z0-9_.-]
//   approx_ecef_m     = [x, y, z] # approximate position for --nearest ("" = RINEX APPROX POSITION)
//   station_silent_s  = 1.0       # current station silent this long (wall) -> switch to the nearest live
//                                 # station with newer data (0.1..10; rover/live/station_choice.hpp)
//   request_period_s  = 1.0       # StationRequest repeat period (0.1..60)
//   nearer_switch_ratio = 0.5     # switch to the server's nearest live station when it is nearer than
//                                 # this fraction of the current one's distance (0 = only on silence;
//                                 # 0..1; rover/live/station_choice.hpp)
//   start_timeout_s   = 10.0      # wait this long for assistance before starting without (0..600)
//   base_wait_ms      = 50        # per epoch, wait up to this long for the base epoch of the same time
//                                 # (data time: wall = base_wait_ms / speed, at least 1 ms) (0..5000)
//   max_base_age_s    = 2.0       # never difference against a base epoch older than this (data
//                                 # time): no stale fixes while a station is silent (0.05..30)
//   assist_candidates = 2         # besides the current station, subscribe to the assistance of this
//                                 # many next candidates of the server's list (0..8): their feeds
//                                 # tell the station choice which are live (rover/live/rover_live.hpp)
//   [dds]
//   domain_id         = 0         # 0..230
//   [source]                      # where the rover's own observations come from (keys as the
//                                 # station's [source]: ldrn_station/config/station_config.hpp)
//   kind              = "rinex"   # "rinex": replay --rinex (with --nav); "sigmf": the software
//                                 # receiver on SigMF recordings; "pipe": on raw I/Q from a FIFO or
//                                 # stdin ("-"); "tcp": on raw I/Q from host:port
//   paths             = []        # sigmf: .sigmf-meta per band (L1, L2); pipe: one FIFO per band
//                                 # (L1, then L2); relative to this file
//   host, port        = "", 0     # tcp (L1)
//   port_l2           = 0         # tcp: the L2 band's stream on this port (0 = L1 only)
//   datatype          = "ci8"     # pipe/tcp: ci8 | ci16_le | cf32_le
//   sample_rate_hz    = 0         # pipe/tcp (required there)
//   center_frequency_hz    = 1575.42e6  # pipe/tcp, the L1 stream
//   center_frequency_l2_hz = 1227.60e6  # pipe/tcp, the L2 stream
//   start_gpst        = ""        # pipe/tcp: GPS time of sample 0, "WEEK:TOW" ("" = from the signals)
//   realtime          = false     # pace the streams at their sample rate (a recording as a front
//                                 # end); false: as fast as the CPU allows (a pipe: its writer's pace)
//   samples_on_network_clock = true  # not realtime, paced on the network's clock (--start and a sync
//                                 # wall), with SBAS wipeoff: each block of samples is taken no earlier
//                                 # than the network's clock reaches it, so the SBAS channels run
//                                 # [wipeoff] sbas_lag_s behind the network (receiver_rover_source.hpp);
//                                 # false: as fast as the writer, the lag then buys nothing
//   receiver_config   = ""        # receiver TOML (common/sdr/config/receiver_config.hpp); relative to
//                                 # this file; "" = defaults. No position: the receiver solves its own.
//   [rtk]                         # the RTK engine options: see `ldrn_rover config`
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/result.hpp"
#include "common/sdr/receiver/receiver.hpp"
#include "common/source/receiver_source.hpp"
#include "rover/rtk/options.hpp"

namespace ldrn::rover {

struct LiveOptions {
  std::string rover_id = "rover";
  std::optional<std::array<double, 3>> approx_ecef_m;
  double station_silent_s = 1.0;
  double request_period_s = 1.0;
  double nearer_switch_ratio = 0.5;
  double start_timeout_s = 10.0;
  int base_wait_ms = 50;
  double max_base_age_s = 2.0;
  int assist_candidates = 2;
  uint32_t domain_id = 0;
  // [source]: kind "rinex" (replay) or the receiver's streams (kind sigmf | pipe | tcp).
  bool receiver_source() const { return streams.kind != "rinex"; }
  source::ReceiverStreamsConfig streams = [] {
    source::ReceiverStreamsConfig c;
    c.kind = "rinex";
    return c;
  }();
  bool realtime = false;
  bool samples_on_network_clock = true;
  std::string receiver_config;  // resolved against the config file's directory
  rtk::RtkOptions rtk;
};

// The rover receiver's defaults, under receiver_config (a key of that file overrides them): the
// paper's receiver, Table 1 row 1 — data wipeoff from the network's symbols ([wipeoff] enabled,
// own_decisions for E1-B and L2 CM), hybrid vector tracking (vector) with the adaptive B_θ tiers
// ([channel] carrier_adaptive) — plus the assisted anchor ([assisted_anchor] enabled) and hot
// re-acquisition ([reacquisition] enabled): a rover knows where it is, and re-acquires a signal
// back from a blockage in 0.1-0.3 s instead of the cold back-off's seconds (docs/receiver.md,
// "Hot re-acquisition"). Without the network's symbols the wiped channels fall back to Costas,
// flagged. A station's receiver keeps ReceiverOptions{} (all off: it decodes its own symbols).
sdr::ReceiverOptions rover_receiver_defaults();

// path "" = defaults. overrides: "rtk.key=value" as for `ldrn_rover rtk --set`.
gnss::Result<LiveOptions> load_live_options(const std::string& path, const std::vector<std::string>& overrides = {});
gnss::Result<LiveOptions> parse_live_options(const std::string& text, const std::string& name,
                                             const std::vector<std::string>& overrides = {});

}  // namespace ldrn::rover
