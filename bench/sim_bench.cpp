// Speed of the controller and the simulator: >= 10 million controller steps per second on one
// core, and a 1000-run Monte Carlo of fig12 (30 s each) in under 2 s on the 2 cores. Results:
// docs/benchmarks.md, "## sim". Baselines measured in the same run: a bare PI step written inline (the
// cost of Algorithm 1 without estimator or predictor), and the same Monte Carlo on one thread.
#include <benchmark/benchmark.h>

#include <cmath>

#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/runtime/controller.h"
#include "wncs/sim/loop.hpp"

namespace {

using namespace wncs;

const System& paper() {
  static System s = system_from_config(Config::builtin_default());
  return s;
}

// Baseline: Algorithm 1's PI alone, inline, same float arithmetic.
void BM_BarePiStep(benchmark::State& st) {
  float i_sum = 0, y = 0, drive = 0;
  for (auto _ : st) {
    float e2 = 100.0f - y;
    drive = e2 * 1.69f + i_sum * 0.1488f;
    i_sum = std::fmin(std::fmax(i_sum + e2, -1714.0f), 1714.0f);
    drive = std::fmin(std::fmax(drive, 0.0f), 255.0f);
    y += 0.0831f * drive - 0.0779f * y;  // a first-order plant so the loop does something
    benchmark::DoNotOptimize(drive);
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_BarePiStep);

// One full controller step of the runtime: tick (estimator rules, ASP coefficient re-evaluation when t_m
// changed), feedback (PI + predictor (12)), send record. The RTT alternates so t_m changes every step.
void BM_ControllerStep(benchmark::State& st) {
  sim::SimOptions o;
  o.predictor = static_cast<sim::PredictorKind>(st.range(0));
  static wncs_ctrl_config cfg;
  cfg = runtime::make_controller_config(sim::make_design(paper(), o)).config;
  wncs_controller ctl;
  wncs_ctrl_init(&ctl, &cfg, 0);
  std::uint32_t t = 0;
  std::uint16_t seq = 0, prev = WNCS_SEQ_NONE;
  float y = 0;
  for (auto _ : st) {
    t += 20000;
    wncs_ctrl_on_tick(&ctl, t);
    float d = wncs_ctrl_on_feedback(&ctl, prev, y, t + 3000 + (seq & 7u) * 1000u, &seq);
    wncs_ctrl_on_sent(&ctl, seq, t + 3000);
    prev = seq;
    y += 0.0831f * d - 0.0779f * y;
    benchmark::DoNotOptimize(d);
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_ControllerStep)->Arg(0)->Arg(1)->Arg(2)->ArgNames({"predictor"});

// 1000 runs of fig12, 30 s each; threads = 1 (baseline) and 2.
void BM_MonteCarloFig12(benchmark::State& st) {
  sim::SimOptions o = sim::scenario("fig12");
  o.duration = 30;
  for (auto _ : st) {
    auto r =
        sim::monte_carlo(sim::make_design(paper(), o), sim::run_options(o), 1000, static_cast<unsigned>(st.range(0)));
    benchmark::DoNotOptimize(r.stable_share);
  }
  st.SetItemsProcessed(st.iterations() * 1000);
}
BENCHMARK(BM_MonteCarloFig12)
    ->Arg(1)
    ->Arg(2)
    ->ArgNames({"threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
