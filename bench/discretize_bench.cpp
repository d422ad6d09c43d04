// lib/discretize speed: the per-sample cost of the adaptive predictor's coefficients (evaluate at a new tau,
// what the controller does whenever the delay estimate changes) against a hand-written baseline (the
// paper's DFR formulas f, h, i, j of eq. (11) typed in directly), and the one-off exact derivation.
#include <benchmark/benchmark.h>

#include "wncs/approx/series.hpp"
#include "wncs/discretize/emit.hpp"
#include "wncs/discretize/predictor.hpp"

using namespace wncs;
using namespace wncs::discretize;

namespace {
Plant paper_plant() { return Plant{TransferFunction{Poly{4.159}, Poly{3.888, 1.0}}, 0.0}; }
}  // namespace

// Baseline: the DFR coefficients as closed formulas in doubles (derived form, g = -f).
static void BM_Baseline_HandWrittenDfr(benchmark::State& st) {
  double tau = 0.24;
  for (auto _ : st) {
    const double r = 1.0 / (1.0 + tau * (49.0 + tau * 954.0));
    double c[7];
    c[0] = 8.15164 * tau * r;
    c[1] = -c[0];
    c[2] = (1.07776 + tau * (-45.18976 + tau * -2787.81696)) * r;
    c[3] = (-0.84448 + tau * (-49.0 + tau * 2713.63392)) * r;
    c[4] = (-0.92224 + tau * (45.18976 + tau * -879.81696)) * r;
    c[5] = c[6] = 0;
    benchmark::DoNotOptimize(c);
    tau += 1e-9;
  }
}
BENCHMARK(BM_Baseline_HandWrittenDfr);

static void BM_Evaluate_Dfr(benchmark::State& st) {
  const auto f = predictor_filter(approx::series_by_name("dfr"), paper_plant(), 0.02);
  double tau = 0.24;
  for (auto _ : st) {
    auto c = evaluate(f, tau);
    benchmark::DoNotOptimize(c);
    tau += 1e-9;
  }
}
BENCHMARK(BM_Evaluate_Dfr);

static void BM_Derive_Exact(benchmark::State& st) {
  const auto s = approx::series_by_name(st.range(0) == 2 ? "dfr" : "pade(4,4)");
  for (auto _ : st) {
    auto p = derive_predictor(s, paper_plant(), 0.02);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_Derive_Exact)->Arg(2)->Arg(4)->Unit(benchmark::kMicrosecond);

static void BM_EmitC(benchmark::State& st) {
  const auto p = derive_predictor(approx::series_by_name("dfr"), paper_plant(), 0.02);
  for (auto _ : st) {
    auto s = emit_c(p);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_EmitC)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
