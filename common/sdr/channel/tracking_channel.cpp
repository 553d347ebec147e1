#include "common/sdr/channel/tracking_channel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "common/sdr/correlator.hpp"
#include "common/sdr/tracking/carrier_policy.hpp"
#include "common/sdr/tracking/discriminators.hpp"
#include "common/sdr/tracking/false_lock.hpp"
#include "common/sdr/tracking/loop_filter.hpp"

namespace ldrn::sdr {

const char* to_string(ChannelState s) {
  switch (s) {
    case ChannelState::kPullIn: return "pull-in";
    case ChannelState::kTracking: return "tracking";
    case ChannelState::kLost: return "lost";
  }
  return "?";
}

const char* to_string(WipeoffMode m) {
  switch (m) {
    case WipeoffMode::kNone: return "none";
    case WipeoffMode::kPredicted: return "predicted";
    case WipeoffMode::kObserved: return "observed";
    case WipeoffMode::kOwnDecisions: return "own-decisions";
  }
  return "?";
}

const char* to_string(LossReason r) {
  switch (r) {
    case LossReason::kNone: return "none";
    case LossReason::kPullInTimeout: return "pull-in timeout";
    case LossReason::kLowCn0: return "low C/N0";
    case LossReason::kLowLockStatistic: return "low lock statistic";
    case LossReason::kOpenLoopOutage: return "open-loop outage";
  }
  return "?";
}

namespace {

using cd = std::complex<double>;
constexpr int kEarly = 0, kPrompt = 1, kLate = 2;
constexpr double kHistory_s = 0.6;         // segments kept for snapshots
constexpr double kSymbolStartHistory_s = 40.0;  // symbol starts kept for telemetry anchors

// Segment record: the NCO over samples [start, end).
struct SegmentRecord {
  int64_t start = 0, end = 0;
  int64_t code_epoch = 0;     // primary period containing `start`
  double code_phase_slots = 0;  // within the primary period at `start`, [0, P)
  double code_step_slots = 0;
  double carrier_cyc = 0;     // accumulated Doppler phase at `start`
  double carrier_step_cyc = 0;  // Doppler cycles per sample
  double doppler_hz = 0;
  WipeoffMode wipeoff = WipeoffMode::kNone;  // the mode of the interval the segment belongs to
  int64_t half_cycle_detections = 0;         // the channel's half-cycle detections before the segment
};

// Interim estimators (replaced by common/sdr/tracking's when they land).
// C/N0 by the moments method over `window` prompts of one interval T: Pd = sqrt(2 M2^2 - M4),
// Pn = M2 - Pd, C/N0 = Pd / (Pn T).
class MomentsCn0 {
 public:
  explicit MomentsCn0(int window) : window_(window) {}
  std::optional<double> push(cd p, double t_s) {
    const double m = std::norm(p);
    m2_ += m;
    m4_ += m * m;
    t_ = t_s;
    if (++n_ < window_) return std::nullopt;
    const double m2 = m2_ / n_, m4 = m4_ / n_;
    m2_ = m4_ = 0;
    n_ = 0;
    const double d = 2 * m2 * m2 - m4;
    if (!(d > 0)) return 10.0;  // no measurable signal: report the floor
    const double pd = std::sqrt(d), pn = m2 - pd;
    if (!(pn > 0)) return 60.0;
    return std::clamp(10.0 * std::log10(pd / (pn * t_)), 10.0, 60.0);
  }
  void reset() { m2_ = m4_ = 0, n_ = 0; }

 private:
  int window_;
  int n_ = 0;
  double m2_ = 0, m4_ = 0, t_ = 0;
};

// s_theta = (I^2 - Q^2) / (I^2 + Q^2) of the coherent sums of n prompts (the paper). Blocks of
// n (one value per n prompts), or sliding (ChannelOptions::lock_sliding: a value at every prompt
// over the last n, once n have been pushed).
class LockStat {
 public:
  explicit LockStat(int n, bool sliding = false) : n_(n), sliding_(sliding) {}
  std::optional<double> push(cd p) {
    if (sliding_) {
      last_.push_back(p);
      if (static_cast<int>(last_.size()) > n_) last_.pop_front();
      if (static_cast<int>(last_.size()) < n_) return std::nullopt;
      cd sum{};
      for (const cd& x : last_) sum += x;
      return statistic(sum);
    }
    sum_ += p;
    if (++k_ < n_) return std::nullopt;
    const cd sum = sum_;
    sum_ = {};
    k_ = 0;
    return statistic(sum);
  }
  // The replica's carrier phase moved by jump_cyc: the prompts held are rotated as if they had
  // been correlated with the moved replica (p · e^{−j2π jump}).
  void rotate(double jump_cyc) {
    const cd r = std::polar(1.0, -2.0 * M_PI * jump_cyc);
    sum_ *= r;
    for (cd& x : last_) x *= r;
  }

 private:
  static double statistic(cd sum) {
    const double i2 = sum.real() * sum.real(), q2 = sum.imag() * sum.imag();
    return i2 + q2 > 0 ? (i2 - q2) / (i2 + q2) : 0.0;
  }
  int n_, k_ = 0;
  bool sliding_ = false;
  cd sum_{};
  std::deque<cd> last_;
};

// Symbol edge from the histogram of prompt sign changes over code periods.
class EdgeHistogram {
 public:
  explicit EdgeHistogram(int periods_per_symbol) : bins_(static_cast<size_t>(periods_per_symbol), 0) {}
  std::optional<int> push(double prompt_i) {
    const int idx = static_cast<int>(count_ % static_cast<int64_t>(bins_.size()));
    if (count_ > 0 && (prompt_i < 0) != (last_ < 0)) {
      ++bins_[static_cast<size_t>(idx)];
      ++changes_;
    }
    last_ = prompt_i;
    ++count_;
    if (changes_ < 20) return std::nullopt;
    const auto best = std::max_element(bins_.begin(), bins_.end());
    int second = 0;
    for (auto it = bins_.begin(); it != bins_.end(); ++it)
      if (it != best) second = std::max(second, *it);
    if (*best >= changes_ / 2 && *best >= 3 * std::max(second, 1)) return static_cast<int>(best - bins_.begin());
    return std::nullopt;
  }

 private:
  std::vector<int> bins_;
  int64_t count_ = 0;
  int changes_ = 0;
  double last_ = 0;
};

}  // namespace

struct TrackingChannel::Impl {
  SignalSpec spec;
  ChannelOptions opt;
  std::vector<const CodeTable*> tables;
  std::vector<double> taps_slots;  // early, prompt, late (slots)
  int data_comp = -1, pilot_comp = -1;
  // Pilot phase within its long table (E1-C 25 periods with CS25, CL 75 periods), unknown at
  // hand-over: found after the data component's lock (pilot sync). Signals whose pilot table is
  // one primary period, or without a pilot, start synced.
  bool pilot_synced = true;
  int pilot_periods = 1;                 // M = pilot table length / P
  std::vector<int8_t> pilot_secondary;   // the secondary chips when the table is a ± per-period product (E1-C)
  std::vector<std::pair<double, int>> sec_prompts;  // (pilot prompt I, table period index) per code period
  std::vector<double> cand_power;        // long pilot code (CL): Σ|P_m|² per candidate period offset m
  std::vector<cd> cand_last;             // last prompt per candidate
  int cand_next = 0;                     // next candidate to evaluate
  int cand_rounds = 0;                   // completed passes over the M candidates
  bool pilot_only_loops = false;         // 2L: the data component only for pull-in, pilot sync and symbols
  double cn0_offset_db = 0;              // total-signal C/N0 from the tracked component's: -10 log10(power share)
  double period_slots = 0;     // primary code period P
  double longest_slots = 0;    // table repeat length
  double period_s = 0;
  int periods_per_symbol = 1;  // data symbol in code periods (1 for a pilot-only signal)
  tracking::Modulation modulation = tracking::Modulation::kBpsk;
  double spacing_chips = 0.5;
  // The code discriminators' unit, chips: one chip, or one slot for L2C, whose CM and CL chips
  // are time-multiplexed into half-chip slots (each component's replica is zero in the other's
  // slots, so its correlation is a BPSK triangle of ±1 slot = ±1/2 chip).
  double dll_unit_chips = 1.0;

