#include "ldrn_station/frontend/receiver_source.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "ldrn_station/pipeline/realtime_report.hpp"

namespace ldrn::station {

gnss::Result<std::unique_ptr<ReceiverSource>> ReceiverSource::open(ReceiverSourceOptions opt) {
  if (!opt.receiver.position_ecef_m)
    return gnss::Error{"station receiver", "the station's antenna position is needed (station.arp_ecef_m or arp_llh)"};
  source::ReceiverSourceOptions co;
  co.streams = opt.streams;
  co.realtime = opt.realtime;
  co.realtime_speed = opt.realtime_speed;
  co.realtime_options = opt.realtime_options;
  co.receiver = opt.receiver;
  co.marker_name = opt.marker_name;
  co.antenna_type = opt.antenna_type;
  auto core = source::ReceiverSource::open(std::move(co));
  if (!core) return core.error();
  std::unique_ptr<ReceiverSource> src(new ReceiverSource());
  src->core_ = std::move(*core);
  src->realtime_ = opt.realtime;
  if (opt.sbas) {
    if (auto st = validate(*opt.sbas); !st.ok()) return st.error();
    src->sbas_ = std::make_unique<SbasSymbolBatcher>(*opt.sbas, opt.marker_name);
    ReceiverSource* self = src.get();
    src->core_->set_round_hook([self](const source::ReceiverRound& r) { self->on_round(r); });
  }
  return src;
}

void ReceiverSource::on_round(const source::ReceiverRound& r) {
  if (r.band0_read) arrivals_.emplace_back(r.end_sample, r.band0_pushed);
  hand_over_sbas(r.at_end);
}

std::chrono::system_clock::time_point ReceiverSource::arrival_of(int64_t end_sample) const {
  // The block holding the symbol's last sample (end_sample − 1): the first with end >= end_sample.
  const auto it = std::lower_bound(arrivals_.begin(), arrivals_.end(), end_sample,
                                   [](const auto& a, int64_t n) { return a.first < n; });
  if (it == arrivals_.end()) return arrivals_.empty() ? std::chrono::system_clock::now() : arrivals_.back().second;
  if (!realtime_) return it->second;
  const double after_s = static_cast<double>(it->first - end_sample) / core_->sample_rate_hz();
  return it->second - std::chrono::duration_cast<std::chrono::system_clock::duration>(std::chrono::duration<double>(after_s));
}

void ReceiverSource::hand_over_sbas(bool at_end) {
  auto& rx = core_->receiver();
  for (const auto& d : rx.take_sbas_symbols()) sbas_->add(d);
  for (const auto& c : rx.take_sbas_corrected()) sbas_->add(c);
  const double fs = core_->sample_rate_hz();
  const int64_t samples = core_->samples_pushed();
  auto due = at_end ? sbas_->take_all() : sbas_->take_due(samples, fs);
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
  while (!arrivals_.empty() && arrivals_.front().first < samples - keep) arrivals_.pop_front();
}

std::vector<nav::SymbolStream> ReceiverSource::take_symbols(const gnss::ObsEpoch&) { return std::exchange(sbas_pending_, {}); }

std::vector<std::string> ReceiverSource::summary_lines(size_t n) const {
  std::vector<std::string> v = core_->summary_lines(n);
  if (sbas_) {
    const auto& c = sbas_->counts();
    v.push_back(fmt::format("SBAS symbols as demodulated: {} decisions, {} dropped before their time was known, {} late, "
                            "{} duplicate; {} batches ({} of incomplete batches) of {} symbols, {} flipped (fault injection); "
                            "{} corrected messages",
                            c.decisions, c.dropped_before_time_known, c.dropped_late, c.duplicates, c.batches,
                            c.incomplete_batches, c.symbols, c.symbols_flipped, c.corrected_streams));
  }
  if (const auto rt = realtime_status()) {
    v.push_back(fmt::format("receiver: {} epochs timed; {}", rt->epochs_measured, realtime_detail(*rt)));
    if (const auto& oc = rt->overrun_causes)
      v.push_back(fmt::format("receiver: overruns by cause: {} ours, {} source, {} platform", oc->ours, oc->source, oc->platform));
  }
  return v;
}

}  // namespace ldrn::station
