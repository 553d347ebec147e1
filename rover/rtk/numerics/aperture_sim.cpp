#include "rover/rtk/numerics/aperture_sim.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>

#include "rover/rtk/numerics/lambda.hpp"
#include "rover/rtk/numerics/srif.hpp"

namespace ldrn::rtk {
namespace {

constexpr double kLambdaL1_m = 0.19029367279836487;  // GPS L1
constexpr double kLambdaL2_m = 0.24421021342456825;  // GPS L2
constexpr double kLambdaL5_m = 0.25482804879085386;  // GPS L5 / Galileo E5a

double log_uniform(SimRng& rng, double lo, double hi) {
  return lo * std::exp(rng.uniform() * std::log(hi / lo));
}

// Whitened DD rows of one frequency over sats[0..ns) (sats[0] is the reference).
// los: ns×3 unit line-of-sight vectors; sig_*: undifferenced σ (m) per satellite.
void add_frequency(const Eigen::MatrixXd& los, const Eigen::VectorXd& sig_code_m,
                   const Eigen::VectorXd& sig_phase_m, int ns, int n_col0, int n_total,
                   double lambda_m, std::vector<Eigen::MatrixXd>& Hx_blocks,
                   std::vector<Eigen::MatrixXd>& Hn_blocks) {
  const int nd = ns - 1;
  Eigen::MatrixXd Dop = Eigen::MatrixXd::Zero(nd, ns);
  for (int i = 0; i < nd; ++i) {
    Dop(i, 0) = -1.0;
    Dop(i, i + 1) = 1.0;
  }
  const Eigen::MatrixXd Hx = -Dop * los.topRows(ns);  // DD range w.r.t. rover position
  const Eigen::VectorXd y = Eigen::VectorXd::Zero(nd);
  for (int kind = 0; kind < 2; ++kind) {
    const Eigen::VectorXd sig = (kind == 0 ? sig_code_m : sig_phase_m).head(ns);
    const Eigen::MatrixXd C = Dop * sig.array().square().matrix().asDiagonal() * Dop.transpose();
    Eigen::MatrixXd Hn = Eigen::MatrixXd::Zero(nd, n_total);
    if (kind == 1) Hn.block(0, n_col0, nd, nd) = lambda_m * Eigen::MatrixXd::Identity(nd, nd);
    Eigen::MatrixXd H(nd, 3 + n_total);
    H << Hx, Hn;
    const auto w = whiten(H, y, C);
    Hx_blocks.push_back(w->H.leftCols(3));
    Hn_blocks.push_back(w->H.rightCols(n_total));
  }
}

// Scale s with 1 − P_s,B(s·D) = pf (bisection in log s; P_s,B decreases with s).
double scale_for_pf(const Eigen::VectorXd& D, double pf) {
  double lo = std::log(1e-12 / D.maxCoeff());
  double hi = std::log(1e6 / D.minCoeff());
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double f = 1.0 - bootstrap_success_rate((std::exp(mid) * D).eval());
    if (f < pf)
      lo = mid;
    else
      hi = mid;
    if (hi - lo < 1e-13) break;
  }
  return std::exp(0.5 * (lo + hi));
}

}  // namespace

double SimRng::uniform() {
  // 53 random bits, shifted off zero: (k + 0.5) / 2^53 ∈ (0, 1).
  const std::uint64_t k = eng_() >> 11;
  return (static_cast<double>(k) + 0.5) * 0x1.0p-53;
}

double SimRng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = uniform();
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double th = 2.0 * std::numbers::pi * u2;
  spare_ = r * std::sin(th);
  has_spare_ = true;
  return r * std::cos(th);
}

std::uint64_t cell_seed(std::uint64_t seed, int dim, int bin) {
  // splitmix64 finaliser over a simple combination.
  std::uint64_t x = seed ^ (static_cast<std::uint64_t>(dim) * 0x9E3779B97F4A7C15ULL) ^
                    (static_cast<std::uint64_t>(bin + 1) * 0xC2B2AE3D27D4EB4FULL);
  x ^= x >> 30;
  x *= 0xBF58476D1CE4E5B9ULL;
  x ^= x >> 27;
  x *= 0x94D049BB133111EBULL;
  x ^= x >> 31;
  return x;
}