  // NCO at the start of the next segment.
  int64_t seg_start = 0;
  double code_phase_slots = 0;  // within the longest table
  int64_t code_epoch = 0;
  double carrier_cyc = 0;       // accumulated Doppler phase
  double doppler_hz = 0;
  double code_rate_chips_per_s = 0;

  tracking::CarrierLoopFilter pll;
  tracking::CodeLoopFilter dll;
  MomentsCn0 cn0_est{50};  // window re-set per state: about 0.2 s of intervals, at least 10
  LockStat lock;
  std::optional<EdgeHistogram> bit_sync;

  ChannelState state = ChannelState::kPullIn;
  LossReason loss = LossReason::kNone;
  double time_in_state_s = 0;
  double bad_s = 0;             // consecutive time below the loss thresholds
  std::optional<cd> last_prompt;  // previous period's prompt (FLL)
  // Pilot prompts since the pilot sync (pull-in): their sum and the sum of their magnitudes.
  cd synced_sum{};
  double synced_mag = 0;
  std::optional<int64_t> symbol_phase;  // code epoch index mod periods_per_symbol at a symbol start
  int interval_periods = 1;     // K: periods per accumulation interval in tracking

  // Accumulation over the current interval.
  std::array<cd, 3> acc{};
  std::array<cd, 3> acc_code{};  // E/P/L for the code discriminator (pilot + wiped data when joint)
  cd acc_data_prompt{};
  int acc_n = 0;
  // Costas false lock (ChannelOptions::false_lock): the carrier prompt over the first ⌊K/2⌋ and
  // the last ⌈K/2⌉ periods of the current interval.
  std::array<cd, 2> acc_half{};
  tracking::FalseLockDetector false_lock;
  // Symbol accumulation.
  double sym_acc = 0;
  int sym_n = 0;
  std::vector<ChannelSymbol> symbols;
  std::deque<std::pair<int64_t, int64_t>> symbol_starts;  // (first sample, code epoch)

  std::optional<double> cn0;
  std::optional<double> lock_stat;
  bool coherent = false;
  double since_trauma_s = 0;  // time phase-locked without trauma (code-loop mode)
  std::optional<bool> inverted;
  std::deque<SegmentRecord> history;
  ChannelDiagnostics diag;

  // Data wipeoff (ChannelOptions::wipeoff; the section "Data wipeoff" below).
  struct Piece {  // the part of one known symbol inside the current interval
    int level = 1;
    cd sum{};     // σ_pol · P summed over its periods (not wiped)
    int n = 0;
  };
  std::map<int64_t, KnownSymbol> known;  // by the code epoch the symbol starts on
  std::vector<Piece> pieces;
  bool iv_wiped = false;                 // the current interval is wiped
  WipeoffMode iv_mode = WipeoffMode::kNone;
  WipeoffMode last_mode = WipeoffMode::kNone;  // of the last completed interval
  double iv_period_s = 0;                // length of the interval's last period (T = that × periods, as tracking_interval)
  int64_t iv_start = 0;                  // first sample of the current interval
  double last_iv_t_s = 0;                // length of the last completed one
  int wiped_periods = 1;                 // K_w = lround(accumulation_s / P): wiped intervals cross symbol edges
  double noise_var = 0;                  // per-period variance of Im of the wiped prompt
  int64_t noise_n = 0;
  cd acc_own{};                          // own-decision wiped data prompt over the interval (pilot signals)
  int64_t end_limit = std::numeric_limits<int64_t>::max();  // advance_until

  explicit Impl(const ChannelOptions& o)
      : opt(o),
        pll(tracking::CarrierLoopOptions{tracking::LoopOrder::kThird, o.pullin_fll_bw_hz}),
        lock(o.lock_intervals, o.lock_sliding),
        false_lock(tracking::FalseLockOptions{o.false_lock.window_s, 50, o.false_lock.threshold_sigma}) {}

  double fs() const { return opt.sample_rate_hz; }
  // Costas (sign-insensitive) carrier discriminator: no pilot, or the pilot's phase in its long
  // table not known yet.
  bool costas() const { return pilot_comp < 0 || !pilot_synced; }
  // The component the loops run on: the pilot once synced, the data component before.
  int carrier_comp() const {
    if (pilot_comp >= 0 && (pilot_synced || data_comp < 0)) return pilot_comp;
    return data_comp;
  }
  bool long_code_search() const { return !pilot_synced && pilot_secondary.empty(); }
  bool pilot_search_active() const { return !pilot_synced && state == ChannelState::kPullIn && lock_stat && *lock_stat > 0.5; }

  void lose(LossReason r) {
    state = ChannelState::kLost;
    loss = r;
  }

  double code_step_slots() const {
    return code_rate_chips_per_s * spec.slots_per_chip / fs();
  }

  // The NCO over the segment from seg_start (one primary code period): set when the previous
  // segment ended (the loops update only at segment ends, and nothing between two segments moves
  // the NCO), so it is known before the segment's samples are. run_segment correlates with it;
  // snapshot_at answers from it for the segment in progress. wipeoff: the segment's flag as far as
  // it is known now (final off the wipeoff path: kOwnDecisions follows from the state; on it the
  // open interval's mode, which its end may still re-flag: settled_sample()).
  SegmentRecord next_record() const {
    const double step = code_step_slots();
    const double in_period = std::fmod(code_phase_slots, period_slots);
    const double remaining = period_slots - in_period;
    const auto n = static_cast<int64_t>(std::ceil(remaining / step));
    SegmentRecord r{seg_start, seg_start + n, code_epoch, in_period, step, carrier_cyc, doppler_hz / fs(), doppler_hz};
    r.half_cycle_detections = diag.half_cycle_detections;  // before the segment (a correction comes after an interval)
    if (state == ChannelState::kTracking) {
      if (wipeoff_path())
        r.wipeoff = acc_n > 0 ? iv_mode : WipeoffMode::kNone;
      else if (own_decisions_active())
        r.wipeoff = WipeoffMode::kOwnDecisions;
    }
    return r;
  }

  // One primary code period from seg_start. Returns false when the window lacks the samples.
  bool run_segment(const SampleWindow& w) {
    SegmentRecord rec = next_record();
    rec.wipeoff = WipeoffMode::kNone;  // on_period flags it
    const double step = rec.code_step_slots;
    const int64_t n = rec.end - rec.start;
    if (seg_start + n > end_limit) return false;  // advance_until: not past the caller's limit
    if (!w.contains(seg_start, seg_start + n)) {
      if (seg_start < w.first_index()) lose(LossReason::kLowCn0);
      return false;
    }
    const double if_step = opt.if_hz / fs();
    const double dopp_step = rec.carrier_step_cyc;
    // Total NCO phase at seg_start: the IF part from the sample index (exact modulo 1), the Doppler part accumulated.
    const long double if_phase = std::fmod(static_cast<long double>(opt.if_hz) / static_cast<long double>(fs()) *
                                               static_cast<long double>(seg_start),
                                           1.0L);
    NcoSegment nco{std::fmod(static_cast<double>(if_phase) + carrier_cyc, 1.0), if_step + dopp_step,
                   code_phase_slots, step};
    std::array<cd, 6> out{};
    const size_t n_out = tables.size() * taps_slots.size();
    correlate(w.view(seg_start, seg_start + n), nco, tables, taps_slots, std::span<cd>(out.data(), n_out));
    const int table_period = static_cast<int>(std::lround((code_phase_slots - rec.code_phase_slots) / period_slots)) %
                             std::max(1, static_cast<int>(std::lround(longest_slots / period_slots)));
    if (long_code_search() && pilot_search_active()) search_candidates(w.view(seg_start, seg_start + n), nco);

    history.push_back(rec);
    while (!history.empty() && static_cast<double>(seg_start - history.front().start) > kHistory_s * fs())
      history.pop_front();

    // Advance the NCO to the next segment.
    code_phase_slots = std::fmod(code_phase_slots + static_cast<double>(n) * step, longest_slots);
    carrier_cyc += static_cast<double>(n) * dopp_step;
    seg_start += n;
    ++code_epoch;
    ++diag.segments;
    on_period(out, static_cast<double>(n) / fs(), table_period);
    return true;
  }

