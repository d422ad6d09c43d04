// Speed of the jump-linear analysis: the fig12 distribution (uniform:0.37:0.636, round trips
// of 19..32 samples) with asp in <= 0.5 s and with dsp and a 1 s line in <= 2 s, spectral radius plus the
// expected step cost. Baseline in the same process: the constant-delay analysis of the same loop at the
// distribution's largest round trip (one dense eigenvalue problem). Results: docs/benchmarks.md, "## loop".
#include <benchmark/benchmark.h>

#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/loop/constant.hpp"
#include "wncs/loop/jump.hpp"
#include "wncs/sim/network.hpp"

namespace {

using namespace wncs;

const System& paper() {
  static System s = system_from_config(Config::builtin_default());
  return s;
}

loop::LoopModel model(loop::Predictor p) {
  loop::LoopOptions o;
  o.predictor = p;
  o.tm_max = 1.0;
  return loop::LoopModel(paper(), o);
}

void BM_ConstantDelayBaseline(benchmark::State& st) {
  const auto m = model(loop::Predictor::asp);
  for (auto _ : st) benchmark::DoNotOptimize(loop::analyze_delay(m, 32, 0.64, false).spectral_radius);
}
BENCHMARK(BM_ConstantDelayBaseline)->Unit(benchmark::kMillisecond);

void jump(benchmark::State& st, loop::Predictor p) {
  const auto m = model(p);
  const auto dist = loop::round_trip_distribution(sim::parse_delay_spec("uniform:0.37:0.636"), paper().T);
  double rho = 0;
  for (auto _ : st) {
    auto r = loop::analyze_jump(m, dist);
    rho = r.ms_spectral_radius;
    benchmark::DoNotOptimize(r.cost);
  }
  st.counters["ms_spectral_radius"] = rho;
}
void BM_JumpFig12Asp(benchmark::State& st) { jump(st, loop::Predictor::asp); }
void BM_JumpFig12Dsp1s(benchmark::State& st) { jump(st, loop::Predictor::dsp); }
BENCHMARK(BM_JumpFig12Asp)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_JumpFig12Dsp1s)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
