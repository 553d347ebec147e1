#include "common/sdr/receiver/receiver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <variant>

#include <Eigen/Dense>

#include "common/gnss/constants.hpp"
#include "common/nav/geometry.hpp"
#include "common/sdr/acquisition.hpp"
#include "common/sdr/receiver/observables.hpp"
#include "common/sdr/sample_window.hpp"
#include "common/sdr/replica.hpp"
#include "common/sdr/stream_clock.hpp"
#include "common/sdr/telemetry/cnav_decoder.hpp"
#include "common/sdr/telemetry/inav_decoder.hpp"
#include "common/sdr/telemetry/lnav_decoder.hpp"
#include "common/sdr/telemetry/sbas_decoder.hpp"

namespace ldrn::sdr {

namespace {

constexpr double kRetention_s = 0.25;      // samples kept per band (acquisition + channel start-up)
constexpr double kNominalTravel_s = 0.075;  // GPS/Galileo signal travel time used before any clock fix
constexpr int kUnlistedRetryFactor = 10;   // cold searches of PRNs absent from a covering nav store
constexpr double kMaxRetry_s = 32.0;        // longest wait between two searches of a signal
constexpr double kGeoTravel_s = 0.125;      // SBAS GEO (36000-41000 km): sbas_message_time needs < 1.5 s
constexpr size_t kSbasSymbolsKept = 1u << 16;  // untaken SBAS symbol decisions kept (about 2 min of 4 GEOs)

// The telemetry decoder of one (satellite, signal), kept across re-acquisitions.
using Decoder = std::variant<telemetry::LnavDecoder, telemetry::InavDecoder, telemetry::SbasDecoder,
                             telemetry::CnavDecoder>;

// What a decoded frame tells the channel: the data polarity and the transmit time of a symbol.
struct FrameEvent {
  bool inverted = false;
  int64_t sample = 0;                 // first sample of the dated symbol
  std::optional<int> tow_s;           // its transmit time, s of week (week resolved by the receiver)
  std::optional<int> week;            // the frame's own week, when it has one
};

bool is_gps_l2c(const gnss::Signal& s) { return s.sys == gnss::System::Gps && s.band == '2'; }

std::vector<int> prns_of(gnss::System sys) {
  std::vector<int> v;
  switch (sys) {
    case gnss::System::Gps:
      for (int p = 1; p <= 32; ++p) v.push_back(p);
      break;
    case gnss::System::Galileo:
      for (int p = 1; p <= 36; ++p) v.push_back(p);
      break;
    case gnss::System::Sbas:
      for (int p = 120; p <= 158; ++p) v.push_back(p);
      break;
    default:
      break;
  }
  return v;
}

gnss::GpsTime wall_clock_gps() {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const double unix_s = std::chrono::duration<double>(now).count();
  // GPS epoch 1980-01-06 is 315964800 s after the Unix epoch; leap seconds are irrelevant here
  // (the value only resolves the 10-bit LNAV week).
  return gnss::GpsTime::from_seconds(static_cast<int64_t>(unix_s) - 315964800, 0.0);
}

gnss::Wipeoff to_gnss(WipeoffMode m) {
  switch (m) {
    case WipeoffMode::kNone: return gnss::Wipeoff::kNone;
    case WipeoffMode::kPredicted: return gnss::Wipeoff::kPredicted;
    case WipeoffMode::kObserved: return gnss::Wipeoff::kObserved;
    case WipeoffMode::kOwnDecisions: return gnss::Wipeoff::kOwnDecisions;
  }
  return gnss::Wipeoff::kNone;
}

struct Candidate {
  gnss::SatId sat;
  gnss::Signal signal;
  int64_t next_try_sample = 0;
  std::optional<double> doppler_hint_hz;
  bool unlisted_deferred = false;  // deferred once as a PRN the nav store does not list
  int failures = 0;                // consecutive searches below threshold (the retry interval doubles)
  std::optional<int64_t> hot_until_sample;  // ReacquisitionOptions: hot searches until this sample
  int64_t hot_since_sample = 0;             // ... since this one (the loss)
};

struct Slot {
  std::unique_ptr<TrackingChannel> ch;
  std::optional<TransmitAnchor> anchor;
  uint8_t pending_lli = 1;  // the first epoch of a channel is a new lock
  std::optional<bool> last_polarity;
  bool anchor_from_other_band = false;  // anchor_from_other_band(): until the signal's own telemetry dates it
  bool anchor_assisted = false;         // assisted_anchor(): until the signal's own telemetry dates it
  std::set<std::string> refusals;       // assisted-anchor refusal reasons already counted for this channel
  bool published_unresolved = false;    // an epoch carried its phase with the half cycle unresolved
  bool symbol_polarity_counted = false;
  ChannelDiagnostics wipeoff_seen;      // the channel's wipeoff counts already summed into the receiver's
  int64_t half_cycle_detections_published = 0;  // the channel's half-cycle detections at its last measured epoch
  int64_t serial = 0;                   // the receiver's count of channels started before this one
  // Costas false locks the channel corrected (ChannelDiagnostics::false_locks) already counted,
  // and the sample from which the next epoch carries loss of lock for the last one.
  int64_t false_locks_seen = 0;
  std::optional<int64_t> false_lock_lli_from;
  // Hot re-acquisition (ReacquisitionOptions): the channel was started by a hot search and its
  // Doppler is still checked against the prediction; from which sample it tracks; released as a
  // false lock.
  bool hot_check = false;
  std::optional<int64_t> tracking_from_sample;
  bool rejected = false;
  // The Doppler watch (ReacquisitionOptions::doppler_watch_s): the last sample checked, and since
  // which sample the Doppler has been off the prediction.
  std::optional<int64_t> watch_checked_sample, watch_off_since;
};

// Where a hot search (ReacquisitionOptions) puts the new channel.
struct HotStart {
  std::optional<int64_t> symbol_phase;
  double pullin_min_s = 0;
};

// A sliced search in progress (Shedding::search_slice_points).
struct PendingSearch {
  gnss::SatId sat;
  gnss::Signal signal;
  Acquirer acq;
  int64_t n0 = 0;   // first sample searched
  int64_t end = 0;  // window end when it began
  double retry_factor = 1.0;  // conclude()'s wait factor (AcquisitionPolicy::cold_retry_cost_scaled)
};

struct Band {
  BandConfig cfg;
  std::optional<PendingSearch> pending;
  SampleWindow window{0};
  std::vector<Slot> slots;
  std::vector<Candidate> candidates;
  std::vector<gnss::Signal> signals;
  // One Acquirer per hot-searched signal (ReacquisitionOptions): its window moves with the
  // prediction (Acquirer::set_doppler_window), its replica FFT and buffers are made once.
  std::map<std::pair<gnss::SatId, gnss::Signal>, Acquirer> hot_acquirers;
};

}  // namespace

double predicted_code_phase_samples(const gnss::GpsTime& t_tx, double code_period_s, double sample_rate_hz, double period_samples) {
  const double into_s = t_tx - t_tx.rounded(code_period_s);  // [−T/2, T/2]
  const double to_next_s = into_s <= 0.0 ? -into_s : code_period_s - into_s;
  const double k = std::fmod(to_next_s * sample_rate_hz, period_samples);
  return k < 0.0 ? k + period_samples : k;
}

double code_phase_offset_samples(double found_samples, double predicted_samples, double period_samples) {
  double d = found_samples - predicted_samples;
  d -= period_samples * std::round(d / period_samples);
  return std::abs(d);
}

int narrow_periods(const ReacquisitionOptions& ro, int noncoherent, double code_period_s) {
  const int wanted = std::max(noncoherent, static_cast<int>(std::lround(ro.narrow_integration_s / code_period_s)));
  // The band keeps kRetention_s of samples: a search must fit in 0.2 s of them.
  const int fits = std::max(1, static_cast<int>(std::floor(0.2 / code_period_s + 1e-9)));
  return std::max(1, std::min({wanted, ro.narrow_max_periods, fits}));
}

struct Receiver::Impl {
  // --- push profile (Receiver::set_profile_clock) --------------------------------------------
  std::function<double()> prof_clock;
  PushProfile prof;
  PushPhase prof_phase = PushPhase::kOther;
  double prof_mark = 0;
  // Time since the last mark goes to the current phase; then `p` is current.
  void phase_to(PushPhase p) {
    if (!prof_clock) return;
    const double t = prof_clock();
    prof.phase_s[static_cast<size_t>(prof_phase)] += t - prof_mark;
    prof_mark = t;
    prof_phase = p;
  }
  struct PhaseScope {
    Impl& m;
    PushPhase prev;
    PhaseScope(Impl& im, PushPhase p) : m(im), prev(im.prof_phase) { m.phase_to(p); }
    ~PhaseScope() { m.phase_to(prev); }
    PhaseScope(const PhaseScope&) = delete;
    PhaseScope& operator=(const PhaseScope&) = delete;
  };

  ReceiverOptions opt;
  std::vector<Band> bands;
  nav::NavStore nav;
  std::map<std::pair<gnss::SatId, gnss::Signal>, Decoder> decoders;
  std::map<std::pair<gnss::SatId, gnss::Signal>, int64_t> lnav_sync_anchor;  // last time-assisted anchor reported
  std::vector<SbasSymbolDecision> sbas_symbols;
  std::vector<SbasCorrectedSymbols> sbas_corrected;
  // Per SBAS satellite since its decoder's last reset: (first symbol index, GPS second) of the
  // last dated message (SbasSymbolDecision::t_transmit).
  std::map<gnss::SatId, std::pair<int64_t, gnss::GpsTime>> sbas_dating;
  std::optional<StreamClock> clock;  // receiver time of band 0's sample index (bands are aligned)
  std::optional<gnss::Vec3> spp_position;  // last single-point position (no known position)
  std::optional<double> spp_sample;          // band-0 sample index of that fix
  std::optional<double> last_solution_sample;  // ... of the last epoch whose clock was solved
  bool clock_solved = false;
  std::optional<std::pair<double, gnss::GpsTime>> last_fix;  // (sample index, GPS time)
  double rate_error = 0.0;
  std::optional<gnss::GpsTime> next_epoch;
  std::vector<gnss::ObsEpoch> epochs;
  ReceiverDiagnostics diag;
  Shedding shedding;
  gnss::GpsTime week_reference = wall_clock_gps();
  const WipeoffSymbolSource* wipeoff_source = nullptr;

  double fs() const { return bands.front().cfg.sample_rate_hz; }

  std::optional<gnss::GpsTime> time_of(double n) const {
    if (!clock) return std::nullopt;
    const auto t = clock->time_of(n);
    if (!t) return std::nullopt;
    return t->t;
  }

  // --- acquisition ---------------------------------------------------------------------------

