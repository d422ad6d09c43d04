// wncs.sim: the networked loop of Fig. 6 in software (`wncs simulate`): one run with its traces as numpy
// arrays, or a Monte Carlo of runs (lib/sim). The settings: the system file's [sim], then a scenario, then the
// keywords (lib/sim's option table: the flags' names, ranges and messages).
#include <fmt/format.h>

#include <cmath>

#include "common.hpp"
#include "wncs/codegen/fail_safe.hpp"
#include "wncs/design/plausible.hpp"
#include "wncs/freq/run_stepinfo.hpp"
#include "wncs/freq/stepinfo.hpp"
#include "wncs/sim/finite.hpp"
#include "wncs/sim/loop.hpp"
#include "wncs/sim/options.hpp"

namespace wncs::python {
namespace {

struct Run {
  sim::SimResult r;
  sim::SimOptions o;
  std::string scenario;
  std::optional<freq::StepInfo> step;
};

struct MonteCarlo {
  sim::MonteCarloResult r;
  sim::SimOptions o;
  std::string scenario;
  std::string network, predictor;
};

const std::vector<std::string> kSimSkip{"runs", "threads", "quiet", "csv", "events", "plot"};
const std::vector<std::string> kMcSkip{"runs", "quiet", "csv", "events", "plot"};

/// The settings of a run as simulate reads them: [sim] of the file, the scenario, the keywords, [codegen]'s
/// fail-safe (link_timeout, safe_drive); the delays' plausibility (ms typed as seconds) as simulate checks it.
std::pair<PySystem, sim::SimOptions> settings(const py::object& system, const py::object& scenario,
                                              bool allow_implausible, const py::kwargs& kw,
                                              const std::vector<std::string>& skip, const char* fn) {
  PySystem s = as_system(system);
  const System sys = system_from_config(s.cfg);
  sim::SimOptions o = sim::design_settings(s.cfg, sys);
  if (!scenario.is_none()) o = sim::scenario(std::string(py::str(scenario)), o);
  apply_kwargs(sim::sim_option_table(), o, kw, skip, fn);
  codegen::apply_fail_safe(s.cfg, sys, o);  // the nodes' fail-safe, as simulate and this file's firmware run it
  implausible(design::implausible_run_delays(o.network, sys, o.duration), allow_implausible);
  s.sys = sys;
  return {std::move(s), o};
}

using sim::require_finite;  // lib/sim finite.hpp

py::dict dist(const sim::Distribution& d) {
  auto v = [](double x) { return std::isfinite(x) ? py::object(py::float_(x)) : py::object(py::none()); };
  py::dict j;
  j["median"] = v(d.median);
  j["p95"] = v(d.p95);
  j["min"] = v(d.min);
  j["max"] = v(d.max);
  j["runs"] = d.count;
  return j;
}

std::string doc_of(const char* head, const std::vector<std::string>& skip) {
  return std::string(head) + kwargs_doc(sim::sim_option_table(), sim::SimOptions{}, skip);
}

}  // namespace

void bind_sim(py::module_& top) {
  py::module_ m = top.def_submodule("sim", "The networked loop simulated: one run, Monte Carlo (lib/sim).");

  Record<Run>(m, "Run", "One simulated run (`wncs simulate --format json`), its traces as numpy arrays.")
      .field("stable", [](const Run& x) { return x.r.metrics.stable; })
      .field("oscillating", [](const Run& x) { return x.r.metrics.oscillating; })
      .field("iae", [](const Run& x) { return x.r.metrics.iae; })
      .field("ise", [](const Run& x) { return x.r.metrics.ise; })
      .field("overshoot_percent", [](const Run& x) { return x.r.metrics.overshoot_percent; })
      .field(
          "settling_time", [](const Run& x) { return x.r.metrics.settling_time; }, "5 % band [s]")
      .field("settled", [](const Run& x) { return x.r.metrics.settled; })
      .field("steady_state_error", [](const Run& x) { return x.r.metrics.steady_state_error; })
      .field("duty_min_percent", [](const Run& x) { return x.r.metrics.duty_min_percent; })
      .field("duty_max_percent", [](const Run& x) { return x.r.metrics.duty_max_percent; })
      .field("saturation_percent", [](const Run& x) { return x.r.metrics.saturation_percent; })
      .field(
          "step_info", [](const Run& x) { return x.step; }, "stepinfo at settling_band (None: no step)")
      .field("counters",
             [](const Run& x) {
               const auto& c = x.r.counters;
               py::dict d;
               d["ticks"] = c.ticks;
               d["controller_steps"] = c.controller_steps;
               d["drives_sent"] = c.drives_sent;
               d["drives_lost"] = c.drives_lost;
               d["feedback_sent"] = c.feedback_sent;
               d["feedback_lost"] = c.feedback_lost;
               d["drives_duplicated"] = c.drives_duplicated;
               d["feedback_duplicated"] = c.feedback_duplicated;
               return d;
             })
      .field("predictor", [](const Run& x) { return x.r.predictor; })
      .field("series",
             [](const Run& x) {
               return x.o.predictor == sim::PredictorKind::none || x.o.predictor == sim::PredictorKind::dsp
                          ? std::optional<std::string>()
                          : std::optional<std::string>(x.o.series);
             })
      .field("delay", [](const Run& x) { return x.r.network; })
      .field("loss", [](const Run& x) { return x.o.network.loss; })
      .field("setpoint", [](const Run& x) { return x.o.setpoint; })
      .field("duration", [](const Run& x) { return x.o.duration; })
      .field("seed", [](const Run& x) { return x.o.seed; })
      .field(
          "t", [](const Run& x) { return array(x.r.trace.t); },
          "[s], every T (a run of more than 200000 periods: every ceil(periods / 200000) T)")
      .field(
          "y", [](const Run& x) { return array(x.r.trace.y); }, "plant output (speed)")
      .field(
          "r", [](const Run& x) { return array(x.r.trace.setpoint); }, "set-point")
      .field(
          "duty_percent", [](const Run& x) { return array(x.r.trace.drive_percent); }, "drive applied [%]")
      .field(
          "rtt", [](const Run& x) { return array(x.r.trace.rtt); }, "last measured round trip [s]")
      .field(
          "tm", [](const Run& x) { return array(x.r.trace.tm); }, "estimated t_m [s]")
      .done();

  Record<MonteCarlo>(m, "MonteCarlo", "A Monte Carlo of runs (`wncs simulate --runs N --format json`).")
      .field("runs", [](const MonteCarlo& x) { return x.r.runs; })
      .field("threads", [](const MonteCarlo& x) { return x.r.threads; })
      .field("predictor", [](const MonteCarlo& x) { return x.predictor; })
      .field("delay", [](const MonteCarlo& x) { return x.network; })
      .field("stable_share", [](const MonteCarlo& x) { return x.r.stable_share; })
      .field("oscillating_share", [](const MonteCarlo& x) { return x.r.oscillating_share; })
      .field(
          "iae", [](const MonteCarlo& x) { return dist(x.r.iae); }, "median, p95, min, max, runs")
      .field("ise", [](const MonteCarlo& x) { return dist(x.r.ise); })
      .field("overshoot_percent", [](const MonteCarlo& x) { return dist(x.r.overshoot_percent); })
      .field("settling_time", [](const MonteCarlo& x) { return dist(x.r.settling_time); })
      .field("steady_state_error", [](const MonteCarlo& x) { return dist(x.r.steady_state_error); })
      .field("duty_min_percent", [](const MonteCarlo& x) { return dist(x.r.duty_min_percent); })
      .field("duty_max_percent", [](const MonteCarlo& x) { return dist(x.r.duty_max_percent); })
      .field("saturation_percent", [](const MonteCarlo& x) { return dist(x.r.saturation_percent); })
      .field("step_info",
             [](const MonteCarlo& x) {
               const auto& s = x.r.step;
               py::dict d;
               d["settling_band"] = s.settling_band;
               d["rise_time"] = dist(s.rise_time);
               d["settling_time"] = dist(s.settling_time);
               d["overshoot_percent"] = dist(s.overshoot_percent);
               d["undershoot_percent"] = dist(s.undershoot_percent);
               d["peak"] = dist(s.peak);
               d["peak_time"] = dist(s.peak_time);
               d["steady_state_error"] = dist(s.steady_state_error);
               return d;
             })
      .field(
          "per_run",
          [](const MonteCarlo& x) {
            std::vector<double> iae, ise, os, st;
            std::vector<bool> stable;
            for (const auto& r : x.r.per_run) {
              iae.push_back(r.iae);
              ise.push_back(r.ise);
              os.push_back(r.overshoot_percent);
              st.push_back(r.settling_time);
              stable.push_back(r.stable);
            }
            py::dict d;
            d["iae"] = array(iae);
            d["ise"] = array(ise);
            d["overshoot_percent"] = array(os);
            d["settling_time"] = array(st);
            d["stable"] = py::array(py::cast(stable));
            return d;
          },
          "each run's metrics as arrays, in run order")
      .done();

  m.def("scenarios", &sim::scenario_names, "The named scenarios of section 6 (fig10, fig11, fig12).");

  const std::string sim_doc = doc_of(
      "simulate(system, scenario=None, *, allow_implausible=False, **options) -> Run\n\n"
      "One run of the networked loop (`wncs simulate`): the lib/runtime controller (estimator, Smith predictor, "
      "PI of Algorithm 1), the network's random delays, loss and duplicates, the plant integrated exactly. "
      "Settings: the file's [sim], then the scenario (fig10, fig11, fig12), then the keywords. Deterministic for a "
      "seed.\n\n",
      kSimSkip);
  m.def(
      "simulate",
      [](const py::object& system, const py::object& scenario, bool allow_implausible, const py::kwargs& kw) {
        auto [s, o] = settings(system, scenario, allow_implausible, kw, kSimSkip, "simulate");
        Run x;
        x.o = o;
        x.scenario = scenario.is_none() ? "" : std::string(py::str(scenario));
        const design::Design design = sim::make_design(s.sys, o, sim::design_source(s.cfg));
        x.r = nogil([&] { return sim::simulate(design, sim::run_options(o)); });
        require_finite(x.r);
        freq::StepInfoOptions si;
        si.settling_band = o.settling_band;
        si.target = o.setpoint;  // the run's set-point (keyword, scenario, else the file's), as simulate does
        x.step = freq::run_step_info(x.r, si);  // a thinned trace: the run's own, over every sample
        return x;
      },
      py::arg("system"), py::arg("scenario") = py::none(), py::kw_only(), py::arg("allow_implausible") = false,
      sim_doc.c_str());

  const std::string mc_doc = doc_of(
      "monte_carlo(system, runs, scenario=None, *, allow_implausible=False, **options) -> MonteCarlo\n\n"
      "runs independent runs (run i seeded from seed and i; the result does not depend on threads), their "
      "metrics' median, p95, min and max and each run's metrics (`wncs simulate --runs`).\n\n",
      kMcSkip);
  m.def(
      "monte_carlo",
      [](const py::object& system, const py::object& runs, const py::object& scenario, bool allow_implausible,
         const py::kwargs& kw) {
        auto [s, o] = settings(system, scenario, allow_implausible, kw, kMcSkip, "monte_carlo");
        for (const auto& r : sim::sim_option_table())
          if (keyword_of(r.flag, r.key) == "runs") r.set(o, option_value(r.type, r.range, runs, "runs"), "runs");
        MonteCarlo x;
        x.o = o;
        const design::Design design = sim::make_design(s.sys, o, sim::design_source(s.cfg));
        const sim::RunOptions run = sim::run_options(o);
        x.r = nogil([&] { return sim::monte_carlo(design, run, o.runs, o.threads); });
        x.network = design::describe(o.network);
        x.predictor = sim::predictor_name(o.predictor);
        return x;
      },
      py::arg("system"), py::arg("runs"), py::arg("scenario") = py::none(), py::kw_only(),
      py::arg("allow_implausible") = false, mc_doc.c_str());
}

}  // namespace wncs::python
