#include "rover/live/receiver_rover_source.hpp"

#include <fmt/format.h>
#include <time.h>

#include <algorithm>
#include <thread>

#include "common/sdr/receiver/observables.hpp"
#include "common/sdr/receiver/rinex_output.hpp"

namespace ldrn::rover {

namespace {

double thread_cpu_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

}  // namespace

// The network's symbols for the receiver's data wipeoff (used when its [wipeoff] enabled is set).
bool attach_wipeoff_source(sdr::Receiver& rx, const sdr::WipeoffSymbolSource* w) {
  rx.set_wipeoff_source(w);
  return true;
}

gnss::Result<std::unique_ptr<ReceiverRoverSource>> ReceiverRoverSource::open(ReceiverRoverSourceOptions opt,
                                                                             const std::atomic<bool>* stop) {
  if (opt.receiver.receiver.position_ecef_m)
    return gnss::Error{"rover receiver", "no antenna position is given to the rover's receiver: it solves its own"};
  opt.receiver.stop = stop;
  auto core = source::ReceiverSource::open(opt.receiver);
  if (!core) return core.error();
  std::unique_ptr<ReceiverRoverSource> src(new ReceiverRoverSource());
  src->core_ = core->get();
  src->meta_ = (*core)->metadata();
  src->paced_ = std::make_unique<source::PacedSource>(std::move(*core), opt.pacing, stop);
  ReceiverRoverSource* self = src.get();
  src->core_->set_round_hook([self](const source::ReceiverRound& r) { self->on_round(r); });
  src->opt_ = std::move(opt);
  return src;
}

void ReceiverRoverSource::on_round(const source::ReceiverRound& r) {
  last_round_ = std::chrono::system_clock::now();
  if (r.band0_read) arrivals_.emplace_back(r.end_sample, r.band0_pushed);
  // Arrival times are needed back to the sample of the oldest epoch not yet formed: 10 s kept.
  const auto keep = static_cast<int64_t>(10.0 * core_->sample_rate_hz());
  while (!arrivals_.empty() && arrivals_.front().first < core_->samples_pushed() - keep) arrivals_.pop_front();
  poll_if_due();
  // The next block (as long as this round's) is taken once its last sample's time has come on
  // the network's clock: waited for here, or, when this round completed an epoch, at the next
  // next() (the epoch goes out first: waiting here would hold it one block longer).
  if (opt_.samples_on_network_clock && sbas_lag_s_ > 0 && !opt_.receiver.realtime && !r.at_end && r.band0_read &&
      last_end_sample_ > 0) {
    const int64_t block = r.end_sample - last_end_sample_;
    const int64_t target = r.end_sample + block;
    // The epoch's last sample (its instant + the lag) comes in a block that ends up to one block
    // later: that is when the epoch is due.
    if (!formation_lag_set_) {
      paced_->set_formation_lag_s(sbas_lag_s_ + static_cast<double>(block) / core_->sample_rate_hz());
      formation_lag_set_ = true;
    }
    if (r.epochs_formed > 0) owed_target_ = target;
    else wait_for_samples_on_clock(target);
  }
  if (r.band0_read) last_end_sample_ = r.end_sample;
}

// Returns once the network's clock has reached band-0 sample `target` (none before the pacing
// clock exists), polling the network meanwhile.
void ReceiverRoverSource::wait_for_samples_on_clock(int64_t target) {
  const auto& clock = paced_->clock();
  if (!clock) return;
  const double fs = core_->sample_rate_hz();
  const auto t0 = std::chrono::steady_clock::now();
  bool waited = false;
  for (;;) {
    if (opt_.receiver.stop && opt_.receiver.stop->load()) break;
    const auto now_idx = core_->receiver().sample_index_of(clock->data_now());
    if (!now_idx || *now_idx >= static_cast<double>(target)) break;
    waited = true;
    const double ahead_wall_s = (static_cast<double>(target) - *now_idx) / fs / clock->speed;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(ahead_wall_s, 0.002)));
    poll_if_due();
  }
  if (!waited) return;
  ++sample_wait_rounds_;
  sample_wait_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void ReceiverRoverSource::poll_if_due() {
  if (!poll_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now < next_poll_) return;
  next_poll_ = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(opt_.poll_period_s));
  const double c0 = thread_cpu_s();
  poll_();
  poll_cpu_s_ += thread_cpu_s() - c0;
}

