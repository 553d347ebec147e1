#pragma once
// The central estimator of hybrid vector tracking (the paper's "Carrier tracking", after Lashley,
// Bevly & Hung, "Performance analysis of vector tracking algorithms for weak GPS signals in high
// dynamics", IEEE JSTSP 3(4), 2009): an extended Kalman filter with a nearly-constant-acceleration (or -velocity)
// model over the receiver's ECEF position and velocity and its clock, updated from every
// channel's pseudorange and Doppler, that returns for each channel the model Doppler f̄_D around
// which the channel closes its local phase loop (tracking/carrier_policy.hpp). Pure: no DDS, no
// threads; the satellite states come from a callback (the receiver's nav store).
//
// States, by key (CONVENTIONS 8): position r_ecef_m (3), velocity v_ecef_mps (3), acceleration
// a_ecef_mps2 (3; NCA only), clock bias
// b_m = c·(receiver time − GPS time) and drift d_mps = ḃ, and one inter-signal bias per signal
// other than the first one seen (key: the signal, e.g. E1X, G2X): the system time offset, the
// group delays and, for L2, the mean ionospheric difference; random walks.
//
// Process model over Δt (per axis; Brown & Hwang, "Introduction to Random Signals and Applied
// Kalman Filtering", 4th ed., §9.3 and the two-state clock of §9.4), one of two dynamics models
// (VectorFilterOptions::dynamics):
//   nearly constant velocity (NCV; white acceleration of PSD q_a, m²/s³):
//   [r; v]: F = [1 Δt; 0 1], Q = q_a·[Δt³/3 Δt²/2; Δt²/2 Δt]
//   nearly constant acceleration (NCA; white jerk of PSD q_j, m²/s⁵; Bar-Shalom, Li &
//   Kirubarajan, "Estimation with Applications to Tracking and Navigation", 2001, §6.2.3):
//   [r; v; a]: F = [1 Δt Δt²/2; 0 1 Δt; 0 0 1],
//              Q = q_j·[Δt⁵/20 Δt⁴/8 Δt³/6; Δt⁴/8 Δt³/3 Δt²/2; Δt³/6 Δt²/2 Δt]
//   Singer (the default; Bar-Shalom et al. §8.2.3): the acceleration a first-order Gauss-Markov
//   process of time constant τ, ȧ = −a/τ + w (w the white jerk of q_j), x = Δt/τ:
//   F = [1 Δt τ²(x − 1 + e^{−x}); 0 1 τ(1 − e^{−x}); 0 0 e^{−x}], Q = NCA's with the
//   acceleration's row and column scaled by √s, s = (1 − e^{−2x})/(2x): NCA for Δt ≪ τ (the 0.2 s
//   updates), while in a coast the extrapolated acceleration decays (the velocity gains at most
//   a·τ) and its variance saturates at q_j τ/2.
//   The acceleration states a_ecef_mps2 (3) exist in all three; NCV keeps them at zero with no
//   variance (decoupled: the NCV filter is the one of three position/velocity axes).
//   Why NCA on a car: between two updates (0.2 s) the aid f̄_D is extrapolated by the model; NCV
//   extrapolates a constant velocity, so on a car turning at 4 m/s on a 7 m radius (2.3 m/s²,
//   sim/scenarios/urban-core-drive.toml) f̄_D is wrong by up to a·Δt/λ = 2.4 Hz at L1 before the
//   next update steps it back — a sawtooth the carrier loop must track (docs/receiver.md "Vector
//   tracking on a moving rover"). NCA extrapolates the estimated acceleration (but also through
//   a coast, see `dynamics`). The sawtooth reaches the NCO only with aid_step_gain > 0
//   (tracking/carrier_policy.hpp); with the default 0 it matters in open loop only.
//   [b; d]: F = [1 Δt; 0 1], Q = [q_b Δt + q_d Δt³/3, q_d Δt²/2; q_d Δt²/2, q_d Δt]
//           q_b = c²·h0/2 (m²/s), q_d = c²·2π²·h−2 (m²/s³): a TCXO's h0 ≈ 2e-19, h−2 ≈ 2e-20
//   inter-signal bias: random walk q_isb (m²/s).
//
// Measurements of one epoch (gnss::ObsEpoch: the tag t is receiver time; the satellite state at
// the transmit time t − b/c − τ, τ iterated, rotated for the Earth's turn over τ):
//   pseudorange  ρ = |R(ωτ)·r_s − r| + b + β_sig − c·dt_s + T(el)        (m; T: troposphere model)
//   Doppler      f_D = −(f_c/c)·(u·(v_s − v) + d − c·ḋt_s)                (Hz, the RINEX D sign:
//                u the unit line of sight receiver → satellite; positive approaching)
// Weights: σ_ρ² = σ_ρ,ref²·10^{(C/N0_ref − C/N0)/10} + σ_ρ,floor²; the Doppler is the carrier
// loop's, trusted by its lock statistic (the paper: the estimator "relies less on Doppler
// measurements when s_θ is low"): σ_f = σ_f,ref·10^{(C/N0_ref − C/N0)/20} / s_θ for s_θ ≥
// doppler_lock_min, not used below (an open-loop channel's Doppler is the filter's own f̄_D).
//
// Quality control, as named stages: (1) pre-fit innovation test: every measurement whose
// normalised innovation |ν|/√(HPHᵀ + R) exceeds innovation_gate is rejected (and reported);
// (2) the update with the rest, when they come from at least min_sats_update satellites (else the
// filter coasts); (3) reinitialisation: from a least-squares fix of the epoch when
// the filter is not initialised, when no update was possible for max_coast_s, or when at least
// reinit_min_rejected pseudoranges (or Dopplers) of strong channels (C/N0 ≥ reinit_cn0_min_dbhz)
// and more than half of the epoch's strong ones were rejected (the filter, not the channels, is
// wrong). Measurements below cn0_min_dbhz are not used at all.
//
// Prediction: f̄_D of any channel at any instant t ≥ the last update (the state propagated with
// F — with NCA the velocity by the estimated acceleration —, no process noise added to the returned state; its variance from P(t) = F P Fᵀ + Q), and its
// rate by a central difference over ±0.05 s, for a channel's linear aid model.
//
// Failure modes: no initialisation until an epoch has ≥ min_sats_init satellites with a
// pseudorange and a satellite state (and ≥ 4 Dopplers for the velocity; else v = 0 with a large
// variance); no prediction before that or for a satellite without a state.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "common/gnss/frames.hpp"
#include "common/gnss/ids.hpp"
#include "common/gnss/observation.hpp"
#include "common/gnss/time.hpp"
#include "common/nav/ephemeris.hpp"
#include "common/nav/nav_store.hpp"

