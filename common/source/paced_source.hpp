#pragma once
// Publication pacing for a source that forms its epochs as fast as its input allows (the software
// receiver on a pipe or on a recording read at full speed): the network's replay clock put on
// top of it, so that several stations and a rover (replaying RINEX, or its own receiver on IF)
// keep one consistent timeline (deploy/network/network.sh). Used by ldrn_station and
// `ldrn_rover live` (the rover also reads the clock and speed back: clock(), speed()).
//
//   * Warm-up: epochs before `start` are formed (the receiver acquires, tracks, decodes time and
//     ephemerides) but not published; navigation data decoded meanwhile passes through.
//   * Timeline: the epoch at time t is due at wall W + (t − start) / speed (gnss::ReplayClock),
//     W = sync_wall_s, or the UNIX time read from sync_wall_file ("<W> [<speed>]": a speed there
//     replaces `speed`). The file is waited for (polled) once the first epoch at or after `start`
//     has been formed: a launcher that waits for every station to be warm (ready_file) then names
//     one W (and speed) for all of them and the rover. Without `start` the reference is the
//     first epoch formed.
//   * Readiness: when that first epoch is formed, ready_file is written ("<GPST> <UNIX wall s>").
//   * Lateness: an epoch formed after its due time is published at once; such epochs are counted
//     and the largest lateness kept (the summary says it), so a station that cannot keep up
//     shows it, never hides it.
// Without any of start, sync_wall_s and sync_wall_file the source is passed through unchanged.
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "common/gnss/replay_clock.hpp"
#include "common/source/observation_source.hpp"

namespace ldrn::source {

struct PacingOptions {
  std::optional<gnss::GpsTime> start;   // first published epoch time (earlier ones: warm-up)
  double speed = 1.0;                   // data seconds per wall second, > 0
  std::optional<double> sync_wall_s;    // UNIX time (s) at which the epoch at start is due
  std::string sync_wall_file;           // ... or read from this file ("<UNIX s> [speed]"), waited for
  std::string ready_file;               // written when the first epoch at or after start is formed
  double sync_wait_timeout_s = 3600.0;  // waiting for sync_wall_file longer than this is an error
  bool active() const { return start || sync_wall_s || !sync_wall_file.empty(); }
};

struct PacingStats {
  int64_t warmup_epochs = 0;           // formed before start, not published
  int64_t paced_epochs = 0;            // handed on with a due time
  int64_t late_epochs = 0;             // formed after their due time
  double max_late_s = 0;               // wall seconds, the largest lateness
  std::optional<gnss::GpsTime> first_time;  // the first epoch handed on
};

class PacedSource final : public ObservationSource {
 public:
  // stop: polled while waiting for sync_wall_file (the wait ends, the stream with it, when set).
  PacedSource(std::unique_ptr<ObservationSource> inner, PacingOptions opt, const std::atomic<bool>* stop = nullptr);

  const SourceMetadata& metadata() const override { return inner_->metadata(); }
  gnss::Result<std::optional<SourceEpoch>> next() override;
  NavigationUpdate take_navigation() override { return inner_->take_navigation(); }
  std::vector<nav::SymbolStream> take_symbols(const gnss::ObsEpoch& e) override { return inner_->take_symbols(e); }
  std::vector<std::string> summary_lines(size_t symbol_streams_published) const override;
  std::string describe() const override;
  const PacingStats& stats() const { return stats_; }
  // Data seconds after its instant at which every epoch is due (default 0): a receiver that forms
  // its epochs that late by design (the rover's SBAS channels run sbas_lag_s behind its samples,
  // which arrive on the network's clock: rover/live/receiver_rover_source.hpp). >= 0.
  void set_formation_lag_s(double lag_s) { formation_lag_s_ = lag_s; }
  // The timeline, once the first epoch at or after start was formed (the sync file read): the
  // clock every due time comes from, and its speed (the sync file's when it named one).
  const std::optional<gnss::ReplayClock>& clock() const { return clock_; }
  double speed() const { return opt_.speed; }

 private:
  gnss::Status begin_timeline(const gnss::GpsTime& first);
  std::unique_ptr<ObservationSource> inner_;
  PacingOptions opt_;
  const std::atomic<bool>* stop_;
  std::optional<gnss::ReplayClock> clock_;
  PacingStats stats_;
  double formation_lag_s_ = 0;
};

}  // namespace ldrn::source