  // What the nav store, the known position and the receiver time say about a satellite now.
  enum class Visibility { kUnknown, kUnlisted, kBelowHorizon, kAbove };
  struct Prediction {
    Visibility vis = Visibility::kUnknown;
    std::optional<double> doppler_hz;
  };
  // The position acquisition predicts from: the known one; a rover's latest single-point fix
  // (AcquisitionPolicy::assist_from_own_fix), else its rough position.
  std::optional<gnss::Vec3> assist_position() const {
    if (opt.position_ecef_m) return opt.position_ecef_m;
    if (opt.acquisition.assist_from_own_fix && spp_position) return spp_position;
    return opt.approx_position_ecef_m;
  }

  Prediction predict(const gnss::SatId& sat, const gnss::Signal& sig, int64_t n) const {
    const auto pos = assist_position();
    if (!pos) return {};
    const auto t = time_of(static_cast<double>(n));
    if (!t) return {};
    if (!nav.select(sat, *t, true)) {
      // No record of this PRN while the store covers its system: not broadcasting (or not yet known).
      const auto sats = nav.satellites();
      const bool covered = std::any_of(sats.begin(), sats.end(), [&](const gnss::SatId& s) { return s.sys == sat.sys; });
      return {covered ? Visibility::kUnlisted : Visibility::kUnknown, std::nullopt};
    }
    const auto st0 = nav.sat_state(sat, *t - kNominalTravel_s);
    const auto st1 = nav.sat_state(sat, *t + 1.0 - kNominalTravel_s);
    if (!st0 || !st1) return {};
    const double r0 = gnss::range_sagnac_m(*pos, st0->r_ecef_m);
    const double r1 = gnss::range_sagnac_m(*pos, st1->r_ecef_m);
    const auto ae = gnss::az_el(*pos, st0->r_ecef_m);
    if (ae.el_rad < 0.0) return {Visibility::kBelowHorizon, std::nullopt};
    return {Visibility::kAbove, -(r1 - r0) / sig.wavelength_m()};
  }

  bool tracked(const Band& b, const gnss::SatId& sat, const gnss::Signal& sig) const {
    return std::any_of(b.slots.begin(), b.slots.end(), [&](const Slot& s) {
      return s.ch->spec().sat == sat && s.ch->spec().signal == sig;
    });
  }

  int channel_limit() const { return std::min(opt.max_channels_per_band, shedding.channel_cap.value_or(opt.max_channels_per_band)); }

  // Shedding: a channel released for load is searched again near its Doppler when the cap lifts.
  void apply_channel_cap(Band& b) {
    const auto cap = static_cast<size_t>(std::max(0, channel_limit()));
    if (b.slots.size() <= cap) return;
    std::stable_sort(b.slots.begin(), b.slots.end(), [](const Slot& x, const Slot& y) {
      return x.ch->cn0_dbhz().value_or(-1e9) > y.ch->cn0_dbhz().value_or(-1e9);
    });
    for (size_t i = cap; i < b.slots.size(); ++i) {
      const auto& spec = b.slots[i].ch->spec();
      for (auto& c : b.candidates)
        if (c.sat == spec.sat && c.signal == spec.signal) {
          c.next_try_sample = b.window.end_index();
          c.doppler_hint_hz = b.slots[i].ch->doppler_hz();
          c.failures = 0;
        }
      ++diag.shed_channels;
    }
    b.slots.erase(b.slots.begin() + static_cast<std::ptrdiff_t>(cap), b.slots.end());
  }

  // A search's outcome for its candidate: a channel when found, else the next try (the wait
  // doubles per consecutive failure, up to kMaxRetry_s).
  // retry_factor: the cold search's cost factor (AcquisitionPolicy::cold_retry_cost_scaled), else 1.
  void conclude(Band& b, Candidate& c, const std::optional<AcqResult>& r, int64_t n0, int64_t end, double retry_factor) {
    const bool found = r && r->peak_metric >= opt.acquisition.threshold;
    c.failures = found ? 0 : std::min(c.failures + 1, 16);
    const double wait_s =
        std::min(kMaxRetry_s, retry_factor * opt.acquisition.retry_s * std::ldexp(1.0, std::max(0, c.failures - 1)));
    c.next_try_sample = end + static_cast<int64_t>(wait_s * b.cfg.sample_rate_hz);
    c.unlisted_deferred = false;
    c.doppler_hint_hz.reset();
    if (found && static_cast<int>(b.slots.size()) < channel_limit())
      start_channel(b, c, static_cast<double>(n0) + r->code_phase_samples, r->doppler_hz);
  }

  // The next slice of the band's search in progress; concluded when its last bin is done.
  void continue_search(Band& b) {
    auto& p = *b.pending;
    const int bins = static_cast<int>(std::max<int64_t>(1, *shedding.search_slice_points / std::max<int64_t>(1, p.acq.points_per_bin())));
    ++diag.search_slices;
    std::optional<AcqResult> r;
    {
      PhaseScope ph(*this, PushPhase::kSearchSlice);
      r = p.acq.step_search(bins);
    }
    if (!r) return;
    auto c = std::find_if(b.candidates.begin(), b.candidates.end(), [&](const Candidate& x) { return x.sat == p.sat && x.signal == p.signal; });
    if (c != b.candidates.end() && !tracked(b, p.sat, p.signal)) {
      if (p.n0 < b.window.first_index()) {  // the channel could not start from its samples any more
        ++diag.searches_outlived;
        c->next_try_sample = b.window.end_index();
      } else {
        conclude(b, *c, r, p.n0, p.end, p.retry_factor);
      }
    }
    b.pending.reset();
  }

  void search(Band& b) {
    PhaseScope ph(*this, PushPhase::kSearchSetup);
    if (shedding.searches_paused) {
      ++diag.shed_search_rounds;
      return;
    }
    if (b.pending) {
      if (shedding.search_slice_points) return continue_search(b);
      b.pending.reset();  // slicing switched off: the search starts over whole
    }
    const int64_t end = b.window.end_index();
    if (opt.reacquisition.enabled) hot_searches(b, end);
    int budget = opt.acquisition.searches_per_block;
    for (auto& c : b.candidates) {
      if (static_cast<int>(b.slots.size()) >= channel_limit()) break;
      if (c.next_try_sample > end || tracked(b, c.sat, c.signal)) continue;
      if (hand_over_from_other_band(b, c)) continue;
      if (is_gps_l2c(c.signal) && l1ca_on_other_band(b)) continue;  // hand-over only (below)
      if (budget <= 0) break;
      AcqOptions ao;
      ao.sample_rate_hz = b.cfg.sample_rate_hz;
      ao.if_hz = c.signal.carrier_hz() - b.cfg.center_frequency_hz;
      ao.doppler_max_hz = opt.acquisition.doppler_max_hz;
      ao.doppler_step_hz = opt.acquisition.doppler_step_hz;
      ao.noncoherent = opt.acquisition.noncoherent;
      const auto retry = static_cast<int64_t>(opt.acquisition.retry_s * b.cfg.sample_rate_hz);
      std::optional<double> centre = c.doppler_hint_hz;
      if (!centre) {
        // Assisted: a satellite below the horizon is not searched; a PRN the covering nav store
        // does not list is searched cold kUnlistedRetryFactor times less often.
        const auto pred = predict(c.sat, c.signal, end);
        if (pred.vis == Visibility::kBelowHorizon) {
          c.next_try_sample = end + retry;
          continue;
        }
        if (pred.vis == Visibility::kUnlisted && !c.unlisted_deferred) {
          c.unlisted_deferred = true;
          c.next_try_sample = end + kUnlistedRetryFactor * retry;
          continue;
        }
        centre = pred.doppler_hz;
      }
      if (centre) {
        ao.doppler_center_hz = *centre;
        ao.doppler_max_hz = opt.acquisition.assisted_window_hz;
        // Coherent over one code period: in the narrow assisted window bins no wider than half
        // its inverse (E1 4 ms: 125 Hz; L2 CM 20 ms: 25 Hz). Cold searches keep the policy's step
        // (cost: a cold CM search at 25 Hz bins is 400 bins of 80000-point FFTs), so a cold CM
        // search finds only signals near a bin centre; L2C's usual path is the L1 hand-over.
        if (const auto spec = signal_spec(c.sat, c.signal))
          ao.doppler_step_hz = std::min(ao.doppler_step_hz, 0.5 / spec->code_period_s);
      }
      auto acq = Acquirer::create(c.sat, c.signal, ao);
      if (!acq) {
        c.next_try_sample = std::numeric_limits<int64_t>::max();  // no replica: never again
        continue;
      }
      const int64_t need = static_cast<int64_t>(acq->period_samples()) * ao.noncoherent;
      if (end - b.window.first_index() < need) return;  // not enough samples yet
      // A cold search's points per bin against a 1 ms single-component search's (C/A: 1).
      const double retry_factor =
          !centre && opt.acquisition.cold_retry_cost_scaled
              ? std::max(1.0, static_cast<double>(acq->points_per_bin()) /
                                  (1e-3 * b.cfg.sample_rate_hz * static_cast<double>(ao.noncoherent)))
              : 1.0;
      --budget;
      ++diag.searches;
      const int64_t n0 = end - need;
      const auto view = b.window.view(n0, end);
      std::vector<std::complex<float>> xf(view.size());
      std::transform(view.begin(), view.end(), xf.begin(), [](std::complex<int16_t> s) {
        return std::complex<float>(s.real(), s.imag());
      });
      if (shedding.search_slice_points) {
        if (!acq->begin_search(xf).ok()) {
          conclude(b, c, std::nullopt, n0, end, retry_factor);
          continue;
        }
        b.pending.emplace(PendingSearch{c.sat, c.signal, std::move(*acq), n0, end, retry_factor});
        continue_search(b);  // its first slice now; one search in progress per band
        break;
      }
      std::optional<AcqResult> r;
      {
        PhaseScope slice_ph(*this, PushPhase::kSearchSlice);
        if (auto whole = acq->search(xf)) r = *whole;
      }
      conclude(b, c, r, n0, end, retry_factor);
    }
    // Searched candidates go to the back of the list so every signal gets its turn.
    std::stable_partition(b.candidates.begin(), b.candidates.end(),
                          [&](const Candidate& c) { return c.next_try_sample <= end; });
  }

  // GPS L2C of a satellite whose L1 C/A is tracked with its bit edge known needs no search: the
  // CM code epoch (20 ms of satellite time) arrives with an L1 bit edge (20 ms GPS epochs; the
  // bands' sample indices are aligned), and the Doppler is L1's scaled by f_L2 / f_L1.
  bool hand_over_from_other_band(Band& b, Candidate& c) {
    if (!is_gps_l2c(c.signal)) return false;
    for (const auto& ob : bands) {
      if (&ob == &b) continue;
      for (const auto& o : ob.slots) {
        if (o.ch->spec().sat != c.sat || !(o.ch->spec().signal == gnss::signals::kGpsL1CA)) continue;
        // Hot re-acquisition (the rover): only from an L1 channel that has the signal now — not
        // one coasting open loop through the blockage, whose hand-over would time out in pull-in.
        if (opt.reacquisition.enabled && (o.ch->state() != ChannelState::kTracking || !(o.ch->locked_s() > 0.0) ||
                                          o.ch->carrier_tier() == tracking::CarrierTier::kOpenLoop))
          continue;
        const auto edge = o.ch->last_symbol_edge_sample();
        if (!edge || *edge < static_cast<double>(b.window.first_index())) continue;
        ++diag.cross_band_handovers;
        c.next_try_sample = b.window.end_index() + static_cast<int64_t>(opt.acquisition.retry_s * b.cfg.sample_rate_hz);
        start_channel(b, c, *edge, o.ch->doppler_hz() * c.signal.carrier_hz() / o.ch->spec().carrier_hz);
        return true;
      }
    }
    return false;
  }

