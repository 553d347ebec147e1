#include "rover/rtk/fix_track.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

#include "rover/rtk/numerics/distributions.hpp"

namespace ldrn::rtk {

FixTrack::FixTrack(FixTrackOptions o) : opt_(o) {
  threshold_ = opt_.alpha > 0 ? chi2_upper_quantile(opt_.alpha, 3) : std::numeric_limits<double>::infinity();
}

bool FixTrack::recent(const gnss::GpsTime& t) const {
  if (!has_) return false;
  const double dt = t - t_;
  return dt >= 0 && dt <= opt_.max_gap_s;
}

void FixTrack::predict(double dt, Vec6& x, Mat6& P) const {
  if (!(dt > 0)) return;
  Mat6 F = Mat6::Identity();
  F.block<3, 3>(0, 3) = dt * Eigen::Matrix3d::Identity();
  const gnss::Mat3 Renu = gnss::R_enu_from_ecef(gnss::geodetic_from_ecef(x.head<3>()));
  const double qh = opt_.vel_noise_h_mps * opt_.vel_noise_h_mps, qv = opt_.vel_noise_v_mps * opt_.vel_noise_v_mps;
  const Eigen::Matrix3d Qa = Renu.transpose() * Eigen::Vector3d(qh, qh, qv).asDiagonal() * Renu;
  Mat6 Q;
  Q << Qa * (dt * dt * dt / 3.0), Qa * (dt * dt / 2.0), Qa * (dt * dt / 2.0), Qa * dt;
  x = F * x;
  P = F * P * F.transpose() + Q;
}

FixTrackTest FixTrack::test(const gnss::GpsTime& t, const gnss::Vec3& r, const Eigen::Matrix3d& C) const {
  FixTrackTest out;
  out.threshold = threshold_;
  Vec6 x = x_;
  Mat6 P = P_;
  predict(t - t_, x, P);
  const Eigen::Vector3d nu = r - x.head<3>();
  const Eigen::Matrix3d S = P.topLeftCorner<3, 3>() + 0.5 * (C + C.transpose());
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  if (!S.allFinite() || !nu.allFinite() || llt.info() != Eigen::Success) {
    out.d2 = std::numeric_limits<double>::infinity();
    return out;
  }
  out.d2 = nu.dot(llt.solve(nu));
  out.passed = out.d2 <= threshold_;
  return out;
}

void FixTrack::start(const gnss::GpsTime& t, const Vec6& x, const Mat6& P) {
  has_ = x.allFinite() && P.allFinite();
  t_ = t;
  x_ = x;
  P_ = 0.5 * (P + P.transpose());
}

void FixTrack::update(const gnss::GpsTime& t, const gnss::Vec3& r, const Eigen::Matrix3d& C) {
  if (!has_) return;
  predict(t - t_, x_, P_);
  t_ = t;
  // Position measurement: K = P Hᵀ S⁻¹ with H = [I 0]; Joseph-free form on the symmetric part.
  const Eigen::Matrix3d S = P_.topLeftCorner<3, 3>() + 0.5 * (C + C.transpose());
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  if (llt.info() != Eigen::Success) {
    has_ = false;
    return;
  }
  const Eigen::Matrix<double, 6, 3> PHt = P_.leftCols<3>();
  const Eigen::Matrix<double, 6, 3> K = llt.solve(PHt.transpose()).transpose();
  x_ += K * (r - x_.head<3>());
  P_ -= K * PHt.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  if (!x_.allFinite() || !P_.allFinite()) has_ = false;
}

}  // namespace ldrn::rtk
