#pragma once
// Strict real time for a receiver on paced sample streams (ldrn_receiver --realtime, ldrn_station
// with [source] realtime = true): what it measures, and when it sheds work and takes it back.
// Shared by both (issue 8, "Strict real time"); the receiver itself only obeys sdr::Shedding
// (receiver.hpp) and knows no clock.
//
// Measured (RealtimeMonitor, on the pacers' clock, common/sdr/io/pacing.hpp):
//   epoch latency   = the instant the epoch is out (ldrn_receiver: returned by the receiver;
//                     the station: published on DDS) − the instant the epoch's sample (band 0's
//                     sample index of the epoch time on the receiver clock,
//                     Receiver::sample_index_of) was due from the pacer
//                     (PacedSampleSource::due_at), ms; p50/p99 over the last latency_window
//                     epochs, max over the run;
//   backlog (lag)   = now − the due instant of the newest sample pushed, s (0 to a few ms when
//                     the receiver keeps up);
//   busy share      = the thread's CPU time / the time elapsed, over about the last second
//                     (PacingClock::thread_cpu: CLOCK_THREAD_CPUTIME_ID; 1 = a whole core): time
//                     the thread was runnable but another process (or the host) ran is not ours,
//                     so preemption does not read as overload. A clock without thread CPU time
//                     (none in the product) falls back to 1 − (time the pacers slept) / (time
//                     elapsed), which counts preemption as busy;
//   processing real-time factor = data seconds pushed / (elapsed − waited) seconds: how many
//                     times faster than the samples arrive the receiver processes them here
//                     (includes time other processes took from its core);
//   overruns        = blocks the pacers delivered more than PacingOptions::late_threshold
//                     (10 ms) after their due time (PacingStats::blocks_late), by cause: ours /
//                     source / platform (io/pacing.hpp: from the thread's CPU time per block;
//                     "ours" is an upper bound where the platform charges a stopped vCPU's time
//                     to the running thread, as this project's VM does: measure the floor with
//                     ldrn_receiver --pacing-only).
//
// Shedding (LoadShedder, pure: time comes in as numbers). Input after every round of blocks:
// the backlog, the busy share and the channels running. Output: sdr::Shedding, in its order:
//   lag > pause_lag_s                        -> acquisition searches paused, until lag <
//                                               resume_lag_s (searches run in the slack only);
//   lag > cap_lag_s and (busy > cap_busy, or
//     the lag above cap_lag_s for the whole
//     last sustained_s),
//     still, every cap_step_s                -> channel cap one below the channels running, down
//                                               to min_channels (lowest C/N0 released first;
//                                               never with min_channels or fewer running);
//   lag < recover_lag_s for recover_hold_s   -> cap + 1 (a cap at max_channels is lifted).
// A backlog while the receiver used little of the core is scheduling (another process on the
// core, the host), which no channel shed would cure: channels are shed when the receiver itself
// uses the core (busy share in CPU time), or when it has not caught up for sustained_s (the share
// of the core it is given, however small, is short of its need: then shedding does cure it;
// preemption in bursts, after which it catches up, does not count).
// Samples are never dropped: the sources block, and the backlog shows in the counters.
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "common/gnss/time.hpp"
#include "common/sdr/io/pacing.hpp"
#include "common/sdr/receiver/receiver.hpp"
#include "common/sdr/receiver/streams.hpp"

namespace ldrn::sdr {

struct LoadSheddingOptions {
  double pause_lag_s = 0.005;
  double resume_lag_s = 0.002;
  double cap_lag_s = 0.1;
  double cap_step_s = 0.5;
  double cap_busy = 0.9;
  int min_channels = 4;
  int max_channels = 12;  // the configured channels per band
  double recover_lag_s = 0.02;
  double recover_hold_s = 5.0;
  double sustained_s = 10.0;
  // Bounded work (always, on a paced source): searches in slices of at most this many
  // correlation points per block (Shedding::search_slice_points): 4 C/A bins at 4 Msps
  // (~0.4 ms), one E1 B+C or L2 CM bin. 0: whole searches.
  int64_t search_slice_points = 160'000;
};

struct LoadSheddingStats {
  int64_t pause_events = 0;     // times searches were paused
  double searches_paused_s = 0; // time of the pauses already ended
  int64_t cap_steps = 0;        // times the channel cap was lowered
  std::optional<int> lowest_cap;
  double max_lag_s = 0;
};

class LoadShedder {
 public:
  explicit LoadShedder(const LoadSheddingOptions& opt) : opt_(opt) {
    if (opt.search_slice_points > 0) cur_.search_slice_points = opt.search_slice_points;
  }
  // now_s: a steady clock, s; channels: channels running now. Returns the shedding to apply.
  Shedding update(double now_s, double lag_s, double busy, int channels);
  const Shedding& current() const { return cur_; }
  const LoadSheddingStats& stats() const { return stats_; }
  // Total time searches were paused, including a pause still running at now_s.
  double searches_paused_s(double now_s) const;

 private:
  LoadSheddingOptions opt_;
  Shedding cur_;
  LoadSheddingStats stats_;
  std::optional<double> last_step_s_;   // last time the cap was lowered
  std::optional<double> calm_since_s_;  // lag below recover_lag_s since
  std::optional<double> paused_since_s_;
  std::optional<double> behind_since_s_;  // lag above cap_lag_s at every update since
};

// Latencies (ms): percentiles over the last `window` values, count and maximum over all.
class LatencyWindow {
 public:
  explicit LatencyWindow(size_t window) : window_(window) {}
  void add(double ms);
  int64_t count() const { return count_; }
  // The p-quantile (0 < p <= 1) of the window: the smallest value with at least p of the values
  // at or below it; none while empty.
  std::optional<double> percentile(double p) const;
  std::optional<double> max() const { return max_; }

