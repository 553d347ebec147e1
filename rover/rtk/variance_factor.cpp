#include "rover/rtk/variance_factor.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "rover/rtk/numerics/distributions.hpp"

namespace ldrn::rtk {

namespace {
constexpr int kBins = static_cast<int>((VarianceFactorEstimate::kLnMax - VarianceFactorEstimate::kLnMin) /
                                       VarianceFactorEstimate::kBinLn) + 1;
}

VarianceFactorEstimate::VarianceFactorEstimate(VarianceFactorOptions o) : o_(o), hist_(static_cast<size_t>(kBins), 0.0) {}

double VarianceFactorEstimate::median_of(int dof) const {
  const auto k = static_cast<size_t>(dof);
  if (med_.size() <= k) med_.resize(k + 1, 0.0);
  double& m = med_[k];
  if (m == 0.0) m = chi2_upper_quantile(0.5, dof) / dof;
  return m;
}

void VarianceFactorEstimate::add(const gnss::GpsTime& t, double chi2, int dof, double k_used) {
  if (dof < 1 || !std::isfinite(chi2) || chi2 < 0 || !(k_used > 0)) return;
  if (t_) {
    const double dt = t - *t_;
    if (dt > 0 && o_.tau_s > 0) {
      const double f = std::exp(-dt / o_.tau_s);
      for (double& h : hist_) h *= f;
      weight_ *= f;
    }
  }
  if (!t_ || t - *t_ > 0) t_ = t;
  const double r = chi2 * k_used / dof / median_of(dof);
  const double lr = r > 0 ? std::log(r) : kLnMin;
  const int b = std::clamp(static_cast<int>(std::floor((lr - kLnMin) / kBinLn)), 0, kBins - 1);
  hist_[static_cast<size_t>(b)] += dof;
  weight_ += dof;
}

std::optional<double> VarianceFactorEstimate::median() const {
  if (!(weight_ > 0)) return std::nullopt;
  double total = 0;
  for (double h : hist_) total += h;
  const double half = 0.5 * total;
  double acc = 0;
  for (int b = 0; b < kBins; ++b) {
    const double h = hist_[static_cast<size_t>(b)];
    if (acc + h >= half && h > 0) {
      // Linear within the bin (in ln r).
      const double frac = std::clamp((half - acc) / h, 0.0, 1.0);
      return std::exp(kLnMin + (b + frac) * kBinLn);
    }
    acc += h;
  }
  return std::exp(kLnMax);
}

double VarianceFactorEstimate::factor() const {
  const auto m = median();
  if (!m || weight_ < o_.min_dof) return 1.0;
  return std::clamp(*m, o_.factor_min, o_.factor_max);
}

FitChi2 position_fit_chi2(const Eigen::MatrixXd& H, const Eigen::VectorXd& y) {
  FitChi2 out;
  const long m = y.size();
  if (m <= 3 || H.rows() != m || H.cols() != 3 || !H.allFinite() || !y.allFinite()) return out;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(H);
  if (qr.rank() < 3) return out;
  const Eigen::Vector3d dr = qr.solve(y);
  out.chi2 = (y - H * dr).squaredNorm();
  out.dof = static_cast<int>(m - 3);
  return out;
}

FitChi2 code_fit_chi2(const DdSystem& sys) {
  const long n = sys.n_code;
  if (n <= 3 || sys.H_pos.rows() < n || sys.y.size() < n) return {};
  return position_fit_chi2(sys.H_pos.topRows(n), sys.y.head(n));
}

FitChi2 phase_fit_chi2(const DdSystem& sys, const Eigen::VectorXd& n_cyc) {
  const long m0 = sys.n_code, np = sys.n_phase;
  if (np <= 3 || n_cyc.size() != np || sys.H_amb.cols() != np || sys.y.size() < m0 + np) return {};
  const Eigen::VectorXd y = sys.y.segment(m0, np) - sys.H_amb.block(m0, 0, np, np) * n_cyc;
  return position_fit_chi2(sys.H_pos.middleRows(m0, np), y);
}

void StochasticScale::begin_epoch() {
  k_code_ = code_.factor();
  k_phase_ = phase_.factor();
}

void StochasticScale::scale(DdCandidates& c) const {
  for (auto& k : c.list) {
    k.var_code_sd_m2 *= k_code_;
    k.var_phase_sd_m2 *= k_phase_;
  }
}

void StochasticScale::observe_float(const gnss::GpsTime& t, const DdSystem& sys) {
  const FitChi2 f = code_fit_chi2(sys);
  code_.add(t, f.chi2, f.dof, k_code_);
}

void StochasticScale::observe_fixed(const gnss::GpsTime& t, const DdSystem& sys, const Eigen::VectorXd& n_cyc) {
  const FitChi2 f = phase_fit_chi2(sys, n_cyc);
  phase_.add(t, f.chi2, f.dof, k_phase_);
}

}  // namespace ldrn::rtk
