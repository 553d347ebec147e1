#include "sim/receiver_model/calibration_stats.hpp"

#include <algorithm>
#include <cmath>

namespace ldrn::sim {

KaplanMeier kaplan_meier(std::vector<std::pair<double, bool>> times) {
  KaplanMeier km;
  // ascending; at equal times events before censorings (the censored were still at risk)
  std::sort(times.begin(), times.end(), [](const auto& a, const auto& b) {
    return a.first < b.first || (a.first == b.first && a.second && !b.second);
  });
  double s = 1;
  size_t at_risk = times.size();
  for (size_t i = 0; i < times.size();) {
    const double t = times[i].first;
    int d = 0, c = 0;
    while (i < times.size() && times[i].first == t) {
      (times[i].second ? d : c) += 1;
      ++i;
    }
    if (d > 0) {
      s *= 1.0 - static_cast<double>(d) / static_cast<double>(at_risk);
      km.t.push_back(t);
      km.survival.push_back(s);
    }
    km.events += d;
    km.censored += c;
    at_risk -= static_cast<size_t>(d + c);
  }
  if (!times.empty()) {
    km.t_max = times.back().first;
    km.last_censored = !times.back().second;
  }
  return km;
}

QuantileTable km_quantiles(const KaplanMeier& km, int n, double& tail_share) {
  QuantileTable q;
  if (km.t.empty()) {
    tail_share = 1;
    q.q = {0, 0};
    return q;
  }
  const double s_end = km.survival.back();
  tail_share = km.last_censored ? s_end : 0.0;
  const double f_max = 1.0 - s_end;
  const int m = std::max(2, n);
  for (int k = 0; k < m; ++k) {
    const double p = static_cast<double>(k) / (m - 1) * f_max;
    size_t i = 0;
    while (i + 1 < km.t.size() && 1.0 - km.survival[i] < p - 1e-12) ++i;
    q.q.push_back(km.t[i]);
  }
  return q;
}

double robust_sigma(std::vector<double> v) {
  if (v.size() < 2) return 0;
  auto median = [](std::vector<double>& x) {
    const size_t h = x.size() / 2;
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(h), x.end());
    double m = x[h];
    if (x.size() % 2 == 0) m = 0.5 * (m + *std::max_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(h)));
    return m;
  };
  const double med = median(v);
  for (double& x : v) x = std::abs(x - med);
  return 1.4826 * median(v);
}

NoiseFit fit_noise(const std::vector<NoiseBin>& bins) {
  // y = sigma^2 = a x1 + b x2, x1 = 1/c, x2 = 1/c^2; weights n / (2 y^2).
  double s11 = 0, s12 = 0, s22 = 0, s1y = 0, s2y = 0;
  for (const auto& b : bins) {
    if (b.n <= 0 || !(b.sigma > 0)) continue;
    const double c = std::pow(10.0, b.cn0_dbhz / 10.0);
    const double x1 = 1 / c, x2 = 1 / (c * c), y = b.sigma * b.sigma;
    const double w = b.n / (2 * y * y);
    s11 += w * x1 * x1;
    s12 += w * x1 * x2;
    s22 += w * x2 * x2;
    s1y += w * x1 * y;
    s2y += w * x2 * y;
  }
  NoiseFit f;
  const double det = s11 * s22 - s12 * s12;
  if (det > 1e-12 * s11 * s22 && s11 > 0) {
    f.a = (s1y * s22 - s2y * s12) / det;
    f.b = (s11 * s2y - s12 * s1y) / det;
  }
  if (!(det > 1e-12 * s11 * s22) || f.a < 0 || f.b < 0) {
    // one-parameter fits; keep the better (smaller weighted residual)
    const double a_only = s11 > 0 ? std::max(0.0, s1y / s11) : 0.0;
    const double b_only = s22 > 0 ? std::max(0.0, s2y / s22) : 0.0;
    double ra = 0, rb = 0;
    for (const auto& b : bins) {
      if (b.n <= 0 || !(b.sigma > 0)) continue;
      const double c = std::pow(10.0, b.cn0_dbhz / 10.0), y = b.sigma * b.sigma, w = b.n / (2 * y * y);
      ra += w * std::pow(y - a_only / c, 2);
      rb += w * std::pow(y - b_only / (c * c), 2);
    }
    f = ra <= rb ? NoiseFit{a_only, 0} : NoiseFit{0, b_only};
  }
  return f;
}

std::vector<NoiseBin> noise_bins(const std::vector<std::pair<double, double>>& cv, double bin_db, int min_per_bin) {
  std::vector<std::pair<double, double>> v = cv;
  std::sort(v.begin(), v.end());
  std::vector<NoiseBin> out;
  for (size_t i = 0; i < v.size();) {
    const double lo = std::floor(v[i].first / bin_db) * bin_db;
    std::vector<double> x;
    double sum = 0;
    while (i < v.size() && v[i].first < lo + bin_db) {
      x.push_back(v[i].second);
      sum += v[i].first;
      ++i;
    }
    if (static_cast<int>(x.size()) >= min_per_bin)
      out.push_back({sum / static_cast<double>(x.size()), robust_sigma(x), static_cast<int>(x.size())});
  }
  return out;
}

