#pragma once
// The software receiver as an observation source (observation_source.hpp), shared by the station
// (ldrn_station/frontend/receiver_source.hpp adds its surveyed position and the SBAS symbols it
// publishes) and the live rover (rover/live/receiver_rover_source.hpp adds the network's
// assistance and its own RINEX): IF sample streams (SigMF files, pipes, a TCP socket; L1 and
// optionally L2: common/sdr/receiver/streams.hpp), the receiver (common/sdr/receiver) with or
// without a known antenna position (ReceiverOptions::position_ecef_m: a clock-only solution, or
// none: single-point positions), observations at its epoch rate on GPS time, and the ephemerides
// the receiver decoded from the signals.
//
// Pacing: with realtime the streams are paced at their sample rate (a recording behaves like a
// front end); a pipe or socket is paced by its writer. An epoch is due as soon as it is formed.
// next() reads one block per stream per round (20 ms of samples, 2 ms when realtime), pushes
// them, and after every round takes the epochs formed, then calls the round hook (set_round_hook:
// the station hands its due SBAS symbols over there, the rover polls the network and waits for
// the network's clock).
// take_navigation() hands over every ephemeris and ionosphere model the receiver decoded since
// the last call, and every LNAV subframe and page it decoded (the decoders' last copies:
// Receiver::lnav_decoders), for a station's predictions.
// Strict real time (realtime): the receiver sheds work behind its source and the source measures
// each epoch's latency from its sample's due time to epoch_published() (common/sdr/receiver/realtime.hpp).
// Errors: a stream that cannot be opened, receiver options the receiver rejects; an I/O error
// while reading (next), naming the stream.
#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "common/sdr/receiver/realtime.hpp"
#include "common/sdr/receiver/receiver.hpp"
#include "common/sdr/receiver/streams.hpp"
#include "common/source/observation_source.hpp"

namespace ldrn::source {

// The [source] table of a node running the receiver (the station's and the rover's share these
// keys; their config readers check them): kind "sigmf" | "pipe" | "tcp".
struct ReceiverStreamsConfig {
  std::string kind = "sigmf";
  std::vector<std::string> paths;  // sigmf: .sigmf-meta per band (L1, L2); pipe: one per band (L1, L2)
  std::string host;                // tcp
  int port = 0;                    // tcp (L1)
  std::optional<int> port_l2;      // tcp: the L2 band's stream on a second port
  std::string datatype = "ci8";    // pipe/tcp: ci8 | ci16_le | cf32_le
  double sample_rate_hz = 0;       // pipe/tcp
  double center_frequency_hz = 1575.42e6;     // pipe/tcp, the first (L1) band
  double center_frequency_l2_hz = 1227.60e6;  // pipe/tcp, the second band
  std::string start_gpst;          // pipe/tcp: GPS time of sample 0 ("" = from the signals)
};
// The streams of such a table. Errors name the field ("source.datatype", "source.start_gpst").
gnss::Result<std::vector<sdr::StreamSpec>> stream_specs(const ReceiverStreamsConfig& c);

struct ReceiverSourceOptions {
  std::vector<sdr::StreamSpec> streams;  // one per band
  bool realtime = false;
  double realtime_speed = 1.0;           // pacing at this multiple of the sample rate (tests)
  sdr::RealtimeOptions realtime_options;  // shedding thresholds; max_channels from receiver
  sdr::ReceiverOptions receiver;
  std::string marker_name, antenna_type;
  // Set (a signal handler): next() ends the stream after the round of blocks it is in.
  const std::atomic<bool>* stop = nullptr;
};

// After every round of blocks pushed (one per stream) and the epochs it completed queued.
struct ReceiverRound {
  bool band0_read = false;  // band 0 had a block this round
  int64_t end_sample = 0;   // band 0's sample index after its newest block
  std::chrono::system_clock::time_point band0_pushed;  // when band 0's block had been pushed
  bool at_end = false;      // a stream ended: the last round
  int epochs_formed = 0;    // epochs the receiver completed in this round (queued for next())
};
using RoundHook = std::function<void(const ReceiverRound&)>;

class ReceiverSource final : public ObservationSource {
 public:
  static gnss::Result<std::unique_ptr<ReceiverSource>> open(ReceiverSourceOptions opt);

  const SourceMetadata& metadata() const override { return meta_; }
  gnss::Result<std::optional<SourceEpoch>> next() override;
  NavigationUpdate take_navigation() override;
  std::vector<nav::SymbolStream> take_symbols(const gnss::ObsEpoch&) override { return {}; }
  // Receiver lines: samples, epochs, searches, acquisitions, losses, ephemerides; clipping.
  std::vector<std::string> summary_lines(size_t symbol_streams_published) const override;
  std::string describe() const override;
  void epoch_published(const gnss::GpsTime& t) override;
  std::optional<RealtimeStatus> realtime_status() const override;

  void set_round_hook(RoundHook h) { hook_ = std::move(h); }
  sdr::Receiver& receiver() { return *rx_; }
  const sdr::Receiver& receiver() const { return *rx_; }
  const std::vector<sdr::ReceiverStream>& streams() const { return streams_; }
  int64_t samples_pushed() const { return samples_; }  // band 0
  double sample_rate_hz() const { return streams_.front().band.sample_rate_hz; }
  const ReceiverSourceOptions& options() const { return opt_; }

 private:
  ReceiverSource() = default;
  void take_lnav_subframes(NavigationUpdate& u);
  ReceiverSourceOptions opt_;
  SourceMetadata meta_;
  std::vector<sdr::ReceiverStream> streams_;
  std::unique_ptr<sdr::Receiver> rx_;
  std::vector<gnss::ObsEpoch> queue_;
  size_t queue_pos_ = 0;
  bool ended_ = false;
  int64_t samples_ = 0;
  RoundHook hook_;
  std::set<std::tuple<gnss::SatId, int64_t, int>> handed_;  // (satellite, reference time, issue) given out
  std::optional<nav::KlobucharCoeffs> klobuchar_handed_;
  std::map<std::tuple<gnss::SatId, int, int>, int64_t> lnav_handed_;  // (sat, subframe, page) -> start sample given out
  std::optional<gnss::GpsTime> last_epoch_t_;  // resolves the week of a subframe's TOW
  std::vector<std::complex<int16_t>> block_;
  std::optional<sdr::RealtimeMonitor> rt_;  // realtime
  std::deque<std::pair<gnss::GpsTime, std::optional<std::chrono::nanoseconds>>> due_;  // given out, not yet published
};

}  // namespace ldrn::source