  // Long pilot code (CL): the pilot prompt at kCandidatesPerPeriod candidate phases
  // c0 + m P (m = 0 .. M-1) per code period, the carrier from the data component's Costas loop.
  static constexpr int kCandidatesPerPeriod = 25;
  static constexpr int kCandidateRounds = 2;
  void search_candidates(std::span<const std::complex<int16_t>> x, const NcoSegment& nco) {
    const CodeTable* t[1] = {tables[static_cast<size_t>(pilot_comp)]};
    const double tap0[1] = {0.0};
    for (int k = 0; k < kCandidatesPerPeriod && cand_next < pilot_periods; ++k, ++cand_next) {
      NcoSegment c = nco;
      c.code_phase_slots = std::fmod(nco.code_phase_slots + cand_next * period_slots, longest_slots);
      cd o[1];
      correlate(x, c, t, tap0, o);
      cand_power[static_cast<size_t>(cand_next)] += std::norm(o[0]);
      cand_last[static_cast<size_t>(cand_next)] = o[0];
    }
    if (cand_next < pilot_periods) return;
    cand_next = 0;
    if (++cand_rounds < kCandidateRounds) return;
    // Decide: the strongest candidate, clearly above the second.
    std::vector<double> sorted = cand_power;
    std::sort(sorted.rbegin(), sorted.rend());
    const auto best = static_cast<int>(std::max_element(cand_power.begin(), cand_power.end()) - cand_power.begin());
    const bool clear = sorted.size() < 2 || sorted[0] > 4.0 * sorted[1];
    if (clear) finish_pilot_sync(best, cand_last[static_cast<size_t>(best)].real() < 0);
    std::fill(cand_power.begin(), cand_power.end(), 0.0);
    cand_rounds = 0;
    ++diag.pilot_sync_attempts;
  }

  // Secondary code (E1-C): per code period the pilot prompt's I (energy there under the data
  // component's Costas lock) and the table period the replica used; after 2 M periods the shift d
  // maximising |Σ_k I_k · sec[j_k] · sec[(j_k + d) mod M]| (the true secondary chip over the
  // replica's) is the pilot's period offset.
  void push_secondary(double pilot_i, int table_period) {
    sec_prompts.emplace_back(pilot_i, table_period);
    if (static_cast<int>(sec_prompts.size()) < 2 * pilot_periods) return;
    const int m = pilot_periods;
    std::vector<double> metric(static_cast<size_t>(m), 0.0);
    for (int d = 0; d < m; ++d)
      for (const auto& [i, j] : sec_prompts)
        metric[static_cast<size_t>(d)] += i * pilot_secondary[static_cast<size_t>(j)] *
                                          pilot_secondary[static_cast<size_t>((j + d) % m)];
    std::vector<double> mag(metric.size());
    std::transform(metric.begin(), metric.end(), mag.begin(), [](double v) { return std::abs(v); });
    const auto best = static_cast<int>(std::max_element(mag.begin(), mag.end()) - mag.begin());
    std::vector<double> sorted = mag;
    std::sort(sorted.rbegin(), sorted.rend());
    // CS25's periodic cross-correlation sidelobes are at most 7/25 of the peak.
    if (sorted[0] > 2.0 * sorted[1]) finish_pilot_sync(best, metric[static_cast<size_t>(best)] < 0);
    sec_prompts.clear();
    ++diag.pilot_sync_attempts;
  }

  // The pilot's period offset is d (the replica's table period j is the signal's j + d... i.e. the
  // replica moves d periods ahead) and its prompt's sign says on which half cycle the Costas loop
  // sits: the carrier NCO moves half a cycle when inverted, so the pilot's atan2 starts at zero.
  void finish_pilot_sync(int d, bool inverted_now) {
    code_phase_slots = std::fmod(code_phase_slots + d * period_slots, longest_slots);
    if (inverted_now) carrier_cyc += 0.5;
    pilot_synced = true;
    last_prompt.reset();
    synced_sum = {};
    synced_mag = 0;
    lock = LockStat(opt.lock_intervals, opt.lock_sliding);
    lock_stat.reset();
    cn0_offset_db = -10.0 * std::log10(spec.components[static_cast<size_t>(pilot_comp)].power_share);
  }

  cd tap(const std::array<cd, 6>& out, int comp, int k) const {
    return out[static_cast<size_t>(comp) * taps_slots.size() + static_cast<size_t>(k)];
  }

  // The code epoch just completed is code_epoch - 1; the next segment starts period code_epoch.
  bool at_symbol_end() const {
    return symbol_phase && ((code_epoch - *symbol_phase) % periods_per_symbol + periods_per_symbol) % periods_per_symbol == 0;
  }

  void on_period(const std::array<cd, 6>& out, double t_s, int table_period) {
    const int cc = carrier_comp();
    const cd p = tap(out, cc, kPrompt), e = tap(out, cc, kEarly), l = tap(out, cc, kLate);
    const cd pd = data_comp >= 0 ? tap(out, data_comp, kPrompt) : cd{};
    time_in_state_s += t_s;
    if (state == ChannelState::kPullIn) {
      if (!pilot_synced && !pilot_secondary.empty() && pilot_search_active())
        push_secondary(tap(out, pilot_comp, kPrompt).real(), table_period);  // the Costas half cycle: constant
      pull_in_period(p, e, l, pd, t_s);
      return;
    }
    if (wipeoff_path()) {
      wipeoff_period(out, t_s);
      return;
    }
    acc[kEarly] += e;
    acc[kPrompt] += p;
    acc[kLate] += l;
    acc_data_prompt += pd;
    acc_half[static_cast<size_t>(acc_n < interval_periods / 2 ? 0 : 1)] += p;
    if (pilot_check_active() && lock_stat && *lock_stat > 0.5) {  // Im of the pilot prompt: noise when phase locked
      ++hc_noise_n;
      hc_noise_var += (p.imag() * p.imag() - hc_noise_var) / static_cast<double>(std::min<int64_t>(hc_noise_n, kNoiseWindow));
    }
    // Joint code tracking (pilot locked): the data component joins the code discriminator with its
    // symbol wiped off by its own prompt's sign (a symbol is one code period for E1-B and CM):
    // twice the power of the pilot alone.
    const bool joint = !costas() && data_comp >= 0 && periods_per_symbol == 1 && !pilot_only_loops;
    const double sgn = pd.real() < 0 ? -1.0 : 1.0;
    for (int k : {kEarly, kPrompt, kLate})
      acc_code[static_cast<size_t>(k)] += tap(out, cc, k) + (joint ? sgn * tap(out, data_comp, k) : cd{});
    if (own_decisions_active()) {
      // The data symbol decided against the pilot's phase, not the replica's: sign(Re(pd · p*))
      // is right whatever the carrier phase error, so the sum d̂·pd + p keeps atan2's single lock
      // point. The sign of Re pd alone flips the decision beyond a quarter cycle of error and
      // cancels the pilot there (a second, false lock point half a cycle away: the half-cycle
      // slips measured through urban blockages, docs/receiver.md).
      acc_own += ((pd * std::conj(p)).real() < 0 ? -1.0 : 1.0) * pd;
      history.back().wipeoff = WipeoffMode::kOwnDecisions;
    }
    ++acc_n;
    if (data_comp >= 0) {
      sym_acc += pd.real();
      ++sym_n;
    }
    if (data_comp >= 0 && at_symbol_end()) emit_symbol();
    if (acc_n >= interval_periods) tracking_interval(t_s * acc_n);
  }

  void emit_symbol() {
    if (sym_n == periods_per_symbol) {
      symbols.push_back({static_cast<float>(sym_acc), seg_start});
      ++diag.symbols;
    }
    symbol_starts.emplace_back(seg_start, code_epoch);
    while (!symbol_starts.empty() &&
           static_cast<double>(seg_start - symbol_starts.front().first) > kSymbolStartHistory_s * fs())
      symbol_starts.pop_front();
    sym_acc = 0;
    sym_n = 0;
  }

