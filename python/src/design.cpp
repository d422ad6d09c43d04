// wncs.design: PI tuning of the networked loop (`wncs design pi`, lib/tune): Kp and Ki of eq. (3) for the
// largest stable constant delay, the expected step cost under a random delay, the median IAE of simulations or
// the spectral abscissa of DDE (15)-(16); the reference (the system's) and the designed gains side by side,
// each checked by a Monte Carlo with the same seeds. The settings and their checks are lib/tune's
// (request.hpp), the CLI's too.
#include <fmt/format.h>

#include <cmath>

#include "common.hpp"
#include "wncs/design/network.hpp"
#include "wncs/tune/request.hpp"

namespace wncs::python {
namespace {

struct Figures {
  tune::Figures f;
  sim::MonteCarloResult check;
  double tau = 0;
};

struct Design {
  tune::PiSettings s;
  tune::TuneResult r;
  Figures reference, designed;
};

template <class T>
std::optional<T> opt(const py::object& v, const char* what) {
  if (v.is_none()) return std::nullopt;
  if constexpr (std::is_same_v<T, std::string>) {
    if (!py::isinstance<py::str>(v)) throw py::type_error(std::string(what) + " must be a str");
    return std::string(py::str(v));
  } else if constexpr (std::is_same_v<T, int>) {
    const double x = as_double(v, what);
    if (!(x == std::floor(x)) || std::abs(x) > 2e9) throw InputError(fmt::format("{} must be a whole number", what));
    return static_cast<int>(x);
  } else {
    return as_double(v, what);
  }
}
std::optional<std::pair<double, double>> bounds(const py::object& v, const char* what) {
  if (v.is_none()) return std::nullopt;
  const std::vector<double> b = vector_of(v, what);
  if (b.size() != 2) throw InputError(fmt::format("{} must be (MIN, MAX)", what));
  return std::make_pair(b[0], b[1]);
}

}  // namespace

void bind_design(py::module_& top) {
  py::module_ m = top.def_submodule("design", "PI tuning of the networked loop (lib/tune).");

  Record<Figures>(m, "GainFigures", "Every figure of one gain pair (design pi's reference / designed).")
      .field("kp", [](const Figures& x) { return x.f.kp; })
      .field(
          "ki", [](const Figures& x) { return x.f.ki; }, "per sample (eq. (3))")
      .field(
          "margin_samples", [](const Figures& x) { return x.f.margin_samples; },
          "largest stable constant round trip [samples] (-1: unstable at 0)")
      .field(
          "margin", [](const Figures& x) { return x.f.margin; }, "[s]")
      .field("margin_limited", [](const Figures& x) { return x.f.margin_limited; })
      .field(
          "nominal_cost", [](const Figures& x) { return finite(x.f.nominal_cost); }, "step cost at round trip 0")
      .field(
          "ms_spectral_radius",
          [](const Figures& x) { return x.f.has_delay ? finite(x.f.ms_spectral_radius) : std::nullopt; },
          "under the random delay (None: no delay given)")
      .field("ms_stable",
             [](const Figures& x) { return x.f.has_delay ? std::optional<bool>(x.f.ms_stable) : std::nullopt; })
      .field(
          "cost", [](const Figures& x) { return x.f.has_delay ? finite(x.f.cost) : std::nullopt; },
          "expected step cost J under the random delay")
      .field(
          "abscissa",
          [](const Figures& x) -> py::object {
            if (!x.f.has_abscissa) return py::none();
            const auto& a = x.f.abscissa;
            py::dict d;
            d["tau"] = x.tau;
            d["value"] = a.value;
            d["root"] = a.root;
            d["residual"] = a.residual;
            d["multiplicity"] = a.multiplicity;
            return d;
          },
          "of DDE (15)-(16) at tau: {tau, value, root, residual, multiplicity}")
      .field("objective", [](const Figures& x) { return finite(x.f.objective); })
      .field(
          "check",
          [](const Figures& x) {
            py::dict d;
            d["iae_median"] = x.check.iae.median;
            d["overshoot_median"] = x.check.overshoot_percent.median;
            d["settling_median"] = x.check.settling_time.median;
            d["stable_share"] = x.check.stable_share;
            return d;
          },
          "the Monte Carlo check (runs, the same seeds for both pairs)")
      .done();

  Record<Design>(m, "PiDesign", "A PI design (`wncs design pi --format json`).")
      .field("objective", [](const Design& x) { return tune::objective_name(x.s.tune.objective); })
      .field("predictor", [](const Design& x) { return sim::predictor_name(x.s.sim.predictor); })
      .field("series",
             [](const Design& x) {
               const auto p = x.s.sim.predictor;
               return p == sim::PredictorKind::csp || p == sim::PredictorKind::asp
                          ? std::optional<std::string>(x.s.sim.series)
                          : std::nullopt;
             })
      .field("delay",
             [](const Design& x) {
               return x.s.have_delay ? std::optional<std::string>(design::describe(x.s.sim.network)) : std::nullopt;
             })
      .field("setpoint", [](const Design& x) { return x.s.tune.setpoint; })
      .field(
          "tau", [](const Design& x) { return x.s.tune.tau; }, "[s], of the abscissa")
      .field(
          "kp_max_drive", [](const Design& x) { return x.r.kp_max_drive; }, "the drive range's bound on Kp")
      .field(
          "ki_min_integral", [](const Design& x) { return x.r.ki_min_integral; },
          "the integral clamp's bound on Ki (0: none)")
      .field(
          "reference", [](const Design& x) { return x.reference; }, "the system's gains")
      .field("designed", [](const Design& x) { return x.designed; })
      .field("evaluations", [](const Design& x) { return x.r.evaluations; })
      .field("algorithm", [](const Design& x) { return x.r.algorithm; })
      .field("termination", [](const Design& x) { return x.r.termination; })
      .field(
          "runs", [](const Design& x) { return x.s.runs; }, "of each check")
      .field("seed", [](const Design& x) { return x.s.sim.seed; })
      .done();

  m.def(
      "tune_pi",
      [](const py::object& system, const py::object& objective, const py::object& scenario, const py::object& predictor,
         const py::object& series, const py::object& tm, const py::object& tm_max, const py::object& delay,
         const py::object& kp_range, const py::object& ki_range, const py::object& cost_weights,
         const py::object& cost_slack, const py::object& setpoint, const py::object& starts,
         const py::object& max_evals, const py::object& seed, const py::object& runs, const py::object& iae_runs,
         const py::object& max_overshoot, const py::object& tau) {
        PySystem ps = as_system(system);
        auto cfg = std::make_shared<Config>(ps.cfg);  // the settings' series point into it
        const System sys = system_from_config(*cfg);
        tune::PiRequest req;
        req.objective = opt<std::string>(objective, "objective");
        req.scenario = opt<std::string>(scenario, "scenario");
        req.predictor = opt<std::string>(predictor, "predictor");
        req.series = opt<std::string>(series, "series");
        req.delay = opt<std::string>(delay, "delay");
        req.tm = seconds_arg(tm, "tm");
        req.tm_max = seconds_arg(tm_max, "tm_max");
        req.tau = seconds_arg(tau, "tau");
        req.kp_range = bounds(kp_range, "kp_range");
        req.ki_range = bounds(ki_range, "ki_range");
        req.cost_weights = opt<double>(cost_weights, "cost_weights");
        req.cost_slack = opt<double>(cost_slack, "cost_slack");
        req.setpoint = opt<double>(setpoint, "setpoint");
        req.max_overshoot = opt<double>(max_overshoot, "max_overshoot");
        req.starts = opt<int>(starts, "starts");
        req.max_evals = opt<int>(max_evals, "max_evals");
        req.runs = opt<int>(runs, "runs");
        req.iae_runs = opt<int>(iae_runs, "iae_runs");
        if (!seed.is_none()) {
          const double v = as_double(seed, "seed");
          if (!(v >= 0 && v == std::floor(v) && v < 1.8e19)) throw InputError("seed must be a whole number >= 0");
          req.seed = static_cast<std::uint64_t>(v);
        }
        // A user's file (not the paper's built-in system): its open settings from its own loop, as the CLI's --config.
        req.user_file = cfg->source() != Config::builtin_default().source();
        Design x;
        x.s = tune::pi_settings(*cfg, sim::design_settings(*cfg, sys), req, keyword_name);
        tune::complete(x.s, *cfg, sys);
        if (x.s.plant.unstable) py::module_::import("warnings").attr("warn")("the plant is " + x.s.plant.describe());
        nogil([&] {
          x.r = tune::tune_pi(sys, x.s.tune);
          if (!x.r.feasible) return;
          const sim::RunOptions run = tune::check_run_options(x.s);
          x.reference = {x.r.reference,
                         tune::check_gains(*x.s.tune.sim, x.r.reference.kp, x.r.reference.ki, run, x.s.runs),
                         x.s.tune.tau};
          x.designed = {x.r.designed, tune::check_gains(*x.s.tune.sim, x.r.designed.kp, x.r.designed.ki, run, x.s.runs),
                        x.s.tune.tau};
        });
        if (!x.r.feasible) throw std::runtime_error(tune::infeasible_message(x.s.tune, x.r));
        x.s.tune.loop.config = nullptr;  // the Config is this call's
        return x;
      },
      py::arg("system"), py::kw_only(), py::arg("objective") = py::none(), py::arg("scenario") = py::none(),
      py::arg("predictor") = py::none(), py::arg("series") = py::none(), py::arg("tm") = py::none(),
      py::arg("tm_max") = py::none(), py::arg("delay") = py::none(), py::arg("kp_range") = py::none(),
      py::arg("ki_range") = py::none(), py::arg("cost_weights") = py::none(), py::arg("cost_slack") = py::none(),
      py::arg("setpoint") = py::none(), py::arg("starts") = py::none(), py::arg("max_evals") = py::none(),
      py::arg("seed") = py::none(), py::arg("runs") = py::none(), py::arg("iae_runs") = py::none(),
      py::arg("max_overshoot") = py::none(), py::arg("tau") = py::none(),
      "tune_pi(system, *, objective='delay-margin', scenario=None, predictor=None, series=None, tm=None, "
      "tm_max=None, delay=None, kp_range=(0.01, 10), ki_range=(0.0001, 2), cost_weights=0, cost_slack=0.25, "
      "setpoint=None, starts=3, max_evals=40, seed=1, runs=200, iae_runs=40, max_overshoot=None, tau=0.2) -> "
      "PiDesign\n\n"
      "Tunes Kp and Ki of the PI of eq. (3) (`wncs design pi`) with NLopt (SBPLX in ln Kp, ln Ki; the system's "
      "gains and seeded random points as starts). objective: 'delay-margin' (the largest stable constant round "
      "trip, the nominal step cost within cost_slack of the reference gains'), 'cost' (the expected step cost J "
      "of the jump-linear loop under delay, mean-square stable; needs delay or scenario), 'iae' (the median IAE "
      "of iae_runs simulations, common random numbers), 'abscissa' (the spectral abscissa of DDE (15)-(16) at "
      "tau, no predictor). Settings: the file's [sim], the scenario (fig10, fig11, fig12), the keywords; delay "
      "as simulate takes it. Constraints: the gain bounds, the drive range (Kp r <= drive_max), the integral "
      "clamp (Ki i_thres >= r / G(0)), and with max_overshoot the median overshoot of iae_runs simulations. "
      "Both gain pairs are checked by runs simulations with the same seeds. RuntimeError when no gains in the "
      "bounds meet the requirements (the CLI's exit 3); ValueError for a plant no PI with Kp, Ki > 0 holds.");
}

}  // namespace wncs::python
