#include "common/sdr/receiver/realtime.hpp"

#include <malloc.h>

#include <algorithm>
#include <cmath>

namespace ldrn::sdr {

bool configure_realtime_memory() {
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
  return mmap_ok && trim_ok;
}

sdr::Shedding LoadShedder::update(double now_s, double lag_s, double busy, int channels) {
  stats_.max_lag_s = std::max(stats_.max_lag_s, lag_s);
  // 1. searches: hysteresis between pause_lag_s and resume_lag_s
  if (!cur_.searches_paused && lag_s > opt_.pause_lag_s) {
    cur_.searches_paused = true;
    paused_since_s_ = now_s;
    ++stats_.pause_events;
  } else if (cur_.searches_paused && lag_s < opt_.resume_lag_s) {
    cur_.searches_paused = false;
    stats_.searches_paused_s += now_s - *paused_since_s_;
    paused_since_s_.reset();
  }
  // 2. channels: one step down per cap_step_s while far behind, one step up per calm hold
  if (lag_s <= opt_.cap_lag_s)
    behind_since_s_.reset();
  else if (!behind_since_s_)
    behind_since_s_ = now_s;
  const bool sustained = behind_since_s_ && now_s - *behind_since_s_ >= opt_.sustained_s;
  if (lag_s > opt_.cap_lag_s && (busy > opt_.cap_busy || sustained)) {
    calm_since_s_.reset();
    // Only channels beyond min_channels are shed (a start-up backlog with few channels costs none).
    if (channels > opt_.min_channels && (!last_step_s_ || now_s - *last_step_s_ >= opt_.cap_step_s)) {
      const int cap = std::max(opt_.min_channels, std::min(cur_.channel_cap.value_or(channels), channels) - 1);
      if (!cur_.channel_cap || cap < *cur_.channel_cap) {
        cur_.channel_cap = cap;
        ++stats_.cap_steps;
        stats_.lowest_cap = std::min(stats_.lowest_cap.value_or(cap), cap);
      }
      last_step_s_ = now_s;
    }
  } else if (cur_.channel_cap && lag_s < opt_.recover_lag_s) {
    if (!calm_since_s_) calm_since_s_ = now_s;
    if (now_s - *calm_since_s_ >= opt_.recover_hold_s) {
      calm_since_s_ = now_s;  // the next step up after another hold
      if (*cur_.channel_cap + 1 >= opt_.max_channels)
        cur_.channel_cap.reset();
      else
        ++*cur_.channel_cap;
    }
  } else {
    calm_since_s_.reset();
  }
  return cur_;
}

double LoadShedder::searches_paused_s(double now_s) const {
  return stats_.searches_paused_s + (paused_since_s_ ? now_s - *paused_since_s_ : 0.0);
}

void LatencyWindow::add(double ms) {
  v_.push_back(ms);
  if (v_.size() > window_) v_.pop_front();
  ++count_;
  max_ = std::max(max_.value_or(ms), ms);
}

std::optional<double> LatencyWindow::percentile(double p) const {
  if (v_.empty()) return std::nullopt;
  std::vector<double> s(v_.begin(), v_.end());
  const auto k = std::min(s.size() - 1, static_cast<size_t>(std::max(0.0, std::ceil(p * static_cast<double>(s.size())) - 1)));
  std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k), s.end());
  return s[k];
}

RealtimeMonitor::RealtimeMonitor(const RealtimeOptions& opt, std::shared_ptr<io::PacingClock> clock)
    : opt_(opt), clock_(std::move(clock)), shedder_(opt.shedding), latency_(opt.latency_window) {}

double RealtimeMonitor::now_s() const { return std::chrono::duration<double>(clock_->now()).count(); }

std::optional<double> RealtimeMonitor::cpu_s() const {
  const auto c = clock_->thread_cpu();
  if (!c) return std::nullopt;
  return std::chrono::duration<double>(*c).count();
}

double RealtimeMonitor::waited_s(const std::vector<ReceiverStream>& streams) {
  double w = 0;
  for (const auto& s : streams)
    if (s.paced) w += std::chrono::duration<double>(s.paced->stats().waited).count();
  return w;
}

bool RealtimeMonitor::after_round(Receiver& rx, const std::vector<ReceiverStream>& streams, int64_t end_index) {
  const auto* paced = streams.front().paced;
  if (!paced) return false;
  fs_ = streams.front().band.sample_rate_hz;
  end_index_ = end_index;
  const auto due = paced->due_at(end_index);
  if (!due) return false;
  if (first_index_ < 0) first_index_ = paced->first_index().value_or(0);
  const double now = now_s();
  lag_s_ = now - std::chrono::duration<double>(*due).count();
  note_lag(static_cast<double>(end_index - first_index_) / fs_, lag_s_ * 1e3);
  const double waited = waited_s(streams);
  if (!busy_mark_) busy_mark_ = BusyMark{now, waited, cpu_s()};
  if (const double dt = now - busy_mark_->now_s; dt >= 1.0) {
    const auto cpu = cpu_s();  // once a window: a thread-CPU read costs ~1.4 µs here
    busy_ = cpu && busy_mark_->cpu_s ? std::clamp((*cpu - *busy_mark_->cpu_s) / dt, 0.0, 1.0)
                                     : std::clamp(1.0 - (waited - busy_mark_->waited_s) / dt, 0.0, 1.0);
    busy_mark_ = BusyMark{now, waited, cpu};
  }
  int running = 0;
  for (const auto& c : rx.channels()) running += c.state != ChannelState::kLost;
  const auto before = shedder_.current().channel_cap;
  rx.set_shedding(shedder_.update(now, lag_s_, busy_, running));
  return before != shedder_.current().channel_cap;
}