  double noncoherent_error_chips(cd e, cd l) const {
    return dll_unit_chips * tracking::dll_noncoherent_chips(e, l, spacing_chips / dll_unit_chips, modulation);
  }

  void update_code_loop(double err_chips, double t_s, double bw_hz) {
    if (carrier_open_loop()) err_chips = bw_hz = 0.0;  // open loop: the carrier aiding alone
    code_rate_chips_per_s = dll.update({err_chips, t_s, bw_hz, doppler_hz});
  }

  void pull_in_period(cd p, cd e, cd l, cd pd, double t_s) {
    std::optional<double> ferr;
    if (last_prompt) ferr = tracking::fll_atan_hz(*last_prompt, p, t_s);
    last_prompt = p;
    const double perr = costas() ? tracking::costas_atan_cyc(p) : tracking::pll_atan2_cyc(p);
    doppler_hz = pll.update({perr, t_s, opt.pullin_pll_bw_hz, ferr});
    update_code_loop(noncoherent_error_chips(e, l), t_s, opt.pullin_dll_bw_hz);
    update_cn0(p, t_s);
    update_lock(costas() ? p * (p.real() < 0 ? -1.0 : 1.0) : p);
    if (bit_sync && !symbol_phase) {
      if (const auto edge = bit_sync->push(data_comp >= 0 ? pd.real() : p.real())) {
        // `edge`: periods since the first pushed one at which symbols start (mod periods_per_symbol).
        symbol_phase = *edge;
      }
    }
    if (!bit_sync) symbol_phase = 0;
    if (time_in_state_s > opt.pullin_max_s) {
      lose(LossReason::kPullInTimeout);
      return;
    }
    if (pilot_periods > 1 && pilot_synced) {
      synced_sum += p;
      synced_mag += std::abs(p);
    }
    const bool locked = lock_stat && *lock_stat > 0.5;
    if (time_in_state_s >= opt.pullin_min_s && pilot_synced && symbol_phase && locked && at_symbol_end()) {
      // A pilot synced to the wrong period offset (the carrier on a Costas false lock 1/(2T) off
      // the signal during the search: prompts of alternating sign mislead the secondary-code
      // correlation) shows prompt signs flipping with the code mismatch: their coherent sum
      // falls far below the sum of magnitudes (a true lock: ~0.85 at a post-correlation SNR of
      // 2, E1-C at 30 dB-Hz, where E|p| ≈ 1.2 |A|). Such a channel would stay on its alias with
      // C/N0 and s_θ flickering around the loss floors: lose it now, the receiver re-acquires.
      if (pilot_periods > 1 && std::abs(synced_sum) < 0.5 * synced_mag) {
        lose(LossReason::kLowLockStatistic);
        return;
      }
      diag.pullin_s = time_in_state_s;
      state = ChannelState::kTracking;
      time_in_state_s = 0;
      if (opt.carrier_adaptive || aid) start_carrier_policy();
      // About 0.2 s of intervals, at least 10; at 20 ms intervals (L2C) 2 s: 10 would scatter by ±3 dB.
      const double ti = period_s * interval_periods;
      cn0_est = MomentsCn0(std::max(10, static_cast<int>(std::lround((ti >= 0.02 ? 2.0 : 0.2) / ti))));
      acc = {};
      acc_code = {};
      acc_data_prompt = {};
      acc_n = 0;
      sym_acc = 0;
      sym_n = 0;
      symbol_starts.emplace_back(seg_start, code_epoch);
      // Tracking starts from pull-in's frequency with a zero rate: pull-in's rate integrator holds
      // that wide loop's own transient (the hand-over's frequency error rings in it at tens to
      // ±100 Hz/s for the first ~second), not the signal's dynamics (< 1 Hz/s static, ~20 Hz/s in
      // a car). Carried over, a rate error above ~55 Hz/s makes the 10 ms / 10 Hz Costas loop
      // slip onto a false lock k/(2 T_a) away (docs/receiver.md, "pull-in rate").
      pll.reset(pll.state().freq_state_hz, 0.0);
    }
  }

  void tracking_interval(double t_s) {
    const cd p = acc[kPrompt];
    ++diag.intervals;
    // Own decisions (pilot signals): the decision-wiped data prompt joins the pilot's for the
    // carrier discriminator only (C/N0 and s_θ stay the pilot's: unbiased by the decisions).
    const bool own = own_decisions_active();
    const cd pdisc = own ? p + acc_own : p;
    if (own) ++diag.own_decision_intervals;
    last_mode = own ? WipeoffMode::kOwnDecisions : WipeoffMode::kNone;
    const double perr = costas() ? tracking::costas_atan_cyc(pdisc) : tracking::pll_atan2_cyc(pdisc);
    const double s = costas() && p.real() < 0 ? -1.0 : 1.0;
    const int n = acc_n;
    const bool fl_check = costas() && acc_n == interval_periods;
    finish_interval(perr, p, costas(), s, true, t_s);
    if (fl_check) check_false_lock(t_s);
    acc_half = {};
    if (pilot_check_active() && hc_noise_n >= kNoiseMin) check_half_cycle(p, n, hc_noise_var, true);
  }

  // --- Costas false frequency lock (ChannelOptions::false_lock; tracking/false_lock.hpp) -------

  // After a whole Costas interval of K ≥ 2 periods (its halves in acc_half, the loops updated).
  void check_false_lock(double t_s) {
    if (!opt.false_lock.enabled || interval_periods < 2 || state != ChannelState::kTracking) return;
    // A Doppler-aided channel (hybrid vector tracking) runs at the central filter's f̄_D plus the
    // loop's residual: a mean error there is the filter's, and a step would fight the aid
    // (measured: a station IF in the rover config, a channel 220 Hz off its aid at the start,
    // stepped 29 times in 10 s). Not checked while aided.
    if (aid_hz()) {
      false_lock.reset();
      return;
    }
    const auto d = false_lock.push(acc_half[0], acc_half[1], t_s);
    diag.false_lock_looks = false_lock.looks();
    if (!d) return;
    // The replica steps onto the signal: NCO, loop integrators and the code rate's carrier aiding.
    const double step = d->correction_hz;
    doppler_hz += step;
    pll.reset(pll.state().freq_state_hz + step, pll.state().rate_hzps);
    if (carrier) carrier->reset(doppler_hz, carrier->filter().state().rate_hzps, aid_hz());
    code_rate_chips_per_s += step / spec.carrier_hz * spec.chip_rate_hz;
    // The accumulated phase drifted by an unknown number of half cycles while off the signal, and
    // the loop settles on either Costas point: the half cycle is unresolved until telemetry (or
    // the known symbols' vote) resolves it again; the code loop's transients restart.
    inverted.reset();
    pv = PolarityVote{};
    since_trauma_s = 0.0;
    ++diag.false_locks;
    diag.last_false_lock_step_hz = step;
    diag.last_false_lock_sample = seg_start;
  }

  // --- Half-cycle check (header: "Half-cycle check") ---------------------------------------------

