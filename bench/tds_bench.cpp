// lib/tds speed (docs/benchmarks.md, "## tds"). Targets: the 4 rightmost roots of DDE (16) at one
// delay to 1e-12 in < 100 us; a 1000-delay sweep on [0.001, 1] in < 0.1 s; for n (N + 1) >= 5000 the sparse
// path >= 10x faster than dense. Each target has its baseline in the same run:
//   BM_Paper4Roots (automatic order)      vs BM_Paper4Roots_FixedOrder60 (a fixed high order, dense)
//   BM_PaperSweep1000/threads:2           vs BM_PaperSweep1000/threads:1
//   BM_Chain_Sparse/n:100 (nN = 5000)     vs BM_Chain_Dense/n:100 (same matrix, Eigen::EigenSolver), also n:40
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "wncs/tds/roots.hpp"

using namespace wncs;
using namespace wncs::tds;

namespace {

Dde paper_at(double tau) { return dde_from_config(Config::builtin_default()).at(tau); }

/// x' = tridiag(1, -2, 1) x - 0.8 x(t - 0.5), n states (decouples into scalar Lambert-W problems).
Dde chain(int n) {
  Dde d;
  d.A0 = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    d.A0(i, i) = -2;
    if (i + 1 < n) d.A0(i, i + 1) = d.A0(i + 1, i) = 1;
  }
  d.A = {-0.8 * Eigen::MatrixXd::Identity(n, n)};
  d.delays = {0.5};
  return d;
}

void BM_Paper4Roots(benchmark::State& st) {
  const Dde d = paper_at(0.3);
  RootsOptions o;
  o.count = 4;
  double worst = 0;
  for (auto _ : st) {
    RootsResult r = rightmost_roots(d, o);
    benchmark::DoNotOptimize(r);
    for (const auto& x : r.roots) worst = std::max(worst, x.residual);
  }
  st.counters["worst_residual"] = worst;
}
BENCHMARK(BM_Paper4Roots)->Unit(benchmark::kMicrosecond);

void BM_Paper4Roots_FixedOrder60(benchmark::State& st) {
  const Dde d = paper_at(0.3);
  RootsOptions o;
  o.count = 4;
  o.order = 60;
  o.path = Path::dense;
  for (auto _ : st) benchmark::DoNotOptimize(rightmost_roots(d, o));
}
BENCHMARK(BM_Paper4Roots_FixedOrder60)->Unit(benchmark::kMicrosecond);

void BM_PaperSweep1000(benchmark::State& st) {
  const Dde d = paper_at(0.1);
  std::vector<double> taus;
  for (int i = 0; i < 1000; ++i) taus.push_back(0.001 + 0.999 * i / 999.0);
  SweepOptions o;
  o.roots.count = 4;
  o.threads = static_cast<int>(st.range(0));
  for (auto _ : st) benchmark::DoNotOptimize(sweep_roots(d, taus, o));
}
BENCHMARK(BM_PaperSweep1000)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

/// n (N + 1) = states x (order + 1): 5000 = 100 x 50 (the target) and 2000 = 40 x 50 (dense still affordable).
void chain_roots(benchmark::State& st, Path path) {
  const Dde d = chain(static_cast<int>(st.range(0)));
  RootsOptions o;
  o.count = 6;
  o.order = 49;
  o.path = path;
  for (auto _ : st) benchmark::DoNotOptimize(rightmost_roots(d, o));
  st.counters["nN"] = static_cast<double>(st.range(0) * 50);
}
void BM_Chain_Sparse(benchmark::State& st) { chain_roots(st, Path::sparse); }
void BM_Chain_Dense(benchmark::State& st) { chain_roots(st, Path::dense); }
BENCHMARK(BM_Chain_Sparse)->ArgName("n")->Arg(40)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Chain_Dense)->ArgName("n")->Arg(40)->Arg(100)->Unit(benchmark::kMillisecond)->Iterations(1);

/// Random stable system of the DDE-BIFTOOL comparison (docs/benchmarks.md): n states, `ndel` delays in [0.5, 1.5],
/// seeded. A0 = Q (D + T) Q^T with D = diag(-1 .. -3) and a small strictly upper T; A_k with entries 0.2 / sqrt(n)
/// uniform in [-1, 1], so that ||A_k||_2 < 0.5 and the system is stable for every delay (|e^{-s tau}| <= 1 on
/// the right half plane).
Dde random_stable(int n, int ndel, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), pos(0, 1);
  Eigen::MatrixXd G(n, n), T = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) G(i, j) = u(rng), T(i, j) = j > i ? 0.1 * u(rng) / std::sqrt(n) : 0.0;
  for (int i = 0; i < n; ++i) T(i, i) = -1.0 - 2.0 * pos(rng);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
  Dde d;
  d.A0 = Q * T * Q.transpose();
  for (int k = 0; k < ndel; ++k) {
    Eigen::MatrixXd A(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = 0.2 * u(rng) / std::sqrt(n);
    d.A.push_back(A);
    d.delays.push_back(0.5 + pos(rng));
  }
  return d;
}

/// 4 rightmost roots of random_stable(n, ndel) with a path; the worst backward error is a counter.
void random_roots(benchmark::State& st, Path path) {
  const Dde d = random_stable(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)), 11);
  RootsOptions o;
  o.count = 4;
  o.path = path;
  double worst = 0;
  int N = 0;
  for (auto _ : st) {
    RootsResult r = rightmost_roots(d, o);
    benchmark::DoNotOptimize(r);
    for (const auto& x : r.roots) worst = std::max(worst, x.residual);
    N = r.order;
    if (!r.converged) st.SkipWithError(r.message.c_str());
  }
  st.counters["worst_residual"] = worst;
  st.counters["N"] = N;
}
void BM_Random_Auto(benchmark::State& st) { random_roots(st, Path::automatic); }
void BM_Random_Dense(benchmark::State& st) { random_roots(st, Path::dense); }
void BM_Random_Sparse(benchmark::State& st) { random_roots(st, Path::sparse); }
// The sizes of the DDE-BIFTOOL comparison: n = 200 with 1 and 3 delays, n = 1000 with 3 delays; the dense path as the
// in-run baseline where it is affordable on a shared machine (n = 20, 50).
BENCHMARK(BM_Random_Auto)
    ->ArgNames({"n", "delays"})
    ->Args({20, 1})
    ->Args({50, 1})
    ->Args({200, 1})
    ->Args({200, 3})
    ->Args({400, 3})
    ->Args({1000, 3})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
// Both paths at the sizes where the automatic choice switches between them (RootsOptions::sparse_threshold).
BENCHMARK(BM_Random_Sparse)
    ->ArgNames({"n", "delays"})
    ->Args({10, 1})
    ->Args({20, 1})
    ->Args({50, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_Random_Dense)
    ->ArgNames({"n", "delays"})
    ->Args({10, 1})
    ->Args({20, 1})
    ->Args({50, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