 private:
  size_t window_;
  std::deque<double> v_;
  int64_t count_ = 0;
  std::optional<double> max_;
};

struct RealtimeOptions {
  LoadSheddingOptions shedding;
  size_t latency_window = 3000;  // epochs the percentiles are over (10 min at 5 Hz)
};

// Everything a paced run reports (ldrn_receiver's summary JSON, the station's heartbeat).
struct RealtimeCounters {
  int64_t epochs_measured = 0;      // epochs with a latency
  int64_t epochs_without_due = 0;   // epochs out before the pacer or the receiver clock had started
  std::optional<double> latency_ms_p50, latency_ms_p99, latency_ms_max;
  double data_s = 0;                // samples pushed, s (band 0)
  double elapsed_s = 0;             // since the first block
  double waited_s = 0;              // the pacers slept, s
  std::optional<double> processing_rtf;  // data_s / (elapsed_s - waited_s)
  int64_t overruns = 0;             // blocks delivered > late_threshold after their due time
  double max_source_lag_ms = 0;     // the pacers' largest lateness of a block
  // Shedding (what and how much).
  int64_t search_pause_events = 0;
  double searches_paused_s = 0;
  int64_t search_rounds_skipped = 0;  // ReceiverDiagnostics::shed_search_rounds
  int64_t cap_steps = 0;
  std::optional<int> lowest_channel_cap;
  int64_t channels_released = 0;      // ReceiverDiagnostics::shed_channels
  double max_backlog_ms = 0;
  Shedding shedding_now;
  // Where the backlog peaked: the kWorstLags largest peaks at least 1 s of samples apart, as
  // (s of samples since the first block, backlog ms), largest first.
  std::vector<std::pair<double, double>> worst_lags;
  double max_read_ms = 0;              // the longest read inside a source (its own stall)
  int64_t reads_over_late_threshold = 0;
  double max_oversleep_ms = 0;  // the latest wake-up after a pacer's sleep (scheduling)
  // Overruns by cause (io/pacing.hpp: ours = our processing alone would have made the block late;
  // source = the reads' I/O waits; platform = the thread did not run while it could have); all
  // when overruns_attributed.
  int64_t overruns_ours = 0, overruns_source = 0, overruns_platform = 0;
  bool overruns_attributed = false;
  double max_lag_ours_ms = 0;  // the largest lateness our processing alone would have caused
  io::WakeupHistogram wakeups;  // the pacers' sleeps' wake-up latencies (summed over the streams)
  // The wake-ups later than late_threshold: (the due instant on the pacing clock s, latency ms), in time order.
  std::vector<std::pair<double, double>> late_wakeups;
  bool busy_from_cpu = false;   // the busy share was the thread's CPU time (PacingClock::thread_cpu)
};

// Memory for a paced run (process-wide; call once before pacing starts): glibc's malloc serves
// every size up to 32 MiB from its heap (M_MMAP_THRESHOLD at its maximum) and never returns freed
// memory to the system (M_TRIM_THRESHOLD), so the buffers a search allocates and frees (its
// samples as floats and their copy, 320 KB each for C/A at 4 Msps; the FFT scratch) reuse pages
// already resident. Without it each was a fresh mmap whose first touches page-faulted: the
// conversion of a C/A search's 40 000 samples took 0.6-1.7 ms and their copy ~1 ms inside one push
// (bench/receiver/README.md, Show 7), where either is ~0.05 ms on resident memory. The heap then
// stays at its peak size (the receiver's is tens of MB). False where mallopt refused.
bool configure_realtime_memory();

class RealtimeMonitor {
 public:
  // clock: the pacers' clock (StreamPacing::clock).
  RealtimeMonitor(const RealtimeOptions& opt, std::shared_ptr<io::PacingClock> clock);
  // After every round of blocks pushed (one per stream): measures the backlog and busy share and
  // sets the receiver's shedding. end_index: band 0's sample index after the newest block pushed.
  // True when the channel cap changed (for a log line).
  bool after_round(Receiver& rx, const std::vector<ReceiverStream>& streams, int64_t end_index);
  // The instant the sample of epoch time t was due from band 0's pacer; none before the receiver
  // has a time or the pacer has started.
  std::optional<std::chrono::nanoseconds> due_of(const Receiver& rx, const std::vector<ReceiverStream>& streams,
                                                 const gnss::GpsTime& t) const;
  // An epoch whose sample was due at `due` is out now.
  void epoch_out(const std::optional<std::chrono::nanoseconds>& due);
  RealtimeCounters counters(const Receiver& rx, const std::vector<ReceiverStream>& streams) const;
  const Shedding& shedding() const { return shedder_.current(); }
  // The last backlog and busy share measured (for log lines).
  double lag_s() const { return lag_s_; }
  double busy() const { return busy_; }

 private:
  double now_s() const;
  static double waited_s(const std::vector<ReceiverStream>& streams);
  RealtimeOptions opt_;
  std::shared_ptr<io::PacingClock> clock_;
  LoadShedder shedder_;
  LatencyWindow latency_;
  int64_t without_due_ = 0;
  struct BusyMark {
    double now_s = 0, waited_s = 0;
    std::optional<double> cpu_s;
  };
  std::optional<BusyMark> busy_mark_;  // at the busy window's start
  std::optional<double> cpu_s() const;
  double busy_ = 0, lag_s_ = 0;
  void note_lag(double data_s, double lag_ms);
  static constexpr size_t kWorstLags = 5;
  std::vector<std::pair<double, double>> worst_;  // (data s, lag ms)
  int64_t first_index_ = -1, end_index_ = 0;
  double fs_ = 0;
};

}  // namespace ldrn::sdr