void RealtimeMonitor::note_lag(double data_s, double lag_ms) {
  if (lag_ms <= 0) return;
  // the same peak (within 1 s of samples) keeps its largest value
  for (auto& w : worst_)
    if (std::abs(w.first - data_s) < 1.0) {
      if (lag_ms > w.second) w = {data_s, lag_ms};
      std::sort(worst_.begin(), worst_.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
      return;
    }
  if (worst_.size() < kWorstLags || lag_ms > worst_.back().second) {
    if (worst_.size() == kWorstLags) worst_.pop_back();
    worst_.push_back({data_s, lag_ms});
    std::sort(worst_.begin(), worst_.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  }
}

std::optional<std::chrono::nanoseconds> RealtimeMonitor::due_of(const Receiver& rx, const std::vector<ReceiverStream>& streams,
                                                                const gnss::GpsTime& t) const {
  const auto* paced = streams.front().paced;
  const auto idx = rx.sample_index_of(t);
  if (!paced || !idx) return std::nullopt;
  return paced->due_at(std::llround(*idx));
}

void RealtimeMonitor::epoch_out(const std::optional<std::chrono::nanoseconds>& due) {
  if (!due) {
    ++without_due_;
    return;
  }
  latency_.add((now_s() - std::chrono::duration<double>(*due).count()) * 1e3);
}

RealtimeCounters RealtimeMonitor::counters(const Receiver& rx, const std::vector<ReceiverStream>& streams) const {
  RealtimeCounters c;
  c.epochs_measured = latency_.count();
  c.epochs_without_due = without_due_;
  c.latency_ms_p50 = latency_.percentile(0.5);
  c.latency_ms_p99 = latency_.percentile(0.99);
  c.latency_ms_max = latency_.max();
  if (const auto* paced = streams.front().paced; paced && first_index_ >= 0 && fs_ > 0) {
    c.data_s = static_cast<double>(end_index_ - first_index_) / fs_;
    if (const auto start = paced->due_at(first_index_)) c.elapsed_s = now_s() - std::chrono::duration<double>(*start).count();
  }
  c.waited_s = waited_s(streams);
  if (c.elapsed_s - c.waited_s > 0 && c.data_s > 0) c.processing_rtf = c.data_s / (c.elapsed_s - c.waited_s);
  c.overruns_attributed = true;
  for (const auto& s : streams) {
    if (!s.paced) continue;
    c.overruns += s.paced->stats().blocks_late;
    c.max_source_lag_ms = std::max(c.max_source_lag_ms, std::chrono::duration<double>(s.paced->stats().max_lag).count() * 1e3);
    c.max_read_ms = std::max(c.max_read_ms, std::chrono::duration<double>(s.paced->stats().max_read).count() * 1e3);
    c.reads_over_late_threshold += s.paced->stats().reads_over_late_threshold;
    const auto& ps = s.paced->stats();
    c.max_oversleep_ms = std::max(c.max_oversleep_ms, std::chrono::duration<double>(ps.max_oversleep).count() * 1e3);
    c.overruns_ours += ps.blocks_late_ours;
    c.overruns_source += ps.blocks_late_source;
    c.overruns_platform += ps.blocks_late_platform;
    c.overruns_attributed = c.overruns_attributed && ps.attributed;
    c.max_lag_ours_ms = std::max(c.max_lag_ours_ms, std::chrono::duration<double>(ps.max_lag_ours).count() * 1e3);
    for (size_t i = 0; i < c.wakeups.counts.size(); ++i) c.wakeups.counts[i] += ps.wakeups.counts[i];
    for (const auto& [due, late] : ps.late_wakeups)
      c.late_wakeups.emplace_back(std::chrono::duration<double>(due).count(), std::chrono::duration<double>(late).count() * 1e3);
  }
  std::sort(c.late_wakeups.begin(), c.late_wakeups.end());
  c.busy_from_cpu = cpu_s().has_value();
  c.worst_lags = worst_;
  const auto& ss = shedder_.stats();
  c.search_pause_events = ss.pause_events;
  c.searches_paused_s = shedder_.searches_paused_s(now_s());
  c.search_rounds_skipped = rx.diagnostics().shed_search_rounds;
  c.cap_steps = ss.cap_steps;
  c.lowest_channel_cap = ss.lowest_cap;
  c.channels_released = rx.diagnostics().shed_channels;
  c.max_backlog_ms = ss.max_lag_s * 1e3;
  c.shedding_now = shedder_.current();
  return c;
}

}  // namespace ldrn::sdr