gnss::Result<std::optional<source::SourceEpoch>> ReceiverRoverSource::next() {
  if (owed_target_) {
    wait_for_samples_on_clock(*owed_target_);
    owed_target_.reset();
  }
  const double c0 = thread_cpu_s();
  auto r = paced_->next();
  cpu_s_ += thread_cpu_s() - c0;
  if (!r || !*r) return r;
  const source::SourceEpoch& se = **r;
  update_position(se.epoch);
  // The latency reference: when the epoch's last sample had been pushed (the block holding the
  // band-0 sample of its instant); a later due time replaces it (epoch_played).
  auto ref = std::chrono::system_clock::now();
  if (const auto idx = core_->receiver().sample_index_of(se.epoch.time)) {
    const auto n = static_cast<int64_t>(std::ceil(*idx + sbas_lag_s_ * core_->sample_rate_hz()));
    const auto it = std::lower_bound(arrivals_.begin(), arrivals_.end(), n,
                                     [](const auto& a, int64_t v) { return a.first < v; });
    if (it != arrivals_.end()) ref = it->second;
  }
  out_.push_back(Out{se.epoch.time, ref, {}, std::max(ref, last_round_), std::chrono::system_clock::now()});
  if (!opt_.rinex_out.empty()) rinex_epochs_.push_back(se.epoch);
  return r;
}

void ReceiverRoverSource::update_position(const gnss::ObsEpoch& e) {
  if (last_spp_t_ && e.time - *last_spp_t_ < opt_.spp_period_s) return;
  const auto fix = sdr::solve_clock(e, core_->receiver().nav(), std::nullopt, {});
  if (!fix || !fix->r_ecef_m) return;
  meta_.approx_arp_ecef_m = fix->r_ecef_m;
  last_spp_t_ = e.time;
}

void ReceiverRoverSource::epoch_published(const gnss::GpsTime& t) {
  core_->epoch_published(t);
  while (!out_.empty() && out_.front().t < t) out_.pop_front();  // given out, not published
  if (out_.empty() || !(out_.front().t == t)) return;
  using ms = std::chrono::duration<double, std::milli>;
  const auto now = std::chrono::system_clock::now();
  const Out& o = out_.front();
  const double total_ms = ms(now - o.ref).count();
  const double wait_ms = ms(o.base_wait).count();
  latency_.add(total_ms);
  own_latency_.add(std::max(0.0, total_ms - wait_ms));
  base_wait_.add(wait_ms);
  // A later due time (epoch_played) moves the reference past the formation: that part is 0.
  const auto formed = std::max(o.formed, o.ref);
  const auto handed = std::max(o.handed, formed);
  split_formed_.add(ms(formed - o.ref).count());
  split_handed_.add(ms(handed - formed).count());
  split_solution_.add(std::max(0.0, ms(now - handed).count() - wait_ms));
  out_.pop_front();
}

void ReceiverRoverSource::epoch_played(const gnss::GpsTime& t, std::chrono::system_clock::time_point due) {
  // A paced source's samples arrive at the front end's pace: the latency runs from them, and a
  // replay clock that plays the epoch later (one aligned to the first epoch's output) adds to it.
  // An unpaced file or pipe runs ahead: its epochs wait for their due time, which is not latency.
  if (opt_.receiver.realtime) return;
  for (auto& o : out_)
    if (o.t == t) o.ref = std::max(o.ref, due);
}

void ReceiverRoverSource::base_waited(const gnss::GpsTime& t, std::chrono::nanoseconds wait) {
  for (auto& o : out_)
    if (o.t == t) o.base_wait += wait;
}

void ReceiverRoverSource::add_assistance(const nav::NavStore& nav) {
  core_->receiver().add_assistance(nav);
  ++assistance_updates_;
}

void ReceiverRoverSource::set_wipeoff_source(const sdr::WipeoffSymbolSource* w) {
  wipeoff_given_ = w != nullptr;
  wipeoff_wired_ = attach_wipeoff_source(core_->receiver(), w);
  // With wipeoff on SBAS the epochs are formed sbas_lag_s after their instant (receiver.hpp).
  const auto& ro = opt_.receiver.receiver;
  const bool sbas = std::any_of(ro.signals.begin(), ro.signals.end(), [](const gnss::Signal& s) { return s.sys == gnss::System::Sbas; });
  sbas_lag_s_ = wipeoff_given_ && wipeoff_wired_ && ro.wipeoff.enabled && sbas ? ro.wipeoff.sbas_lag_s : 0.0;
}

std::optional<gnss::ReplayClock> ReceiverRoverSource::clock() const { return paced_->clock(); }

