#include "ldrn_station/frontend/receiver_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <variant>

#include "common/gnss/constants.hpp"
#include "ldrn_station/pipeline/realtime_report.hpp"

namespace ldrn::station {

gnss::Result<std::unique_ptr<ReceiverSource>> ReceiverSource::open(ReceiverSourceOptions opt) {
  if (!opt.receiver.position_ecef_m)
    return gnss::Error{"station receiver", "the station's antenna position is needed (station.arp_ecef_m or arp_llh)"};
  std::optional<sdr::StreamPacing> pacing;
  if (opt.realtime) pacing = sdr::StreamPacing{{opt.realtime_speed}, sdr::io::steady_pacing_clock()};
  auto streams = sdr::open_streams(opt.streams, pacing);
  if (!streams) return streams.error();
  std::vector<sdr::BandConfig> bands;
  for (const auto& s : *streams) bands.push_back(s.band);
  auto rx = sdr::Receiver::create(bands, opt.receiver);
  if (!rx) return rx.error();
  std::unique_ptr<ReceiverSource> src(new ReceiverSource());
  src->streams_ = std::move(*streams);
  src->rx_ = std::move(*rx);
  src->meta_.origin = opt.streams.front().kind == sdr::StreamKind::kTcp
                          ? fmt::format("{}:{}", opt.streams.front().host, opt.streams.front().port)
                          : opt.streams.front().path;
  src->meta_.marker_name = opt.marker_name;
  src->meta_.receiver_type = "LDRN SDR";
  src->meta_.antenna_type = opt.antenna_type;
  src->meta_.approx_arp_ecef_m = opt.receiver.position_ecef_m;
  src->meta_.signals = opt.receiver.signals;
  if (opt.sbas) {
    if (auto st = validate(*opt.sbas); !st.ok()) return st.error();
    src->sbas_ = std::make_unique<SbasSymbolBatcher>(*opt.sbas, opt.marker_name);
  }
  if (pacing) {
    auto ro = opt.realtime_options;
    ro.shedding.max_channels = opt.receiver.max_channels_per_band;
    ro.shedding.min_channels = std::min(ro.shedding.min_channels, ro.shedding.max_channels);
    src->rt_.emplace(ro, pacing->clock);
  }
  src->opt_ = std::move(opt);
  return src;
}

gnss::Result<std::optional<SourceEpoch>> ReceiverSource::next() {
  const size_t block = static_cast<size_t>(std::llround(streams_.front().band.sample_rate_hz * (opt_.realtime ? 0.002 : 0.02)));
  while (queue_pos_ >= queue_.size() && !ended_) {
    queue_.clear();
    queue_pos_ = 0;
    for (size_t i = 0; i < streams_.size(); ++i) {
      auto r = sdr::read_block(streams_[i], block, block_);
      if (!r) return r.error();
      if (!r->has_value()) {
        ended_ = true;
        break;
      }
      if (auto st = rx_->push(static_cast<int>(i), (*r)->first_sample_index, block_); !st.ok()) return st.error();
      if (i == 0) {
        samples_ = (*r)->first_sample_index + static_cast<int64_t>((*r)->samples);
        if (sbas_) arrivals_.emplace_back(samples_, std::chrono::system_clock::now());
      }
    }
    if (sbas_) hand_over_sbas(ended_);
    for (auto& e : rx_->take_epochs()) queue_.push_back(std::move(e));
    if (rt_) {
      for (size_t k = queue_pos_; k < queue_.size(); ++k) due_.emplace_back(queue_[k].time, rt_->due_of(*rx_, streams_, queue_[k].time));
      rt_->after_round(*rx_, streams_, samples_);
    }
  }
  if (queue_pos_ >= queue_.size()) return std::optional<SourceEpoch>{};
  last_epoch_t_ = queue_[queue_pos_].time;
  return std::optional<SourceEpoch>{SourceEpoch{std::move(queue_[queue_pos_++]), std::chrono::system_clock::now()}};
}

void ReceiverSource::take_lnav_subframes(NavigationUpdate& u) {
  for (const auto& [sat, dec] : rx_->lnav_decoders()) {
    std::optional<gnss::GpsTime> ref = last_epoch_t_;
    if (!ref && dec->week()) ref = gnss::GpsTime::from_week_tow(*dec->week(), 0.0);
    if (!ref) continue;  // the week is not known yet: handed over later
    auto give = [&](const std::optional<sdr::telemetry::LnavFrame>& f, int id, int page) {
      if (!f) return;
      auto& last = lnav_handed_[{sat, id, page}];
      if (last == f->start_sample + 1) return;  // already given (stored + 1: 0 = none yet)
      last = f->start_sample + 1;
      gnss::GpsTime t = gnss::GpsTime::from_week_tow(ref->week(), f->tow_start_s);
      if (t - *ref > 302400.0) t = t - gnss::kSecondsPerWeek;
      if (*ref - t > 302400.0) t = t + gnss::kSecondsPerWeek;
      u.lnav_subframes.push_back({sat, f->subframe, t});
    };
    for (int id = 1; id <= 3; ++id) give(dec->last_subframe(id), id, 0);
    for (int id = 4; id <= 5; ++id)
      for (int page = 1; page <= 25; ++page) give(dec->last_page(id, page), id, page);
  }
}

NavigationUpdate ReceiverSource::take_navigation() {
  NavigationUpdate u;
  const auto& nav = rx_->nav();
  for (const auto& sat : nav.satellites()) {
    for (const auto& e : nav.records(sat)) {
      const int issue = std::visit(
          [](const auto& x) {
            if constexpr (std::is_same_v<std::decay_t<decltype(x)>, nav::KeplerEph>) return x.iode;
            else return 0;
          },
          e);
      const auto key = std::make_tuple(sat, nav::reference_time(e).whole_s(), issue);
      if (handed_.insert(key).second) u.ephemerides.push_back(e);
    }
  }
  take_lnav_subframes(u);
  const auto& k = nav.klobuchar();
  const auto same = [](const nav::KlobucharCoeffs& a, const nav::KlobucharCoeffs& b) {
    return std::equal(a.alpha, a.alpha + 4, b.alpha) && std::equal(a.beta, a.beta + 4, b.beta);
  };
  if (!klobuchar_handed_ || !same(k, *klobuchar_handed_)) {
    if (k.valid) {
      u.klobuchar = k;
      klobuchar_handed_ = k;
    }
  }
  return u;
}

std::string ReceiverSource::describe() const {
  return fmt::format("software receiver on {} ({} stream{}{})", meta_.origin, streams_.size(), streams_.size() == 1 ? "" : "s",
                     opt_.realtime ? ", paced at the sample rate" : "");
}

std::chrono::system_clock::time_point ReceiverSource::arrival_of(int64_t end_sample) const {
  // The block holding the symbol's last sample (end_sample − 1): the first with end >= end_sample.
  const auto it = std::lower_bound(arrivals_.begin(), arrivals_.end(), end_sample,
                                   [](const auto& a, int64_t n) { return a.first < n; });
  if (it == arrivals_.end()) return arrivals_.empty() ? std::chrono::system_clock::now() : arrivals_.back().second;
  if (!opt_.realtime) return it->second;
  const double after_s = static_cast<double>(it->first - end_sample) / streams_.front().band.sample_rate_hz;
  return it->second - std::chrono::duration_cast<std::chrono::system_clock::duration>(std::chrono::duration<double>(after_s));
}

void ReceiverSource::hand_over_sbas(bool at_end) {
  for (const auto& d : rx_->take_sbas_symbols()) sbas_->add(d);
  for (const auto& c : rx_->take_sbas_corrected()) sbas_->add(c);
  const double fs = streams_.front().band.sample_rate_hz;
  auto due = at_end ? sbas_->take_all() : sbas_->take_due(samples_, fs);
  if (!due.empty()) {
    std::vector<DueSymbols> out;
    out.reserve(due.size());
    for (auto& b : due) {
      DueSymbols d{std::move(b.stream), {}, b.corrected};
      d.last_sample_wall.reserve(b.end_samples.size());
      for (int64_t n : b.end_samples) d.last_sample_wall.push_back(arrival_of(n));
      out.push_back(std::move(d));
    }
    if (sink_) {
      sink_(std::move(out));
    } else {
      for (auto& d : out) sbas_pending_.push_back(std::move(d.stream));
    }
  }
  // Arrival times are needed back to the oldest symbol a batch may still hold (max latency) and
  // a re-encoded message (about 1.3 s): 3 s kept.
  const auto keep = static_cast<int64_t>(std::llround(3.0 * fs));
  while (!arrivals_.empty() && arrivals_.front().first < samples_ - keep) arrivals_.pop_front();
}

std::vector<nav::SymbolStream> ReceiverSource::take_symbols(const gnss::ObsEpoch&) { return std::exchange(sbas_pending_, {}); }

std::vector<std::string> ReceiverSource::summary_lines(size_t) const {
  const auto& d = rx_->diagnostics();
  std::vector<std::string> v;
  v.push_back(fmt::format("receiver: {:.1f} s of samples, {} epochs, {} searches, {} acquisitions, {} losses, {} ephemerides decoded",
                          static_cast<double>(samples_) / streams_.front().band.sample_rate_hz, d.epochs, d.searches,
                          d.acquisitions, d.losses, d.ephemerides_decoded));
  int64_t clipped = 0;
  for (const auto& s : streams_) clipped += s.clipped;
  if (clipped) v.push_back(fmt::format("receiver: {} samples clipped to the kernel range", clipped));
  if (sbas_) {
    const auto& n = sbas_->counts();
    v.push_back(fmt::format("SBAS symbols as demodulated: {} decisions, {} dropped before their time was known, {} late, "
                            "{} duplicate; {} batches ({} of incomplete batches) of {} symbols, {} flipped (fault injection); "
                            "{} corrected messages",
                            n.decisions, n.dropped_before_time_known, n.dropped_late, n.duplicates, n.batches,
                            n.incomplete_batches, n.symbols, n.symbols_flipped, n.corrected_streams));
  }
  if (const auto rt = realtime_status())
    v.push_back(fmt::format("receiver: {} epochs timed; {}", rt->epochs_measured, realtime_detail(*rt)));
  return v;
}

void ReceiverSource::epoch_published(const gnss::GpsTime& t) {
  if (!rt_) return;
  while (!due_.empty() && due_.front().first < t) due_.pop_front();  // given out, not published
  if (due_.empty() || !(due_.front().first == t)) return;
  rt_->epoch_out(due_.front().second);
  due_.pop_front();
}

std::optional<source::RealtimeStatus> ReceiverSource::realtime_status() const {
  if (!rt_) return std::nullopt;
  const auto c = rt_->counters(*rx_, streams_);
  source::RealtimeStatus s;
  s.epochs_measured = c.epochs_measured;
  s.latency_ms_p50 = c.latency_ms_p50;
  s.latency_ms_p99 = c.latency_ms_p99;
  s.latency_ms_max = c.latency_ms_max;
  s.processing_rtf = c.processing_rtf;
  s.overruns = c.overruns;
  s.search_rounds_skipped = c.search_rounds_skipped;
  s.channels_released = c.channels_released;
  s.searches_paused = c.shedding_now.searches_paused;
  s.channel_cap = c.shedding_now.channel_cap;
  return s;
}

}  // namespace ldrn::station
