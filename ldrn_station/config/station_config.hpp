#pragma once
// ldrn_station configuration (TOML). Every key (see deploy/config/station.toml):
//
//   [station]
//   id            = "base1"      # 1-31 chars [A-Za-z0-9_.-], unique in the network (required)
//   name          = ""           # free text, <= 63 chars
//   arp_ecef_m    = [x, y, z]    # surveyed antenna reference point, WGS-84 ECEF, m
//   arp_llh       = [lat_deg, lon_deg, h_m]  # alternative to arp_ecef_m (ellipsoidal height)
//                                # neither given: the RINEX header APPROX POSITION + ANTENNA DELTA
//   antenna_type  = ""           # IGS/ANTEX antenna + radome ("" = from the RINEX header)
//   receiver_type = ""           # ("" = from the RINEX header)
//   [dds]
//   domain_id     = 0            # 0..230
//   station_partition = true     # write StationInfo, observations, ephemerides and bits in the
//                                # DDS partition "station/<id>" (proto/dds.hpp partitions; the
//                                # only one a secured station's grant allows); false: the default
//                                # partition, for a server older than the partitions
//   [publish]
//   heartbeat_period_s    = 1.0    # (0.05 .. 60]
//   ephemeris_period_s    = 30.0   # republish the current ephemeris set, s (1 .. 3600)
//   station_info_period_s = 10.0   # republish StationInfo, s (1 .. 3600)
//   wait_subscribers      = 0      # before replaying, wait until this many observation readers
//                                  # (servers) have matched (0 = start at once)
//   wait_timeout_s        = 10.0   # give up waiting after this long (error), s
//   lnav_predictions      = true   # publish GPS LNAV bit predictions (BitStream) for the next
//                                  # subframe of each GPS satellite in view (needs --nav)
//   [symbols]                      # navigation symbols published "as observed" (BitStream kind
//                                  # observed; pipeline/observed_symbols.hpp)
//   log              = ""          # symbol log to observe from (nav_symbols.txt of `ldrn_sim run`);
//                                  # "" = none; --symbols overrides. Relative to the config file.
//   signals          = ["S1C"]     # signals of the log to publish: system letter + RINEX code
//                                  # (S1C SBAS L1, G1C LNAV, E1B I/NAV, G2S CNAV)
//   error_model      = "cn0"       # "cn0": symbol errors of coherent BPSK at the station's C/N0;
//                                  # "none": the symbols as transmitted
//   extra_error_rate = 0.0         # additional symbol flip probability [0, 0.5] (fault injection)
//   seed             = 1           # of the error draws (mixed with the station id)
//                                  # With the software receiver as source (kind != "rinex"), S1C in
//                                  # `signals` publishes the SBAS symbols it demodulated
//                                  # (pipeline/sbas_batches.hpp; error_model and log unused there,
//                                  # extra_error_rate and seed flip its raw symbols):
//   batch_symbols    = 25          # raw 2 ms decisions per batch (divides 500; batches on a GPS-time
//                                  # grid shared by all stations, so the server votes them)
//   max_latency_s    = 0.1         # an incomplete batch goes when its oldest symbol is this old
//                                  # (>= batch_symbols x 2 ms, <= 2 s)
//   corrected        = false       # also the Viterbi-corrected messages re-encoded (500 symbols,
//                                  # about 0.26 s after the message's last symbol)
//   published_log    = ""          # append every observed stream published to this file ("" = none):
//                                  # <week> <tow_first_s> <sat> <code> <period_s> <n> <hex> <latency_first_ms> <latency_last_ms>
//   [source]                       # where observations come from
//   kind             = "rinex"     # "rinex": replay --rinex (with --nav); "sigmf": the software
//                                  # receiver on SigMF recordings; "pipe": on raw I/Q from a FIFO
//                                  # or stdin ("-"); "tcp": on raw I/Q from host:port
//   paths            = []          # sigmf: .sigmf-meta per band (L1, L2); pipe: one path
//   host, port                     # tcp
//   datatype         = "ci8"       # pipe/tcp: ci8 | ci16_le | cf32_le
//   sample_rate_hz   = 0           # pipe/tcp
//   center_frequency_hz = 1575.42e6  # pipe/tcp
//   start_gpst       = ""          # pipe/tcp: GPS time of sample 0, "WEEK:TOW" ("" = from the signals)
//   realtime         = false       # sigmf: pace the recording at its sample rate
//   receiver_config  = ""          # receiver TOML (common/sdr/config/receiver_config.hpp);
//                                  # relative to this file; "" = defaults
//   [[ntrip_push]]                 # push the station's stream as RTCM 3 to an NTRIP caster (the
//                                  # NTRIP server role; ldrn_station/push/rtcm_push.hpp); one table
//                                  # per caster, none = no push
//   host             = ""          # the caster (required)
//   port             = 2101
//   mountpoint       = ""          # "" = the station id; [A-Za-z0-9_.-]
//   version          = 2           # 1: "SOURCE <password> /<mount>"; 2: "POST" (chunked, Basic auth)
//   user             = ""          # v2 only
//   password         = ""          # v1: the mountpoint's password; v2: with user
//   msm              = 7           # 4 (1074/1094/1104) or 7 (1077/1097/1107)
//   rtcm_station_id  = 0           # DF003, 0..4095
//   msm_interval_s   = 1.0         # data time between MSM epochs, 0 = every epoch, <= 3600
//   arp_interval_s   = 10.0        # 1006 (ARP), (0, 3600]
//   descriptor_interval_s = 30.0   # 1033 (antenna and receiver descriptors), (0, 3600]
//   ephemeris_interval_s  = 60.0   # every current 1019/1045/1046 again (a new record goes at once)
//   reconnect_interval_s  = 5.0    # after a refusal or a lost connection, [0.1, 3600]
//   queue_max_bytes  = 262144      # bytes waiting for the socket; beyond, an epoch's frames are
//                                  # dropped (counted) -- a slow caster never delays the station
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "common/gnss/ids.hpp"
#include "common/gnss/result.hpp"