  // With L1 C/A on another band, L2C waits for the hand-over from it instead of a CM search: at
  // 25 Hz bins (20 ms coherent) and 80000-point FFTs a CM search costs about 65 C/A searches.
  bool l1ca_on_other_band(const Band& b) const {
    return std::any_of(bands.begin(), bands.end(), [&](const Band& o) {
      return &o != &b && std::find(o.signals.begin(), o.signals.end(), gnss::signals::kGpsL1CA) != o.signals.end();
    });
  }

  // --- hot re-acquisition (ReacquisitionOptions; receiver.hpp has the equations) -----------

  // The line of sight and the satellite's motion for a receiver at pos at receiver time t.
  struct SatMotion {
    gnss::Vec3 u{0, 0, 0};         // unit vector receiver → satellite
    double v_sat_along_mps = 0;    // u · v_sat
    double clock_drift_mps = 0;    // c ḃ_sat
    gnss::GpsTime t_tx;            // predicted transmit time (satellite clock) of the signal arriving at t
    double el_rad = 0;
  };
  std::optional<SatMotion> sat_motion(const gnss::SatId& sat, const gnss::GpsTime& t, const gnss::Vec3& pos) const {
    double tau = sat.sys == gnss::System::Sbas ? kGeoTravel_s : kNominalTravel_s;
    std::optional<nav::SatState> st;
    for (int it = 0; it < 3; ++it) {
      st = nav.sat_state(sat, t - tau);
      if (!st) return std::nullopt;
      tau = gnss::range_sagnac_m(pos, st->r_ecef_m) / gnss::kSpeedOfLight_mps;
    }
    const gnss::Vec3 d = st->r_ecef_m - pos;
    const double r = d.norm();
    if (!(r > 0.0)) return std::nullopt;
    const gnss::Vec3 u = d / r;
    return SatMotion{u, u.dot(st->v_ecef_mps), gnss::kSpeedOfLight_mps * st->clock_drift_sps, t - tau + st->clock_s,
                     gnss::az_el(pos, st->r_ecef_m).el_rad};
  }

  // The receiver's velocity and clock drift from its steady channels' Dopplers, once per push.
  struct VelocityFix {
    gnss::Vec3 v_rx_mps{0, 0, 0};
    double clock_drift_mps = 0;  // c ḃ_rx
    double sigma_mps = 0;        // rms residual (at least 0.2 m/s)
    Eigen::Matrix4d cov_unit = Eigen::Matrix4d::Zero();  // (HᵀH)⁻¹
  };
  std::optional<std::optional<VelocityFix>> velocity_cache;  // reset by push()
  bool hot_fault_used = false;  // ReacquisitionOptions::fault_sat
  std::set<gnss::SatId> l2c_tracked;  // satellites whose L2C channel tracked before a loss

  // Without a fix now (too few steady channels: an urban canyon), the last one no older than
  // AssistedAnchorOptions::max_fix_age_s, its σ grown by kMaxAccel_mps2 per second of age.
  static constexpr double kMaxAccel_mps2 = 2.0;
  std::optional<std::pair<gnss::GpsTime, VelocityFix>> last_velocity;
  std::optional<VelocityFix> velocity_fix(const gnss::GpsTime& t, const gnss::Vec3& pos) {
    if (!velocity_cache) {
      velocity_cache.emplace(solve_velocity(t, pos));
      if (*velocity_cache) last_velocity = {t, **velocity_cache};
    }
    if (*velocity_cache) return *velocity_cache;
    if (!last_velocity) return std::nullopt;
    const double age = std::abs(t - last_velocity->first);
    if (age > opt.assisted_anchor.max_fix_age_s) return std::nullopt;
    VelocityFix f = last_velocity->second;
    f.sigma_mps += kMaxAccel_mps2 * age;
    return f;
  }

  std::optional<VelocityFix> solve_velocity(const gnss::GpsTime& t, const gnss::Vec3& pos) {
    struct Row {
      Eigen::Vector4d h;
      double y = 0;
    };
    std::vector<Row> rows;
    for (const auto& b : bands)
      for (const auto& s : b.slots) {
        const TrackingChannel& ch = *s.ch;
        if (s.hot_check || ch.state() != ChannelState::kTracking || ch.locked_s() < 1.0) continue;
        const auto ls = ch.lock_stat();
        const auto cn0 = ch.cn0_dbhz();
        if (!ls || *ls < opt.channel.coherent_lock_min || !cn0 || *cn0 < 30.0) continue;
        const auto m = sat_motion(ch.spec().sat, t, pos);
        if (!m) continue;
        const double lambda = ch.spec().signal.wavelength_m();
        rows.push_back({Eigen::Vector4d(-m->u.x(), -m->u.y(), -m->u.z(), 1.0),
                        -lambda * ch.doppler_hz() - m->v_sat_along_mps + m->clock_drift_mps});
      }
    for (;;) {
      if (rows.size() < 5) return std::nullopt;
      Eigen::Matrix4d n = Eigen::Matrix4d::Zero();
      Eigen::Vector4d g = Eigen::Vector4d::Zero();
      for (const auto& r : rows) {
        n += r.h * r.h.transpose();
        g += r.h * r.y;
      }
      const Eigen::FullPivLU<Eigen::Matrix4d> lu(n);
      if (!lu.isInvertible()) return std::nullopt;
      const Eigen::Vector4d x = lu.solve(g);
      size_t worst = 0;
      double worst_abs = -1, ss = 0;
      for (size_t i = 0; i < rows.size(); ++i) {
        const double e = rows[i].y - rows[i].h.dot(x);
        ss += e * e;
        if (std::abs(e) > worst_abs) {
          worst_abs = std::abs(e);
          worst = i;
        }
      }
      if (rows.size() >= 6 && worst_abs > 1.5) {  // a reflection's or a false lock's Doppler
        rows.erase(rows.begin() + static_cast<std::ptrdiff_t>(worst));
        continue;
      }
      VelocityFix f;
      f.v_rx_mps = x.head<3>();
      f.clock_drift_mps = x[3];
      f.sigma_mps = std::max(0.2, std::sqrt(ss / static_cast<double>(rows.size() - 4)));
      f.cov_unit = lu.inverse();
      ++diag.reacquisition.velocity_fixes;
      return f;
    }
  }

  struct HotPrediction {
    double doppler_hz = 0, sigma_hz = 0;
    gnss::GpsTime t_tx;  // of the signal arriving at the sample predicted for
    bool above = true;   // above the horizon
  };
  // What the receiver's solution says about a signal at band-0 sample n (nullopt: not enough to say).
  std::optional<HotPrediction> hot_predict(const gnss::SatId& sat, const gnss::Signal& sig, double n) {
    const auto t = time_of(n);
    if (!clock_solved || !t || !last_solution_sample || (n - *last_solution_sample) / fs() > opt.assisted_anchor.max_fix_age_s)
      return std::nullopt;
    const auto pos = assist_position(*t, n);
    if (!pos) return std::nullopt;
    const auto m = sat_motion(sat, *t, *pos);
    if (!m) return std::nullopt;
    HotPrediction p;
    p.t_tx = m->t_tx;
    p.above = m->el_rad >= 0.0;
    if (vector && vector->initialised())
      if (const auto d = vector->predict_doppler(sat, sig, *t)) {
        p.doppler_hz = d->doppler_hz;
        p.sigma_hz = std::max(1.0, d->sigma_hz);
        return p;
      }
    const auto vf = velocity_fix(*t, *pos);
    if (!vf) return std::nullopt;
    const double lambda = sig.wavelength_m();
    const Eigen::Vector4d h(-m->u.x(), -m->u.y(), -m->u.z(), 1.0);
    const double rate_mps = m->v_sat_along_mps - m->u.dot(vf->v_rx_mps) + vf->clock_drift_mps - m->clock_drift_mps;
    p.doppler_hz = -rate_mps / lambda;
    p.sigma_hz = std::max(1.0, vf->sigma_mps * std::sqrt(std::max(0.0, h.dot(vf->cov_unit * h))) / lambda);
    return p;
  }

  enum class HotOutcome { kSearched, kNotYet, kNoPrediction, kBelowHorizon };
  static constexpr double kMaxHotWindow_hz = 1000.0;  // a poor prediction widens the window to 3σ, up to this

