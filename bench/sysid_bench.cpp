// lib/sysid speed: fitting 100,000 samples (the target is < 0.5 s), against baselines measured in the
// same run: the ARX initial guess alone, one exact simulation, and a 10,000-sample fit.
// Results: docs/benchmarks.md, "## sysid".
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "wncs/sysid/fit.hpp"

using namespace wncs::sysid;

namespace {

/// The paper's motor (4.159/(s + 3.888)) with dead time `theta`, PRBS-like PWM levels, jittered 0.02 s
/// sampling, 1 % noise.
IoData make(std::size_t n, double theta) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(-0.3, 0.3);
  IoData d;
  double t = 0, level = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 10 == 0) level = (rng() & 1) ? 200.0 : 60.0;
    d.t.push_back(t);
    d.u.push_back(level);
    d.y.push_back(0);
    t += 0.02 * (1 + U(rng));
  }
  d.y = simulate({4.159, 3.888, theta, 0.0}, d);
  std::normal_distribution<double> N(0, 1.4);
  for (double& y : d.y) y += N(rng);
  return d;
}

void BM_Fit(benchmark::State& st) {
  const bool delay = st.range(1) != 0;
  const IoData d = make(static_cast<std::size_t>(st.range(0)), delay ? 0.05 : 0.0);
  FitOptions o;
  o.model = delay ? Model::first_order_delay : Model::first_order;
  int evals = 0;
  for (auto _ : st) {
    FitResult r = fit(d, o);
    evals = r.evaluations;
    benchmark::DoNotOptimize(r.params.K);
  }
  st.counters["evaluations"] = evals;
}
BENCHMARK(BM_Fit)
    ->Args({10000, 0})
    ->Args({100000, 0})
    ->Args({10000, 1})
    ->Args({100000, 1})
    ->Unit(benchmark::kMillisecond);

void BM_ArxGuess(benchmark::State& st) {
  const IoData d = make(static_cast<std::size_t>(st.range(0)), 0.0);
  for (auto _ : st) benchmark::DoNotOptimize(arx_guess(d, {0, d.size()}, true, 0, Initial::rest).params.a);
}
BENCHMARK(BM_ArxGuess)->Arg(100000)->Unit(benchmark::kMillisecond);

void BM_Simulate(benchmark::State& st) {
  const IoData d = make(static_cast<std::size_t>(st.range(0)), 0.0);
  for (auto _ : st) benchmark::DoNotOptimize(simulate({4.159, 3.888, 0.05, 0.0}, d).back());
}
BENCHMARK(BM_Simulate)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
