#include "common/sdr/io/pacing.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include <time.h>

namespace ldrn::sdr::io {
namespace {

class SteadyPacingClock final : public PacingClock {
 public:
  std::chrono::nanoseconds now() const override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch());
  }
  void sleep_until(std::chrono::nanoseconds t) override {
    std::this_thread::sleep_until(
        std::chrono::steady_clock::time_point(std::chrono::duration_cast<std::chrono::steady_clock::duration>(t)));
  }
  std::optional<std::chrono::nanoseconds> thread_cpu() const override {
    timespec ts{};
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return std::nullopt;
    return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
  }
};

}  // namespace

std::shared_ptr<PacingClock> steady_pacing_clock() { return std::make_shared<SteadyPacingClock>(); }

void WakeupHistogram::add(std::chrono::nanoseconds late) {
  const double us = std::chrono::duration<double, std::micro>(late).count();
  const auto it = std::upper_bound(kWakeupBinEdges_us.begin(), kWakeupBinEdges_us.end(), us);
  ++counts[static_cast<std::size_t>(it - kWakeupBinEdges_us.begin())];
}

std::int64_t WakeupHistogram::total() const {
  std::int64_t n = 0;
  for (auto c : counts) n += c;
  return n;
}

std::optional<double> WakeupHistogram::quantile_bound_us(double p) const {
  const auto n = total();
  if (n == 0) return std::nullopt;
  std::int64_t below = 0;
  for (std::size_t i = 0; i < kWakeupBinEdges_us.size(); ++i) {
    below += counts[i];
    if (static_cast<double>(below) >= p * static_cast<double>(n)) return kWakeupBinEdges_us[i];
  }
  return std::nullopt;
}

Pacer::Pacer(double sample_rate_hz, const PacingOptions& opt)
    : samples_per_ns_(sample_rate_hz * opt.speed_factor * 1e-9) {}

std::chrono::nanoseconds Pacer::due_after_start(std::int64_t end_index) const {
  return std::chrono::nanoseconds(std::llround(static_cast<double>(end_index) / samples_per_ns_));
}

PacedSampleSource::PacedSampleSource(std::unique_ptr<SampleSource> inner, const PacingOptions& opt,
                                     std::shared_ptr<PacingClock> clock, std::shared_ptr<PacingStart> group_start)
    : inner_(std::move(inner)),
      opt_(opt),
      clock_(std::move(clock)),
      pacer_(inner_->format().sample_rate_hz, opt),
      group_start_(std::move(group_start)) {}

template <class Sample>
gnss::Result<std::optional<BlockInfo>> PacedSampleSource::read(std::size_t max_samples, std::vector<Sample>& out) {
  const auto t0 = clock_->now();
  auto r = inner_->next_block(max_samples, out);
  note_read(clock_->now() - t0);
  if (r) pace(*r);
  return r;
}

gnss::Result<std::optional<BlockInfo>> PacedSampleSource::next_block(std::size_t max_samples,
                                                                     std::vector<SampleI16>& out) {
  return read(max_samples, out);
}

gnss::Result<std::optional<BlockInfo>> PacedSampleSource::next_block(std::size_t max_samples,
                                                                     std::vector<SampleF32>& out) {
  return read(max_samples, out);
}

std::optional<std::chrono::nanoseconds> PacedSampleSource::due_at(std::int64_t index) const {
  if (!start_) return std::nullopt;
  return *start_ + pacer_.due_after_start(index - start_index_);
}

void PacedSampleSource::note_read(std::chrono::nanoseconds d) {
  stats_.max_read = std::max(stats_.max_read, d);
  if (d > opt_.late_threshold) ++stats_.reads_over_late_threshold;
  io_wait_ += d;
}

void PacedSampleSource::pace(const std::optional<BlockInfo>& block) {
  if (!block) return;
  if (!start_) {
    start_ = group_start_ && group_start_->at ? *group_start_->at : clock_->now();
    if (group_start_) group_start_->at = start_;
    start_index_ = block->first_sample_index;
  }
  const auto end_index = block->first_sample_index + static_cast<std::int64_t>(block->samples) - start_index_;
  const auto due = *start_ + pacer_.due_after_start(end_index);
  const auto now = clock_->now();
  ++stats_.blocks;
  // The hypothetical deliveries on a core of our own (the header's h_k, g_k), from the thread
  // CPU used since the previous delivery.
  std::optional<std::chrono::nanoseconds> late_ours, late_source;
  const auto cpu = clock_->thread_cpu();
  if (cpu && cpu_at_delivery_) {
    const auto c = *cpu - *cpu_at_delivery_;
    h_ = std::max(due, h_ + c);
    g_ = std::max(due, g_ + c + io_wait_);
    late_ours = h_ - due;
    late_source = g_ - due;
    stats_.attributed = true;
    stats_.max_lag_ours = std::max(stats_.max_lag_ours, *late_ours);
  } else {
    h_ = g_ = std::max(due, now);  // the first block (or no CPU clock): no history
  }
  io_wait_ = std::chrono::nanoseconds{0};
  if (now < due) {
    stats_.waited += due - now;
    clock_->sleep_until(due);
    const auto woke = clock_->now() - due;
    stats_.max_oversleep = std::max(stats_.max_oversleep, woke);
    stats_.wakeups.add(woke);
    if (woke > opt_.late_threshold && stats_.late_wakeups.size() < kMaxLateWakeups) stats_.late_wakeups.emplace_back(due, woke);
    ++stats_.blocks_waited;
    cpu_at_delivery_ = cpu;  // a sleep uses no CPU
    return;
  }
  cpu_at_delivery_ = cpu;
  const auto lag = now - due;
  if (lag > stats_.max_lag) stats_.max_lag = lag;
  if (lag > opt_.late_threshold) {
    ++stats_.blocks_late;
    if (late_ours) {
      if (*late_ours > opt_.late_threshold)
        ++stats_.blocks_late_ours;
      else if (*late_source > opt_.late_threshold)
        ++stats_.blocks_late_source;
      else
        ++stats_.blocks_late_platform;
    }
  }
}

}  // namespace ldrn::sdr::io