  double hc_g = 0;             // the CUSUM
  int64_t hc_run_start = 0;    // first sample of the first interval of the CUSUM's current run (g > 0)
  double hc_noise_var = 0;     // pilot: per-period variance of Im of the pilot prompt while locked
  int64_t hc_noise_n = 0;
  // A synced pilot of a channel with own decisions (the rover's E1-C, L2 CL): its sign is known.
  bool pilot_check_active() const {
    return opt.wipeoff.half_cycle_check && opt.wipeoff.own_decisions && pilot_comp >= 0 && !costas() &&
           state == ChannelState::kTracking;
  }
  // One checked interval: s the prompt whose in-phase part is positive on the right half cycle,
  // over n periods; var the per-period variance of its quadrature part. Called after the
  // interval's loop update, so a correction moves the NCO of the next segment.
  void check_half_cycle(cd s, int n, double var, bool pilot) {
    if (!(var > 0) || n <= 0) return;
    ++diag.half_cycle_checked_intervals;
    const double z = s.real() / std::sqrt(var * n);
    const double interval_samples = n * period_slots / code_step_slots();
    if (hc_g == 0) hc_run_start = seg_start - static_cast<int64_t>(std::lround(interval_samples));
    hc_g = std::max(0.0, hc_g + std::min(-z, opt.wipeoff.half_cycle_clip) - opt.wipeoff.half_cycle_k);
    if (hc_g <= opt.wipeoff.half_cycle_h) return;
    hc_g = 0;
    ++diag.half_cycle_detections;
    if (pilot) ++diag.half_cycle_detections_pilot;
    diag.last_half_cycle_sample = seg_start;
    diag.last_half_cycle_delay_s = static_cast<double>(seg_start - hc_run_start) / fs();
    if (!opt.wipeoff.half_cycle_correct) return;
    carrier_cyc += 0.5;  // the replica back on the signal's half cycle (RINEX L moves by −½)
    lock.rotate(0.5);
  }

  // The loops' update after an interval's discriminators: carrier (perr), C/N0 (on cn0_p), s_θ
  // (on cn0_p, folded to Re ≥ 0 when fold_lock: Costas), code (coherent on the E/P/L signed by code_sign, or non-coherent; none when
  // !code_update: the Doppler-aided rate only), then the loss-of-lock test.
  void finish_interval(double perr, cd cn0_p, bool fold_lock, double code_sign, bool code_update, double t_s) {
    const cd e = acc_code[kEarly], l = acc_code[kLate], pc = acc_code[kPrompt];
    doppler_hz = carrier_update(cn0_p, perr, t_s);
    update_cn0(cn0_p, t_s);
    // A relock jump in this interval: its prompt as if correlated with the moved replica.
    cd lock_p = pending_jump_cyc != 0.0 ? cn0_p * std::polar(1.0, -2.0 * M_PI * pending_jump_cyc) : cn0_p;
    pending_jump_cyc = 0.0;
    if (fold_lock && lock_p.real() < 0) lock_p = -lock_p;
    update_lock(lock_p);
    coherent = lock_stat && *lock_stat >= opt.coherent_lock_min;
    since_trauma_s = coherent ? since_trauma_s + t_s : 0.0;
    if (!code_update) {
      update_code_loop(0.0, t_s, coherent ? opt.dll_bw_hz : opt.dll_noncoherent_bw_hz);
    } else if (coherent) {
      const double bw = since_trauma_s < opt.dll_transient1_s   ? opt.dll_transient1_bw_hz
                        : since_trauma_s < opt.dll_transient2_s ? opt.dll_transient2_bw_hz
                                                                : opt.dll_bw_hz;
      const double s = code_sign;
      update_code_loop(dll_unit_chips * tracking::dll_coherent_chips(s * e.real(), s * l.real(), s * pc.real(), modulation),
                       t_s, bw);
    } else {
      update_code_loop(noncoherent_error_chips(e, l), t_s,
                       opt.dll_noncoherent_bw_hz);
    }
    acc = {};
    acc_code = {};
    acc_data_prompt = {};
    acc_own = {};
    acc_n = 0;
    const bool bad = (cn0 && *cn0 < opt.loss_cn0_dbhz) || (lock_stat && *lock_stat < opt.loss_lock_min);
    bad_s = bad ? bad_s + t_s : 0.0;
    // The aid bridges a blockage for aided_loss_after_s of open loop, not longer: on noise the
    // estimates flicker above the loss floors now and then (C/N0 of M2M4 on noise, a Costas s_θ
    // folded to Re ≥ 0 reads ≈ 0.7), each reset bad_s, and a channel open loop on its aid stayed
    // "tracking" through blockages of a minute (docs/receiver.md "The aided outage limit").
    outage_open_s = !aided_outage ? 0.0 : outage_open_s + (carrier_open_loop() ? t_s : 0.0);
    if (bad_s > loss_limit_s()) {
      lose(cn0 && *cn0 < opt.loss_cn0_dbhz ? LossReason::kLowCn0 : LossReason::kLowLockStatistic);
    } else if (outage_open_s > opt.aided_loss_after_s) {
      lose(LossReason::kOpenLoopOutage);
    }
  }

  // --- Data wipeoff (header: "Data wipeoff") ---------------------------------------------------

  bool wipeoff_path() const { return opt.wipeoff.enabled && pilot_comp < 0 && data_comp >= 0; }
  bool own_decisions_active() const {
    return opt.wipeoff.own_decisions && !costas() && data_comp >= 0 && periods_per_symbol == 1 && !pilot_only_loops;
  }
  int64_t symbol_offset(int64_t k) const {
    return ((k - *symbol_phase) % periods_per_symbol + periods_per_symbol) % periods_per_symbol;
  }

  // One code period in tracking on a data-only signal with wipeoff enabled.
  void wipeoff_period(const std::array<cd, 6>& out, double t_s) {
    const int dc = data_comp;
    const cd p = tap(out, dc, kPrompt);
    const int64_t k = code_epoch - 1;  // the period just correlated
    const bool sym_start = symbol_offset(k) == 0;
    const int64_t k0 = k - symbol_offset(k);
    while (!known.empty() && known.begin()->first < k0) known.erase(known.begin());
    const auto it = known.find(k0);
    const KnownSymbol* ks = it != known.end() ? &it->second : nullptr;
    if (sym_start && inverted && !ks) ++diag.symbols_missing;
    if (!inverted) vote_polarity(p, ks, k);
    const bool wipe = ks && inverted.has_value();
    if (acc_n > 0 && wipe != iv_wiped) wipeoff_interval(1);  // a symbol edge: the mode changes
    if (acc_n == 0) {
      iv_start = history.back().start;
      iv_wiped = wipe;
      iv_mode = wipe ? ks->mode : WipeoffMode::kNone;
      pieces.clear();
    }
    const double pol = inverted.value_or(false) ? -1.0 : 1.0;
    const double w = iv_wiped ? pol * ks->level : 1.0;
    for (int j : {kEarly, kPrompt, kLate}) {
      acc[static_cast<size_t>(j)] += w * tap(out, dc, j);
      acc_code[static_cast<size_t>(j)] += w * tap(out, dc, j);
    }
    if (!iv_wiped) acc_half[static_cast<size_t>(acc_n < interval_periods / 2 ? 0 : 1)] += p;
    if (iv_wiped) {
      if (sym_start || pieces.empty()) pieces.push_back({ks->level, cd{}, 0});
      pieces.back().sum += pol * p;
      ++pieces.back().n;
      if (lock_stat && *lock_stat > 0.5) {  // Im of the wiped prompt: noise when phase locked
        const double q2 = (w * p).imag() * (w * p).imag();
        ++noise_n;
        noise_var += (q2 - noise_var) / static_cast<double>(std::min<int64_t>(noise_n, kNoiseWindow));
      }
    }
    history.back().wipeoff = iv_mode;
    ++acc_n;
    iv_period_s = t_s;
    sym_acc += p.real();
    ++sym_n;
    if (at_symbol_end()) emit_symbol();
    const bool end = iv_wiped ? acc_n >= wiped_periods : (acc_n >= interval_periods || at_symbol_end());
    if (end) wipeoff_interval(0);
  }
  // Polarity from known symbols (ChannelOptions::Wipeoff::polarity_from_symbols; header). p: the
  // prompt of period k, ks: its known symbol (none: the symbol in progress does not vote).
  struct PolarityVote {
    double sym_sum = 0;     // level · Re P over the symbol in progress
    int sym_n = 0;          // its periods
    bool sym_ok = true;     // every period of it had its known symbol
    double sum = 0;         // over the voted symbols
    int64_t n = 0;          // their periods
    int64_t symbols = 0;
    double noise_var = 0;   // mean Im² per period while locked
    int64_t noise_n = 0;
    std::vector<double> sums;  // per voted symbol, for the disagreement count
  } pv;
  void vote_polarity(const cd& p, const KnownSymbol* ks, int64_t k) {
    if (!opt.wipeoff.polarity_from_symbols || state != ChannelState::kTracking) return;
    if (lock_stat && *lock_stat > 0.5) {
      ++pv.noise_n;
      pv.noise_var += (p.imag() * p.imag() - pv.noise_var) / static_cast<double>(std::min<int64_t>(pv.noise_n, kNoiseWindow));
    }
    if (symbol_offset(k) == 0) {
      pv.sym_sum = 0;
      pv.sym_n = 0;
      pv.sym_ok = true;
    }
    if (!ks) {
      pv.sym_ok = false;  // this symbol cannot vote
      return;
    }
    pv.sym_sum += ks->level * p.real();
    ++pv.sym_n;
    if (symbol_offset(k) != periods_per_symbol - 1 || !pv.sym_ok || pv.sym_n != periods_per_symbol) return;
    pv.sums.push_back(pv.sym_sum);
    pv.sum += pv.sym_sum;
    pv.n += periods_per_symbol;
    ++pv.symbols;
    ++diag.polarity_votes;
    const double t_s = static_cast<double>(pv.n) * period_s;
    if (t_s < opt.wipeoff.polarity_min_s || pv.noise_n < kNoiseMin) return;
    int64_t against = 0;
    for (double x : pv.sums) against += (x < 0) != (pv.sum < 0);
    const bool clear = std::abs(pv.sum) > opt.wipeoff.polarity_sigma * std::sqrt(pv.noise_var * static_cast<double>(pv.n));
    const bool few_against = static_cast<double>(against) <= opt.wipeoff.polarity_max_disagree * static_cast<double>(pv.symbols);
    if (few_against && clear) {
      inverted = pv.sum < 0;
      diag.polarity_from_symbols = true;
      return;
    }
    // Too many symbols against the sum (a half-cycle slip while voting, a grid or symbols off):
    // start over once the vote has run twice its minimum length.
    if ((!few_against && t_s >= 2.0 * opt.wipeoff.polarity_min_s) || pv.symbols > 1000) {
      const double nv = pv.noise_var;
      const int64_t nn = pv.noise_n;
      pv = PolarityVote{};
      pv.noise_var = nv;
      pv.noise_n = nn;
      ++diag.polarity_vote_restarts;
    }
  }
  static constexpr int64_t kNoiseWindow = 500;  // periods (EWMA length of the noise estimate)
  static constexpr int64_t kNoiseMin = 50;      // periods before the contradiction test applies