namespace ldrn::sdr::vector_tracking {

// Satellite state (position, velocity, clock and drift) at a GPS transmit time.
using SatStateFn = std::function<std::optional<nav::SatState>(const gnss::SatId&, const gnss::GpsTime&)>;
// From a nav store (healthy records only); the store must outlive the function.
SatStateFn sat_states_from(const nav::NavStore& nav);

enum class Dynamics { kConstantVelocity, kConstantAcceleration, kSinger };

struct VectorFilterOptions {
  // Singer by default (docs/receiver.md "L2C slips traced"): NCV lags a car's accelerations (the
  // aid a staircase between updates: the open-loop drifts of 1.4-2 Hz that were most of the
  // urban drive's L2C slips), NCA extrapolates its acceleration estimate through a coast (every
  // channel faded: measured on a static antenna's 5 s fade, hundreds of slips against none with
  // NCV; "Vector tracking on a moving rover"); Singer is NCA's aid while updates arrive
  // (AidFollowsACarInTown's bound) and forgets the acceleration in a coast.
  Dynamics dynamics = Dynamics::kSinger;
  double accel_psd_m2ps3 = 4.0;        // q_a (NCV): a car in town (σ_a ~ 2 m/s² over a second)
  // q_j (NCA): a white-jerk PSD for a car in town: its acceleration (1.2 m/s² longitudinal,
  // 2.3 m/s² in a 4 m/s turn of 7 m radius: sim/scenarios/urban-core-drive.toml; 2-3 m/s² is
  // ordinary urban driving) changes by ~2 m/s² within ~1 s, σ_a(1 s) = √(q_j·1 s) ≈ 2 m/s²
  // → q_j ≈ 4 m²/s⁵; chosen by a sweep on the simulator (docs/receiver.md).
  double jerk_psd_m2ps5 = 4.0;
  // Singer (kSinger): the acceleration a first-order Gauss-Markov process of time constant τ
  // (ȧ = −a/τ + w, w the white jerk of q_j): NCA while updates arrive (Δt = 0.2 s ≪ τ), but in a
  // coast the extrapolated acceleration decays (the velocity gains at most a·τ) and its variance
  // saturates at q_j·τ/2. > 0.
  double accel_time_constant_s = 1.0;
  double initial_accel_sigma_mps2 = 3.0;  // NCA: the acceleration's prior σ per axis at a (re)start
  double clock_bias_psd_m2ps = 0.01;   // q_b
  double clock_drift_psd_m2ps3 = 0.04; // q_d
  double isb_psd_m2ps = 1e-4;          // q_isb
  double pseudorange_sigma_ref_m = 0.6;    // at cn0_ref_dbhz
  double pseudorange_sigma_floor_m = 3.0;  // multipath, unmodelled ionosphere
  double doppler_sigma_ref_hz = 0.2;       // at cn0_ref_dbhz and s_θ = 1
  double cn0_ref_dbhz = 40.0;
  double doppler_lock_min = 0.3;           // s_θ below this: the Doppler is not used
  // Below this C/N0 a channel's measurements are not used: the weak channels are the ones the
  // filter aids (their code and carrier are noise-dominated, open loop their Doppler is f̄_D).
  double cn0_min_dbhz = 30.0;
  // Only rejections of measurements at or above this C/N0 count towards reinitialisation: weak
  // channels disagreeing with the filter say nothing about the filter.
  double reinit_cn0_min_dbhz = 35.0;
  double innovation_gate = 5.0;            // normalised innovation limit (σ)
  int reinit_min_rejected = 3;
  double max_coast_s = 10.0;               // no update for longer: reinitialise
  int min_sats_init = 5;
  int min_sats_update = 4;                 // fewer satellites pass the screens: no update (coast)
  double elevation_min_deg = 5.0;
  bool troposphere = true;                 // model T(el) (nav::troposphere_delay_m)
  std::optional<gnss::Vec3> initial_position_ecef_m;  // start of the least-squares iteration
};

enum class Rejection { kInnovation, kLowElevation };
const char* to_string(Rejection r);
enum class MeasurementKind { kPseudorange, kDoppler };
const char* to_string(MeasurementKind k);

struct RejectedMeasurement {
  gnss::SatId sat;
  gnss::Signal sig;
  MeasurementKind kind = MeasurementKind::kPseudorange;
  Rejection why = Rejection::kInnovation;
  double normalised_innovation = 0;  // ν/√S (kInnovation)
};

struct UpdateDiagnostics {
  bool initialised = false;     // the filter has a state after this call
  bool reinitialised = false;   // this call (re)started it from a least-squares fix
  bool coasted = false;         // fewer than min_sats_update satellites: no measurement update
  int pseudoranges_used = 0;
  int dopplers_used = 0;
  std::vector<RejectedMeasurement> rejected;
  double postfit_rms_m = 0;     // pseudorange residual rms after the update
};

struct DopplerPrediction {
  double doppler_hz = 0;   // f̄_D (RINEX sign)
  double sigma_hz = 0;     // from P(t) (position sensitivity neglected: mm/s per m)
  double rate_hzps = 0;    // d f̄_D / dt at t
};

// The state at an instant (receiver time of the filter's time base).
struct VectorState {
  gnss::GpsTime t;
  gnss::Vec3 r_ecef_m{0, 0, 0};
  gnss::Vec3 v_ecef_mps{0, 0, 0};
  gnss::Vec3 a_ecef_mps2{0, 0, 0};  // NCA and Singer; zero with NCV
  double clock_bias_m = 0;
  double clock_drift_mps = 0;
  std::map<gnss::Signal, double> inter_signal_bias_m;
  Eigen::MatrixXd covariance;   // order: r, v, a, b, d, biases in the map's order
};

class VectorFilter {
 public:
  VectorFilter(const VectorFilterOptions& opt, SatStateFn sat_states);