  // One narrow search around the prediction (ReacquisitionOptions); a channel when found.
  HotOutcome hot_search(Band& b, Candidate& c, int64_t end) {
    const ReacquisitionOptions& ro = opt.reacquisition;
    const auto spec = signal_spec(c.sat, c.signal);
    if (!spec) return HotOutcome::kNoPrediction;
    const double fs_b = b.cfg.sample_rate_hz;
    const double t_code = spec->code_period_s;
    const bool narrow = ro.narrow_threshold > 0.0;
    const int periods = narrow ? narrow_periods(ro, opt.acquisition.noncoherent, t_code) : opt.acquisition.noncoherent;
    const int64_t need = static_cast<int64_t>(std::ceil(t_code * fs_b)) * periods;
    if (end - b.window.first_index() < need) return HotOutcome::kNotYet;
    const int64_t n0 = end - need;
    const auto p = hot_predict(c.sat, c.signal, static_cast<double>(n0));
    if (!p) return HotOutcome::kNoPrediction;
    if (!p->above) return HotOutcome::kBelowHorizon;
    AcqOptions ao;
    ao.sample_rate_hz = fs_b;
    ao.if_hz = c.signal.carrier_hz() - b.cfg.center_frequency_hz;
    ao.doppler_center_hz = p->doppler_hz;
    ao.doppler_max_hz = std::clamp(3.0 * p->sigma_hz, ro.window_hz, std::max(ro.window_hz, kMaxHotWindow_hz));
    ao.doppler_step_hz = std::min(opt.acquisition.doppler_step_hz, 0.5 / t_code);
    ao.noncoherent = periods;
    const auto key = std::make_pair(c.sat, c.signal);
    auto cached = b.hot_acquirers.find(key);
    if (cached == b.hot_acquirers.end()) {
      auto made = Acquirer::create(c.sat, c.signal, ao);
      if (!made) return HotOutcome::kNoPrediction;
      cached = b.hot_acquirers.emplace(key, std::move(*made)).first;
    } else if (!cached->second.set_doppler_window(ao.doppler_center_hz, ao.doppler_max_hz).ok() ||
               !cached->second.set_noncoherent(periods).ok()) {
      return HotOutcome::kNoPrediction;
    }
    Acquirer* acq = &cached->second;
    // Where the prediction puts the code: the next code epoch after n0 starts
    // (T − (t_tx(n0) mod T)) f_s samples later.
    const double period = static_cast<double>(acq->period_samples());
    const double predicted = predicted_code_phase_samples(p->t_tx, t_code, fs_b, period);
    const double half_window = ro.code_window_chips / spec->chip_rate_hz * fs_b;
    if (!acq->set_code_window(narrow ? std::optional<CodeWindow>(CodeWindow{predicted, half_window}) : std::nullopt).ok())
      return HotOutcome::kNoPrediction;
    const auto view = b.window.view(n0, end);
    std::vector<std::complex<float>> xf(view.size());
    std::transform(view.begin(), view.end(), xf.begin(), [](std::complex<int16_t> x) { return std::complex<float>(x.real(), x.imag()); });
    const auto r = acq->search(xf);
    ++diag.searches;
    ++diag.reacquisition.searches;
    if (narrow) ++diag.reacquisition.narrow_searches;
    const double since_s = static_cast<double>(end - c.hot_since_sample) / fs_b;
    const double retry_s = std::min(std::max(ro.retry_s, ro.retry_max_s), ro.retry_s + ro.retry_growth * since_s);
    c.next_try_sample = end + static_cast<int64_t>(std::llround(retry_s * fs_b));
    c.doppler_hint_hz.reset();
    if (!r) return HotOutcome::kSearched;
    if (narrow) {
      // The window's peak (in the window by construction); a stronger whole-grid peak passing
      // `threshold` elsewhere says the prediction is wrong (or a cross-correlation): not started.
      if (r->grid_peak_metric >= ro.threshold && r->grid_peak_metric > r->peak_metric) {
        ++diag.reacquisition.code_window_misses;
        return HotOutcome::kSearched;
      }
      if (r->peak_metric < ro.narrow_threshold) return HotOutcome::kSearched;
      if (r->grid_peak_metric < ro.threshold) ++diag.reacquisition.narrow_acquisitions;
    } else {
      if (r->peak_metric < ro.threshold) return HotOutcome::kSearched;
      if (code_phase_offset_samples(r->code_phase_samples, predicted, period) / fs_b * spec->chip_rate_hz > ro.code_window_chips) {
        ++diag.reacquisition.code_window_misses;
        return HotOutcome::kSearched;
      }
    }
    if (static_cast<int>(b.slots.size()) >= channel_limit()) return HotOutcome::kSearched;
    HotStart hs;
    hs.pullin_min_s = ro.pullin_min_s;
    // Symbol edges from the transmit time of the channel's first code epoch.
    int pps = 1;
    for (const auto& comp : spec->components)
      if (comp.kind == Component::kData && comp.symbol_period_s) {
        pps = std::max(1, static_cast<int>(std::lround(*comp.symbol_period_s / t_code)));
        break;
      }
    if (ro.predicted_symbol_edge && pps > 1) {
      const gnss::GpsTime t_k = (p->t_tx + r->code_phase_samples / fs_b).rounded(t_code);
      const auto k = static_cast<int64_t>(std::llround(t_k.tow_s() / t_code));
      const int64_t m = (k % pps + pps) % pps;  // the first epoch's place within its symbol
      hs.symbol_phase = (pps - m) % pps;
      ++diag.reacquisition.predicted_symbol_edges;
    }
    double f0 = r->doppler_hz;
    if (ro.predicted_doppler_handover && p->sigma_hz <= std::min(ao.doppler_step_hz / 4.0, ro.max_doppler_error_hz / 2.0) &&
        std::abs(p->doppler_hz - r->doppler_hz) <= ao.doppler_step_hz / 2.0 + 3.0 * p->sigma_hz) {
      f0 = p->doppler_hz;
      ++diag.reacquisition.predicted_dopplers;
    }
    if (ro.fault_sat == c.sat && !hot_fault_used) {
      f0 += ro.fault_doppler_offset_hz;
      hot_fault_used = true;
    }
    ++diag.reacquisition.acquisitions;
    start_channel(b, c, static_cast<double>(n0) + r->code_phase_samples, f0, &hs);
    return HotOutcome::kSearched;
  }

  // The hot searches due on a band, before the cold ones (their own budget of searches_per_block).
  void hot_searches(Band& b, int64_t end) {
    int budget = opt.acquisition.searches_per_block;
    for (auto& c : b.candidates) {
      if (!c.hot_until_sample) continue;
      if (static_cast<int>(b.slots.size()) >= channel_limit() || budget <= 0) break;
      if (c.next_try_sample > end || tracked(b, c.sat, c.signal)) continue;
      if (end > *c.hot_until_sample || (is_gps_l2c(c.signal) && l1ca_on_other_band(b))) {
        c.hot_until_sample.reset();  // the cold back-off from here (or L2C's hand-over)
        c.failures = 0;
        continue;
      }
      switch (hot_search(b, c, end)) {
        case HotOutcome::kSearched: --budget; break;
        case HotOutcome::kNotYet: return;
        case HotOutcome::kNoPrediction: ++diag.reacquisition.no_prediction; break;  // the cold search below, this time
        case HotOutcome::kBelowHorizon:
          c.next_try_sample = end + static_cast<int64_t>(opt.acquisition.retry_s * b.cfg.sample_rate_hz);
          break;
      }
    }
  }

  // A hot-started channel whose Doppler leaves the prediction in its first doppler_check_s of
  // tracking is a false lock: marked for release.
  void check_hot_channels(Band& b) {
    const ReacquisitionOptions& ro = opt.reacquisition;
    for (auto& s : b.slots) {
      if (s.ch->state() != ChannelState::kTracking) continue;
      if (!s.hot_check) {
        watch_channel(b, s);
        continue;
      }
      const int64_t n = s.ch->next_sample();
      if (!s.tracking_from_sample) s.tracking_from_sample = n;
      if (static_cast<double>(n - *s.tracking_from_sample) / b.cfg.sample_rate_hz >= ro.doppler_check_s) {  // 0: no check
        s.hot_check = false;
        continue;
      }
      const auto p = hot_predict(s.ch->spec().sat, s.ch->spec().signal, static_cast<double>(n - 1));
      if (!p || p->sigma_hz > ro.max_doppler_error_hz / 3.0) continue;
      if (std::abs(s.ch->doppler_hz() - p->doppler_hz) > ro.max_doppler_error_hz) {
        s.rejected = true;
        ++diag.reacquisition.doppler_rejections;
      }
    }
  }

  // The Doppler watch after the hot check's window (ReacquisitionOptions::doppler_watch_s), every
  // kWatchStep_s of the channel's samples.
  static constexpr double kWatchStep_s = 0.05;
  void watch_channel(const Band& b, Slot& s) {
    const ReacquisitionOptions& ro = opt.reacquisition;
    if (!(ro.doppler_watch_s > 0.0)) return;
    const int64_t n = s.ch->next_sample();
    const double fs_b = b.cfg.sample_rate_hz;
    if (s.watch_checked_sample && static_cast<double>(n - *s.watch_checked_sample) < kWatchStep_s * fs_b) return;
    s.watch_checked_sample = n;
    const auto p = hot_predict(s.ch->spec().sat, s.ch->spec().signal, static_cast<double>(n - 1));
    if (!p || p->sigma_hz > ro.max_doppler_error_hz / 3.0 || std::abs(s.ch->doppler_hz() - p->doppler_hz) <= ro.max_doppler_error_hz) {
      s.watch_off_since.reset();
      return;
    }
    if (!s.watch_off_since) s.watch_off_since = n;
    if (static_cast<double>(n - *s.watch_off_since) >= ro.doppler_watch_s * fs_b) {
      s.rejected = true;
      ++diag.reacquisition.doppler_watch_releases;
    }
  }

  void start_channel(Band& b, const Candidate& c, double code_epoch_sample, double doppler_hz,
                     const HotStart* hot = nullptr) {
    PhaseScope ph(*this, PushPhase::kChannelStart);
    auto spec = signal_spec(c.sat, c.signal);
    if (!spec) return;
    ChannelOptions co = opt.channel;
    if (hot) co.pullin_min_s = hot->pullin_min_s;
    co.wipeoff.enabled = wipeoff_active();
    co.wipeoff.own_decisions = opt.wipeoff.own_decisions;
    co.wipeoff.contradiction_sigma = opt.wipeoff.contradiction_sigma;
    co.wipeoff.polarity_from_symbols = opt.wipeoff.polarity_from_symbols;
    co.wipeoff.polarity_min_s = opt.wipeoff.polarity_min_s;
    co.wipeoff.half_cycle_check = opt.wipeoff.half_cycle_check;
    co.wipeoff.half_cycle_h = opt.wipeoff.half_cycle_h;
    co.wipeoff.half_cycle_correct = opt.wipeoff.half_cycle_correct;
    co.sample_rate_hz = b.cfg.sample_rate_hz;
    co.if_hz = c.signal.carrier_hz() - b.cfg.center_frequency_hz;
    auto ch = TrackingChannel::create(*spec, Handover{code_epoch_sample, doppler_hz, hot ? hot->symbol_phase : std::nullopt}, co);
    if (!ch) return;
    ++diag.acquisitions;
    Slot s;
    s.ch = std::move(ch.value());
    s.serial = diag.acquisitions - 1;
    s.hot_check = hot != nullptr;
    b.slots.push_back(std::move(s));
    const auto key = std::make_pair(c.sat, c.signal);
    auto it = decoders.find(key);
    if (it != decoders.end()) {
      std::visit([](auto& d) { d.reset_lost_lock(); }, it->second);
      sbas_dating.erase(c.sat);  // symbol indices restart
    } else if (auto d = make_decoder(c.sat, c.signal, code_epoch_sample)) {
      decoders.emplace(key, std::move(*d));
    }
  }

  std::optional<Decoder> make_decoder(const gnss::SatId& sat, const gnss::Signal& sig, double n) const {
    const gnss::GpsTime t_ref = time_of(n).value_or(week_reference);
    if (sat.sys == gnss::System::Gps && sig.band == '1') {
      telemetry::LnavDecoderOptions o;
      o.prn = sat.prn;
      o.week_reference = t_ref;
      Decoder d(std::in_place_type<telemetry::LnavDecoder>, o);
      std::get<telemetry::LnavDecoder>(d).set_time_hint([this, sat](int64_t k) { return predicted_transmit_tow(sat, k); });
      return d;
    }
    if (sat.sys == gnss::System::Galileo && sig.band == '1' && sig.attr != 'C') {
      telemetry::InavDecoderOptions o;
      o.prn = sat.prn;
      return Decoder(std::in_place_type<telemetry::InavDecoder>, o);
    }
    if (sat.sys == gnss::System::Sbas) {
      telemetry::SbasDecoderOptions o;
      o.prn = sat.prn;
      o.time_reference = t_ref;
      return Decoder(std::in_place_type<telemetry::SbasDecoder>, o);
    }
    if (is_gps_l2c(sig)) {  // 2S, 2X, and 2L (whose channel correlates CM for its symbols)
      telemetry::CnavDecoderOptions o;
      o.prn = sat.prn;
      return Decoder(std::in_place_type<telemetry::CnavDecoder>, o);
    }
    return std::nullopt;
  }