  // The piece contradicts its symbol: level · Re(σ_pol P) < −κ σ √n.
  bool contradicted(const Piece& pc) const {
    if (noise_n < kNoiseMin) return false;
    const double sigma = std::sqrt(noise_var * pc.n);
    return pc.level * pc.sum.real() < -opt.wipeoff.contradiction_sigma * sigma;
  }

  // newer: segments in the history after the interval's (the period that closed it early).
  void wipeoff_interval(size_t newer) {
    const double t_s = iv_period_s * acc_n;
    ++diag.intervals;
    cd p = acc[kPrompt];
    const cd wiped = p;  // Σ σ_pol · d_k · P_k: Re > 0 on the right half cycle
    const int n_iv = acc_n;
    const bool check = iv_wiped && opt.wipeoff.half_cycle_check && noise_n >= kNoiseMin;
    bool contra = false;
    if (iv_wiped) {
      for (const auto& pc : pieces)
        if (contradicted(pc)) {
          contra = true;
          ++diag.symbols_contradicted;
        }
      diag.symbols_wiped += static_cast<int64_t>(pieces.size());
    }
    // A change of interval length (SBAS: 10 ms wiped, 2 ms Costas): C/N0 and s_θ sums restart.
    if (last_iv_t_s > 0 && std::abs(t_s - last_iv_t_s) > 0.5 * period_s) {
      cn0_est = MomentsCn0(std::max(10, static_cast<int>(std::lround(0.2 / t_s))));
      lock = LockStat(opt.lock_intervals, opt.lock_sliding);
    }
    last_iv_t_s = t_s;
    if (iv_wiped && !contra) {
      ++diag.wiped_intervals;
      last_mode = iv_mode;
      finish_interval(tracking::pll_atan2_cyc(p), p, false, 1.0, true, t_s);
      if (check) check_half_cycle(wiped, n_iv, noise_var, false);
      acc_half = {};
      return;
    }
    const bool fl_check = !iv_wiped && acc_n == interval_periods;
    if (contra) {
      // Fall back to Costas on the receiver's own decisions; the wiped E/P/L are not used.
      p = {};
      for (const auto& pc : pieces) p += (pc.sum.real() < 0 ? -1.0 : 1.0) * pc.sum;
      ++diag.contradicted_intervals;
      for (size_t i = newer; i < newer + static_cast<size_t>(acc_n) && i < history.size(); ++i)
        history[history.size() - 1 - i].wipeoff = WipeoffMode::kNone;
    }
    if (inverted) ++diag.fallback_intervals;
    last_mode = WipeoffMode::kNone;
    const double s = p.real() < 0 ? -1.0 : 1.0;
    finish_interval(tracking::costas_atan_cyc(p), p, true, s, !contra, t_s);
    // A contradicted interval (Costas on own decisions holds π as well as 0) is evidence too.
    if (check) check_half_cycle(wiped, n_iv, noise_var, false);
    if (fl_check) check_false_lock(t_s);
    acc_half = {};
  }

  // --- Adaptive carrier loop and Doppler aid (ChannelOptions::carrier_*, set_doppler_aid) ------

  std::optional<tracking::AdaptiveCarrierLoop> carrier;  // engaged in tracking when adaptive or aided
  std::optional<DopplerAid> aid;
  tracking::CarrierTier tier = tracking::CarrierTier::kNominal;
  std::array<long, 3> tier_base{};  // tier counts of previous carrier loops of this channel

  tracking::CarrierPolicyOptions policy_options() const {
    tracking::CarrierPolicyOptions p;
    p.adaptive = opt.carrier_adaptive;
    p.tiers.nominal_bw_hz = opt.pll_bw_hz;
    p.tiers.reduced_bw_hz = opt.carrier_reduced_bw_hz;
    p.tiers.gamma1 = opt.carrier_gamma1;
    p.tiers.gamma0 = opt.carrier_gamma0;
    p.tiers.open_loop_relax_intervals = static_cast<std::size_t>(std::max(1, opt.carrier_open_loop_relax_intervals));
    p.hysteresis = opt.carrier_hysteresis;
    p.aid_step_gain = opt.carrier_aid_step_gain;
    if (!opt.carrier_adaptive) {  // the fixed loop (aided or not) uses the nominal tier only
      p.tiers = tracking::CarrierTierParams{};
      p.tiers.nominal_bw_hz = opt.pll_bw_hz;
      p.tiers.reduced_bw_hz = std::min(p.tiers.reduced_bw_hz, opt.pll_bw_hz);
      p.hysteresis = std::max(1.0, p.hysteresis);
    }
    p.amplitude_window = static_cast<std::size_t>(std::max(1, opt.carrier_amplitude_intervals));
    // About 1 s of intervals for the noise floor.
    p.noise_window = static_cast<std::size_t>(std::max(10L, std::lround(1.0 / (period_s * interval_periods))));
    return p;
  }
  // The aid at the centre of the interval that starts at the next segment.
  std::optional<double> aid_hz() const {
    if (!aid) return std::nullopt;
    const double n = static_cast<double>(seg_start) + 0.5 * interval_periods * period_slots / code_step_slots();
    if (n > aid->valid_until_sample) return std::nullopt;
    return aid->doppler_hz + aid->rate_hzps * (n - aid->sample) / fs();
  }
  // Takes the scalar loop's state over exactly (its update uses only the integrators).
  void start_carrier_policy() {
    if (carrier) {
      for (size_t i = 0; i < 3; ++i) tier_base[i] += carrier->tier_intervals()[i];
    }
    carrier.emplace(tracking::CarrierLoopOptions{tracking::LoopOrder::kThird, opt.pullin_fll_bw_hz}, policy_options());
    carrier->reset(pll.state().freq_state_hz, pll.state().rate_hzps);
  }
  double carrier_update(cd prompt, double perr, double t_s) {
    if (!carrier) return pll.update({perr, t_s, opt.pll_bw_hz, std::nullopt});
    tracking::CarrierPolicyInput in;
    in.prompt = prompt;
    in.phase_error_cyc = perr;
    in.interval_s = t_s;
    in.aid_hz = aid_hz();
    if (in.aid_hz) in.aid_rate_hzps = aid->rate_hzps;
    in.relock_jump = opt.carrier_relock_jump;
    const auto o = carrier->update(in);
    tier = o.tier;
    if (o.phase_jump_cyc) {
      carrier_cyc += *o.phase_jump_cyc;
      lock.rotate(*o.phase_jump_cyc);
      pending_jump_cyc = *o.phase_jump_cyc;
      ++diag.relock_jumps;
    }
    // The loss test's wait: the aided one from the first aided open-loop interval until the loop
    // is back in its nominal tier and phase locked (noise can lift the amplitude into the reduced
    // tier for a moment; after the outage C/N0 and s_θ need their windows to recover).
    if (o.tier == tracking::CarrierTier::kOpenLoop && in.aid_hz) aided_outage = true;
    const bool weak = (cn0 && *cn0 < opt.loss_cn0_dbhz) || (lock_stat && *lock_stat < opt.coherent_lock_min);
    if ((o.tier == tracking::CarrierTier::kNominal && !weak) || !in.aid_hz) aided_outage = false;
    return o.frequency_hz;
  }
  bool aided_outage = false;
  double outage_open_s = 0;     // open-loop time within the current aided outage (the loss test)
  double pending_jump_cyc = 0;  // the relock jump of this interval: its prompt is rotated with it for s_θ
  bool carrier_open_loop() const { return carrier && state == ChannelState::kTracking && tier == tracking::CarrierTier::kOpenLoop; }
  double loss_limit_s() const { return aided_outage ? opt.aided_loss_after_s : opt.loss_after_s; }

