#pragma once
// Several tracking channels ("lanes") on one SyntheticIf, each with its own options and its own
// known-symbol feed, against the IF's truth: carrier phase error per 10 ms, s_θ, diagnostics.
// Telemetry is played by the harness: each lane's polarity (set_polarity) is the sign of its last
// polarity_symbols symbols against the transmitted ones when at least 90 % agree one way (a
// frame whose parity checks), re-resolved at most every polarity_period_s (a frame: 6 s LNAV,
// 1 s SBAS), as a decoder's frame sync would.
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>
#include <optional>
#include <vector>

#include "common/sdr/channel/tests/synthetic_if.hpp"
#include "common/sdr/channel/tracking_channel.hpp"
#include "common/sdr/sample_window.hpp"

namespace ldrn::sdr::test {

// The known level of the symbol starting at code period k (t: its start, IF time), or none.
using SymbolFeed = std::function<std::optional<int>(int64_t k, double t_s)>;

struct Lane {
  ChannelOptions opt;
  std::optional<SymbolFeed> feed;  // wipeoff lanes
};

struct Sample {
  double t_s = 0;
  double err_cyc = 0;  // replica − truth, full cycle (the half cycle of the polarity included), (−0.5, 0.5]
  std::optional<double> lock_stat;
  WipeoffMode wipeoff = WipeoffMode::kNone;
  double doppler_err_hz = 0;  // replica − truth
  std::optional<double> cn0_dbhz;
  ChannelState state = ChannelState::kTracking;
};

struct LaneResult {
  std::vector<Sample> samples;
  ChannelDiagnostics diag;
  ChannelState state = ChannelState::kPullIn;
  bool polarity_set = false;
};

inline double wrap_cyc(double x) { return x - std::round(x); }
inline double wrap_half_cyc(double x) { return x - 0.5 * std::round(2.0 * x); }

struct HarnessOptions {
  double duration_s = 10.0;
  double polarity_period_s = 6.0;
  int polarity_symbols = 20;  // symbols in the majority vote
  double sample_every_s = 0.01;
};

inline std::vector<LaneResult> run_lanes(const SignalSpec& spec, const SyntheticIfOptions& io, const std::vector<Lane>& lanes,
                                         const HarnessOptions& ho) {
  SyntheticIf sif(spec, io, ho.duration_s + 1.0);
  const double fs = io.sample_rate_hz;
  std::vector<std::unique_ptr<TrackingChannel>> ch;
  for (const auto& l : lanes) {
    ChannelOptions o = l.opt;
    o.sample_rate_hz = fs;
    o.if_hz = 0;
    ch.push_back(TrackingChannel::create(spec, Handover{sif.code_epoch_sample(0), sif.doppler_hz(0) + 30.0}, o).value());
  }
  std::vector<LaneResult> res(lanes.size());
  std::vector<std::vector<int>> agree(lanes.size());  // +1 agrees, −1 disagrees, per recent symbol
  std::vector<double> next_polarity(lanes.size(), 0.0);
  SampleWindow w(static_cast<int64_t>(0.1 * fs));
  std::vector<std::complex<int16_t>> block;
  const auto per_block = static_cast<int64_t>(std::lround(1e-3 * fs));
  const int pps = sif.periods_per_symbol();
  double next_sample_t = 0;
  for (int64_t idx = 0; static_cast<double>(idx) / fs < ho.duration_s; idx += per_block) {
    sif.next(per_block, block);
    w.append(idx, block);
    for (size_t i = 0; i < lanes.size(); ++i) {
      auto& c = *ch[i];
      if (lanes[i].feed && res[i].polarity_set && c.symbol_grid()) {
        const auto g = *c.symbol_grid();
        const int64_t k0 = c.next_code_epoch();
        for (int64_t k = k0 + ((g.phase - k0) % pps + pps) % pps; k <= k0 + 2 * pps + 40; k += pps)
          if (!c.has_known_symbol(k))
            if (const auto lv = (*lanes[i].feed)(k, sif.code_epoch_sample(k) / fs))
              c.push_known_symbol({k, *lv, WipeoffMode::kPredicted});
      }
      c.advance(w);
      for (const auto& sym : c.take_symbols()) {
        const double tau = sif.code_time_s(static_cast<double>(sym.end_sample) / fs);
        const int64_t m = std::llround(tau / spec.code_period_s) - 1;
        agree[i].push_back((sym.soft < 0 ? -1 : 1) == sif.level_of_period(m) ? 1 : -1);
        if (static_cast<int>(agree[i].size()) > ho.polarity_symbols) agree[i].erase(agree[i].begin());
      }
      const double t = static_cast<double>(idx) / fs;
      const int vote = std::accumulate(agree[i].begin(), agree[i].end(), 0);
      // A frame decodes only when its symbols are clean (parity): at least 90 % one way.
      if (static_cast<int>(agree[i].size()) >= ho.polarity_symbols && t >= next_polarity[i] &&
          std::abs(vote) >= 8 * ho.polarity_symbols / 10) {
        c.set_polarity(vote < 0);
        res[i].polarity_set = true;
        next_polarity[i] = t + ho.polarity_period_s;
      }
    }
    const double t_end = static_cast<double>(idx + per_block) / fs;
    if (t_end < next_sample_t) continue;
    next_sample_t = t_end + ho.sample_every_s;
    int64_t n = idx + per_block;
    for (const auto& c : ch) n = std::min(n, c->settled_sample());
    for (size_t i = 0; i < lanes.size(); ++i) {
      const auto snap = ch[i]->snapshot_at(static_cast<double>(n - 1));
      if (!snap) continue;
      const double tn = static_cast<double>(n - 1) / fs;
      res[i].samples.push_back({tn, wrap_cyc(-snap->carrier_phase_cyc - sif.carrier_cyc(tn)), snap->lock_stat, snap->wipeoff,
                                snap->doppler_hz - sif.doppler_hz(tn), snap->cn0_dbhz, snap->state});
    }
  }
  for (size_t i = 0; i < lanes.size(); ++i) {
    res[i].diag = ch[i]->diagnostics();
    res[i].state = ch[i]->state();
  }
  return res;
}

struct PhaseStats {
  size_t n = 0;
  double sd_half_cyc = 0;      // jitter about the nearest half cycle (the Costas loop's own sense)
  double wrong_half = 0;       // fraction of samples off by half a cycle (|err| > 0.25)
  double mean_lock = 0;        // mean s_θ
  double sd_full_cyc = 0;      // rms full-cycle error
};

inline PhaseStats phase_stats(const LaneResult& r, double from_s, double to_s = 1e30) {
  PhaseStats s;
  double h2 = 0, f2 = 0, lk = 0;
  size_t nl = 0, wrong = 0;
  for (const auto& x : r.samples) {
    if (x.t_s < from_s || x.t_s >= to_s || x.state != ChannelState::kTracking) continue;
    ++s.n;
    const double h = wrap_half_cyc(x.err_cyc);
    h2 += h * h;
    f2 += x.err_cyc * x.err_cyc;
    if (std::abs(x.err_cyc) > 0.25) ++wrong;
    if (x.lock_stat) lk += *x.lock_stat, ++nl;
  }
  if (s.n == 0) return s;
  const double n = static_cast<double>(s.n);
  s.sd_half_cyc = std::sqrt(h2 / n);
  s.sd_full_cyc = std::sqrt(f2 / n);
  s.wrong_half = static_cast<double>(wrong) / n;
  s.mean_lock = nl ? lk / static_cast<double>(nl) : 0;
  return s;
}

// Recovery after a blockage ending at t_return (next event at t_next): the time from t_return to
// the first sample from which, up to t_next, the replica stays within a quarter cycle of the true
// carrier phase (full-cycle lock: the right half cycle), and to the first sample from which
// s_θ ≥ lock_min also holds throughout (the lock statistic computed after the return: samples
// with s_θ from windows that began during the blockage do not count). None when never.
struct Recovery {
  std::optional<double> phase_s;
  std::optional<double> lock_s;
};
inline Recovery recovery(const LaneResult& r, double t_return, double t_next, double lock_min, double lock_window_s) {
  Recovery out;
  std::optional<double> phase_from, lock_from;
  for (const auto& x : r.samples) {
    if (x.t_s < t_return || x.t_s >= t_next) continue;
    const bool right = x.state == ChannelState::kTracking && std::abs(x.err_cyc) < 0.25;
    if (!right) phase_from.reset();
    else if (!phase_from) phase_from = x.t_s;
    const bool stat = right && x.t_s >= t_return + lock_window_s && x.lock_stat && *x.lock_stat >= lock_min;
    if (!stat) lock_from.reset();
    else if (!lock_from) lock_from = x.t_s;
  }
  if (phase_from) out.phase_s = *phase_from - t_return;
  if (lock_from) out.lock_s = *lock_from - t_return;
  return out;
}

}  // namespace ldrn::sdr::test