  // --- telemetry -----------------------------------------------------------------------------

  // The satellite-clock transmit time (s of week) of the signal arriving at sample n, predicted
  // from the solved receiver time, the known position and the ephemeris (LNAV time-assisted
  // sync); nullopt without all three. The position: the known one, else the last SPP fix (metres:
  // the travel time to 0.1 µs). Good to microseconds; the hint's tolerance is 10 ms.
  std::optional<double> predicted_transmit_tow(const gnss::SatId& sat, int64_t n) const {
    const std::optional<gnss::Vec3>& pos = opt.position_ecef_m ? opt.position_ecef_m : spp_position;
    if (!clock_solved || !pos) return std::nullopt;
    const auto t = time_of(static_cast<double>(n));
    if (!t) return std::nullopt;
    double tau = kNominalTravel_s;
    std::optional<nav::SatState> st;
    for (int it = 0; it < 2; ++it) {
      st = nav.sat_state(sat, *t - tau);
      if (!st) return std::nullopt;
      tau = gnss::range_sagnac_m(*pos, st->r_ecef_m) / gnss::kSpeedOfLight_mps;
    }
    return (*t - tau + st->clock_s).tow_s();
  }

  // One symbol into the signal's decoder: ephemerides into the nav store, and the frame event.
  std::optional<FrameEvent> decode(telemetry::LnavDecoder& dec, const Slot& s, const ChannelSymbol& sym) {
    const auto u = dec.push(sym.soft, sym.end_sample);
    if (u.ephemeris && dec.ephemeris()) add_ephemeris(*dec.ephemeris(), s);
    if (u.iono && dec.klobuchar()) nav.set_klobuchar(*dec.klobuchar());
    if (!u.frame) {
      // A time-assisted sync knows the TOW and polarity from the first TLM/HOW, a subframe
      // before its first frame completes: reported once per new anchor.
      const auto a = dec.sync().anchor();
      const auto inv = dec.sync().inverted();
      if (!a || !inv || dec.sync().diagnostics().syncs_time_assisted == 0) return std::nullopt;
      auto& last = lnav_sync_anchor[{s.ch->spec().sat, s.ch->spec().signal}];
      if (last == a->sample) return std::nullopt;
      last = a->sample;
      return FrameEvent{*inv, a->sample, a->tow_s, dec.week()};
    }
    const auto a = u.frame->anchor();
    return FrameEvent{u.frame->inverted, a.sample, a.tow_s, dec.week()};
  }
  std::optional<FrameEvent> decode(telemetry::InavDecoder& dec, const Slot& s, const ChannelSymbol& sym) {
    const auto u = dec.push(sym.soft, sym.end_sample);
    if (u.ephemeris && dec.ephemeris()) add_ephemeris(*dec.ephemeris(), s);
    if (!u.page) return std::nullopt;
    FrameEvent ev{u.page->inverted, u.page->start_sample, std::nullopt, u.page->week};
    if (const auto a = u.page->anchor()) ev.tow_s = a->tow_s;
    return ev;
  }
  std::optional<FrameEvent> decode(telemetry::SbasDecoder& dec, const Slot& s, const ChannelSymbol& sym) {
    const auto u = dec.push(sym.soft, sym.end_sample);
    const gnss::SatId& sat = s.ch->spec().sat;
    const std::optional<gnss::GpsTime> t_end = time_of(static_cast<double>(sym.end_sample));
    std::optional<gnss::GpsTime> t_msg;  // the GPS second the decoded message starts on
    if (u.message) {
      if (const auto t = time_of(static_cast<double>(u.message->frame.start_sample)))
        t_msg = telemetry::sbas_message_time(u.message->message.preamble_index, *t - kGeoTravel_s);
      if (t_msg) date_sbas(sat, u.message->frame.first_symbol, *t_msg);
    }
    if (sbas_symbols.size() >= kSbasSymbolsKept) {
      sbas_symbols.erase(sbas_symbols.begin(), sbas_symbols.begin() + static_cast<std::ptrdiff_t>(kSbasSymbolsKept / 4));
      diag.sbas_symbols_dropped += static_cast<int64_t>(kSbasSymbolsKept / 4);
    }
    std::optional<gnss::GpsTime> t_tx;
    if (const auto d = sbas_dating.find(sat); d != sbas_dating.end() && u.symbol.polarity_known)
      t_tx = d->second.second + sbas_symbols_s(u.symbol.index - d->second.first);
    sbas_symbols.push_back({sat, u.symbol.end_sample, t_end, u.symbol.soft, u.symbol.bit, u.symbol.polarity_known, t_tx});
    if (!u.message) return std::nullopt;
    ++diag.sbas_messages;
    const auto& fr = u.message->frame;
    if (sbas_corrected.size() >= kSbasSymbolsKept / 500) {
      sbas_corrected.erase(sbas_corrected.begin());  // untaken: the oldest goes
      ++diag.sbas_corrected_dropped;
    }
    if (t_msg && fr.reencoded_symbols)
      sbas_corrected.push_back({sat, *t_msg, *fr.reencoded_symbols, fr.start_sample,
                                fr.end_sample, u.symbol.end_sample});
    if (u.message->geo) {
      // MT9's t0 is a time of day, resolved by the decoder against its time reference (the
      // receiver's time at channel start, or the wall clock when that was unknown): re-resolved
      // here against the receiver's time of the message; without one the day is unknown.
      if (const auto t = time_of(static_cast<double>(fr.start_sample))) {
        nav::SbasGeoEph g = *u.message->geo;
        g.t0 = *t + std::remainder(g.t0 - *t, 86400.0);
        add_ephemeris(g, s);
      }
    }
    FrameEvent ev{fr.inverted, fr.start_sample, std::nullopt, std::nullopt};
    // Messages start on whole GPS seconds: the receiver's time of the first symbol, less the GEO
    // travel time, names the second (needs the receiver's time from another system's telemetry).
    if (t_msg) ev.tow_s = static_cast<int>(std::lround(t_msg->tow_s())) % 604800;
    return ev;
  }
  static double sbas_symbols_s(int64_t k) { return static_cast<double>(k) * telemetry::kSbasSymbolPeriod_s; }
  // A dated message of sat: (first symbol index, GPS second); counted when it moves the dating.
  void date_sbas(const gnss::SatId& sat, int64_t first_symbol, const gnss::GpsTime& t) {
    auto it = sbas_dating.find(sat);
    if (it != sbas_dating.end()) {
      const gnss::GpsTime predicted = it->second.second + sbas_symbols_s(first_symbol - it->second.first);
      if (std::fabs(predicted - t) > 1e-6) ++diag.sbas_dating_changes;
      it->second = {first_symbol, t};
    } else {
      sbas_dating.emplace(sat, std::make_pair(first_symbol, t));
    }
  }
  std::optional<FrameEvent> decode(telemetry::CnavDecoder& dec, const Slot& s, const ChannelSymbol& sym) {
    const auto u = dec.push(sym.soft, sym.end_sample);
    if (u.ephemeris && dec.ephemeris()) add_ephemeris(*dec.ephemeris(), s);
    if (!u.message) return std::nullopt;
    const auto a = u.message->anchor();
    return FrameEvent{u.message->frame.inverted, a.sample, a.tow_s, std::nullopt};
  }

  void add_ephemeris(nav::Ephemeris e, const Slot& s) {
    const auto& spec = s.ch->spec();
    std::visit([&](auto& x) { x.sat = spec.sat; }, e);
    ++diag.ephemerides_by_signal[spec.signal.to_string()];
    if (nav.add(e)) ++diag.ephemerides_decoded;
  }

  // A frame's polarity and transmit time into the slot: one path for every signal kind.
  void apply(Slot& s, const FrameEvent& ev) {
    if (s.last_polarity && *s.last_polarity != ev.inverted) s.pending_lli |= gnss::kLliLossOfLock;  // half-cycle slip (Costas)
    if (!s.last_polarity)
      if (const auto p = s.ch->polarity(); p && *p != ev.inverted) {  // the known symbols' vote was wrong
        s.pending_lli |= gnss::kLliLossOfLock;
        ++diag.symbol_polarity_mismatches;
      }
    s.last_polarity = ev.inverted;
    s.ch->set_polarity(ev.inverted);
    ++diag.frames_by_signal[s.ch->spec().signal.to_string()];
    if (!ev.tow_s) return;
    const auto k = s.ch->code_epoch_starting_at(ev.sample);
    if (!k) return;
    if (!clock) {
      // No time yet: the receiver time of the anchor is its transmit time plus a nominal travel time.
      const gnss::GpsTime t_tx = gnss::GpsTime::from_week_tow(ev.week.value_or(week_reference.week()), *ev.tow_s);
      clock = StreamClock::create(fs(), t_tx + kNominalTravel_s - static_cast<double>(ev.sample) / fs()).value();
    }
    const auto t_rx = time_of(static_cast<double>(ev.sample));
    if (!t_rx) return;
    // The week of the transmit time: the one that puts it within half a week of the receiver time.
    gnss::GpsTime t_tx = gnss::GpsTime::from_week_tow(t_rx->week(), *ev.tow_s);
    if (t_tx - *t_rx > 302400.0) t_tx = t_tx - 604800.0;
    if (*t_rx - t_tx > 302400.0) t_tx = t_tx + 604800.0;
    const TransmitAnchor a{*k, t_tx};
    if (s.anchor && (s.anchor_from_other_band || s.anchor_assisted)) {
      const auto snap = s.ch->snapshot_at(static_cast<double>(s.ch->next_sample()) - 1.0);
      if (snap) {
        const auto& spec = s.ch->spec();
        const double d = transmit_time(a, {snap->code_epoch, snap->code_phase_chips}, spec.code_period_s, spec.chip_rate_hz) -
                         transmit_time(*s.anchor, {snap->code_epoch, snap->code_phase_chips}, spec.code_period_s, spec.chip_rate_hz);
        if (s.anchor_assisted) {
          if (std::abs(d) > 1e-6) {
            // A wrong assisted transmit time: never silent. Counted, the arc is broken (LLI).
            ++diag.assisted_anchor_mismatches;
            s.pending_lli |= gnss::kLliLossOfLock;
          } else {
            ++diag.assisted_anchors_verified;
            diag.assisted_anchor_max_verified_error_s = std::max(diag.assisted_anchor_max_verified_error_s, std::abs(d));
          }
        } else if (std::abs(d) > 1e-6) {
          ++diag.cross_band_anchor_mismatches;
        }
      }
    }
    s.anchor = a;
    s.anchor_from_other_band = false;
    s.anchor_assisted = false;
  }

