// wncs.loop: the sampled loop of Fig. 6 with its Smith predictor as a linear discrete-time system in the plant's
// clock (`wncs analyze loop`, lib/loop): poles and spectral radius per constant round trip, the first
// instability and the (d, t_m) map; under a random round trip the jump-linear loop's mean-square stability,
// expected step cost and stationary variances. The settings and their checks are lib/loop's (request.hpp),
// the CLI's too.
#include <pybind11/eigen.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "common.hpp"
#include "wncs/design/plausible.hpp"
#include "wncs/loop/constant.hpp"
#include "wncs/loop/jump.hpp"
#include "wncs/loop/request.hpp"
#include "wncs/sim/network.hpp"

namespace wncs::python {
namespace {

std::optional<double> number(const py::object& v, const std::string& what) {
  if (v.is_none()) return std::nullopt;
  return as_double(v, what);
}
std::optional<std::string> text(const py::object& v, const std::string& what) {
  if (v.is_none()) return std::nullopt;
  if (!py::isinstance<py::str>(v)) throw py::type_error(what + " must be a str");
  return std::string(py::str(v));
}

/// The loop's system, predictor settings and model, built once per call.
struct Setup {
  PySystem s;
  loop::LoopSettings settings;
  std::shared_ptr<loop::LoopModel> model;
};

Setup setup(const py::object& system, bool allow_implausible) {
  Setup u{as_system(system), {}, {}};
  u.s.sys = system_from_config(u.s.cfg);
  implausible(design::implausible_sampling(u.s.sys, u.s.sys.T, "sampling.T"), allow_implausible);
  return u;
}

/// The settings and the model (after `setup` returned: the model's options point into u.s.cfg, a user series).
void build(Setup& u, const loop::LoopRequest& req) {
  u.settings = loop::loop_settings(loop::file_loop_options(u.s.cfg, u.s.sys), req, keyword_name);
  u.model = std::make_shared<loop::LoopModel>(u.s.sys, u.settings.options);
}

loop::LoopRequest request(const py::object& predictor, const py::object& series, const py::object& tm,
                          const py::object& tm_error, const py::object& tm_max, bool fractional,
                          const py::object& model) {
  loop::LoopRequest req;
  req.predictor = text(predictor, "predictor");
  req.series = text(series, "series");
  req.model = text(model, "model");
  req.tm = seconds_arg(tm, "tm");
  req.tm_error = seconds_arg(tm_error, "tm_error");
  req.tm_max = seconds_arg(tm_max, "tm_max");
  req.fractional = fractional;
  return req;
}

bool has_series(const loop::LoopOptions& lo) {
  return lo.predictor == loop::Predictor::csp || lo.predictor == loop::Predictor::asp;
}
std::optional<std::string> series_of(const loop::LoopOptions& lo) {
  return has_series(lo) ? std::optional<std::string>(lo.series) : std::nullopt;
}
std::optional<double> finite(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }

py::array_t<int> int_array(const std::vector<int>& v) {
  return py::array_t<int>(static_cast<py::ssize_t>(v.size()), v.data());
}

py::array_t<std::complex<double>> complex_array(const std::vector<std::complex<double>>& v) {
  return py::array_t<std::complex<double>>(static_cast<py::ssize_t>(v.size()), v.data());
}

struct Point {
  loop::DelayPoint p;
};

struct Constant {
  std::string predictor;
  std::optional<std::string> series;
  double T = 0;
  std::optional<double> tm, tm_error;
  std::vector<Point> delays;
  loop::FirstInstability first;
  int search_max = 0;
  std::optional<loop::StabilityMap> map;
};

struct Jump {
  std::string predictor;
  std::optional<std::string> series;
  std::string delay;
  loop::RoundTripDistribution dist;
  loop::JumpOptions jo;
  loop::JumpResult r;
  double mean_wait = 0;
};

struct Closed {
  loop::ClosedLoop cl;
  int d = 0;
  double tm = 0;
};

std::vector<int> delays_of(const py::object& v, double T) {
  if (py::isinstance<py::str>(v)) return loop::parse_delays(std::string(py::str(v)), T, "delays");
  std::vector<int> d;
  for (double x : vector_of(v, "delays")) {
    if (!(std::abs(x - std::round(x)) <= 1e-9))
      throw InputError(fmt::format("delays: a round trip in samples must be a whole number, got {}", x));
    d.push_back(static_cast<int>(std::lround(std::clamp(x, -1.0, 1e6))));
  }
  loop::check_delays(d, "delays");
  return d;
}

const char* kSettingsDoc =
    "The predictor and its settings: the system file's [sim] (predictor, series, tm_fixed, tm_min, tm_max; without "
    "a [sim] predictor the loop has none), then the keywords: predictor ('none', 'csp' fixed t_m, 'asp' t_m = the "
    "measured round trip, 'dsp' the ZOH model and a delay line), series (csp/asp: the delay approximant, dfr), tm "
    "(csp: the fixed model delay [s]), tm_max (asp/dsp: the estimate's clamp; dsp's line of ceil(tm_max / T) "
    "samples), fractional (dsp: interpolated taps), model (dsp: 'zoh' or 'euler'). Durations: seconds, or a str "
    "with a unit ('60ms'). allow_implausible: proceed (with a warning) when T or the delays look like ms typed "
    "as seconds.";

}  // namespace

void bind_loop(py::module_& top) {
  py::module_ m = top.def_submodule(
      "loop", "The sampled loop with its Smith predictor under constant and random round trips (lib/loop).");

  Record<Point>(m, "DelayPoint", "The loop at one constant round trip (analyze loop's delays[]).")
      .field(
          "d", [](const Point& x) { return x.p.d; }, "round trip [samples]")
      .field(
          "tau", [](const Point& x) { return x.p.tau; }, "= d T [s]")
      .field(
          "tm", [](const Point& x) { return x.p.tm; }, "the model delay the predictor runs with [s]")
      .field(
          "spectral_radius", [](const Point& x) { return x.p.spectral_radius; },
          "largest |pole| of the loop as it moves (poles_at_rest left out)")
      .field(
          "stable", [](const Point& x) { return x.p.stable; }, "spectral_radius < 1")
      .field(
          "poles",
          [](const Point& x) {
            return complex_array(std::vector<std::complex<double>>(x.p.poles.begin(), x.p.poles.end() - x.p.at_rest));
          },
          "closed-loop eigenvalues, decreasing modulus")
      .field(
          "poles_at_rest",
          [](const Point& x) {
            return complex_array(std::vector<std::complex<double>>(x.p.poles.end() - x.p.at_rest, x.p.poles.end()));
          },
          "the realisation's states that start at rest and have no input (not in the radius)")
      .done();

  Record<Constant>(m, "ConstantLoop", "The loop under constant round trips (`wncs analyze loop --format json`).")
      .field("predictor", [](const Constant& c) { return c.predictor; })
      .field("series", [](const Constant& c) { return c.series; })
      .field(
          "T", [](const Constant& c) { return c.T; }, "[s]")
      .field(
          "tm", [](const Constant& c) { return c.tm; }, "csp: the fixed model delay [s]")
      .field(
          "tm_error", [](const Constant& c) { return c.tm_error; }, "asp/dsp: t_m = true round trip + this [s]")
      .field(
          "delays", [](const Constant& c) { return c.delays; }, "one DelayPoint per round trip asked")
      .field(
          "spectral_radius",
          [](const Constant& c) {
            std::vector<double> v;
            for (const auto& p : c.delays) v.push_back(p.p.spectral_radius);
            return array(v);
          },
          "over delays, as an array")
      .field(
          "max_stable_delay_samples", [](const Constant& c) { return c.first.max_stable_delay_samples; },
          "the largest D with every round trip 0..D stable (-1: unstable at 0)")
      .field(
          "max_stable_delay", [](const Constant& c) { return c.first.max_stable_delay; }, "= D T [s]")
      .field(
          "limited", [](const Constant& c) { return c.first.limited; }, "still stable at search_max")
      .field(
          "search_max", [](const Constant& c) { return c.search_max; }, "[samples]")
      .field(
          "map",
          [](const Constant& c) -> py::object {
            if (!c.map) return py::none();
            py::dict d;
            d["d"] = int_array(c.map->d);
            d["tm"] = array(c.map->tm);
            py::array_t<double> r(
                {static_cast<py::ssize_t>(c.map->d.size()), static_cast<py::ssize_t>(c.map->tm.size())});
            auto a = r.mutable_unchecked<2>();
            for (std::size_t i = 0; i < c.map->d.size(); ++i)
              for (std::size_t k = 0; k < c.map->tm.size(); ++k) a(i, k) = c.map->spectral_radius[i][k];
            d["spectral_radius"] = r;
            return d;
          },
          "map=True: {d, tm, spectral_radius[d, tm]}")
      .field(
          "tm_interval",
          [](const Constant& c) -> py::object {
            if (!c.map) return py::none();
            py::list out;
            for (const auto& iv : c.map->intervals) {
              py::dict e;
              e["d"] = iv.d;
              e["tm_min"] = iv.tm_min;
              e["tm_max"] = iv.tm_max;
              e["tm_min_at_grid_end"] = iv.at_grid_min;
              e["tm_max_at_grid_end"] = iv.at_grid_max;
              out.append(e);
            }
            return out;
          },
          "map=True: per d the stable t_m interval around the true delay (None bounds: unstable there)")
      .done();

  m.def(
      "constant",
      [](const py::object& system, const py::object& delays, const py::object& predictor, const py::object& series,
         const py::object& tm, const py::object& tm_error, const py::object& tm_max, bool fractional,
         const py::object& model, const py::object& search_max, bool want_map, const py::object& tm_range,
         bool allow_implausible) {
        Setup u = setup(system, allow_implausible);
        build(u, request(predictor, series, tm, tm_error, tm_max, fractional, model));
        const loop::LoopOptions& lo = u.settings.options;
        const std::vector<int> d = delays_of(delays, u.s.sys.T);
        std::optional<int> given;
        if (!search_max.is_none()) {
          const double v = as_double(search_max, "search_max");
          check_option_value(OptionType::integer, Range::closed(0, 5000), v, "search_max");
          given = static_cast<int>(v);
        }
        Constant c;
        c.search_max = loop::search_max(d, given, keyword_name);
        if (want_map && lo.predictor == loop::Predictor::none) throw InputError("map needs predictor csp, asp or dsp");
        if (!tm_range.is_none() && !want_map) throw InputError("tm_range applies to map=True");
        std::vector<double> tm_grid;
        if (want_map) {
          std::optional<std::vector<double>> g;
          if (!tm_range.is_none()) g = vector_of(tm_range, "tm_range");
          tm_grid = loop::map_grid(d, u.s.sys.T, g, keyword_name);
        }
        c.predictor = loop::predictor_name(lo.predictor);
        c.series = series_of(lo);
        c.T = u.s.sys.T;
        if (lo.predictor == loop::Predictor::csp) c.tm = lo.tm_fixed;
        if (lo.predictor == loop::Predictor::asp || lo.predictor == loop::Predictor::dsp)
          c.tm_error = u.settings.tm_error;
        const loop::LoopModel& lm = *u.model;
        const double tm_err = u.settings.tm_error;
        nogil([&] {
          for (int x : d) c.delays.push_back({loop::analyze_delay(lm, x, loop::model_delay(lm, x, tm_err))});
          c.first = loop::first_instability(lm, tm_err, c.search_max);
          if (want_map) c.map = loop::stability_map(lm, d, tm_grid);
        });
        return c;
      },
      py::arg("system"), py::arg("delays") = "0:30samples", py::kw_only(), py::arg("predictor") = py::none(),
      py::arg("series") = py::none(), py::arg("tm") = py::none(), py::arg("tm_error") = py::none(),
      py::arg("tm_max") = py::none(), py::arg("fractional") = false, py::arg("model") = py::none(),
      py::arg("search_max") = py::none(), py::arg("map") = false, py::arg("tm_range") = py::none(),
      py::arg("allow_implausible") = false,
      (std::string("constant(system, delays='0:30samples', *, predictor=None, series=None, tm=None, tm_error=None, "
                   "tm_max=None, fractional=False, model=None, search_max=None, map=False, tm_range=None, "
                   "allow_implausible=False) -> ConstantLoop\n\n"
                   "Poles and spectral radius of the sampled loop per constant round trip (`wncs analyze loop`): "
                   "delays is a spec (D, A:B or A:B:STEP in seconds, '0:30samples' in samples) or a sequence of "
                   "whole samples; the first instability searched up to search_max samples (default max(250, the "
                   "last delay)); map=True (csp/asp/dsp): the spectral radius over (d, t_m) on tm_range [s] "
                   "(default 0 to twice the largest delay, step T/2) and the stable t_m interval per d. tm_error "
                   "(asp/dsp): the model delay is the true round trip plus this.\n\n") +
       kSettingsDoc)
          .c_str());

  Record<Jump>(m, "JumpLoop",
               "The loop under a random round trip, a Markov jump-linear system (`wncs analyze loop --delay`).")
      .field("predictor", [](const Jump& j) { return j.predictor; })
      .field("series", [](const Jump& j) { return j.series; })
      .field("delay", [](const Jump& j) { return j.delay; })
      .field(
          "round_trip",
          [](const Jump& j) {
            py::dict d;
            d["d"] = int_array(j.dist.d);
            d["p"] = array(j.dist.p);
            d["method"] = j.dist.method;
            if (j.dist.markov()) {
              py::dict c;
              c["states"] = j.dist.channel.names;
              c["transition"] = py::cast(Eigen::MatrixXd(j.dist.channel.P));
              c["stationary"] = py::cast(Eigen::VectorXd(j.dist.channel.pi));
              d["channel"] = c;
            }
            return d;
          },
          "the round trip's distribution in samples {d, p, method[, channel]}")
      .field(
          "ms_spectral_radius", [](const Jump& j) { return j.r.ms_spectral_radius; },
          "spectral radius of the second-moment operator")
      .field(
          "ms_stable", [](const Jump& j) { return j.r.ms_stable; }, "ms_spectral_radius < 1")
      .field(
          "decay_rate", [](const Jump& j) { return finite(j.r.decay_rate); }, "of the RMS envelope [1/s]")
      .field(
          "cost", [](const Jump& j) { return finite(j.r.cost); }, "expected step cost J (None: not ms stable)")
      .field(
          "cost_parts",
          [](const Jump& j) {
            py::dict d;
            d["error"] = finite(j.r.cost_error);
            d["drive"] = finite(j.r.cost_drive);
            return d;
          },
          "E sum e^2 T, E sum (u - u_ss)^2 T")
      .field("cost_weights", [](const Jump& j) { return j.jo.rho; })
      .field("setpoint", [](const Jump& j) { return *j.jo.setpoint; })
      .field("noise", [](const Jump& j) { return j.jo.noise; })
      .field(
          "startup",
          [](const Jump& j) -> py::object {
            if (!j.jo.startup) return py::none();
            py::dict d;
            d["tm_initial"] = j.jo.tm_initial;
            d["mean_wait_samples"] = j.mean_wait;
            return d;
          },
          "the firmware's start (None: no_startup=True)")
      .field(
          "variance",
          [](const Jump& j) {
            py::dict d;
            d["error"] = finite(j.r.variance_error);
            d["drive"] = finite(j.r.variance_drive);
            return d;
          },
          "stationary variances under the measurement noise")
      .field("modes", [](const Jump& j) { return j.r.modes.size(); })
      .field("states", [](const Jump& j) { return j.r.states; })
      .field("method", [](const Jump& j) { return j.r.method; })
      .done();

  m.def(
      "jump",
      [](const py::object& system, const std::string& delay, const py::object& predictor, const py::object& series,
         const py::object& tm, const py::object& tm_max, bool fractional, const py::object& model,
         const py::object& noise, const py::object& cost_weights, const py::object& setpoint,
         const py::object& tm_initial, bool no_startup, bool allow_implausible) {
        if (loop::is_bounded_delay(delay))
          throw InputError(
              "delay: bounded:MIN:MAX (the worst case over every round-trip sequence) is `wncs analyze loop "
              "--delay bounded:...`, not bound in wncs.loop; jump() takes a distribution (uniform:MIN:MAX, "
              "constant:RTT, bursty:MIN:MAX:BURST_MAX, trace:FILE)");
        Setup u = setup(system, allow_implausible);
        build(u, request(predictor, series, tm, py::none(), tm_max, fractional, model));
        const sim::NetworkOptions net = sim::parse_delay_spec(delay, {}, "delay");
        implausible(design::implausible_delays(net, u.s.sys.T, design::slowest_time_constant(u.s.sys)),
                    allow_implausible);
        loop::JumpRequest jr;
        jr.noise = number(noise, "noise");
        jr.cost_weights = number(cost_weights, "cost_weights");
        jr.setpoint = number(setpoint, "setpoint");
        jr.tm_initial = seconds_arg(tm_initial, "tm_initial");
        jr.no_startup = no_startup;
        Jump j;
        j.jo = loop::jump_options(u.s.sys, jr, keyword_name);
        j.predictor = loop::predictor_name(u.settings.options.predictor);
        j.series = series_of(u.settings.options);
        j.delay = sim::describe(net);
        const loop::LoopModel& lm = *u.model;
        nogil([&] {
          j.dist = loop::round_trip_distribution(net, u.s.sys.T);
          j.r = loop::analyze_jump(lm, j.dist, j.jo);
        });
        j.mean_wait = loop::mean_start_wait(j.dist);
        return j;
      },
      py::arg("system"), py::arg("delay"), py::kw_only(), py::arg("predictor") = py::none(),
      py::arg("series") = py::none(), py::arg("tm") = py::none(), py::arg("tm_max") = py::none(),
      py::arg("fractional") = false, py::arg("model") = py::none(), py::arg("noise") = py::none(),
      py::arg("cost_weights") = py::none(), py::arg("setpoint") = py::none(), py::arg("tm_initial") = py::none(),
      py::arg("no_startup") = false, py::arg("allow_implausible") = false,
      (std::string("jump(system, delay, *, predictor=None, series=None, tm=None, tm_max=None, fractional=False, "
                   "model=None, noise=None, cost_weights=None, setpoint=None, tm_initial=None, no_startup=False, "
                   "allow_implausible=False) -> JumpLoop\n\n"
                   "The loop under a random round trip (`wncs analyze loop --delay SPEC`): delay as simulate takes "
                   "it (uniform:MIN:MAX, constant:RTT, bursty:MIN:MAX:BURST_MAX, trace:FILE); mean-square "
                   "stability, the expected step cost J = E sum (e^2 + cost_weights (u - u_ss)^2) T of a step of "
                   "setpoint (default: the system's) from the firmware's start (tm_initial: the estimator's t_m "
                   "before the first measured round trip; no_startup=True: stationary from the first step), and "
                   "with noise (the standard deviation of a white measurement noise) the stationary variances.\n\n") +
       kSettingsDoc)
          .c_str());

  Record<Closed>(m, "ClosedLoop",
                 "x(k+1) = A x(k) + B r at one constant round trip; e = Ce x + r, u = Cu x + Du r (lib/loop).")
      .field(
          "d", [](const Closed& c) { return c.d; }, "round trip [samples]")
      .field(
          "tm", [](const Closed& c) { return c.tm; }, "the model delay [s]")
      .field("A", [](const Closed& c) { return py::cast(Eigen::MatrixXd(c.cl.A)); })
      .field("B", [](const Closed& c) { return py::cast(Eigen::VectorXd(c.cl.B)); })
      .field("Ce", [](const Closed& c) { return py::cast(Eigen::VectorXd(c.cl.Ce.transpose())); })
      .field("Cu", [](const Closed& c) { return py::cast(Eigen::VectorXd(c.cl.Cu.transpose())); })
      .field("Du", [](const Closed& c) { return c.cl.Du; })
      .field(
          "yd_state", [](const Closed& c) { return c.cl.yd_state; }, "the state y_d reads")
      .field(
          "at_rest", [](const Closed& c) { return c.cl.at_rest; },
          "states that start at rest and stay there (not in the spectral radius)")
      .field(
          "moving", [](const Closed& c) { return py::cast(loop::moving_part(c.cl)); },
          "A without the at_rest states: its eigenvalues are DelayPoint.poles")
      .done();

  m.def(
      "closed_loop",
      [](const py::object& system, int d, const py::object& predictor, const py::object& series, const py::object& tm,
         const py::object& tm_error, const py::object& tm_max, bool fractional, const py::object& model,
         const py::object& buffer) {
        Setup u = setup(system, true);
        build(u, request(predictor, series, tm, tm_error, tm_max, fractional, model));
        loop::check_delays({d}, "d");
        int buf = d;
        if (!buffer.is_none()) {
          const double b = as_double(buffer, "buffer");
          check_option_value(OptionType::integer, Range::closed(d, 100000), b, "buffer");
          buf = static_cast<int>(b);
        }
        Closed c;
        c.d = d;
        c.tm = loop::model_delay(*u.model, d, u.settings.tm_error);
        c.cl = u.model->closed_loop(d, c.tm, buf);
        return c;
      },
      py::arg("system"), py::arg("d"), py::kw_only(), py::arg("predictor") = py::none(), py::arg("series") = py::none(),
      py::arg("tm") = py::none(), py::arg("tm_error") = py::none(), py::arg("tm_max") = py::none(),
      py::arg("fractional") = false, py::arg("model") = py::none(), py::arg("buffer") = py::none(),
      (std::string("closed_loop(system, d, *, predictor=None, ..., buffer=None) -> ClosedLoop\n\n"
                   "The loop's matrices at a constant round trip of d samples, with the model delay constant() "
                   "uses (csp: tm; asp/dsp: d T + tm_error, clamped): numpy's eigenvalues of .moving are its "
                   "poles. buffer (>= d, default d): past plant outputs kept in the state, so that the matrices "
                   "of several round trips act on one state (the jump-linear model's, buffer = the largest).\n\n") +
       kSettingsDoc)
          .c_str());
}

}  // namespace wncs::python
