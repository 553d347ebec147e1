#pragma once
// The software receiver as the station's observation source: the receiver source shared with the
// rover (common/source/receiver_source.hpp: IF sample streams, the receiver, observations at 5 Hz
// on GPS time, the ephemerides and LNAV subframes it decoded — not a navigation file), with the
// station's surveyed antenna position (clock-only solution) and the SBAS symbols it publishes.
//
// Pacing: with realtime the streams are paced at their sample rate (a recording behaves like a
// front end); a pipe or socket is paced by its writer. An epoch is due as soon as it is formed.
// take_navigation() also hands over every LNAV subframe and page the receiver decoded since the
// last call (the decoders' last copies: Receiver::lnav_decoders), for the station's predictions.
// SBAS symbols as demodulated (options sbas): the receiver's raw 2 ms decisions (and, asked, its
// re-encoded messages) cut into batches on the shared GPS-time grid (pipeline/sbas_batches.hpp);
// after every pushed block the due batches go to the symbol sink at once (bounded latency, not
// the next epoch), each symbol with the wall time its last sample arrived (paced source: the
// block's read time less the samples after it; unpaced: the block's read time). Without a sink
// take_symbols() hands them over at the next epoch. At the end of the stream the open batches go.
// Strict real time (realtime): the receiver sheds work behind its source and the source measures
// each epoch's latency from its sample's due time to epoch_published() (common/sdr/receiver/realtime.hpp).
#include <chrono>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "common/source/receiver_source.hpp"
#include "ldrn_station/frontend/observation_source.hpp"
#include "ldrn_station/pipeline/sbas_batches.hpp"

namespace ldrn::station {

struct ReceiverSourceOptions {
  std::vector<sdr::StreamSpec> streams;  // one per band
  bool realtime = false;
  double realtime_speed = 1.0;           // pacing at this multiple of the sample rate (tests)
  sdr::RealtimeOptions realtime_options;  // shedding thresholds; max_channels from receiver
  sdr::ReceiverOptions receiver;         // position_ecef_m: the station's ARP
  std::string marker_name, antenna_type;
  std::optional<SbasBatchOptions> sbas;  // publish SBAS symbols as demodulated; nullopt: not
};

class ReceiverSource final : public ObservationSource {
 public:
  // Errors: a stream that cannot be opened, receiver options it rejects, no position.
  static gnss::Result<std::unique_ptr<ReceiverSource>> open(ReceiverSourceOptions opt);

  const SourceMetadata& metadata() const override { return core_->metadata(); }
  gnss::Result<std::optional<SourceEpoch>> next() override { return core_->next(); }
  NavigationUpdate take_navigation() override { return core_->take_navigation(); }
  std::vector<nav::SymbolStream> take_symbols(const gnss::ObsEpoch& e) override;
  void set_symbol_sink(SymbolSink sink) override { sink_ = std::move(sink); }
  std::vector<std::string> summary_lines(size_t symbol_streams_published) const override;
  const SbasBatchCounts* sbas_counts() const { return sbas_ ? &sbas_->counts() : nullptr; }
  std::string describe() const override { return core_->describe(); }
  void epoch_published(const gnss::GpsTime& t) override { core_->epoch_published(t); }
  std::optional<source::RealtimeStatus> realtime_status() const override { return core_->realtime_status(); }

 private:
  ReceiverSource() = default;
  void on_round(const source::ReceiverRound& r);
  void hand_over_sbas(bool at_end);
  std::chrono::system_clock::time_point arrival_of(int64_t end_sample) const;
  std::unique_ptr<source::ReceiverSource> core_;
  bool realtime_ = false;
  // SBAS symbols as demodulated
  std::unique_ptr<SbasSymbolBatcher> sbas_;
  SymbolSink sink_;
  std::vector<nav::SymbolStream> sbas_pending_;  // no sink: for take_symbols
  std::deque<std::pair<int64_t, std::chrono::system_clock::time_point>> arrivals_;  // (band 0 block end, read wall time)
};

}  // namespace ldrn::station