  void telemetry(Slot& s) {
    PhaseScope ph(*this, prof_phase == PushPhase::kCatchUp ? PushPhase::kCatchUp : PushPhase::kTelemetry);
    const auto& spec = s.ch->spec();
    const auto symbols = s.ch->take_symbols();
    auto it = decoders.find({spec.sat, spec.signal});
    if (it != decoders.end())
      for (const auto& sym : symbols)
        if (const auto ev = std::visit([&](auto& d) { return decode(d, s, sym); }, it->second)) apply(s, *ev);
    if (!s.anchor) anchor_from_other_band(s);
    if (!s.anchor) assisted_anchor(s);
    if (!s.symbol_polarity_counted && s.ch->diagnostics().polarity_from_symbols) {
      s.symbol_polarity_counted = true;
      ++diag.symbol_polarities;
    }
  }

  // --- the assisted anchor (AssistedAnchorOptions) -------------------------------------------

  // The receiver's position at band-0 sample n for the assisted anchor: the known one, else the
  // newest of the vector filter's state (moved by its velocity) and the last single-point fix, if
  // no older than max_fix_age_s.
  std::optional<gnss::Vec3> assist_position(const gnss::GpsTime& t, double n) const {
    if (opt.position_ecef_m) return opt.position_ecef_m;
    const double max_age = opt.assisted_anchor.max_fix_age_s;
    std::optional<gnss::Vec3> best;
    double best_age = max_age;
    if (vector && vector->initialised())
      if (const auto st = vector->state(); st && std::abs(t - st->t) <= max_age) {
        best = st->r_ecef_m + st->v_ecef_mps * (t - st->t);
        best_age = std::abs(t - st->t);
      }
    if (spp_position && spp_sample) {
      const double age = (n - *spp_sample) / fs();
      if (age <= max_age && (!best || age < best_age)) best = spp_position;
    }
    return best;
  }

  // Dates a tracking channel without a transmit time from the receiver's time, position and the
  // satellite's ephemeris (receiver.hpp: AssistedAnchorOptions, the equations and the bound).
  void assisted_anchor(Slot& s) {
    if (!opt.assisted_anchor.enabled || s.ch->state() != ChannelState::kTracking) return;
    const auto& spec = s.ch->spec();
    const auto refuse = [&](const char* why) {
      if (s.refusals.insert(why).second) ++diag.assisted_anchor_refusals[why];
    };
    const double n = static_cast<double>(s.ch->next_sample()) - 1.0;
    const auto t = time_of(n);
    if (!clock_solved || !t || !last_solution_sample || (n - *last_solution_sample) / fs() > opt.assisted_anchor.max_fix_age_s)
      return refuse("no_time");
    const auto pos = assist_position(*t, n);
    if (!pos) return refuse("no_position");
    const auto snap = s.ch->snapshot_at(n);
    if (!snap) return;
    double tau = spec.sat.sys == gnss::System::Sbas ? kGeoTravel_s : kNominalTravel_s;
    std::optional<nav::SatState> st;
    for (int it = 0; it < 3; ++it) {
      st = nav.sat_state(spec.sat, *t - tau);
      if (!st) return refuse("no_ephemeris");
      tau = gnss::range_sagnac_m(*pos, st->r_ecef_m) / gnss::kSpeedOfLight_mps;
    }
    const gnss::GpsTime t_start = *t - tau + st->clock_s - snap->code_phase_chips / spec.chip_rate_hz;
    const gnss::GpsTime t_k = t_start.rounded(spec.code_period_s);
    const double r = t_start - t_k;
    if (!(std::abs(r) <= opt.assisted_anchor.max_residual_s)) return refuse("residual");
    // The symbol grid of bit synchronisation must fall on the transmit-time grid.
    if (const auto grid = s.ch->symbol_grid(); grid && grid->periods_per_symbol > 1) {
      const int pps = grid->periods_per_symbol;
      const int64_t k = snap->code_epoch;
      const int64_t k_s = k + ((grid->phase - k) % pps + pps) % pps;
      const gnss::GpsTime t_s = t_k + static_cast<double>(k_s - k) * spec.code_period_s;
      if (std::abs(t_s - t_s.rounded(pps * spec.code_period_s)) > 1e-7) return refuse("symbol_grid");
    }
    const double fault_s = opt.assisted_anchor.fault_sat == spec.sat ? opt.assisted_anchor.fault_offset_s : 0.0;
    s.anchor = TransmitAnchor{snap->code_epoch, t_k + fault_s};
    s.anchor_assisted = true;
    ++diag.assisted_anchors;
    diag.assisted_anchor_max_residual_s = std::max(diag.assisted_anchor_max_residual_s, std::abs(r));
  }

  // A signal not dated by its own telemetry yet (L2C before its first CNAV messages, 24 s or
  // more) takes its transmit time from the same satellite's dated signal on another band: at a
  // sample n both channels cover, t_tx(n) of the dated one, less this one's code phase, rounded to
  // this signal's code period (code epochs are whole periods of satellite time), is the start of
  // its code epoch (ignoring the inter-frequency group delay and ionosphere, ns: far below a
  // period). Replaced by the signal's own telemetry when that dates it (mismatches counted).
  void anchor_from_other_band(Slot& s) {
    if (s.ch->state() != ChannelState::kTracking) return;
    const auto& spec = s.ch->spec();
    for (const auto& b : bands)
      for (const auto& o : b.slots) {
        if (&o == &s || !o.anchor || o.anchor_from_other_band || o.ch->spec().sat != spec.sat ||
            o.ch->state() != ChannelState::kTracking)
          continue;
        const double n = static_cast<double>(std::min(s.ch->next_sample(), o.ch->next_sample())) - 1.0;
        const auto so = o.ch->snapshot_at(n);
        const auto ss = s.ch->snapshot_at(n);
        if (!so || !ss) continue;
        const auto& os = o.ch->spec();
        const gnss::GpsTime t_tx = transmit_time(*o.anchor, {so->code_epoch, so->code_phase_chips}, os.code_period_s, os.chip_rate_hz);
        const gnss::GpsTime t0 = (t_tx - ss->code_phase_chips / spec.chip_rate_hz).rounded(spec.code_period_s);
        s.anchor = TransmitAnchor{ss->code_epoch, t0};
        s.anchor_from_other_band = true;
        ++diag.cross_band_anchors;
        return;
      }
  }

  // --- data wipeoff (WipeoffOptions) ---------------------------------------------------------

  bool wipeoff_active() const { return opt.wipeoff.enabled && wipeoff_source != nullptr; }
  static bool wipes_from_source(const gnss::Signal& s) {
    return s == gnss::signals::kGpsL1CA || s == gnss::signals::kSbasL1;
  }

  // One channel over the band's samples: as far as they go, or sbas_lag_s short of them (SBAS with
  // wipeoff), the known symbols of the periods it is about to integrate fed first.
  void advance_slot(Band& b, Slot& s) {
    PhaseScope ph(*this, prof_phase == PushPhase::kCatchUp ? PushPhase::kCatchUp : PushPhase::kTrack);
    if (!wipeoff_active()) {
      s.ch->advance(b.window);
      note_false_locks(s);
      sum_wipeoff_diagnostics(s);  // own decisions' pilot checks (counts only)
      return;
    }
    const bool lagged = s.ch->spec().sat.sys == gnss::System::Sbas;
    const int64_t limit =
        b.window.end_index() - (lagged ? static_cast<int64_t>(std::lround(opt.wipeoff.sbas_lag_s * b.cfg.sample_rate_hz)) : 0);
    feed_known_symbols(s, limit);
    s.ch->advance_until(b.window, limit);
    sum_wipeoff_diagnostics(s);
    note_false_locks(s);
  }

  // A Costas false lock the channel corrected (tracking/false_lock.hpp): counted, and the first
  // epoch at or after the correction carries loss of lock (the phase before it followed the
  // alias). The half cycle is unresolved in the channel until the next frame; that frame's
  // polarity is not compared with the one before the correction.
  void note_false_locks(Slot& s) {
    const ChannelDiagnostics& d = s.ch->diagnostics();
    if (d.false_locks == s.false_locks_seen) return;
    const int64_t n = d.false_locks - s.false_locks_seen;
    diag.false_locks += n;
    diag.false_locks_by_signal[s.ch->spec().sat.to_string() + ":" + s.ch->spec().signal.code()] += n;
    s.false_locks_seen = d.false_locks;
    s.false_lock_lli_from = d.last_false_lock_sample;
    s.last_polarity.reset();
  }

  // The source's symbols for the symbol starts from the channel's next code epoch to the one at
  // sample `limit` (and one period beyond), on the channel's grid, by transmit time.
  void feed_known_symbols(Slot& s, int64_t limit) {
    const auto& spec = s.ch->spec();
    // Asked once the channel is dated: by its telemetry (polarity known), or assisted (the
    // channel then decides the polarity from the known symbols before wiping them).
    if (!wipes_from_source(spec.signal) || !s.anchor || (!s.last_polarity && !s.anchor_assisted) ||
        s.ch->state() != ChannelState::kTracking)
      return;
    const auto grid = s.ch->symbol_grid();
    if (!grid) return;
    const int64_t k_next = s.ch->next_code_epoch();
    const double ahead = static_cast<double>(limit - s.ch->next_sample()) / s.ch->period_samples();
    if (ahead < 0) return;
    const int64_t k_last = k_next + static_cast<int64_t>(std::ceil(ahead)) + 1;
    const int pps = grid->periods_per_symbol;
    const double t_sym_s = pps * spec.code_period_s;
    int64_t k = k_next + ((grid->phase - k_next) % pps + pps) % pps;  // first symbol start at or after k_next
    for (; k <= k_last; k += pps) {
      if (s.ch->has_known_symbol(k)) continue;
      const gnss::GpsTime t = transmit_time(*s.anchor, {k, 0.0}, spec.code_period_s, spec.chip_rate_hz).rounded(t_sym_s);
      ++diag.wipeoff_queries;
      const auto sym = wipeoff_source->symbol_at(spec.sat, spec.signal, t);
      if (!sym) {
        ++diag.wipeoff_query_misses;
        continue;
      }
      s.ch->push_known_symbol({k, sym->bit ? -1 : 1, sym->mode});
    }
  }

