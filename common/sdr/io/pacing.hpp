#pragma once
// --realtime pacing: a source delivers each block no earlier than the instant its last sample
// would have arrived from a front end running at the stream's sample rate (times speed_factor),
// measured on a steady clock from the first block. A consumer slower than that is never held
// back further; the lag is counted (PacingStats) so overruns can be reported.
//
// Why a block was late (PacingStats::blocks_late_ours / _source / _platform), from measured
// data per block, with a clock that knows the calling thread's CPU time (PacingClock::thread_cpu;
// the steady clock does: CLOCK_THREAD_CPUTIME_ID). Between the deliveries of blocks k−1 and k
// the consumer's thread used c_k of CPU (its processing, the read's own CPU) and the read took
// w_k of wall time (an upper bound of its I/O wait: a page-cache read of a 2 ms block is a few µs
// of CPU; one thread-CPU read per block, as those cost ~1.4 µs each here). On a core of its own, never preempted and never
// woken late, block k would have been delivered at
//   h_k = max(due_k, h_{k−1} + c_k)                  (h_0 = the first delivery)
// and, with the source's I/O waits too, at g_k = max(due_k, g_{k−1} + c_k + w_k). A late block
// (delivered > late_threshold after due_k) is
//   ours      when h_k − due_k > late_threshold: our own processing alone would have made it late;
//   source    else when g_k − due_k > late_threshold: the reads' I/O waits made it late;
//   platform  else: the thread was not running while it could have (woken late from its sleep,
//             preempted by another process, a descheduled vCPU).
// A 100 ms gap in which the thread does not run makes ~45 blocks of 2 ms late, all "platform"
// (h and g stay on time); a 28 ms push makes the next ~10 late, all "ours".
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>

#include "common/sdr/io/sample_source.hpp"

namespace ldrn::sdr::io {

struct PacingOptions {
  double speed_factor = 1.0;                        // 1 = real time, 2 = twice as fast
  std::chrono::nanoseconds late_threshold{10'000'000};  // a block this late counts as late
};

// The clock pacing runs on; tests inject a fake one.
class PacingClock {
 public:
  virtual ~PacingClock() = default;
  virtual std::chrono::nanoseconds now() const = 0;
  virtual void sleep_until(std::chrono::nanoseconds t) = 0;
  // The CPU time the calling thread has used, if the clock knows it (the late-block attribution
  // and the monitor's busy share need it).
  virtual std::optional<std::chrono::nanoseconds> thread_cpu() const { return std::nullopt; }
};
// std::chrono::steady_clock (CLOCK_MONOTONIC: one time base for every process on the machine,
// so two runs' wake-up events can be compared), thread CPU time from CLOCK_THREAD_CPUTIME_ID.
std::shared_ptr<PacingClock> steady_pacing_clock();

// Wake-up latencies (how long after its due time a sleep returned), counted in fixed bins:
// bin i holds latencies in [kWakeupBinEdges_us[i-1], kWakeupBinEdges_us[i]) µs (bin 0 from 0,
// the last one open-ended).
inline constexpr std::array<double, 13> kWakeupBinEdges_us{50, 100, 200, 500, 1e3, 2e3, 5e3, 1e4, 2e4, 5e4, 1e5, 2e5, 5e5};
struct WakeupHistogram {
  std::array<std::int64_t, kWakeupBinEdges_us.size() + 1> counts{};
  void add(std::chrono::nanoseconds late);
  std::int64_t total() const;
  // The smallest bin edge (µs) at or above which fewer than (1 - p) of the wake-ups lie: an upper
  // bound of the p-quantile; none while empty or when it falls in the open-ended bin.
  std::optional<double> quantile_bound_us(double p) const;
};

// The pacing arithmetic: when the sample with index `samples_delivered - 1` is due.
class Pacer {
 public:
  Pacer(double sample_rate_hz, const PacingOptions& opt);
  // Due time of a block ending before sample index end_index, relative to the start instant.
  std::chrono::nanoseconds due_after_start(std::int64_t end_index) const;

