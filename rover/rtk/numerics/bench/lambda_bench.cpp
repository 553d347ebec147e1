// LAMBDA throughput for geometry-like ambiguity covariances (n = 10, 20, 30).
#include <benchmark/benchmark.h>

#include "rover/rtk/numerics/aperture_sim.hpp"
#include "rover/rtk/numerics/lambda.hpp"

namespace {

using namespace ldrn::rtk;

struct Problem {
  Eigen::MatrixXd Q;
  std::vector<Eigen::VectorXd> floats;
};

// A model with bootstrapped failure bound ≈ 1e-3 (typical of a fixable epoch) and float draws.
Problem make_problem(int n) {
  SimRng rng(static_cast<std::uint64_t>(1000 + n));
  Problem p;
  p.Q = random_ambiguity_covariance(n, rng);
  const Reduction red = lambda_reduce(p.Q);
  double s = 1.0;
  for (int it = 0; it < 200; ++it) {  // crude scale search to P_f,B ≈ 1e-3
    const double pf = 1.0 - bootstrap_success_rate((s * red.D).eval());
    s *= pf > 1e-3 ? 0.95 : 1.05;
  }
  p.Q *= s;
  const Eigen::MatrixXd S = Eigen::LLT<Eigen::MatrixXd>(p.Q).matrixL();
  for (int k = 0; k < 64; ++k) {
    Eigen::VectorXd e(n);
    for (int i = 0; i < n; ++i) e(i) = rng.normal();
    p.floats.push_back(S * e + Eigen::VectorXd::Constant(n, 100.0 * k));
  }
  return p;
}

void BM_IlsLambda(benchmark::State& st) {
  const Problem p = make_problem(static_cast<int>(st.range(0)));
  std::size_t k = 0;
  for (auto _ : st) {
    IlsResult r = ils_lambda(p.floats[k++ % p.floats.size()], p.Q);
    benchmark::DoNotOptimize(r.q_best);
  }
}

void BM_Reduce(benchmark::State& st) {
  const Problem p = make_problem(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    Reduction r = lambda_reduce(p.Q);
    benchmark::DoNotOptimize(r.D.data());
  }
}

void BM_Search(benchmark::State& st) {
  const Problem p = make_problem(static_cast<int>(st.range(0)));
  const Reduction red = lambda_reduce(p.Q);
  std::vector<Eigen::VectorXd> zs;
  for (const auto& a : p.floats) zs.push_back(red.Z.transpose() * (a - a.array().round().matrix()));
  SearchWorkspace ws;
  std::size_t k = 0;
  for (auto _ : st) {
    SearchResult r = ils_search(red.L, red.D, zs[k++ % zs.size()], 2, &ws);
    benchmark::DoNotOptimize(r.q.data());
  }
}

}  // namespace

BENCHMARK(BM_IlsLambda)->Arg(10)->Arg(20)->Arg(30);
BENCHMARK(BM_Reduce)->Arg(10)->Arg(20)->Arg(30);
BENCHMARK(BM_Search)->Arg(10)->Arg(20)->Arg(30);