Eigen::MatrixXd random_ambiguity_covariance(int dim, SimRng& rng) {
  const bool dual = dim >= 2 && rng.uniform() < 0.5;
  const int n1 = dual ? (dim + 1) / 2 : dim;
  const int n2 = dim - n1;
  const int ns = n1 + 1;
  // Random sky, sorted by elevation (highest = reference, index 0).
  std::vector<std::pair<double, double>> sky(static_cast<std::size_t>(ns));
  const double el_min = 10.0 * std::numbers::pi / 180.0;
  for (auto& s : sky) {
    s.first = std::asin(std::sin(el_min) + rng.uniform() * (1.0 - std::sin(el_min)));
    s.second = 2.0 * std::numbers::pi * rng.uniform();
  }
  std::sort(sky.begin(), sky.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  Eigen::MatrixXd los(ns, 3);
  Eigen::VectorXd sig_code(ns), sig_phase(ns);
  const double code_zenith_m = log_uniform(rng, 0.2, 1.5);
  const double phase_zenith_m = log_uniform(rng, 0.002, 0.006);
  for (int i = 0; i < ns; ++i) {
    const double el = sky[static_cast<std::size_t>(i)].first;
    const double az = sky[static_cast<std::size_t>(i)].second;
    los.row(i) << std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el);
    sig_code(i) = code_zenith_m / std::sin(el);
    sig_phase(i) = phase_zenith_m / std::sin(el);
  }
  std::vector<Eigen::MatrixXd> hx, hn;
  add_frequency(los, sig_code, sig_phase, ns, 0, dim, kLambdaL1_m, hx, hn);
  if (n2 > 0) {
    const double lambda2 = rng.uniform() < 0.5 ? kLambdaL2_m : kLambdaL5_m;
    add_frequency(los, sig_code, sig_phase, n2 + 1, n1, dim, lambda2, hx, hn);
  }
  int m = 0;
  for (const auto& h : hx) m += static_cast<int>(h.rows());
  Eigen::MatrixXd Hx(m, 3), Hn(m, dim);
  int r = 0;
  for (std::size_t b = 0; b < hx.size(); ++b) {
    const auto rows = hx[b].rows();
    Hx.middleRows(r, rows) = hx[b];
    Hn.middleRows(r, rows) = hn[b];
    r += static_cast<int>(rows);
  }
  // Position prior: from nearly diffuse (fresh start) to a few cm (propagated fixed state).
  const double sig_prior_m = log_uniform(rng, 0.02, 100.0);
  SrifState prior{Eigen::MatrixXd::Identity(3, 3) / sig_prior_m, Eigen::VectorXd::Zero(3)};
  const MixedSolve ms = solve_mixed(prior, Hx, Hn, Eigen::VectorXd::Zero(m));
  const Eigen::MatrixXd U =
      ms.R_n.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(dim, dim));
  Eigen::MatrixXd Q = U * U.transpose();
  return 0.5 * (Q + Q.transpose());
}

std::vector<DifferenceSample> simulate_difference_cell(const CellOptions& opt) {
  std::vector<DifferenceSample> out;
  out.reserve(static_cast<std::size_t>(opt.n_geometries) *
              static_cast<std::size_t>(opt.samples_per_geometry));
  SimRng rng(opt.seed);
  SearchWorkspace ws;
  const int n = opt.dim;
  Eigen::VectorXd eps(n), zhat(n);
  for (int g = 0; g < opt.n_geometries; ++g) {
    Reduction red;
    for (int attempt = 0; attempt < 10 && !red.ok; ++attempt)
      red = lambda_reduce(random_ambiguity_covariance(n, rng));
    if (!red.ok) continue;
    const double s = scale_for_pf(red.D, opt.pf_ils);
    const Eigen::VectorXd D = s * red.D;
    const Eigen::VectorXd sqrtD = D.cwiseSqrt();
    const Eigen::MatrixXd Lt = red.L.transpose();
    for (int k = 0; k < opt.samples_per_geometry; ++k) {
      for (int i = 0; i < n; ++i) eps(i) = sqrtD(i) * rng.normal();
      zhat.noalias() = Lt.triangularView<Eigen::Upper>() * eps;  // ẑ ~ N(0, Lᵀ D L)
      const SearchResult res = ils_search(red.L, D, zhat, 2, &ws);
      if (!res.ok) continue;
      out.push_back({res.q(1) - res.q(0), res.candidates.col(0).isZero(0.0)});
    }
  }
  return out;
}

double fixed_failure_rate_mu(const std::vector<DifferenceSample>& samples, double target_pf,
                             double confidence_z) {
  std::vector<double> wrong;
  for (const auto& s : samples)
    if (!s.correct) wrong.push_back(s.diff);
  const double expected = target_pf * static_cast<double>(samples.size());
  const auto allowed = static_cast<std::size_t>(
      std::max(0.0, std::floor(expected - confidence_z * std::sqrt(expected))));
  if (wrong.size() <= allowed) return 0.0;
  // The (allowed+1)-th largest wrong difference must be rejected: μ just above it.
  std::nth_element(wrong.begin(), wrong.begin() + static_cast<std::ptrdiff_t>(allowed),
                   wrong.end(), std::greater<>());
  return std::nextafter(wrong[allowed], std::numeric_limits<double>::infinity());
}

ApertureRates evaluate_difference_threshold(const std::vector<DifferenceSample>& samples,
                                            double mu) {
  ApertureRates r;
  if (samples.empty()) return r;
  std::size_t ok = 0, bad = 0;
  for (const auto& s : samples) {
    if (!difference_test_accepts(0.0, s.diff, mu)) continue;
    (s.correct ? ok : bad)++;
  }
  const auto n = static_cast<double>(samples.size());
  r.p_success = static_cast<double>(ok) / n;
  r.p_fail = static_cast<double>(bad) / n;
  r.p_undecided = 1.0 - r.p_success - r.p_fail;
  return r;
}

DifferenceTestTable build_difference_table(const TableOptions& opt) {
  DifferenceTestTable t;
  t.target_pf = opt.target_pf;
  t.dims = opt.dims;
  t.pf_ils_bins = opt.pf_bins;
  for (int dim : opt.dims) {
    std::vector<double> row;
    double running = 0.0;
    for (std::size_t b = 0; b < opt.pf_bins.size(); ++b) {
      double mu = 0.0;
      if (opt.pf_bins[b] > opt.target_pf) {
        CellOptions c;
        c.dim = dim;
        c.pf_ils = opt.pf_bins[b];
        c.n_geometries = opt.n_geometries;
        c.samples_per_geometry = opt.samples_per_geometry;
        c.seed = cell_seed(opt.seed, dim, static_cast<int>(b));
        mu = fixed_failure_rate_mu(simulate_difference_cell(c), opt.target_pf, opt.confidence_z);
      }
      running = std::max(running, mu);
      row.push_back(running);
      if (opt.on_cell) opt.on_cell(dim, opt.pf_bins[b], running);
    }
    t.mu.push_back(std::move(row));
  }
  return t;
}

}  // namespace ldrn::rtk