  // One epoch of measurements (time tag = receiver time of the measurement instant).
  UpdateDiagnostics update(const gnss::ObsEpoch& epoch);
  // f̄_D for a satellite signal at receiver time t; none before initialisation or without a state.
  std::optional<DopplerPrediction> predict_doppler(const gnss::SatId& sat, const gnss::Signal& sig,
                                                   const gnss::GpsTime& t) const;
  bool initialised() const { return initialised_; }
  std::optional<VectorState> state() const;
  // Forget the state: the next update reinitialises from a least-squares fix.
  void reset();

 private:
  struct Row;
  void propagate(const gnss::GpsTime& t);
  // The acceleration's coefficients over Δt in r, v and a (NCV: none; NCA: Δt²/2, Δt, 1; Singer: above).
  struct AccelCoeffs {
    double r = 0, v = 0, a = 1;
  };
  AccelCoeffs accel_coeffs(double dt) const;
  double singer_variance_scale(double dt) const;
  Eigen::MatrixXd transition(double dt) const;
  Eigen::MatrixXd process_noise(double dt) const;
  int bias_index(const gnss::Signal& sig, bool create);
  bool initialise(const gnss::ObsEpoch& epoch, UpdateDiagnostics& d);
  std::vector<Row> rows(const gnss::ObsEpoch& epoch, const Eigen::VectorXd& x, bool with_doppler,
                        UpdateDiagnostics* d) const;

  VectorFilterOptions opt_;
  SatStateFn sat_states_;
  bool initialised_ = false;
  gnss::GpsTime t_;
  std::optional<gnss::GpsTime> last_update_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  std::map<gnss::Signal, int> bias_;   // signal → state index (11, 12, ...)
  std::optional<gnss::Signal> reference_signal_;
};

}  // namespace ldrn::sdr::vector_tracking