namespace ldrn::station {

struct NtripPushConfig {
  std::string host;
  int port = 2101;
  std::string mountpoint;  // "" in the file = the station id (resolved by the parser)
  int version = 2;         // 1 | 2
  std::string user, password;
  int msm = 7;             // 4 | 7
  int rtcm_station_id = 0;
  double msm_interval_s = 1.0;
  double arp_interval_s = 10.0;
  double descriptor_interval_s = 30.0;
  double ephemeris_interval_s = 60.0;
  double reconnect_interval_s = 5.0;
  int64_t queue_max_bytes = 262144;
};

struct StationConfig {
  std::string id;
  std::string name;
  std::optional<std::array<double, 3>> arp_ecef_m;
  std::optional<std::array<double, 3>> arp_llh;  // deg, deg, m
  std::string antenna_type, receiver_type;
  uint32_t domain_id = 0;
  bool station_partition = true;
  double heartbeat_period_s = 1.0;
  double ephemeris_period_s = 30.0;
  double station_info_period_s = 10.0;
  int wait_subscribers = 0;
  double wait_timeout_s = 10.0;
  bool lnav_predictions = true;
  std::string symbols_log;  // resolved against the config file's directory
  std::vector<gnss::Signal> symbol_signals{gnss::signals::kSbasL1};
  bool symbol_errors_cn0 = true;
  double symbol_extra_error_rate = 0;
  uint64_t symbol_seed = 1;
  int symbol_batch_symbols = 25;
  double symbol_max_latency_s = 0.1;
  bool symbol_corrected = false;
  std::string symbols_published_log;  // resolved against the config file's directory
  // [source]
  std::string source_kind = "rinex";  // rinex | sigmf | pipe | tcp
  std::vector<std::string> source_paths;  // resolved against the config file's directory
  std::string source_host;
  int source_port = 0;
  std::string source_datatype = "ci8";
  double source_sample_rate_hz = 0;
  double source_center_frequency_hz = 1575.42e6;
  std::string source_start_gpst;
  bool source_realtime = false;
  std::string receiver_config;  // resolved against the config file's directory
  std::vector<NtripPushConfig> ntrip_push;
};

gnss::Result<StationConfig> parse_station_config(const std::string& toml_text, const std::string& name);
gnss::Result<StationConfig> load_station_config(const std::string& path);

}  // namespace ldrn::station