double ReceiverRoverSource::data_s() const { return static_cast<double>(core_->samples_pushed()) / core_->sample_rate_hz(); }

gnss::Status ReceiverRoverSource::finish() {
  if (opt_.rinex_out.empty()) return {};
  sdr::ReceiverRinexHeader h;
  h.program = "ldrn_rover live";
  h.marker = opt_.receiver.marker_name;
  h.antenna_type = opt_.receiver.antenna_type.empty() ? "UNKNOWN" : opt_.receiver.antenna_type;
  h.position_ecef_m = meta_.approx_arp_ecef_m;
  h.signals = opt_.receiver.receiver.signals;
  h.interval_s = opt_.receiver.receiver.epoch_interval_s;
  return sdr::write_receiver_rinex(opt_.rinex_out, h, rinex_epochs_);
}

std::vector<std::string> ReceiverRoverSource::summary_lines(size_t n) const {
  auto v = paced_->summary_lines(n);
  const double data = data_s();
  v.push_back(fmt::format("rover receiver: {:.2f} CPU s for {:.1f} s of samples ({:.3f} CPU s per s of data; "
                          "{:.2f} CPU s polling the network inside it), {} assistance updates",
                          receiver_cpu_s(), data, data > 0 ? receiver_cpu_s() / data : 0.0, poll_cpu_s_, assistance_updates_));
  if (sample_wait_rounds_ > 0)
    v.push_back(fmt::format("rover receiver: samples taken on the network's clock (SBAS lag {:.3f} s behind it): waited "
                            "{:.1f} s of wall time in {} rounds",
                            sbas_lag_s_, sample_wait_s_, sample_wait_rounds_));
  const auto f = [](const std::optional<double>& x) { return x ? fmt::format("{:.1f}", *x) : std::string("-"); };
  const auto q = [&f](const sdr::LatencyWindow& w) {
    return fmt::format("p50 {} ms, p99 {} ms, max {} ms", f(w.percentile(0.5)), f(w.percentile(0.99)), f(w.max()));
  };
  v.push_back(fmt::format("rover receiver: latency from an epoch's last sample (or its due time{}) to its Solution "
                          "{} over {} epochs; without the wait for the base epoch {}; that wait {}",
                          sbas_lag_s_ > 0 ? fmt::format("; the SBAS lag of {:.3f} s not counted", sbas_lag_s_) : std::string(),
                          q(latency_), latency_.count(), q(own_latency_), q(base_wait_)));
  v.push_back(fmt::format("rover receiver: latency split: to the end of the receiver round that formed the epoch {}; "
                          "to its hand-over {}; to the Solution less the base wait {}",
                          q(split_formed_), q(split_handed_), q(split_solution_)));
  if (const auto rt = core_->realtime_status(); rt && rt->latency_ms_p50)
    v.push_back(fmt::format("rover receiver: latency from the instant the epoch's band-0 sample was due (the pacer's) to its "
                            "Solution p50 {} ms, p99 {} ms, max {} ms",
                            f(rt->latency_ms_p50), f(rt->latency_ms_p99), f(rt->latency_ms_max)));
  v.push_back(fmt::format("rover receiver: data wipeoff {}", !wipeoff_given_ ? "off (no symbol source)"
                                                              : wipeoff_wired_ ? "source: the network's symbols (wiped when [wipeoff] enabled)"
                                                                               : "not in this receiver yet (the network's symbols are held and logged only)"));
  if (opt_.receiver.receiver.wipeoff.enabled) {
    const auto& d = core_->receiver().diagnostics();
    std::string modes;
    for (const auto& [mode, count] : d.wipeoff_obs_by_mode) modes += fmt::format("{}{} {}", modes.empty() ? "" : ", ", mode, count);
    std::string missing;
    for (const auto& [sig, count] : d.wipeoff_symbols_missing_by_signal)
      missing += fmt::format("{}{} {}", missing.empty() ? ": " : ", ", sig, count);
    v.push_back(fmt::format("rover receiver: wipeoff {} intervals wiped, {} fell back to Costas ({} symbols missing{}, {} "
                            "contradicted); observations by wipeoff mode: {}",
                            d.wipeoff_wiped_intervals, d.wipeoff_fallback_intervals, d.wipeoff_symbols_missing, missing,
                            d.wipeoff_symbols_contradicted, modes.empty() ? "-" : modes));
  }
  if (!opt_.rinex_out.empty())
    v.push_back(fmt::format("rover receiver: {} epochs -> {}", rinex_epochs_.size(), opt_.rinex_out));
  return v;
}

}  // namespace ldrn::rover
