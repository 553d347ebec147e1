#include "common/sdr/io/pacing.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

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
};

}  // namespace

std::shared_ptr<PacingClock> steady_pacing_clock() { return std::make_shared<SteadyPacingClock>(); }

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

gnss::Result<std::optional<BlockInfo>> PacedSampleSource::next_block(std::size_t max_samples,
                                                                     std::vector<SampleI16>& out) {
  const auto t0 = clock_->now();
  auto r = inner_->next_block(max_samples, out);
  note_read(clock_->now() - t0);
  if (r) pace(*r);
  return r;
}

gnss::Result<std::optional<BlockInfo>> PacedSampleSource::next_block(std::size_t max_samples,
                                                                     std::vector<SampleF32>& out) {
  const auto t0 = clock_->now();
  auto r = inner_->next_block(max_samples, out);
  note_read(clock_->now() - t0);
  if (r) pace(*r);
  return r;
}

std::optional<std::chrono::nanoseconds> PacedSampleSource::due_at(std::int64_t index) const {
  if (!start_) return std::nullopt;
  return *start_ + pacer_.due_after_start(index - start_index_);
}

void PacedSampleSource::note_read(std::chrono::nanoseconds d) {
  stats_.max_read = std::max(stats_.max_read, d);
  if (d > opt_.late_threshold) ++stats_.reads_over_late_threshold;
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
  if (now < due) {
    stats_.waited += due - now;
    clock_->sleep_until(due);
    stats_.max_oversleep = std::max(stats_.max_oversleep, clock_->now() - due);
    ++stats_.blocks_waited;
    return;
  }
  const auto lag = now - due;
  if (lag > stats_.max_lag) stats_.max_lag = lag;
  if (lag > opt_.late_threshold) ++stats_.blocks_late;
}

}  // namespace ldrn::sdr::io
