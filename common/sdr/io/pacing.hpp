#pragma once
// --realtime pacing: a source delivers each block no earlier than the instant its last sample
// would have arrived from a front end running at the stream's sample rate (times speed_factor),
// measured on a steady clock from the first block. A consumer slower than that is never held
// back further; the lag is counted (PacingStats) so overruns can be reported.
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
};
// std::chrono::steady_clock.
std::shared_ptr<PacingClock> steady_pacing_clock();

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
};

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

  std::unique_ptr<SampleSource> inner_;
  PacingOptions opt_;
  std::shared_ptr<PacingClock> clock_;
  Pacer pacer_;
  std::shared_ptr<PacingStart> group_start_;
  std::optional<std::chrono::nanoseconds> start_;
  std::int64_t start_index_ = 0;
  PacingStats stats_;
};

}  // namespace ldrn::sdr::io