  void update_cn0(cd p, double t_s) {
    if (const auto c = cn0_est.push(p, t_s)) cn0 = *c + cn0_offset_db;
  }
  void update_lock(cd p) {
    if (const auto s = lock.push(p)) lock_stat = *s;
  }
};

TrackingChannel::TrackingChannel() = default;
TrackingChannel::~TrackingChannel() = default;

gnss::Result<std::unique_ptr<TrackingChannel>> TrackingChannel::create(const SignalSpec& spec, const Handover& h,
                                                                       const ChannelOptions& opt) {
  const std::string where = "channel " + spec.sat.to_string() + " " + spec.signal.code();
  if (spec.components.empty()) return gnss::Error{where, "signal has no components"};
  // At least one sample per slot (BOC(1,1) at 4 Msps: 1.96 samples per half chip, its main lobes
  // inside the band); the correlator's code step limit is 1.5 slots per sample.
  if (!(opt.sample_rate_hz >= spec.slot_rate_hz))
    return gnss::Error{where, "sample rate " + std::to_string(opt.sample_rate_hz) + " Hz is below one sample per slot (" +
                                  std::to_string(spec.slot_rate_hz) + " Hz needed)"};
  std::unique_ptr<TrackingChannel> ch(new TrackingChannel());
  ch->impl_ = std::make_unique<Impl>(opt);
  Impl& m = *ch->impl_;
  m.spec = spec;
  if (spec.signal.sys == gnss::System::Gps && spec.signal.band == '2' && spec.signal.attr == 'L') {
    // CL only (2L): the CM data component is correlated too, for pull-in and the CL phase search
    // and its symbols, but the code and carrier loops run on CL alone once it is synced. Segments
    // are CM periods (20 ms).
    auto cm = signal_spec(spec.sat, gnss::signals::kGpsL2CM);
    if (!cm) return cm.error();
    m.spec.code_period_s = cm->code_period_s;
    m.spec.components.push_back(cm->components.front());
    m.pilot_only_loops = true;
  }
  const SignalSpec& sp = m.spec;
  for (size_t i = 0; i < sp.components.size(); ++i) {
    m.tables.push_back(&m.spec.components[i].table);
    if (sp.components[i].kind == Component::kData && m.data_comp < 0) m.data_comp = static_cast<int>(i);
    if (sp.components[i].kind == Component::kPilot && m.pilot_comp < 0) m.pilot_comp = static_cast<int>(i);
  }
  m.period_slots = static_cast<double>(sp.primary_period_slots());
  m.longest_slots = static_cast<double>(sp.longest_table_slots());
  m.period_s = sp.code_period_s;
  const bool boc = spec.signal.sys == gnss::System::Galileo;
  m.modulation = boc ? tracking::Modulation::kBoc11 : tracking::Modulation::kBpsk;
  const bool l2c = spec.signal.sys == gnss::System::Gps && spec.signal.band == '2';
  m.dll_unit_chips = l2c ? 1.0 / spec.slots_per_chip : 1.0;
  m.spacing_chips = (boc ? opt.boc_spacing_chips : opt.early_late_spacing_chips) * m.dll_unit_chips;
  const double half_slots = m.spacing_chips / 2.0 * spec.slots_per_chip;
  m.taps_slots = {half_slots, 0.0, -half_slots};
  if (m.data_comp >= 0) {
    const double sym = *sp.components[static_cast<size_t>(m.data_comp)].symbol_period_s;
    m.periods_per_symbol = std::max(1, static_cast<int>(std::lround(sym / sp.code_period_s)));
  }
  if (m.periods_per_symbol > 1) m.bit_sync.emplace(m.periods_per_symbol);
  if (h.symbol_phase && m.periods_per_symbol > 1)  // known from a predicted transmit time: no bit sync
    m.symbol_phase = (*h.symbol_phase % m.periods_per_symbol + m.periods_per_symbol) % m.periods_per_symbol;
  if (m.pilot_comp >= 0) {
    const auto& pt = sp.components[static_cast<size_t>(m.pilot_comp)].table.slots;
    const long p = sp.primary_period_slots();
    m.pilot_periods = static_cast<int>(static_cast<long>(pt.size()) / p);
    if (m.pilot_periods > 1) {
      if (m.data_comp < 0)
        return gnss::Error{where, "a pilot-only signal with a table longer than one code period needs its data "
                                  "component for pull-in"};
      m.pilot_synced = false;
      // A ± per-period product of one primary code (a secondary code), or a long code?
      long s0 = 0;
      while (s0 < p && pt[static_cast<size_t>(s0)] == 0) ++s0;
      std::vector<int8_t> sec(static_cast<size_t>(m.pilot_periods));
      bool product = s0 < p;
      for (int j = 0; j < m.pilot_periods && product; ++j) {
        const int8_t c = static_cast<int8_t>(pt[static_cast<size_t>(j * p + s0)] * pt[static_cast<size_t>(s0)]);
        sec[static_cast<size_t>(j)] = c;
        for (long k = 0; k < p && product; ++k)
          product = pt[static_cast<size_t>(j * p + k)] == c * pt[static_cast<size_t>(k)];
      }
      if (product) m.pilot_secondary = std::move(sec);
      m.cand_power.assign(static_cast<size_t>(m.pilot_periods), 0.0);
      m.cand_last.assign(static_cast<size_t>(m.pilot_periods), cd{});
    }
  }
  m.cn0_offset_db = -10.0 * std::log10(sp.components[static_cast<size_t>(m.carrier_comp())].power_share);
  // Accumulation interval: whole periods, within one symbol for a data-only signal.
  int k = std::max(1, static_cast<int>(std::lround(opt.accumulation_s / sp.code_period_s)));
  if (m.pilot_comp < 0) {
    k = std::min(k, m.periods_per_symbol);
    while (m.periods_per_symbol % k != 0) --k;
  }
  m.interval_periods = k;
  m.wiped_periods = std::max(1, static_cast<int>(std::lround(opt.accumulation_s / sp.code_period_s)));

  if (const auto st = tracking::validate(m.policy_options()); !st.ok())
    return gnss::Error{where, "carrier " + st.error().where + ": " + st.error().what};
  m.cn0_est = MomentsCn0(std::max(10, static_cast<int>(std::lround(0.05 / sp.code_period_s))));
  // Hand-over: the first segment starts at the first whole sample after the code epoch.
  m.seg_start = static_cast<int64_t>(std::ceil(h.code_epoch_sample));
  m.doppler_hz = h.doppler_hz;
  m.code_rate_chips_per_s = spec.chip_rate_hz * (1.0 + h.doppler_hz / spec.carrier_hz);
  m.code_phase_slots = (static_cast<double>(m.seg_start) - h.code_epoch_sample) * m.code_step_slots();
  m.pll.reset(h.doppler_hz);
  m.dll = tracking::CodeLoopFilter(tracking::CodeLoopOptions{spec.chip_rate_hz, spec.carrier_hz});
  return ch;
}

const SignalSpec& TrackingChannel::spec() const { return impl_->spec; }
ChannelState TrackingChannel::state() const { return impl_->state; }
LossReason TrackingChannel::loss_reason() const { return impl_->loss; }
int64_t TrackingChannel::next_sample() const { return impl_->seg_start; }
std::optional<double> TrackingChannel::cn0_dbhz() const { return impl_->cn0; }
std::optional<double> TrackingChannel::lock_stat() const { return impl_->lock_stat; }
double TrackingChannel::doppler_hz() const { return impl_->doppler_hz; }
const ChannelDiagnostics& TrackingChannel::diagnostics() const { return impl_->diag; }

void TrackingChannel::advance(const SampleWindow& w) {
  while (impl_->state != ChannelState::kLost && impl_->run_segment(w)) {
  }
}

std::optional<ChannelSnapshot> TrackingChannel::snapshot_at(double n) const {
  const Impl& m = *impl_;
  // The completed segments first, then the segment in progress (its NCO is known: next_record).
  // At a segment boundary the completed segment answers (as before the segment in progress did).
  const auto found = std::find_if(m.history.rbegin(), m.history.rend(),
                                  [&](const SegmentRecord& r) { return static_cast<double>(r.start) <= n; });
  std::optional<SegmentRecord> pending;
  const SegmentRecord* it = nullptr;
  if (found != m.history.rend() && n <= static_cast<double>(found->end)) {
    it = &*found;
  } else if (m.state != ChannelState::kLost && n >= static_cast<double>(m.seg_start) &&
             (m.history.empty() || n > static_cast<double>(m.history.back().end))) {
    pending = m.next_record();
    if (n <= static_cast<double>(pending->end)) it = &*pending;
  }
  if (!it) return std::nullopt;
  const double dn = n - static_cast<double>(it->start);
  ChannelSnapshot s;
  s.code_epoch = it->code_epoch;
  double p = it->code_phase_slots + dn * it->code_step_slots;
  if (p >= m.period_slots) {
    p -= m.period_slots;
    ++s.code_epoch;
  }
  s.code_phase_chips = p / m.spec.slots_per_chip;
  // RINEX sign: L grows with range, so it is minus the replica's accumulated Doppler phase.
  // A pilot-locked channel has no half-cycle ambiguity: telemetry's polarity is the data's own.
  const bool half = m.costas() && m.inverted.value_or(false);
  s.carrier_phase_cyc = -(it->carrier_cyc + dn * it->carrier_step_cyc) - (half ? 0.5 : 0.0);
  s.doppler_hz = it->doppler_hz;
  s.cn0_dbhz = m.cn0;
  s.lock_stat = m.lock_stat;
  s.coherent_code = m.coherent;
  s.half_cycle_resolved = !m.costas() || m.inverted.has_value();
  s.half_cycle_added = half;
  s.wipeoff = it->wipeoff;
  s.state = m.state;
  s.half_cycle_detections = it->half_cycle_detections;
  return s;
}

std::optional<int64_t> TrackingChannel::code_epoch_starting_at(int64_t sample) const {
  for (const auto& [start, epoch] : impl_->symbol_starts)
    if (start == sample) return epoch;
  for (const auto& r : impl_->history)
    if (r.start == sample) return r.code_epoch;
  return std::nullopt;
}

std::optional<double> TrackingChannel::last_symbol_edge_sample() const {
  const Impl& m = *impl_;
  if (m.state != ChannelState::kTracking || !m.symbol_phase) return std::nullopt;
  for (auto it = m.history.rbegin(); it != m.history.rend(); ++it) {
    const int64_t r = ((it->code_epoch - *m.symbol_phase) % m.periods_per_symbol + m.periods_per_symbol) % m.periods_per_symbol;
    if (r == 0) return static_cast<double>(it->start) - it->code_phase_slots / it->code_step_slots;
  }
  return std::nullopt;
}

bool TrackingChannel::pilot_synced() const { return impl_->pilot_synced; }

std::vector<ChannelSymbol> TrackingChannel::take_symbols() { return std::exchange(impl_->symbols, {}); }

void TrackingChannel::set_polarity(bool inverted) {
  if (impl_->inverted != inverted) impl_->hc_g = 0;  // the half cycle re-resolved: the evidence restarts
  impl_->inverted = inverted;
}
std::optional<bool> TrackingChannel::polarity() const { return impl_->inverted; }

// --- Data wipeoff ---------------------------------------------------------------------------

void TrackingChannel::push_known_symbol(const KnownSymbol& s) {
  Impl& m = *impl_;
  if (s.code_epoch < m.code_epoch || (s.level != 1 && s.level != -1)) return;
  m.known[s.code_epoch] = s;
}

bool TrackingChannel::has_known_symbol(int64_t code_epoch) const { return impl_->known.count(code_epoch) > 0; }

std::optional<SymbolGrid> TrackingChannel::symbol_grid() const {
  const Impl& m = *impl_;
  if (!m.symbol_phase) return std::nullopt;
  return SymbolGrid{((*m.symbol_phase % m.periods_per_symbol) + m.periods_per_symbol) % m.periods_per_symbol,
                    m.periods_per_symbol};
}

int64_t TrackingChannel::next_code_epoch() const { return impl_->code_epoch; }

double TrackingChannel::period_samples() const { return impl_->period_slots / impl_->code_step_slots(); }

void TrackingChannel::advance_until(const SampleWindow& w, int64_t end_sample) {
  impl_->end_limit = end_sample;
  advance(w);
  impl_->end_limit = std::numeric_limits<int64_t>::max();
}

WipeoffMode TrackingChannel::wipeoff_mode() const { return impl_->last_mode; }

int64_t TrackingChannel::measurable_until_sample() const {
  const Impl& m = *impl_;
  if (m.state == ChannelState::kTracking && m.wipeoff_path()) return settled_sample();
  return m.next_record().end;
}

int64_t TrackingChannel::settled_sample() const {
  const Impl& m = *impl_;
  return m.state == ChannelState::kTracking && m.wipeoff_path() && m.acc_n > 0 ? m.iv_start : m.seg_start;
}

// --- Adaptive carrier loop and Doppler aid ----------------------------------------------------

void TrackingChannel::set_doppler_aid(const DopplerAid& aid) {
  Impl& m = *impl_;
  m.aid = aid;
  if (!m.carrier && m.state == ChannelState::kTracking) m.start_carrier_policy();
}

void TrackingChannel::clear_doppler_aid() { impl_->aid.reset(); }

bool TrackingChannel::doppler_aided() const { return impl_->aid_hz().has_value(); }

tracking::CarrierTier TrackingChannel::carrier_tier() const { return impl_->tier; }

double TrackingChannel::locked_s() const {
  return impl_->state == ChannelState::kTracking && !impl_->aided_outage ? impl_->since_trauma_s : 0.0;
}

std::array<long, 3> TrackingChannel::carrier_tier_intervals() const {
  const Impl& m = *impl_;
  std::array<long, 3> n = m.tier_base;
  if (m.carrier)
    for (size_t i = 0; i < 3; ++i) n[i] += m.carrier->tier_intervals()[i];
  return n;
}

}  // namespace ldrn::sdr
