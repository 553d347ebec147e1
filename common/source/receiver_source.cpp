#include "common/source/receiver_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <variant>

#include "common/gnss/constants.hpp"
#include "common/sdr/io/sample_format.hpp"

namespace ldrn::source {

gnss::Result<std::vector<sdr::StreamSpec>> stream_specs(const ReceiverStreamsConfig& c) {
  std::vector<sdr::StreamSpec> out;
  if (c.kind == "sigmf") {
    if (c.paths.empty() || c.paths.size() > 2) return gnss::Error{"source.paths", "sigmf: one .sigmf-meta per band (L1, L2)"};
    for (const auto& p : c.paths) out.push_back(sdr::sigmf_stream(p));
    return out;
  }
  if (c.kind != "pipe" && c.kind != "tcp")
    return gnss::Error{"source.kind", "\"" + c.kind + "\": expected sigmf, pipe or tcp"};
  sdr::StreamSpec sp;
  sp.kind = c.kind == "tcp" ? sdr::StreamKind::kTcp : sdr::StreamKind::kPipe;
  auto type = sdr::io::sample_type_from_string(c.datatype, "source.datatype");
  if (!type) return type.error();
  sp.type = *type;
  sp.sample_rate_hz = c.sample_rate_hz;
  sp.center_frequency_hz = c.center_frequency_hz;
  if (!c.start_gpst.empty()) {
    auto t = gnss::parse_gps_time(c.start_gpst);
    if (!t) return gnss::Error{"source.start_gpst", t.error().what};
    sp.start_time = *t;
  }
  sp.host = c.host;
  sp.port = static_cast<uint16_t>(c.port);
  if (sp.kind == sdr::StreamKind::kPipe) {
    if (c.paths.empty() || c.paths.size() > 2) return gnss::Error{"source.paths", "pipe: one FIFO (or \"-\") per band (L1, L2)"};
    sp.path = c.paths.front();
  }
  out.push_back(sp);
  const bool l2 = sp.kind == sdr::StreamKind::kPipe ? c.paths.size() == 2 : c.port_l2.has_value();
  if (l2) {
    sp.center_frequency_hz = c.center_frequency_l2_hz;
    if (sp.kind == sdr::StreamKind::kPipe) sp.path = c.paths[1];
    else sp.port = static_cast<uint16_t>(*c.port_l2);
    out.push_back(sp);
  }
  return out;
}

gnss::Result<std::unique_ptr<ReceiverSource>> ReceiverSource::open(ReceiverSourceOptions opt) {
  if (opt.streams.empty()) return gnss::Error{"receiver source", "no sample stream"};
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
  if (pacing) {
    auto ro = opt.realtime_options;
    ro.shedding.max_channels = opt.receiver.max_channels_per_band;
    ro.shedding.min_channels = std::min(ro.shedding.min_channels, ro.shedding.max_channels);
    src->rt_.emplace(ro, pacing->clock);
    // As ldrn_receiver --realtime: no page faults, no FFT planning and no whole search in a push.
    sdr::configure_realtime_memory();
    src->rx_->prepare();
    src->rx_->set_shedding(src->rt_->shedding());
  }
  src->opt_ = std::move(opt);
  return src;
}

gnss::Result<std::optional<SourceEpoch>> ReceiverSource::next() {
  const size_t block = static_cast<size_t>(std::llround(streams_.front().band.sample_rate_hz * (opt_.realtime ? 0.002 : 0.02)));
  while (queue_pos_ >= queue_.size() && !ended_) {
    queue_.clear();
    queue_pos_ = 0;
    ReceiverRound round;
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
        round.band0_read = true;
        round.end_sample = samples_;
        round.band0_pushed = std::chrono::system_clock::now();
      }
    }
    if (opt_.stop && opt_.stop->load()) ended_ = true;
    round.at_end = ended_;
    for (auto& e : rx_->take_epochs()) {
      queue_.push_back(std::move(e));
      ++round.epochs_formed;
    }
    if (hook_) hook_(round);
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

std::vector<std::string> ReceiverSource::summary_lines(size_t) const {
  const auto& d = rx_->diagnostics();
  std::vector<std::string> v;
  v.push_back(fmt::format("receiver: {:.1f} s of samples, {} epochs, {} searches, {} acquisitions, {} losses, {} ephemerides decoded",
                          static_cast<double>(samples_) / streams_.front().band.sample_rate_hz, d.epochs, d.searches,
                          d.acquisitions, d.losses, d.ephemerides_decoded));
  int64_t clipped = 0;
  for (const auto& s : streams_) clipped += s.clipped;
  if (clipped) v.push_back(fmt::format("receiver: {} samples clipped to the kernel range", clipped));
  return v;
}

void ReceiverSource::epoch_published(const gnss::GpsTime& t) {
  if (!rt_) return;
  while (!due_.empty() && due_.front().first < t) due_.pop_front();  // given out, not published
  if (due_.empty() || !(due_.front().first == t)) return;
  rt_->epoch_out(due_.front().second);
  due_.pop_front();
}

std::optional<RealtimeStatus> ReceiverSource::realtime_status() const {
  if (!rt_) return std::nullopt;
  const auto c = rt_->counters(*rx_, streams_);
  RealtimeStatus s;
  s.epochs_measured = c.epochs_measured;
  s.latency_ms_p50 = c.latency_ms_p50;
  s.latency_ms_p99 = c.latency_ms_p99;
  s.latency_ms_max = c.latency_ms_max;
  s.processing_rtf = c.processing_rtf;
  s.overruns = c.overruns;
  if (c.overruns_attributed) s.overrun_causes = RealtimeStatus::OverrunCauses{c.overruns_ours, c.overruns_source, c.overruns_platform};
  s.search_rounds_skipped = c.search_rounds_skipped;
  s.channels_released = c.channels_released;
  s.searches_paused = c.shedding_now.searches_paused;
  s.channel_cap = c.shedding_now.channel_cap;
  return s;
}

}  // namespace ldrn::source
