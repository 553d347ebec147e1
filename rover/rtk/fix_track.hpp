#pragma once
// Dynamics consistency of a candidate fix (issue 11, "integrity before availability: a fix must
// agree with the dynamics"; RtkOptions::fix_dynamics_alpha).
//
// A track of the published fixed epochs, kept apart from the engine's own state: a nearly-constant-
// velocity Kalman filter over x = [r_ecef_m; v_ecef_mps] with the engine's process noise (velocity
// random walk, q_h = vel_noise_h², q_v = vel_noise_v² in local ENU; F = [I dt I; 0 I],
// Q = [q dt³/3, q dt²/2; q dt²/2, q dt] per axis), started from a fix's 6-state posterior and
// updated by each later published fix as a position measurement r̂ with covariance C
// (H = [I 0]). A candidate fix (r, C) at time t is tested against the prediction x⁻(t), P⁻(t):
//   ν = r − r⁻(t),   S = P⁻_rr(t) + C,   d² = νᵀ S⁻¹ ν ~ χ²(3) for a right fix on the model,
// and passes when d² ≤ χ²_α(3) (α = fix_dynamics_alpha: 16.3 at 0.001). A fixed position the
// prediction puts many σ away is a jump no vehicle of the model makes: a wrong integer set (or a
// wrong track). The track is "recent" while its last update is at most max_gap_s old; an older
// track predicts too loosely to test anything and is dropped (the engine then applies its
// start-of-track test, RtkOptions::fix_start_pf_ils_max).
//
// Units: metres, m/s, seconds; ECEF. Failure modes: a test whose S does not factorise (not
// positive definite, non-finite) fails (d² = +inf).
#include <Eigen/Core>
#include <optional>

#include "common/gnss/time.hpp"
#include "common/gnss/frames.hpp"

namespace ldrn::rtk {

struct FixTrackOptions {
  double vel_noise_h_mps = 0.4;  // the engine's NCV process noise (RtkOptions::vel_noise_h_mps)
  double vel_noise_v_mps = 0.06;
  double alpha = 0.001;          // false-alarm probability of the test for a right fix
  double max_gap_s = 5.0;        // a track not updated for longer is dropped
};

struct FixTrackTest {
  double d2 = 0;         // νᵀ S⁻¹ ν
  double threshold = 0;  // χ²_α(3)
  bool passed = false;
};

class FixTrack {
 public:
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  explicit FixTrack(FixTrackOptions o);
  // A track updated at most max_gap_s before t exists.
  bool recent(const gnss::GpsTime& t) const;
  // The candidate (r, C) at t against the prediction; precondition: recent(t).
  FixTrackTest test(const gnss::GpsTime& t, const gnss::Vec3& r_ecef_m, const Eigen::Matrix3d& C_m2) const;
  // Start a track at a fix: mean x (position, velocity) and its covariance P.
  void start(const gnss::GpsTime& t, const Vec6& x, const Mat6& P);
  // Update the (recent) track with a published fix.
  void update(const gnss::GpsTime& t, const gnss::Vec3& r_ecef_m, const Eigen::Matrix3d& C_m2);
  void clear() { has_ = false; }

 private:
  void predict(double dt_s, Vec6& x, Mat6& P) const;
  FixTrackOptions opt_;
  double threshold_ = 0;
  bool has_ = false;
  gnss::GpsTime t_;
  Vec6 x_ = Vec6::Zero();
  Mat6 P_ = Mat6::Zero();
};

}  // namespace ldrn::rtk
