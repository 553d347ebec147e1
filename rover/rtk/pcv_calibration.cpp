#include "rover/rtk/pcv_calibration.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "common/gnss/constants.hpp"

namespace ldrn::rtk {

namespace {

// Hat-function weights of elevation el_deg on the nodes (index of the left node, weight of it).
std::pair<int, double> locate(const std::vector<double>& nodes, double el_deg) {
  if (el_deg <= nodes.front()) return {0, 1.0};
  if (el_deg >= nodes.back()) return {static_cast<int>(nodes.size()) - 2, 0.0};
  int i = 0;
  while (el_deg > nodes[static_cast<size_t>(i + 1)]) ++i;
  const double w = (nodes[static_cast<size_t>(i + 1)] - el_deg) / (nodes[static_cast<size_t>(i + 1)] - nodes[static_cast<size_t>(i)]);
  return {i, w};
}

}  // namespace

std::vector<DdResidual> residuals_at(const EpochSolution& s, const gnss::Vec3& r_known) {
  std::vector<DdResidual> out = s.diag.residuals;
  const gnss::Vec3 d = r_known - s.r_ecef_m;
  for (auto& r : out) r.phase_m -= r.h_pos.dot(d);
  return out;
}

PcvCalibration calibrate_pcv(const std::vector<DdResidual>& residuals, const PcvCalibrationOptions& opt) {
  PcvCalibration out;
  std::vector<double> nodes;
  for (double e = opt.first_node_deg; e < 90.0 - 1e-9; e += opt.node_step_deg) nodes.push_back(e);
  nodes.push_back(90.0);
  const int n = static_cast<int>(nodes.size()) - 1;  // unknowns: nodes except 90° (p = 0 there)
  std::map<char, std::vector<const DdResidual*>> by_band;
  for (const auto& r : residuals) {
    if (std::abs(r.phase_m) > opt.max_residual_m) {
      ++out.residuals_rejected;
      continue;
    }
    by_band[r.freq.band].push_back(&r);
  }
  double ss_before = 0, ss_after = 0;
  for (const auto& [band, rs] : by_band) {
    const long m = static_cast<long>(rs.size());
    const long n_smooth = std::max(0, n - 1);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m + n_smooth, n);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(m + n_smooth);
    std::vector<int> support(nodes.size(), 0);
    auto add = [&](long row, double el_deg, double sign) {
      const auto [i, w] = locate(nodes, el_deg);
      if (i < n) A(row, i) += sign * w;
      if (i + 1 < n) A(row, i + 1) += sign * (1.0 - w);
      support[static_cast<size_t>(w >= 0.5 ? i : i + 1)] += 1;
    };
    for (long k = 0; k < m; ++k) {
      add(k, rs[static_cast<size_t>(k)]->el_sat_rad * gnss::kRadToDeg, 1.0);
      add(k, rs[static_cast<size_t>(k)]->el_ref_rad * gnss::kRadToDeg, -1.0);
      b(k) = rs[static_cast<size_t>(k)]->phase_m;
    }
    // Smoothness: (p[i-1] − 2 p[i] + p[i+1]) / σ_s ≈ 0, scaled to the residual noise (~σ of b).
    const double sigma_b = m > 0 ? std::max(1e-4, std::sqrt(b.head(m).squaredNorm() / static_cast<double>(m))) : 1e-3;
    const double ws = sigma_b / opt.smoothness_m;
    for (long i = 0; i < n_smooth; ++i) {
      const long r = m + i;
      A(r, i) = ws;
      if (i + 1 < n) A(r, i + 1) = -2.0 * ws;
      if (i + 2 < n) A(r, i + 2) = ws;  // the node at 90° is zero
    }
    const Eigen::VectorXd p = A.colPivHouseholderQr().solve(b);
    PcvTable t;
    for (double e = 0.0; e <= 90.0 + 1e-9; e += opt.node_step_deg) {
      t.el_deg.push_back(e);
      const auto [i, w] = locate(nodes, e);
      const double pi = i < n ? p(i) : 0.0, pj = i + 1 < n ? p(i + 1) : 0.0;
      t.pcv_m.push_back(w * pi + (1.0 - w) * pj);
      const auto [ni, nw] = locate(nodes, e);
      t.support.push_back(e < nodes.front() ? 0 : support[static_cast<size_t>(nw >= 0.5 ? ni : ni + 1)]);
    }
    ss_before += b.head(m).squaredNorm();
    ss_after += (b.head(m) - A.topRows(m) * p).squaredNorm();
    out.residuals_used += static_cast<size_t>(m);
    out.by_band[band] = std::move(t);
  }
  if (out.residuals_used > 0) {
    out.rms_before_m = std::sqrt(ss_before / static_cast<double>(out.residuals_used));
    out.rms_after_m = std::sqrt(ss_after / static_cast<double>(out.residuals_used));
  }
  return out;
}

}  // namespace ldrn::rtk
