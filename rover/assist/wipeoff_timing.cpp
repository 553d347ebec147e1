#include "rover/assist/wipeoff_timing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ldrn::rover {

std::optional<double> WipeoffTimingSummary::quantile(const std::vector<double>& values, double p) {
  if (values.empty()) return std::nullopt;
  std::vector<double> v = values;
  const auto n = static_cast<double>(v.size());
  const auto k = static_cast<size_t>(std::clamp(std::ceil(p * n) - 1.0, 0.0, n - 1.0));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

void WipeoffTiming::arrived(const nav::SymbolStream& s, int64_t now_ns, std::optional<gnss::GpsTime> data_now) {
  if (!timed(s.sat()) || s.empty()) return;
  PerSig& p = by_sig_[{s.sat(), s.sig()}];
  if (p.streams.count(s.t_first_ns())) return;  // a repeat of a span held: timed by its first copy
  ++sum_.streams;
  if (data_now) sum_.arrival_ages_s.push_back(*data_now - s.t_end());
  const int64_t t_end = gnss::gps_ns(s.t_end());
  Arrival a{t_end, now_ns, false};
  // Symbols of this stream asked for before it came: late by the earliest such ask.
  auto lo = p.first_miss.lower_bound(s.t_first_ns());
  auto hi = p.first_miss.lower_bound(t_end);
  if (lo != hi) {
    int64_t earliest = lo->second;
    for (auto it = lo; it != hi; ++it) earliest = std::min(earliest, it->second);
    p.first_miss.erase(lo, hi);
    a.decided = true;
    ++sum_.streams_late;
    sum_.margins_s.push_back(static_cast<double>(earliest - now_ns) * 1e-9);
  }
  p.streams.emplace(s.t_first_ns(), a);
  p.newest_end_ns = std::max(p.newest_end_ns, t_end);
  p.newest_ns = std::max(p.newest_ns, t_end);
  if (sum_.streams % 256 == 0) prune(p);
}

void WipeoffTiming::asked(const gnss::SatId& sat, const gnss::Signal& sig, const gnss::GpsTime& t, bool found,
                          int64_t now_ns, std::optional<gnss::GpsTime> data_now) {
  if (!timed(sat)) return;
  PerSig& p = by_sig_[{sat, sig}];
  const int64_t t_ns = gnss::gps_ns(t);
  if (t_ns > p.newest_asked_ns) {
    p.newest_asked_ns = t_ns;
    if (data_now) sum_.ask_ages_s.push_back(*data_now - t);
  }
  p.newest_ns = std::max(p.newest_ns, t_ns);
  if (found) {
    auto it = p.streams.upper_bound(t_ns);
    if (it == p.streams.begin()) return;
    Arrival& a = std::prev(it)->second;
    if (a.decided || t_ns >= a.t_end_ns) return;
    a.decided = true;
    ++sum_.streams_early;
    sum_.margins_s.push_back(static_cast<double>(now_ns - a.arrival_ns) * 1e-9);
    return;
  }
  if (t_ns >= p.newest_end_ns) ++sum_.misses_ahead;
  else ++sum_.misses_gap;
  p.first_miss.emplace(t_ns, now_ns);  // kept: the first ask
  if (p.first_miss.size() % 1024 == 0) prune(p);
}

void WipeoffTiming::prune(PerSig& p) {
  const int64_t cut = p.newest_ns - static_cast<int64_t>(std::llround(o_.keep_s * 1e9));
  while (!p.streams.empty() && p.streams.begin()->second.t_end_ns < cut) p.streams.erase(p.streams.begin());
  p.first_miss.erase(p.first_miss.begin(), p.first_miss.lower_bound(cut));
}

std::string WipeoffTiming::summary_line(double speed) const {
  const WipeoffTimingSummary& s = sum_;
  std::string line = fmt::format("{} streams arrived: {} before the receiver first asked for one of their symbols, {} after, {} never asked for",
                                 s.streams, s.streams_early, s.streams_late, s.streams_unused());
  if (const auto p50 = s.margin_quantile_s(0.5)) {
    const double p10 = *s.margin_quantile_s(0.1), p90 = *s.margin_quantile_s(0.9);
    line += fmt::format("; margin (first ask - arrival; < 0: late) p10 {:.1f} ms, p50 {:.1f} ms, p90 {:.1f} ms of wall time "
                        "({:.1f} / {:.1f} / {:.1f} ms of data at {}x)",
                        p10 * 1e3, *p50 * 1e3, p90 * 1e3, p10 * speed * 1e3, *p50 * speed * 1e3, p90 * speed * 1e3, speed);
  }
  line += fmt::format("; look-ups missed: {} before their symbol had arrived, {} in a gap", s.misses_ahead, s.misses_gap);
  const auto ages = [](const std::vector<double>& v) {
    return fmt::format("p10 {:.1f} ms, p50 {:.1f} ms, p90 {:.1f} ms", *WipeoffTimingSummary::quantile(v, 0.1) * 1e3,
                       *WipeoffTimingSummary::quantile(v, 0.5) * 1e3, *WipeoffTimingSummary::quantile(v, 0.9) * 1e3);
  };
  if (!s.arrival_ages_s.empty() && !s.ask_ages_s.empty())
    line += fmt::format("; on the network's clock (data time): a stream's age at arrival (now - the transmit time of "
                        "its last symbol's end) {}; a symbol's age at its first ask {}",
                        ages(s.arrival_ages_s), ages(s.ask_ages_s));
  return line;
}

}  // namespace ldrn::rover
