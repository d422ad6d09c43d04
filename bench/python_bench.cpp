// The C++ side of the Python module's speed targets (docs/benchmarks.md, "## python"): the calls wncs.freq.step_info
// and wncs.tds.rightmost_roots make, timed here in Google Benchmark; bench/python_timing.py times the same calls
// from Python in one process with this program's figures as the baseline (a Python call cannot be timed from
// Google Benchmark), and the Monte Carlo against the CLI's. Targets: a call's overhead <= 5 us over the C++ call;
// the rightmost roots of DDE (16) within 1.5x of the C++ call; a Monte Carlo of 1000 runs within 1.1x of the CLI's.
#include <benchmark/benchmark.h>

#include <cmath>

#include "wncs/freq/stepinfo.hpp"
#include "wncs/tds/roots.hpp"

using namespace wncs;

namespace {

/// The 100-sample step response of a first-order lag (wncs.freq.step_info's input in python_timing.py).
void BM_StepInfo100(benchmark::State& st) {
  std::vector<double> t, y;
  for (int i = 0; i < 100; ++i) {
    t.push_back(0.05 * i);
    y.push_back(2.0 * (1 - std::exp(-t.back() / 0.5)));
  }
  freq::StepInfoOptions o;
  o.y_final = 2.0;
  for (auto _ : st) benchmark::DoNotOptimize(freq::step_info(t, y, o));
}
BENCHMARK(BM_StepInfo100)->Unit(benchmark::kMicrosecond);

/// The 4 rightmost roots of the paper's loop DDE at tau = 0.3 s (DDE (16)'s form with Ki/T per second, analyze roots'
/// default; tds_bench's BM_Paper4Roots; the Dde python_timing.py builds with wncs.tds.Dde), with the verdict the
/// binding adds.
void BM_Dde16Roots4(benchmark::State& st) {
  const tds::Dde d = tds::dde_from_config(Config::builtin_default()).at(0.3);
  tds::RootsOptions o;
  o.count = 4;
  for (auto _ : st) {
    tds::RootsResult r = tds::rightmost_roots(d, o);
    benchmark::DoNotOptimize(tds::classify(r.roots, 1e-9, tds::root_unit(d)));
  }
}
BENCHMARK(BM_Dde16Roots4)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
