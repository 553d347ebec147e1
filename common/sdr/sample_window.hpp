#pragma once
// The most recent samples of one stream, contiguous and addressed by absolute sample index, so
// that channels can each run at their own pace (a channel started by acquisition begins inside
// samples that other channels already processed) without copying blocks per channel.
#include <complex>
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

namespace ldrn::sdr {

class SampleWindow {
 public:
  using Sample = std::complex<int16_t>;
  // retain_samples: how many samples before the newest one stay addressable. The buffer's whole
  // capacity (kBufferFactor x the retention) is reserved here: grown by doubling, a 4 Msps
  // window copied its samples at 64, 128, 256 and 512 ms of input, the last two 13 and 26 ms of
  // CPU inside one push (bench/receiver/README.md, Show 7).
  explicit SampleWindow(int64_t retain_samples) : retain_(retain_samples) {
    buf_.reserve(static_cast<size_t>(std::max<int64_t>(0, kBufferFactor * retain_)));
  }

  // Appends a block whose first sample has index first_index; a gap (first_index > end_index())
  // restarts the window at first_index (the caller counts the lost samples).
  // Addressable: [first_index(), end_index()), trimmed to the retention when it exceeds 1.5x the
  // retention. The buffer itself drops the samples before first_index() only when it holds more
  // than kBufferFactor x the retention, so the samples kept are moved (memmove) a few times less
  // often than the window is trimmed; what is addressable does not depend on it.
  void append(int64_t first_index, std::span<const Sample> block) {
    if (buf_.empty() || first_index != end_index()) {
      buf_.clear();
      first_ = buf_first_ = first_index;
    }
    const int64_t total = end_index() - first_ + static_cast<int64_t>(block.size());
    if (total > retain_ + retain_ / 2) first_ += std::min<int64_t>(total - retain_, end_index() - first_);
    if (static_cast<int64_t>(buf_.size() + block.size()) > kBufferFactor * retain_ && first_ > buf_first_) {
      buf_.erase(buf_.begin(), buf_.begin() + (first_ - buf_first_));
      buf_first_ = first_;
    }
    buf_.insert(buf_.end(), block.begin(), block.end());
  }
  int64_t first_index() const { return first_; }
  int64_t end_index() const { return buf_first_ + static_cast<int64_t>(buf_.size()); }
  bool contains(int64_t begin, int64_t end) const { return begin >= first_ && end <= end_index() && begin <= end; }
  // Samples [begin, end); precondition contains(begin, end).
  std::span<const Sample> view(int64_t begin, int64_t end) const {
    return std::span<const Sample>(buf_).subspan(static_cast<size_t>(begin - buf_first_), static_cast<size_t>(end - begin));
  }

 private:
  static constexpr int64_t kBufferFactor = 4;
  int64_t retain_;
  int64_t first_ = 0;      // first addressable sample
  int64_t buf_first_ = 0;  // index of buf_[0] (<= first_)
  std::vector<Sample> buf_;
};

}  // namespace ldrn::sdr