FamilyCalibration calibrate_family(SignalKind family, const CalibrationInput& in, const CalibrationOptions& opt,
                                   double integration_s) {
  FamilyCalibration r;
  r.family = family;
  r.wipeoff = WipeoffMode::kNone;
  r.source = CalibrationSource::kMeasured;
  r.integration_s = integration_s;
  // re-acquisition
  int own = 0;
  for (const auto& e : in.reacq) own += e.family == family && !e.coasted && e.code_lock_s.has_value();
  // coasted share by blockage length, pooled over every family
  for (size_t i = 0; i + 1 < opt.coast_bin_edges_s.size(); ++i) {
    int n = 0, c = 0;
    for (const auto& e : in.reacq)
      if (e.blocked_s >= opt.coast_bin_edges_s[i] && e.blocked_s < opt.coast_bin_edges_s[i + 1]) {
        ++n;
        c += e.coasted;
      }
    r.coast_blocked_lo_s.push_back(opt.coast_bin_edges_s[i]);
    r.coast_blocked_hi_s.push_back(opt.coast_bin_edges_s[i + 1]);
    r.coast_share.push_back(n ? static_cast<double>(c) / n : 0.0);
    r.coast_events.push_back(n);
  }
  const bool pool = own < opt.min_reacq_events;
  std::vector<std::pair<double, bool>> code, full, half;
  for (const auto& e : in.reacq) {
    if (e.coasted || (e.family != family && !pool)) continue;
    code.push_back(e.code_lock_s ? std::make_pair(*e.code_lock_s, true) : std::make_pair(e.observed_s, false));
    full.push_back(e.full_cycle_s ? std::make_pair(*e.full_cycle_s, true) : std::make_pair(e.observed_s, false));
    if (e.code_lock_s && (e.family == family || pilot_tracked(e.family) == pilot_tracked(family)))
      half.push_back(e.half_cycle_s ? std::make_pair(*e.half_cycle_s, true) : std::make_pair(e.half_cycle_observed_s, false));
  }
  const KaplanMeier kc = kaplan_meier(code);
  r.reacq_events = kc.events;
  r.reacq_censored = kc.censored;
  r.reacq_horizon_s = kc.t_max;
  r.code_lock_delay_s = km_quantiles(kc, opt.quantiles, r.reacq_tail_share);
  double tail_full = 0, tail_half = 0;
  r.full_cycle_lock_delay_s = km_quantiles(kaplan_meier(full), opt.quantiles, tail_full);
  r.half_cycle_s = km_quantiles(kaplan_meier(half), opt.quantiles, tail_half);
  if (pool)
    r.note = "re-acquisition pooled over all families (" + std::to_string(own) + " of this family), half cycles over the " +
             (pilot_tracked(family) ? "pilot" : "Costas") + "-tracked ones";
  // noise
  std::vector<std::pair<double, double>> cc, cp;
  for (const auto& s : in.noise)
    if (s.family == family) {
      cc.emplace_back(s.cn0_dbhz, s.code_m);
      cp.emplace_back(s.cn0_dbhz, s.phase_cyc);
    }
  const auto bc = noise_bins(cc, opt.noise_bin_db, opt.noise_min_per_bin);
  const auto bp = noise_bins(cp, opt.noise_bin_db, opt.noise_min_per_bin);
  r.code_m = fit_noise(bc);
  r.phase_cyc = fit_noise(bp);
  for (const auto& b : bc) r.noise_samples += b.n;
  if (!bc.empty()) {
    r.noise_cn0_min_dbhz = bc.front().cn0_dbhz;
    r.noise_cn0_max_dbhz = bc.back().cn0_dbhz;
  }
  // slips
  const auto& e = opt.slip_bin_edges_dbhz;
  for (size_t i = 0; i + 1 < e.size(); ++i) r.slips.push_back({e[i], e[i + 1], 0.0, 0.0});
  double n_slip = 0, n_half = 0;
  std::vector<std::pair<double, bool>> flag;
  for (const auto& s : in.steps) {
    if (s.family != family || r.slips.empty()) continue;
    SlipBin* b = &r.slips.front();
    for (auto& x : r.slips)
      if (s.cn0_dbhz >= x.cn0_lo_dbhz) b = &x;
    b->exposure_s += s.dt_s;
    if (s.slip) {
      b->slips += 1;
      n_slip += 1;
      n_half += s.half_cycle;
      flag.emplace_back(s.flag_s, s.flagged);
    }
  }
  r.half_cycle_slip_share = n_slip > 0 ? n_half / n_slip : 0.0;
  if (!flag.empty()) {
    const KaplanMeier kf = kaplan_meier(flag);
    r.slip_flag_delay_s = km_quantiles(kf, opt.quantiles, r.slip_flag_tail_share);
    r.slip_flag_events = kf.events;
    r.slip_flag_censored = kf.censored;
  }
  return r;
}

}  // namespace ldrn::sim
