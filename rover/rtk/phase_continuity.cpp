#include "rover/rtk/phase_continuity.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

namespace ldrn::rtk {

double two_sided_z(double alpha) {
  // Solve erfc(z/√2) = alpha by bisection (monotone; alpha in (0, 1)).
  double lo = 0, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (std::erfc(mid / std::sqrt(2.0)) > alpha) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {
struct Pair {
  const gnss::SignalObs* o0 = nullptr;
  const gnss::SignalObs* o1 = nullptr;
};
Pair find_pair(const gnss::ObsEpoch& prev, const gnss::ObsEpoch& cur, const ContinuityTrack& t) {
  Pair p;
  if (const auto* s = prev.find(t.sat)) p.o0 = s->find(t.sig);
  if (const auto* s = cur.find(t.sat)) p.o1 = s->find(t.sig);
  return p;
}
// two_sided_z of the last alpha asked (200 erfc per call; every epoch asks the same alpha twice).
double two_sided_z_cached(double alpha) {
  thread_local std::optional<std::pair<double, double>> last;  // (alpha, z)
  if (!last || last->first != alpha) last = std::pair<double, double>{alpha, two_sided_z(alpha)};
  return last->second;
}
// Median of the ascending values `sorted` with one element equal to `x` left out (x is among them).
double median_without(const std::vector<double>& sorted, double x) {
  const size_t p = static_cast<size_t>(std::lower_bound(sorted.begin(), sorted.end(), x) - sorted.begin());
  auto at = [&](size_t q) { return sorted[q < p ? q : q + 1]; };
  const size_t n = sorted.size() - 1;
  return n % 2 ? at(n / 2) : 0.5 * (at(n / 2 - 1) + at(n / 2));
}
}  // namespace

std::vector<ContinuityVerdict> check_phase_continuity(const gnss::ObsEpoch& prev, const gnss::ObsEpoch& cur,
                                                      const std::vector<ContinuityTrack>& tracks,
                                                      const ContinuityOptions& opt) {
  const size_t n = tracks.size();
  std::vector<ContinuityVerdict> v(n);
  const double dt = cur.time - prev.time;
  const double z = two_sided_z_cached(opt.alpha);
  std::vector<Pair> pairs(n);
  std::vector<std::optional<double>> d(n);  // Doppler discrepancy, cycles
  for (size_t i = 0; i < n; ++i) {
    pairs[i] = find_pair(prev, cur, tracks[i]);
    const auto& p = pairs[i];
    if (!p.o0 || !p.o1 || !p.o0->carrier_cyc || !p.o1->carrier_cyc) {
      v[i].reason = "missing";
    } else if (!(dt >= 0) || dt > opt.max_gap_s) {
      v[i].reason = "gap";
    } else if (p.o1->lli & 1u) {
      v[i].reason = "lli";
    } else if (p.o0->doppler_hz && p.o1->doppler_hz) {
      d[i] = (*p.o1->carrier_cyc - *p.o0->carrier_cyc) + 0.5 * (*p.o0->doppler_hz + *p.o1->doppler_hz) * dt;
    }
  }
  // Geometry-free partner: another track of the same satellite that passed checks 1-2.
  std::vector<int> partner(n, -1);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n && partner[i] < 0; ++j)
      if (j != i && tracks[j].sat == tracks[i].sat && v[i].reason.empty() && v[j].reason.empty()) partner[i] = static_cast<int>(j);
  // 3. Doppler, between tracks of one frequency: each track against the median of the others'
  // discrepancies (the sorted discrepancies of its frequency with one copy of its own left out).
  std::vector<gnss::FreqId> freq(n);
  for (size_t i = 0; i < n; ++i) freq[i] = gnss::freq_of(tracks[i].sig);
  std::vector<std::pair<gnss::FreqId, std::vector<double>>> sorted_d;  // per frequency, ascending
  for (size_t i = 0; i < n; ++i) {
    if (!d[i]) continue;
    auto it = std::find_if(sorted_d.begin(), sorted_d.end(), [&](const auto& g) { return g.first == freq[i]; });
    if (it == sorted_d.end()) it = sorted_d.insert(sorted_d.end(), {freq[i], {}});
    it->second.push_back(*d[i]);
  }
  for (auto& g : sorted_d) std::sort(g.second.begin(), g.second.end());
  for (size_t i = 0; i < n; ++i) {
    if (!v[i].reason.empty()) continue;
    if (!d[i]) {
      if (partner[i] < 0 && !opt.unverified_lli_only) v[i].reason = "no_doppler";
      continue;
    }
    const auto& all = std::find_if(sorted_d.begin(), sorted_d.end(), [&](const auto& g) { return g.first == freq[i]; })->second;
    const size_t n_others = all.size() - 1;
    const double lambda = tracks[i].sig.wavelength_m();
    const double s_phi = opt.sigma_phase_m / lambda;
    const double var_d = 0.5 * (opt.doppler_sigma_hz * dt) * (opt.doppler_sigma_hz * dt) + 2 * s_phi * s_phi;
    const double k = n_others == 0 ? 1.0 : n_others == 1 ? 2.0 : 1.0 + 1.0 / static_cast<double>(n_others);
    const double stat = n_others == 0 ? *d[i] : *d[i] - median_without(all, *d[i]);
    v[i].doppler_stat_cyc = stat;
    v[i].doppler_thr_cyc = z * std::sqrt(var_d * k);
    if (std::abs(stat) > v[i].doppler_thr_cyc) v[i].reason = "doppler";
    else v[i].verified = true;
  }
  // 4. Geometry-free, on the satellite's first partner (both tracks fail together).
  std::vector<bool> gf_bad(n, false);
  for (size_t i = 0; i < n; ++i) {
    const int j = partner[i];
    if (j < 0) continue;
    const auto& a = pairs[i];
    const auto& b = pairs[static_cast<size_t>(j)];
    const double la = tracks[i].sig.wavelength_m(), lb = tracks[static_cast<size_t>(j)].sig.wavelength_m();
    const double g0 = la * *a.o0->carrier_cyc - lb * *b.o0->carrier_cyc;
    const double g1 = la * *a.o1->carrier_cyc - lb * *b.o1->carrier_cyc;
    v[i].gf_change_m = g1 - g0;
    v[i].gf_thr_m = z * 2.0 * opt.sigma_phase_m + opt.gf_rate_mps * dt;
    if (std::abs(v[i].gf_change_m) > v[i].gf_thr_m) {
      gf_bad[i] = true;
      gf_bad[static_cast<size_t>(j)] = true;
    } else {
      v[i].verified = true;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (gf_bad[i] && v[i].reason.empty()) v[i].reason = "geometry_free";
    v[i].continuous = v[i].reason.empty();
    if (!v[i].continuous) v[i].verified = false;
  }
  return v;
}

}  // namespace ldrn::rtk
