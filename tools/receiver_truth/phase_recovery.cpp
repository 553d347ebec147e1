#include "tools/receiver_truth/phase_recovery.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

namespace ldrn::receiver_truth {
namespace {

bool claim(const RecoveryInstant& x, const RecoveryOptions& o) {
  return x.rx && x.rx->tracking && x.rx->dated && x.rx->lock_stat && *x.rx->lock_stat >= o.lock_min && x.rx->half_cycle_resolved;
}
bool right(const RecoveryInstant& x, double c) { return std::abs(wrap_half(x.rx->phase_cyc - x.true_phase_cyc - c)) < 0.25; }
bool good(const RecoveryInstant& x, double c, const RecoveryOptions& o) { return x.visible && claim(x, o) && right(x, c); }

}  // namespace

double wrap_half(double x) { return x - std::floor(x + 0.5); }

std::optional<double> phase_offset_cyc(const std::vector<const std::vector<RecoveryInstant>*>& series, const RecoveryOptions& o) {
  std::complex<double> sum{};
  int64_t n = 0;
  for (const auto* s : series)
    for (const auto& x : *s)
      if (x.visible && claim(x, o)) {
        sum += std::polar(1.0, 2 * M_PI * (x.rx->phase_cyc - x.true_phase_cyc));
        ++n;
      }
  if (n == 0 || std::abs(sum) == 0) return std::nullopt;
  return wrap_half(std::arg(sum) / (2 * M_PI));
}

std::vector<RecoveryEvent> recovery_events(const std::vector<RecoveryInstant>& s, double c, const RecoveryOptions& o) {
  std::vector<RecoveryEvent> out;
  if (s.empty()) return out;
  const double t0 = s.front().t_s;
  bool seen = false;
  size_t absent_from = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (!s[i].visible) {
      if (i == 0 || s[i - 1].visible) absent_from = i;
      continue;
    }
    const bool was_absent = i > 0 && !s[i - 1].visible;
    const bool event = seen && was_absent && s[i].t_s - s[absent_from].t_s >= o.min_blockage_s - 1e-9 && s[i].t_s - t0 >= o.warmup_s;
    seen = true;
    if (!event) continue;
    size_t end = i;
    while (end + 1 < s.size() && s[end + 1].visible) ++end;
    RecoveryEvent e;
    e.t_return_s = s[i].t_s;
    e.blocked_s = s[i].t_s - s[absent_from].t_s;
    e.present_s = s[end].t_s - s[i].t_s;
    const auto& before = s[absent_from - 1].rx;  // absent_from > 0: seen before
    e.kept = before && s[i].rx && before->serial == s[i].rx->serial;
    for (size_t j = i; j <= end && !e.recovery_s; ++j) {
      if (!good(s[j], c, o)) continue;
      size_t k = j;
      while (k + 1 <= end && good(s[k + 1], c, o) && s[k + 1].t_s - s[j].t_s <= o.hold_s + 1e-9) ++k;
      if (s[k].t_s - s[j].t_s >= o.hold_s - 1e-9 || k == end) e.recovery_s = s[j].t_s - s[i].t_s;
    }
    out.push_back(e);
  }
  return out;
}

SlipCounts slip_counts(const std::vector<RecoveryInstant>& s, double c, const RecoveryOptions& o) {
  SlipCounts r;
  std::optional<int64_t> serial;
  double n_ref = 0;
  size_t last_ok = 0, first_off = 0;  // last instant within ¼ of N_ref; first of the current excursion
  bool in_excursion = false;
  int off = 0;
  std::vector<double> excursion;  // N over the current excursion
  bool prev_wrong = false, prev_claimed = false;
  std::optional<int64_t> first_claim_serial;
  double first_claim_t = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const auto& x = s[i];
    if (!(x.visible && claim(x, o))) {
      prev_claimed = false;
      continue;
    }
    const double dt = i > 0 ? x.t_s - s[i - 1].t_s : 0.0;
    r.exposure_s += dt;
    const bool wrong = !right(x, c);
    if (wrong) r.wrong_half_s += dt;
    const bool same = serial && *serial == x.rx->serial;
    if (first_claim_serial != x.rx->serial) first_claim_serial = x.rx->serial, first_claim_t = x.t_s;
    if (wrong && !(same && prev_claimed && prev_wrong)) {
      ++r.half_cycle_errors;
      r.wrong_entries.push_back({x.t_s, x.rx->serial, wrap_half(x.rx->phase_cyc - x.true_phase_cyc - c), x.t_s - first_claim_t});
    }
    prev_wrong = wrong;
    prev_claimed = true;
    const double n = x.rx->phase_cyc - x.true_phase_cyc;
    if (!same) {  // a new channel: a new arc
      serial = x.rx->serial;
      n_ref = n;
      last_ok = i;
      in_excursion = false;
      off = 0;
      continue;
    }
    const double d = n - n_ref;
    if (std::abs(d) < 0.25) {
      last_ok = i;
      in_excursion = false;
      off = 0;
      continue;
    }
    if (!in_excursion) first_off = i, in_excursion = true, excursion.clear();
    excursion.push_back(n);
    ++off;
    // Settled: held sustain instants and moved < 0.1 cycle over the last sustain of them.
    if (off < o.sustain || std::abs(n - excursion[excursion.size() - static_cast<size_t>(o.sustain)]) >= 0.1) continue;
    const size_t first = first_off;
    const bool gap = last_ok + 1 != first;
    const double to_int = std::abs(d - std::round(d));
    const double to_half = std::abs(d - (std::floor(d) + 0.5));
    if (gap)
      ++r.outage_jumps;
    else if (to_int <= 0.125)
      ++r.cycle_slips;
    else if (to_half <= 0.125)
      ++r.half_cycle_slips;
    else
      ++r.quarter_jumps;
    r.jumps.push_back({s[first].t_s, d, gap});
    n_ref = n;
    last_ok = i;
    in_excursion = false;
    off = 0;
  }
  return r;
}

std::optional<double> quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace ldrn::receiver_truth