 private:
  double samples_per_ns_;
};

struct PacingStats {
  std::int64_t blocks = 0;
  std::int64_t blocks_waited = 0;  // delivered after a sleep
  std::int64_t blocks_late = 0;    // delivered more than late_threshold after their due time
  std::chrono::nanoseconds max_lag{0};
  std::chrono::nanoseconds waited{0};  // total time slept waiting for blocks to be due
  // Time inside the wrapped source's reads (a file's I/O, a pipe's writer): a slow read is the
  // source's stall, not the consumer's.
  std::chrono::nanoseconds max_read{0};
  std::int64_t reads_over_late_threshold = 0;
  // How long after the due time a sleep returned (the thread was woken late: scheduling).
  std::chrono::nanoseconds max_oversleep{0};
  WakeupHistogram wakeups;  // every sleep's wake-up latency
  // Every wake-up later than late_threshold: (the due instant on the pacing clock, latency), in
  // time order, the first kMaxLateWakeups of them (two processes' gaps compare on the monotonic clock).
  std::vector<std::pair<std::chrono::nanoseconds, std::chrono::nanoseconds>> late_wakeups;
  // blocks_late by cause (the header's attribution; all zero when the clock has no thread_cpu).
  std::int64_t blocks_late_ours = 0;
  std::int64_t blocks_late_source = 0;
  std::int64_t blocks_late_platform = 0;
  bool attributed = false;  // the clock gave thread CPU times: the three counts sum to blocks_late
  std::chrono::nanoseconds max_lag_ours{0};  // h_k − due_k at its largest
};
inline constexpr std::size_t kMaxLateWakeups = 4096;

// The start instant shared by the aligned streams of one front end (L1 and L2 from sample-time
// aligned recordings or pipes): the first block of any of them starts the clock of all, so
// sample k after each stream's first is due at the same instant in every stream. Without it
// each stream starts at its own first block, and a stream read after another's first push runs
// behind it by that push for the whole run (a two-band receiver then saw a backlog of that
// push's length in every round and never resumed its searches).
struct PacingStart {
  std::optional<std::chrono::nanoseconds> at;
};

// Wraps a source; the first block starts the clock (the group's, with a shared PacingStart).
class PacedSampleSource final : public SampleSource {
 public:
  PacedSampleSource(std::unique_ptr<SampleSource> inner, const PacingOptions& opt,
                    std::shared_ptr<PacingClock> clock, std::shared_ptr<PacingStart> group_start = nullptr);
  const StreamFormat& format() const override { return inner_->format(); }
  const std::string& name() const override { return inner_->name(); }
  std::int64_t next_sample_index() const override { return inner_->next_sample_index(); }
  std::optional<std::int64_t> total_samples() const override { return inner_->total_samples(); }
  gnss::Result<std::optional<BlockInfo>> next_block(std::size_t max_samples, std::vector<SampleI16>& out) override;
  gnss::Result<std::optional<BlockInfo>> next_block(std::size_t max_samples, std::vector<SampleF32>& out) override;
  gnss::Result<std::int64_t> skip(std::int64_t samples) override { return inner_->skip(samples); }
  const PacingStats& stats() const { return stats_; }
  // The clock instant at which sample `index` is (or was) due: the first block's delivery instant
  // (of the group's first stream, with a PacingStart) + (index - this stream's first index) /
  // (fs * speed_factor). None before this stream's first block.
  std::optional<std::chrono::nanoseconds> due_at(std::int64_t index) const;
  // The first delivered block's first sample index; none before it.
  std::optional<std::int64_t> first_index() const {
    return start_ ? std::optional<std::int64_t>(start_index_) : std::nullopt;
  }

 private:
  void pace(const std::optional<BlockInfo>& block);
  void note_read(std::chrono::nanoseconds d);
  template <class Sample>
  gnss::Result<std::optional<BlockInfo>> read(std::size_t max_samples, std::vector<Sample>& out);

  std::unique_ptr<SampleSource> inner_;
  PacingOptions opt_;
  std::shared_ptr<PacingClock> clock_;
  Pacer pacer_;
  std::shared_ptr<PacingStart> group_start_;
  std::optional<std::chrono::nanoseconds> start_;
  std::int64_t start_index_ = 0;
  PacingStats stats_;
  // Attribution state: the thread CPU at the last delivery, the hypothetical deliveries h and g,
  // the read's I/O wait since the last delivery.
  std::optional<std::chrono::nanoseconds> cpu_at_delivery_;
  std::chrono::nanoseconds h_{0}, g_{0}, io_wait_{0};
};

}  // namespace ldrn::sdr::io
