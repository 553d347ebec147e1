#include "tools/receiver_truth/observable_errors.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "common/gnss/constants.hpp"

namespace ldrn::receiver_truth {

namespace {

struct Row {
  size_t epoch = 0;
  int arc = 0;
  double r_code_m = 0;   // P − c·delay
  double q_phase_m = 0;  // λ (L − φ)
  double lambda_m = 0;
  Residual out;
};

double median(std::vector<double>& v) {
  const size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  if (v.size() % 2) return v[h];
  const double hi = v[h];
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
}

// Alternating solution of y = common(t) + scale_k · x_k: common by median per epoch, x_k by
// median per arc (median polish). Returns the iterations used. The arc's median, not its mean: an
// epoch whose common term is wrong (few signals there, a falsely locked one among them moving the
// median by hundreds of cycles) would shift a mean-fitted x_k of every arc through it, and arcs
// through different such epochs then disagree by cycles; wherever an epoch's median falls between
// two such groups every signal shows the same fake step (urban-core-drive rover seed 7: ~600
// cycles over 12 epochs of 4 signals, two SBAS false locks among them, gave G20/E07 an 11.5-cycle
// offset against G06/E26 and ~10 equal "slips" on every L1 signal at >= 45 dB-Hz).
int solve_two_way(const std::vector<Row>& rows, size_t n_epochs, size_t n_arcs, bool phase, int max_iterations,
                  std::vector<double>& common, std::vector<double>& x) {
  common.assign(n_epochs, 0.0);
  x.assign(n_arcs, 0.0);
  std::vector<std::vector<size_t>> by_epoch(n_epochs);
  for (size_t i = 0; i < rows.size(); ++i) by_epoch[rows[i].epoch].push_back(i);
  auto y = [&](const Row& r) { return phase ? r.q_phase_m : r.r_code_m; };
  auto scale = [&](const Row& r) { return phase ? r.lambda_m : 1.0; };
  // Start: each arc's first value (no common term), so the epochs' medians compare like with like.
  std::vector<bool> seen(n_arcs, false);
  for (const auto& r : rows)
    if (!seen[static_cast<size_t>(r.arc)]) {
      seen[static_cast<size_t>(r.arc)] = true;
      x[static_cast<size_t>(r.arc)] = y(r) / scale(r);
    }
  std::vector<double> tmp;
  std::vector<std::vector<double>> by_arc_values(n_arcs);
  int it = 0;
  for (; it < max_iterations; ++it) {
    for (size_t e = 0; e < n_epochs; ++e) {
      tmp.clear();
      for (size_t i : by_epoch[e]) tmp.push_back(y(rows[i]) - scale(rows[i]) * x[static_cast<size_t>(rows[i].arc)]);
      common[e] = tmp.empty() ? 0.0 : median(tmp);
    }
    for (auto& v : by_arc_values) v.clear();
    for (const auto& r : rows) by_arc_values[static_cast<size_t>(r.arc)].push_back((y(r) - common[r.epoch]) / scale(r));
    double change_m = 0;
    for (size_t k = 0; k < n_arcs; ++k) {
      if (by_arc_values[k].empty()) continue;
      const double nx = median(by_arc_values[k]);
      change_m = std::max(change_m, std::abs(nx - x[k]) * (phase ? 0.2 : 1.0));
      x[k] = nx;
    }
    if (change_m < 1e-6) break;
  }
  return it + 1;
}

}  // namespace

ObservableErrors observable_errors(const std::vector<gnss::ObsEpoch>& epochs, const TruthFn& truth,
                                   const ErrorOptions& opt) {
  ObservableErrors out;
  std::vector<Row> rows;
  std::map<std::pair<gnss::SatId, gnss::Signal>, std::pair<int, gnss::GpsTime>> open;  // current arc, last time
  for (size_t ei = 0; ei < epochs.size(); ++ei) {
    const auto& e = epochs[ei];
    out.epoch_times.push_back(e.time);
    out.rinex_clock_s.push_back(e.rx_clock_offset_s);
    const gnss::GpsTime t_true = e.time - e.rx_clock_offset_s.value_or(0.0);
    for (const auto& so : e.sats)
      for (const auto& s : so.signals) {
        const auto tr = truth(so.sat, s.sig, t_true);
        if (!tr || !s.pseudorange_m || !s.carrier_cyc) {
          ++out.signals_without_truth;
          continue;
        }
        const auto key = std::make_pair(so.sat, s.sig);
        auto it = open.find(key);
        const bool new_arc = it == open.end() || (s.lli & 1) || e.time - it->second.second > opt.max_gap_s;
        if (new_arc) {
          Arc a;
          a.sat = so.sat;
          a.sig = s.sig;
          a.first = e.time;
          out.arcs.push_back(a);
          open[key] = {static_cast<int>(out.arcs.size()) - 1, e.time};
          it = open.find(key);
        }
        it->second.second = e.time;
        Arc& arc = out.arcs[static_cast<size_t>(it->second.first)];
        arc.last = e.time;
        ++arc.epochs;
        if (s.lli & 2) ++arc.epochs_half_cycle_unresolved;
        const double lambda = s.sig.wavelength_m();
        Row r;
        r.epoch = ei;
        r.arc = it->second.first;
        r.r_code_m = *s.pseudorange_m - tr->range_m;
        r.q_phase_m = lambda * (*s.carrier_cyc - tr->carrier_cyc);
        r.lambda_m = lambda;
        r.out.t = e.time;
        r.out.sat = so.sat;
        r.out.sig = s.sig;
        r.out.cn0_true_dbhz = tr->cn0_dbhz;
        r.out.cn0_rx_dbhz = s.cn0_dbhz;
        r.out.lli = s.lli;
        r.out.arc = r.arc;
        rows.push_back(r);
      }
  }
  std::vector<double> clock_code, bias, clock_phase, amb;
  const int it_code = solve_two_way(rows, epochs.size(), out.arcs.size(), false, opt.max_iterations, clock_code, bias);
  const int it_phase = solve_two_way(rows, epochs.size(), out.arcs.size(), true, opt.max_iterations, clock_phase, amb);
  out.iterations = std::max(it_code, it_phase);
  // Gauge of the code: the GPS L1 C/A arcs' mean bias is 0 (the clock takes it).
  double g = 0;
  int ng = 0;
  for (size_t k = 0; k < out.arcs.size(); ++k)
    if (out.arcs[k].sig == gnss::signals::kGpsL1CA) {
      g += bias[k];
      ++ng;
    }
  if (ng) g /= ng;
  for (size_t k = 0; k < out.arcs.size(); ++k) {
    out.arcs[k].code_bias_m = bias[k] - g;
    out.arcs[k].ambiguity_cyc = amb[k];
  }
  for (double& c : clock_code) c = (c + g) / gnss::kSpeedOfLight_mps;
  out.code_clock_s = clock_code;
  // Residuals and slips.
  std::vector<std::optional<double>> prev_eta(out.arcs.size());
  for (auto& r : rows) {
    const auto k = static_cast<size_t>(r.arc);
    r.out.code_m = r.r_code_m - bias[k] - clock_code[r.epoch] * gnss::kSpeedOfLight_mps + g;
    r.out.phase_m = r.q_phase_m - clock_phase[r.epoch] - r.lambda_m * amb[k];
    if (prev_eta[k]) {
      const double step_cyc = std::abs(r.out.phase_m - *prev_eta[k]) / r.lambda_m;
      if (step_cyc > opt.slip_threshold_cyc) {
        ++out.arcs[k].slips;
        if (std::abs(step_cyc - std::floor(step_cyc) - 0.5) <= 0.125) ++out.arcs[k].half_cycle_slips;
      }
    }
    prev_eta[k] = r.out.phase_m;
    out.residuals.push_back(r.out);
  }
  // Half-cycle consistency per wavelength: against the band's longest GPS arc (else the longest).
  std::map<long, int> ref;  // wavelength (µm) -> reference arc
  for (size_t k = 0; k < out.arcs.size(); ++k) {
    const long key = std::lround(out.arcs[k].sig.wavelength_m() * 1e6);
    const auto it = ref.find(key);
    auto better = [&](size_t a, size_t b) {  // is a a better reference than b
      const bool ga = out.arcs[a].sat.sys == gnss::System::Gps, gb = out.arcs[b].sat.sys == gnss::System::Gps;
      if (ga != gb) return ga;
      return out.arcs[a].epochs > out.arcs[b].epochs;
    };
    if (it == ref.end() || better(k, static_cast<size_t>(it->second))) ref[key] = static_cast<int>(k);
  }
  for (auto& a : out.arcs) {
    const double r = out.arcs[static_cast<size_t>(ref.at(std::lround(a.sig.wavelength_m() * 1e6)))].ambiguity_cyc;
    const double d = a.ambiguity_cyc - r;
    a.frac_cyc = d - std::floor(d + 0.5);
  }
  return out;
}

}  // namespace ldrn::receiver_truth