  void sum_wipeoff_diagnostics(Slot& s) {
    const ChannelDiagnostics& d = s.ch->diagnostics();
    ChannelDiagnostics& o = s.wipeoff_seen;
    diag.wipeoff_wiped_intervals += d.wiped_intervals - o.wiped_intervals;
    diag.wipeoff_fallback_intervals += d.fallback_intervals - o.fallback_intervals;
    diag.wipeoff_symbols_missing += d.symbols_missing - o.symbols_missing;
    if (d.symbols_missing != o.symbols_missing)
      diag.wipeoff_symbols_missing_by_signal[s.ch->spec().signal.to_string()] += d.symbols_missing - o.symbols_missing;
    diag.wipeoff_symbols_contradicted += d.symbols_contradicted - o.symbols_contradicted;
    diag.wipeoff_contradicted_intervals += d.contradicted_intervals - o.contradicted_intervals;
    diag.half_cycle_checked_intervals += d.half_cycle_checked_intervals - o.half_cycle_checked_intervals;
    if (d.half_cycle_detections != o.half_cycle_detections) {
      const auto& spec = s.ch->spec();
      diag.half_cycle_detections_by_signal[spec.signal.to_string()] += d.half_cycle_detections - o.half_cycle_detections;
      diag.half_cycle_events.push_back({spec.sat.to_string() + " " + spec.signal.to_string(), d.last_half_cycle_delay_s,
                                        s.ch->cn0_dbhz().value_or(0.0)});
    }
    o = d;
  }

  // --- epochs --------------------------------------------------------------------------------

  gnss::ObsEpoch measure(const gnss::GpsTime& t_e, double n_e) {
    gnss::ObsEpoch e;
    e.time = t_e;
    for (auto& b : bands) {
      for (auto& s : b.slots) {
        if (!s.anchor || s.ch->state() != ChannelState::kTracking) continue;
        const auto snap = s.ch->snapshot_at(n_e);
        if (!snap) continue;
        const auto& spec = s.ch->spec();
        const gnss::GpsTime t_tx =
            transmit_time(*s.anchor, {snap->code_epoch, snap->code_phase_chips}, spec.code_period_s, spec.chip_rate_hz);
        const double rho = gnss::kSpeedOfLight_mps * (t_e - t_tx);
        if (!(rho > 0.0 && rho < 1.0e8)) continue;
        gnss::SignalObs o;
        o.sig = spec.signal;
        o.pseudorange_m = rho;
        o.carrier_cyc = snap->carrier_phase_cyc;
        o.doppler_hz = snap->doppler_hz;
        o.cn0_dbhz = snap->cn0_dbhz;
        // s_θ is filled for every tracking channel (docs/receiver.md "Observation flags"): a
        // channel leaves pull-in only with s_θ > 0.5, and nothing resets it in tracking.
        if (!snap->lock_stat) {
          ++diag.signals_without_lock_stat;
          continue;
        }
        o.lock_stat = snap->lock_stat;
        // A phase published with its half cycle unresolved that the resolution moved by half a
        // cycle: the arc is broken (LLI loss of lock at the first resolved epoch).
        if (!snap->half_cycle_resolved) {
          s.published_unresolved = true;
        } else if (s.published_unresolved) {
          if (snap->half_cycle_added) s.pending_lli |= gnss::kLliLossOfLock;
          s.published_unresolved = false;
        }
        if (s.false_lock_lli_from && n_e >= static_cast<double>(*s.false_lock_lli_from)) {
          s.pending_lli |= gnss::kLliLossOfLock;
          s.false_lock_lli_from.reset();
        }
        // A half-cycle detection of the channel (tracking_channel.hpp "Half-cycle check") between
        // this signal's previous epoch and this one: the phase moved by half a cycle (corrected) or
        // is known to be off by one — a phase discontinuity, so the arc is broken.
        if (snap->half_cycle_detections != s.half_cycle_detections_published) {
          s.pending_lli |= gnss::kLliLossOfLock;
          s.half_cycle_detections_published = snap->half_cycle_detections;
        }
        o.lli = static_cast<uint8_t>(s.pending_lli | (snap->half_cycle_resolved ? 0 : gnss::kLliHalfCycle));
        o.tracking = gnss::TrackingFlags{snap->coherent_code, to_gnss(snap->wipeoff)};
        if (wipeoff_active() || opt.wipeoff.own_decisions) ++diag.wipeoff_obs_by_mode[to_string(snap->wipeoff)];
        auto sit = std::find_if(e.sats.begin(), e.sats.end(), [&](const gnss::SatObs& so) { return so.sat == spec.sat; });
        if (sit == e.sats.end()) {
          e.sats.push_back({spec.sat, {}});
          sit = e.sats.end() - 1;
        }
        sit->signals.push_back(o);
      }
    }
    std::sort(e.sats.begin(), e.sats.end(), [](const gnss::SatObs& a, const gnss::SatObs& b) { return a.sat < b.sat; });
    return e;
  }

  // The epoch at band-0 sample n_e can be formed: every band holds its samples past n_e and every
  // live channel's replica there is final (TrackingChannel::measurable_until_sample): a channel
  // whose code period holding n_e is still in progress (L2 CM: 20 ms) answers from that period's
  // NCO, set at its start, so the epoch does not wait for the period to end; with wipeoff the
  // channels on the wipeoff path (GPS L1 C/A, SBAS) wait for the interval holding n_e to end (its
  // contradiction test may re-flag it), the lagged SBAS ones sbas_lag_s behind.
  bool channels_past(double n_e) const {
    for (const auto& b : bands)
      if (static_cast<double>(b.window.end_index()) <= n_e + 1.0) return false;
    for (const auto& b : bands)
      for (const auto& s : b.slots)
        if (s.ch->state() != ChannelState::kLost && static_cast<double>(s.ch->measurable_until_sample()) <= n_e + 1.0)
          return false;
    return true;
  }

  void steer(double n_e, const gnss::GpsTime& t_gps) {
    if (last_fix && t_gps - last_fix->second > 0.5) {
      const double d = (n_e - last_fix->first) / (fs() * (t_gps - last_fix->second)) - 1.0;
      if (std::abs(d) < 1e-4) rate_error = clock_solved ? 0.8 * rate_error + 0.2 * d : d;
    }
    last_fix = {n_e, t_gps};
    if (clock->set_solution(n_e, t_gps, rate_error).ok()) clock_solved = true;
    ++diag.clock_solutions;
  }

  // --- hybrid vector tracking ----------------------------------------------------------------

  std::optional<vector_tracking::VectorFilter> vector;  // ReceiverOptions::vector

  // The epoch into the central filter, then every tracking channel's f̄_D from its next sample on.
  void vector_update(const gnss::ObsEpoch& epoch) {
    gnss::ObsEpoch e = epoch;
    for (auto& so : e.sats)
      std::erase_if(so.signals, [&](const gnss::SignalObs& o) {
        for (const auto& b : bands)
          for (const auto& s : b.slots)
            if (s.ch->spec().sat == so.sat && s.ch->spec().signal == o.sig)
              return s.ch->locked_s() < opt.vector_min_locked_s || (s.anchor_assisted && !opt.assisted_anchor.feed_vector);
        return true;
      });
    std::erase_if(e.sats, [](const gnss::SatObs& so) { return so.signals.empty(); });
    const auto d = vector->update(e);
    auto& vd = diag.vector;
    ++vd.updates;
    vd.initialisations += d.reinitialised;
    vd.pseudoranges_used += d.pseudoranges_used;
    vd.dopplers_used += d.dopplers_used;
    vd.rejected += static_cast<int64_t>(d.rejected.size());
    for (auto& b : bands)
      for (auto& s : b.slots) {
        const double n = static_cast<double>(s.ch->next_sample());
        const auto t = time_of(n);
        const auto p = t && d.initialised ? vector->predict_doppler(s.ch->spec().sat, s.ch->spec().signal, *t) : std::nullopt;
        if (!p) {
          s.ch->clear_doppler_aid();
          continue;
        }
        s.ch->set_doppler_aid({n, p->doppler_hz, p->rate_hzps, n + opt.vector_aid_valid_s * b.cfg.sample_rate_hz});
        ++vd.aids_set;
      }
  }

