// lib/approx speed: the exact ISE of one series at one delay (target < 20 us), the whole compare table
// (target < 10 ms), the ise2 fit, against a baseline measured in the same run: the same ISE by composite
// 8-point Gauss-Legendre quadrature of the partial-fraction step response (accuracy ~1e-12, as in the tests).
#include <benchmark/benchmark.h>

#include <cmath>
#include <complex>

#include "wncs/approx/compare.hpp"
#include "wncs/approx/fit.hpp"
#include "wncs/approx/ise.hpp"

using namespace wncs;
using namespace wncs::approx;

namespace {

double quadrature_ise(const Approximant& a, double tau) {
  static const double x[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                              0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static const double w[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                              0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const auto r = a.den.roots();
  const Poly d = a.den.derivative();
  std::vector<std::complex<double>> k;
  double slowest = 1e300;
  for (const auto& ri : r) {
    k.push_back(a.num(ri) / (ri * d(ri)));
    slowest = std::min(slowest, -ri.real());
  }
  auto e2 = [&](double t) {
    std::complex<double> y = 1.0;
    for (std::size_t i = 0; i < r.size(); ++i) y += k[i] * std::exp(r[i] * (t / tau));
    const double e = y.real() - (t >= tau ? 1.0 : 0.0);
    return e * e;
  };
  auto gauss = [&](double lo, double hi, int panels) {
    const double h = (hi - lo) / panels;
    double s = 0;
    for (int p = 0; p < panels; ++p)
      for (int i = 0; i < 8; ++i) s += w[i] * e2(lo + (p + 0.5) * h + 0.5 * h * x[i]);
    return s * 0.5 * h;
  };
  const double end = tau + tau * 25.0 / slowest;
  return gauss(0, tau, 200) + gauss(tau, end, std::max(400, static_cast<int>(40 * (end - tau) / tau)));
}

void BM_Baseline_QuadratureIse_DFR(benchmark::State& st) {
  const Approximant a = series_by_name("dfr");
  for (auto _ : st) benchmark::DoNotOptimize(quadrature_ise(a, 0.24));
}
BENCHMARK(BM_Baseline_QuadratureIse_DFR)->Unit(benchmark::kMicrosecond);

void BM_ExactIse_DFR(benchmark::State& st) {
  const Approximant a = series_by_name("dfr");
  for (auto _ : st) benchmark::DoNotOptimize(ise(a, 0.24));
}
BENCHMARK(BM_ExactIse_DFR)->Unit(benchmark::kMicrosecond);

void BM_ExactIse_Pade66(benchmark::State& st) {
  const Approximant a = pade(6, 6);
  for (auto _ : st) benchmark::DoNotOptimize(ise(a, 0.24));
}
BENCHMARK(BM_ExactIse_Pade66)->Unit(benchmark::kMicrosecond);

void BM_ExactIse_MarshallFiniteHorizon20s(benchmark::State& st) {
  const Approximant a = series_by_name("marshall");
  for (auto _ : st) benchmark::DoNotOptimize(ise(a, 0.04));
}
BENCHMARK(BM_ExactIse_MarshallFiniteHorizon20s)->Unit(benchmark::kMicrosecond);

void BM_CompareTable3(benchmark::State& st) {
  for (auto _ : st) benchmark::DoNotOptimize(compare(CompareOptions{}));
}
BENCHMARK(BM_CompareTable3)->Unit(benchmark::kMillisecond);

void BM_FitIse2(benchmark::State& st) {
  for (auto _ : st) benchmark::DoNotOptimize(fit(FitOptions{}));
}
BENCHMARK(BM_FitIse2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
