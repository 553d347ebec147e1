#pragma once
// Carrier-phase continuity between two epochs of one receiver (beyond the paper: the checks that
// let an ambiguity survive epochs; engine.hpp "Persistent ambiguities").
//
// A track is one (satellite, frequency) with the signal the engine uses. Between the previous
// epoch (t₀) and this one (t₁ = t₀ + dt) the phase of a track is continuous when every check
// below passes; the first that fails names the reason. Thresholds come from the noise with one
// two-sided false-alarm probability α, z = Φ⁻¹(1 − α/2):
//  1. "missing": phase at both epochs, same signal;  "gap": dt ≤ max_gap_s;
//  2. "lli": the loss-of-lock bit 0 of this epoch is clear;
//  3. "doppler": the phase change against the Doppler-integrated one (RINEX: ΔΦ ≈ −D̄ dt),
//       d = (Φ₁ − Φ₀) + (D₀ + D₁)/2 · dt   [cycles]
//     minus the median d of the receiver's other tracks on the same frequency (removes the
//     receiver clock: a clock jump moves every d alike; with a single track nothing is removed).
//     σ_d² = (σ_D dt)²/2 + 2 σ_φ²  (σ_φ = sigma_phase_m/λ), and the difference to a median of
//     n ≥ 2 others has variance σ_d² (1 + 1/n) (with one other 2 σ_d²; none: σ_d²).
//     A whole-cycle slip k shows as k; with σ_D = 0.2 Hz at dt = 1 s, z(1e-4) = 3.89 the threshold
//     is 0.62 cycles against one other track. A track without Doppler skips the test only when
//     check 4 applies to it, else it fails ("no_doppler") — unless unverified_lli_only is set:
//     then it passes checks 1-2 alone and is reported continuous but not verified
//     (ContinuityVerdict::verified = false), for the caller to test against its own prediction
//     (the engine's innovation test of the carried ambiguity, engine.hpp "Persistent ambiguities"
//     step a'); a single-frequency receiver without Doppler (RINEX 2 L1 C1, the cssrlib files)
//     has no other continuity evidence in the observations of one receiver;
//  4. "geometry_free": where the satellite has two tracks (two carriers), the change of
//       g = λ_a Φ_a − λ_b Φ_b   [m]
//     must satisfy |Δg| ≤ z · 2 σ_phase_m + gf_rate_mps · dt (σ of Δg: √(4 σ²) for four phases;
//     the rate bounds the ionosphere's drift). A slip of one L1 cycle moves g by 0.19 m; slips
//     with λ_a k_a ≈ λ_b k_b (9 L1 / 7 L2 cycles) escape it and are left to check 3.
// Pure function: no state, no allocation beyond the result.
#include <string>
#include <vector>

#include "common/gnss/observation.hpp"

namespace ldrn::rtk {

struct ContinuityTrack {
  gnss::SatId sat;
  gnss::Signal sig;  // the signal the engine uses on this (satellite, frequency)
};

struct ContinuityOptions {
  double doppler_sigma_hz = 0.2;
  double sigma_phase_m = 0.004;  // undifferenced carrier σ
  double gf_rate_mps = 0.01;
  double alpha = 1e-4;           // two-sided false-alarm probability per test
  double max_gap_s = 2.0;
  // A track with neither Doppler nor a second carrier: continuous on LLI and gap alone, not
  // verified (check 3 above). false: it fails "no_doppler".
  bool unverified_lli_only = false;
};

struct ContinuityVerdict {
  bool continuous = false;
  bool verified = false;     // continuous by a Doppler or geometry-free test (not by LLI alone)
  std::string reason;        // "" when continuous, else the first failed check (see above)
  double doppler_stat_cyc = 0;  // d minus the median of the others (0 when not tested)
  double doppler_thr_cyc = 0;
  double gf_change_m = 0;       // Δg (0 when not tested)
  double gf_thr_m = 0;
};

// z with P(|N(0,1)| > z) = alpha (0 < alpha < 1).
double two_sided_z(double alpha);

// One verdict per track of `tracks`, in order. prev/cur: the same receiver's epochs, prev older.
std::vector<ContinuityVerdict> check_phase_continuity(const gnss::ObsEpoch& prev, const gnss::ObsEpoch& cur,
                                                      const std::vector<ContinuityTrack>& tracks,
                                                      const ContinuityOptions& opt);

}  // namespace ldrn::rtk