  void form_epochs() {
    PhaseScope ph(*this, PushPhase::kEpochs);
    if (!clock) return;
    if (!next_epoch) {
      const auto t = time_of(static_cast<double>(bands.front().window.end_index()));
      if (!t) return;
      next_epoch = (*t + opt.epoch_interval_s).rounded(opt.epoch_interval_s);
    }
    for (;;) {
      const auto n = clock->index_at(*next_epoch);
      if (!n || !channels_past(*n)) return;
      gnss::ObsEpoch e = measure(*next_epoch, *n);
      if (const auto fix = solve_clock(e, nav, opt.position_ecef_m, {})) {
        last_solution_sample = *n;
        if (fix->r_ecef_m) {
          spp_position = fix->r_ecef_m;
          spp_sample = *n;
        }
        if (!clock_solved || std::abs(fix->bias_s) > opt.clock_steer_threshold_s) {
          steer(*n, *next_epoch - fix->bias_s);
          const auto n2 = clock->index_at(*next_epoch);
          if (n2 && channels_past(*n2)) {
            e = measure(*next_epoch, *n2);
            if (const auto fix2 = solve_clock(e, nav, opt.position_ecef_m, {})) e.rx_clock_offset_s = fix2->bias_s;
          }
        } else {
          e.rx_clock_offset_s = fix->bias_s;
        }
      }
      if (clock_solved && !e.sats.empty()) {
        for (auto& b : bands)
          for (auto& s : b.slots)
            if (const auto* so = s.anchor ? e.find(s.ch->spec().sat) : nullptr; so && so->find(s.ch->spec().signal))
              s.pending_lli = 0;
        if (vector) vector_update(e);
        epochs.push_back(std::move(e));
        ++diag.epochs;
      }
      *next_epoch += opt.epoch_interval_s;
    }
  }
};

Receiver::Receiver() = default;
Receiver::~Receiver() = default;

gnss::Result<std::unique_ptr<Receiver>> Receiver::create(const std::vector<BandConfig>& bands,
                                                         const ReceiverOptions& opt) {
  if (bands.empty()) return gnss::Error{"receiver", "no sample streams"};
  if (!(opt.wipeoff.sbas_lag_s >= 0.0 && opt.wipeoff.sbas_lag_s < 0.5))
    return gnss::Error{"receiver", "wipeoff.sbas_lag_s " + std::to_string(opt.wipeoff.sbas_lag_s) + " s is outside [0, 0.5)"};
  if (!(opt.assisted_anchor.max_residual_s > 0.0 && opt.assisted_anchor.max_residual_s <= 1e-4))
    return gnss::Error{"receiver", "assisted_anchor.max_residual_s must be in (0, 1e-4] s"};
  if (!(opt.assisted_anchor.max_fix_age_s > 0.0 && opt.assisted_anchor.max_fix_age_s <= 600.0))
    return gnss::Error{"receiver", "assisted_anchor.max_fix_age_s must be in (0, 600] s"};
  if (!(opt.wipeoff.contradiction_sigma > 0.0))
    return gnss::Error{"receiver", "wipeoff.contradiction_sigma must be positive"};
  if (!(opt.wipeoff.half_cycle_h > 0.0))
    return gnss::Error{"receiver", "wipeoff.half_cycle_h must be positive"};
  for (const auto& b : bands)
    if (b.sample_rate_hz != bands.front().sample_rate_hz)
      return gnss::Error{"receiver", "the bands' streams must share one sample rate (aligned front end)"};
  std::unique_ptr<Receiver> r(new Receiver());
  r->impl_ = std::make_unique<Impl>();
  Impl& m = *r->impl_;
  m.opt = opt;
  int n_signals = 0;
  for (const auto& bc : bands) {
    Band b;
    b.cfg = bc;
    // With wipeoff the SBAS channels run sbas_lag_s behind: the window holds that much more.
    const double retention_s = kRetention_s + (opt.wipeoff.enabled ? opt.wipeoff.sbas_lag_s : 0.0);
    b.window = SampleWindow(static_cast<int64_t>(retention_s * bc.sample_rate_hz));
    for (const auto& sig : opt.signals) {
      const double off = sig.carrier_hz() - bc.center_frequency_hz;
      if (std::abs(off) > bc.sample_rate_hz / 2) continue;
      b.signals.push_back(sig);
      // SBAS: not the 39 PRNs cold, only the configured ones and those the nav store knows
      // (add_assistance); GPS and Galileo: every PRN.
      const std::vector<int> prns = sig.sys == gnss::System::Sbas ? opt.sbas_prns : prns_of(sig.sys);
      for (int prn : prns) b.candidates.push_back({gnss::SatId{sig.sys, prn}, sig, 0, std::nullopt, false, 0, std::nullopt, 0});
      ++n_signals;
    }
    m.bands.push_back(std::move(b));
  }
  if (n_signals == 0) return gnss::Error{"receiver", "none of the requested signals lies in any band"};
  if (opt.vector) m.vector.emplace(opt.vector_filter, vector_tracking::sat_states_from(m.nav));
  if (bands.front().start_time) m.clock = StreamClock::create(bands.front().sample_rate_hz, bands.front().start_time).value();
  return r;
}

void Receiver::add_assistance(const nav::NavStore& nav) {
  for (const auto& sat : nav.satellites()) {
    for (const auto& e : nav.records(sat)) impl_->nav.add(e);
    if (sat.sys != gnss::System::Sbas) continue;
    for (auto& b : impl_->bands)
      for (const auto& sig : b.signals) {
        if (sig.sys != gnss::System::Sbas) continue;
        const bool known = std::any_of(b.candidates.begin(), b.candidates.end(),
                                       [&](const Candidate& c) { return c.sat == sat && c.signal == sig; });
        if (!known) b.candidates.push_back({sat, sig, 0, std::nullopt, false, 0, std::nullopt, 0});
      }
  }
  // Assistance without an ionosphere model (a rover's network store before any) keeps the decoded one.
  if (nav.klobuchar().valid) impl_->nav.set_klobuchar(nav.klobuchar());
}

gnss::Status Receiver::push(int band, int64_t first_index, std::span<const std::complex<int16_t>> block) {
  Impl& m = *impl_;
  if (band < 0 || band >= static_cast<int>(m.bands.size())) return gnss::Error{"receiver", "no band " + std::to_string(band)};
  Band& b = m.bands[static_cast<size_t>(band)];
  if (m.prof_clock) {
    m.prof = {};
    m.prof_phase = PushPhase::kOther;
    m.prof_mark = m.prof_clock();
  }
  const double prof_t0 = m.prof_mark;
  if (b.window.end_index() != first_index && b.window.end_index() != b.window.first_index()) ++m.diag.sample_gaps;
  b.window.append(first_index, block);
  m.velocity_cache.reset();
  for (auto& s : b.slots) {
    m.advance_slot(b, s);
    m.telemetry(s);
  }
  if (m.opt.reacquisition.enabled) m.check_hot_channels(b);
  // Release lost channels (and hot-started false locks); search them again soon near their last
  // Doppler (hot: ReacquisitionOptions).
  for (auto it = b.slots.begin(); it != b.slots.end();) {
    if (it->ch->state() != ChannelState::kLost && !it->rejected) {
      ++it;
      continue;
    }
    ++m.diag.losses;
    ++m.diag.loss_reasons[it->rejected ? "doppler_mismatch" : to_string(it->ch->loss_reason())];
    const auto& spec = it->ch->spec();
    // An L2C hand-over that never pulled in is most likely a satellite without L2C (Block IIR):
    // handed over again only kUnlistedRetryFactor retry periods later.
    // With hot re-acquisition, not a satellite whose L2C this receiver has tracked before.
    if (is_gps_l2c(spec.signal) && it->ch->loss_reason() != LossReason::kPullInTimeout) m.l2c_tracked.insert(spec.sat);
    const bool no_l2c = is_gps_l2c(spec.signal) && it->ch->loss_reason() == LossReason::kPullInTimeout &&
                        !(m.opt.reacquisition.enabled && m.l2c_tracked.count(spec.sat));
    for (auto& c : b.candidates)
      if (c.sat == spec.sat && c.signal == spec.signal) {
        c.next_try_sample = b.window.end_index() +
                            (no_l2c ? static_cast<int64_t>(kUnlistedRetryFactor * m.opt.acquisition.retry_s * b.cfg.sample_rate_hz) : 0);
        c.doppler_hint_hz = it->ch->doppler_hz();
        c.failures = 0;
        if (m.opt.reacquisition.enabled && !no_l2c) {
          c.hot_until_sample = b.window.end_index() + static_cast<int64_t>(m.opt.reacquisition.max_s * b.cfg.sample_rate_hz);
          c.hot_since_sample = b.window.end_index();
          ++m.diag.reacquisition.losses_hot;
        }
      }
    it = b.slots.erase(it);
  }
  m.apply_channel_cap(b);
  m.search(b);
  // Newly started channels catch up over the retained samples.
  {
    Impl::PhaseScope ph(m, PushPhase::kCatchUp);
    for (auto& s : b.slots) {
      m.advance_slot(b, s);
      m.telemetry(s);
    }
  }
  m.form_epochs();
  if (m.prof_clock) {
    m.phase_to(PushPhase::kOther);
    m.prof.total_s = m.prof_mark - prof_t0;
  }
  return {};
}

std::vector<gnss::ObsEpoch> Receiver::take_epochs() { return std::exchange(impl_->epochs, {}); }

std::vector<SbasSymbolDecision> Receiver::take_sbas_symbols() { return std::exchange(impl_->sbas_symbols, {}); }
std::vector<SbasCorrectedSymbols> Receiver::take_sbas_corrected() { return std::exchange(impl_->sbas_corrected, {}); }

std::vector<ChannelStatus> Receiver::channels() const {
  std::vector<ChannelStatus> v;
  for (const auto& b : impl_->bands)
    for (const auto& s : b.slots) {
      ChannelStatus c;
      c.sat = s.ch->spec().sat;
      c.signal = s.ch->spec().signal;
      c.state = s.ch->state();
      c.cn0_dbhz = s.ch->cn0_dbhz();
      c.lock_stat = s.ch->lock_stat();
      c.doppler_hz = s.ch->doppler_hz();
      c.has_transmit_time = s.anchor.has_value();
      c.transmit_time_from_own_telemetry = s.anchor.has_value() && !s.anchor_from_other_band && !s.anchor_assisted;
      c.transmit_time_assisted = s.anchor_assisted;
      c.wipeoff = s.ch->wipeoff_mode();
      c.doppler_aided = s.ch->doppler_aided();
      c.carrier_tier = s.ch->carrier_tier();
      c.phase_locked = c.state == ChannelState::kTracking ||
                       (c.state == ChannelState::kPullIn && c.lock_stat && *c.lock_stat >= impl_->opt.channel.coherent_lock_min);
      v.push_back(c);
    }
  return v;
}

std::vector<ChannelTraceRow> Receiver::channel_snapshots(int band, double sample) const {
  std::vector<ChannelTraceRow> v;
  if (band < 0 || static_cast<size_t>(band) >= impl_->bands.size()) return v;
  for (const auto& s : impl_->bands[static_cast<size_t>(band)].slots) {
    const auto snap = s.ch->snapshot_at(sample);
    if (!snap) continue;
    v.push_back({s.ch->spec().sat, s.ch->spec().signal, s.serial, *snap, s.anchor.has_value(), s.ch->carrier_tier(), s.ch->doppler_aided()});
  }
  return v;
}

void Receiver::set_shedding(const Shedding& s) { impl_->shedding = s; }

void Receiver::prepare() {
  // One single-bin search of each (band, signal) on zeros, over as many periods as a real one:
  // FFTW plans the size (plans_for caches it for the process; FFTW_ESTIMATE plans the same
  // whenever it is asked) and runs it once, the SIMD kernels are dispatched, and the heap grows to
  // a search's buffers (kept, with configure_realtime_memory). The receiver's state is untouched.
  for (const auto& b : impl_->bands)
    for (const auto& sig : b.signals) {
      const auto c = std::find_if(b.candidates.begin(), b.candidates.end(), [&](const Candidate& x) { return x.signal == sig; });
      if (c == b.candidates.end()) continue;
      AcqOptions ao;
      ao.sample_rate_hz = b.cfg.sample_rate_hz;
      ao.if_hz = sig.carrier_hz() - b.cfg.center_frequency_hz;
      ao.doppler_max_hz = 0;
      ao.noncoherent = impl_->opt.acquisition.noncoherent;
      auto acq = Acquirer::create(c->sat, sig, ao);
      if (!acq) continue;
      const std::vector<std::complex<float>> zeros(static_cast<size_t>(acq->period_samples()) * static_cast<size_t>(ao.noncoherent));
      if (acq->begin_search(zeros).ok()) (void)acq->step_search(1);
    }
}

void Receiver::set_profile_clock(std::function<double()> cpu_now_s) { impl_->prof_clock = std::move(cpu_now_s); }
const PushProfile& Receiver::last_push_profile() const { return impl_->prof; }

const char* to_string(PushPhase p) {
  switch (p) {
    case PushPhase::kTrack: return "track";
    case PushPhase::kTelemetry: return "telemetry";
    case PushPhase::kSearchSetup: return "search_setup";
    case PushPhase::kSearchSlice: return "search_slice";
    case PushPhase::kChannelStart: return "channel_start";
    case PushPhase::kCatchUp: return "catch_up";
    case PushPhase::kEpochs: return "epochs";
    case PushPhase::kOther: return "other";
  }
  return "?";
}

void Receiver::set_wipeoff_source(const WipeoffSymbolSource* source) { impl_->wipeoff_source = source; }

std::optional<double> Receiver::sample_index_of(const gnss::GpsTime& t) const {
  if (!impl_->clock) return std::nullopt;
  return impl_->clock->index_at(t);
}

const nav::NavStore& Receiver::nav() const { return impl_->nav; }
const ReceiverDiagnostics& Receiver::diagnostics() const { return impl_->diag; }

std::map<gnss::SatId, const telemetry::LnavDecoder*> Receiver::lnav_decoders() const {
  std::map<gnss::SatId, const telemetry::LnavDecoder*> m;
  for (const auto& [key, d] : impl_->decoders)
    if (const auto* l = std::get_if<telemetry::LnavDecoder>(&d)) m[key.first] = l;
  return m;
}

}  // namespace ldrn::sdr
