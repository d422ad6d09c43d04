// Speed of `wncs design pi --scenario fig12 --objective cost`: NLopt over (Kp, Ki), one
// jump-linear analysis of the fig12 loop (asp, uniform:0.37:0.636, 196 modes with the start-up) per candidate,
// 3 starts x 40 evaluations, then the figures of both gain pairs (without the command's simulate check).
// Baseline in the same process: loop_bench's, the constant-delay analysis of the same asp loop at 32 samples
// (one dense eigenvalue problem); also one candidate's analysis alone (`analyze_jump`, the paper's gains,
// tol 1e-8 as the objective uses it). Results: docs/benchmarks.md, "## design".
#include <benchmark/benchmark.h>

#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/loop/constant.hpp"
#include "wncs/loop/jump.hpp"
#include "wncs/sim/loop.hpp"
#include "wncs/tune/pi.hpp"

namespace {

using namespace wncs;

const Config& config() {
  static Config c = Config::builtin_default();
  return c;
}
const System& paper() {
  static System s = system_from_config(config());
  return s;
}

/// The options `wncs design pi --scenario fig12 --objective cost` builds (cli/cmd_design_pi.cpp).
tune::TuneOptions fig12_cost() {
  const sim::SimOptions o = sim::scenario("fig12", sim::design_settings(config(), paper()));
  tune::TuneOptions t;
  t.objective = tune::Objective::cost;
  t.loop.predictor = o.predictor;
  t.loop.series = o.series;
  t.loop.tm_fixed = o.tm_fixed;
  t.loop.tm_min = o.tm_min;
  t.loop.tm_max = o.tm_max;
  t.loop.fractional = o.fractional;
  t.loop.config = &config();
  t.setpoint = o.setpoint;
  t.tm_initial = o.tm_initial;
  t.seed = o.seed;
  t.duration = o.duration;
  t.delay = loop::round_trip_distribution(o.network, paper().T);
  return t;
}

void BM_ConstantDelayBaseline(benchmark::State& st) {
  const loop::LoopModel m(paper(), fig12_cost().loop);
  for (auto _ : st) benchmark::DoNotOptimize(loop::analyze_delay(m, 32, 0.64, false).spectral_radius);
}
BENCHMARK(BM_ConstantDelayBaseline)->Unit(benchmark::kMillisecond);

void BM_OneJumpAnalysis(benchmark::State& st) {
  const auto t = fig12_cost();
  const loop::LoopModel m(paper(), t.loop);
  loop::JumpOptions jo;
  jo.tm_initial = t.tm_initial;
  jo.setpoint = t.setpoint;
  jo.tol = 1e-8;
  for (auto _ : st) benchmark::DoNotOptimize(loop::analyze_jump(m, *t.delay, jo).cost);
}
BENCHMARK(BM_OneJumpAnalysis)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_DesignPiFig12Cost(benchmark::State& st) {
  const auto t = fig12_cost();
  double kp = 0, ki = 0;
  int evals = 0;
  for (auto _ : st) {
    const auto r = tune::tune_pi(paper(), t);
    kp = r.designed.kp;
    ki = r.designed.ki;
    evals = r.evaluations;
  }
  st.counters["kp"] = kp;
  st.counters["ki"] = ki;
  st.counters["evaluations"] = evals;
}
BENCHMARK(BM_DesignPiFig12Cost)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
