#pragma once
// The live rover's software receiver on IF (rover_source.hpp): the receiver source shared with
// the station (common/source/receiver_source.hpp: SigMF files, pipes or TCP, L1 and optionally
// L2, paced at the sample rate or as fast as the CPU allows) with no known antenna position (the
// receiver solves single-point positions), optionally paced on the network's clock (--start with
// --sync-wall or --sync-wall-file, --ready-file: common/source/paced_source.hpp, as a station's
// receiver), and:
//   * assistance: the network's ephemerides go to Receiver::add_assistance (assisted
//     acquisition: predicted Doppler and visibility once the receiver has a time and position);
//   * data wipeoff: the network's navigation symbols (a WipeoffSymbolSource) are handed to the
//     receiver by attach_wipeoff_source (below);
//   * metadata().approx_arp_ecef_m: the receiver's latest single-point position (sdr::solve_clock
//     on its epochs; none before the first), so --nearest can rank stations without a configured
//     position;
//   * its RINEX 3.04 observation file (options.rinex_out), written by finish(): the epochs given
//     out (after the warm-up), for post-processing (rnx2rtkp) beside the live solution;
//   * measured (summary_lines): the CPU time of the receiver on the rover's thread per second of
//     samples (thread CPU inside next(), less the poll hook's), and the latency from the wall
//     time an epoch's last sample had been pushed — or, unless the source is paced ([source]
//     realtime: its samples arrive in real time), the time it was due on the rover's clock
//     (epoch_played), if later — to epoch_published() (the Solution written): p50/p99/max, with
//     the rover's wait for the base epoch (at most [live] base_wait_ms) and without it
//     (base_waited), and that wait alone. With data wipeoff on SBAS the epoch's last sample is
//     the one sbas_lag_s after its instant (the lagged SBAS channels need it before the epoch
//     can be formed): the SBAS lag is not counted. The base wait is the network's (a station
//     epoch published later than the rover's own); the rest is the rover's: receiver, RTK
//     engine, outputs. The same latency split (latency_split()): from the reference to the end
//     of the receiver round that formed the epoch (the bands' reads and pushes of that round:
//     the receiver), from there to next() handing it out (the rest of the round: the DDS poll
//     hook, the realtime monitor; the navigation hand-over), and from there to the Solution less
//     the base wait (the RTK engine and the outputs). realtime_status(): the pacer's latency, from
//     the instant the epoch's band-0 sample was due (not when its block was pushed).
// Samples on the network's clock (with data wipeoff on SBAS, a pacing clock and a source that is
// not paced at its sample rate itself): the receiver takes each block of samples no earlier than
// the network's clock says its last sample was received (a front end's timing), polling the
// network while it waits. The SBAS channels then run sbas_lag_s behind the network's time, which
// is what the lag is for: a pipe from a simulator runs ahead of that time, and a receiver whose
// epochs are paced (formed early, then held until due) would otherwise read the samples of the
// next epoch the moment one is released — with its SBAS channels at the very data time the
// stations are just then demodulating, whatever the lag (measured: issue 10, the demo's SBAS
// symbols all missing). Its epochs then form sbas_lag_s plus up to one block (the block holding
// the instant + the lag arrives at its end) after their instant: that is their due time
// (PacedSource::set_formation_lag_s), so they are not counted late.
// Errors: as source::ReceiverSource::open; a position given in the receiver options (the rover
// solves its own); the RINEX file that cannot be written (finish).
#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/sdr/receiver/realtime.hpp"
#include "common/source/paced_source.hpp"
#include "common/source/receiver_source.hpp"
#include "rover/live/rover_source.hpp"

namespace ldrn::rover {

// The receiver's data wipeoff from the network's symbols: hands w to the receiver. Returns false
// while the receiver has no wipeoff input (Receiver::set_wipeoff_source, issue 10's i10-wipeoff
// branch, is not merged yet): the symbols are then only held and logged.
bool attach_wipeoff_source(sdr::Receiver& rx, const sdr::WipeoffSymbolSource* w);

struct ReceiverRoverSourceOptions {
  source::ReceiverSourceOptions receiver;  // receiver.position_ecef_m must be empty
  source::PacingOptions pacing;            // inactive: epochs due when formed
  std::string rinex_out;                   // "" = no RINEX file
  double poll_period_s = 0.02;             // the poll hook's period (wall time) inside next()
  bool samples_on_network_clock = true;    // with SBAS wipeoff and a pacing clock (above)
  double spp_period_s = 5.0;               // re-solve the approximate position this often (data time)
};

class ReceiverRoverSource final : public RoverSource {
 public:
  // stop: ends the stream (and a wait for the sync file) when set.
  static gnss::Result<std::unique_ptr<ReceiverRoverSource>> open(ReceiverRoverSourceOptions opt,
                                                                  const std::atomic<bool>* stop = nullptr);

  const source::SourceMetadata& metadata() const override { return meta_; }
  gnss::Result<std::optional<source::SourceEpoch>> next() override;
  source::NavigationUpdate take_navigation() override { return paced_->take_navigation(); }
  std::vector<nav::SymbolStream> take_symbols(const gnss::ObsEpoch&) override { return {}; }
  std::vector<std::string> summary_lines(size_t symbol_streams_published) const override;
  std::string describe() const override { return paced_->describe() + ", no known position"; }
  void epoch_published(const gnss::GpsTime& t) override;
  void epoch_played(const gnss::GpsTime& t, std::chrono::system_clock::time_point due) override;
  void base_waited(const gnss::GpsTime& t, std::chrono::nanoseconds wait) override;
  std::optional<source::RealtimeStatus> realtime_status() const override { return core_->realtime_status(); }

  void add_assistance(const nav::NavStore& nav) override;
  void set_wipeoff_source(const sdr::WipeoffSymbolSource* w) override;
  void set_poll_hook(std::function<void()> f) override { poll_ = std::move(f); }
  gnss::Status finish() override;
  std::optional<gnss::ReplayClock> clock() const override;

  // Measured so far.
  double receiver_cpu_s() const { return cpu_s_ - poll_cpu_s_; }
  double data_s() const;
  const sdr::LatencyWindow& latency() const { return latency_; }
  const sdr::LatencyWindow& latency_without_base_wait() const { return own_latency_; }
  const sdr::LatencyWindow& base_wait() const { return base_wait_; }
  struct LatencySplit {
    const sdr::LatencyWindow& to_formed;    // reference -> the end of the round that formed the epoch
    const sdr::LatencyWindow& to_handed;    // -> next() handing it out
    const sdr::LatencyWindow& to_solution;  // -> epoch_published(), less the base wait
  };
  LatencySplit latency_split() const { return {split_formed_, split_handed_, split_solution_}; }
  int64_t assistance_updates() const { return assistance_updates_; }
  const sdr::ReceiverDiagnostics& receiver_diagnostics() const { return core_->receiver().diagnostics(); }
  // Samples on the network's clock: wall time waited for them, and the rounds that waited.
  double sample_wait_s() const { return sample_wait_s_; }
  int64_t sample_wait_rounds() const { return sample_wait_rounds_; }

 private:
  ReceiverRoverSource() = default;
  void on_round(const source::ReceiverRound& r);
  void poll_if_due();
  void wait_for_samples_on_clock(int64_t target);
  void update_position(const gnss::ObsEpoch& e);
  ReceiverRoverSourceOptions opt_;
  source::ReceiverSource* core_ = nullptr;      // owned by paced_
  std::unique_ptr<source::PacedSource> paced_;  // over core_
  source::SourceMetadata meta_;
  std::function<void()> poll_;
  std::chrono::steady_clock::time_point next_poll_{};
  std::vector<gnss::ObsEpoch> rinex_epochs_;
  std::optional<gnss::GpsTime> last_spp_t_;
  double cpu_s_ = 0, poll_cpu_s_ = 0;
  std::deque<std::pair<int64_t, std::chrono::system_clock::time_point>> arrivals_;  // (band 0 end sample, pushed)
  // Given out, not yet published: time, latency reference (last sample pushed or due, if
  // later), the base wait so far.
  struct Out {
    gnss::GpsTime t;
    std::chrono::system_clock::time_point ref;
    std::chrono::nanoseconds base_wait{0};
    std::chrono::system_clock::time_point formed, handed;  // the end of the round that formed it; next() returning it
  };
  std::chrono::system_clock::time_point last_round_{};  // the end of the receiver's last round (before the poll hook)
  std::deque<Out> out_;
  double sbas_lag_s_ = 0;  // the epochs' formation lag from SBAS wipeoff (s of samples), not counted
  sdr::LatencyWindow latency_{3000}, own_latency_{3000}, base_wait_{3000};
  sdr::LatencyWindow split_formed_{3000}, split_handed_{3000}, split_solution_{3000};
  int64_t assistance_updates_ = 0;
  int64_t last_end_sample_ = 0;  // band 0 after the previous round
  std::optional<int64_t> owed_target_;  // the wait for the next block, deferred to next()
  bool formation_lag_set_ = false;
  double sample_wait_s_ = 0;
  int64_t sample_wait_rounds_ = 0;
  bool wipeoff_wired_ = false, wipeoff_given_ = false;
};

}  // namespace ldrn::rover
