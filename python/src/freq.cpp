// wncs.freq: the loop's gain, phase and delay margins, continuous (eq. 15) and sampled as the boards run it
// (`wncs analyze margins`), and step-response characteristics (stepinfo).
#include <fmt/format.h>

#include <cmath>

#include "common.hpp"
#include "wncs/core/pi_model.hpp"
#include "wncs/discretize/plant.hpp"
#include "wncs/freq/format.hpp"
#include "wncs/freq/margins.hpp"
#include "wncs/freq/pi_loop.hpp"
#include "wncs/freq/stepinfo.hpp"

namespace wncs::python {
namespace {

/// One loop's margins (the JSON of analyze margins: its top level, or its "sampled" object).
struct LoopMargins {
  freq::Margins m;
  std::optional<double> T;     ///< sampled: the period (delay_margin_samples)
  std::optional<bool> stable;  ///< closed loop stable without extra delay (None: a dead time, continuous)
  std::string loop, plant;
};

struct MarginsResult {
  LoopMargins continuous, sampled;
};

std::optional<double> at(const std::optional<freq::Crossing>& c, bool frequency) {
  if (!c) return std::nullopt;
  return frequency ? c->w : c->margin;
}

std::vector<std::pair<double, double>> pairs(const std::vector<freq::Crossing>& v) {
  std::vector<std::pair<double, double>> out;
  for (const auto& c : v) out.emplace_back(c.w, c.margin);
  return out;
}

}  // namespace

void bind_freq(py::module_& top) {
  py::module_ m = top.def_submodule("freq", "Stability margins and step-response characteristics (lib/freq).");

  Record<LoopMargins>(m, "LoopMargins",
                      "Margins of one loop (MATLAB's allmargin, python-control's stability_margins); None: infinite.")
      .field(
          "gain_margin", [](const LoopMargins& l) { return at(l.m.gain, false); }, "ratio")
      .field("gain_margin_db",
             [](const LoopMargins& l) {
               return l.m.gain ? std::optional<double>(20 * std::log10(l.m.gain->margin)) : std::nullopt;
             })
      .field(
          "phase_crossover", [](const LoopMargins& l) { return at(l.m.gain, true); }, "[rad/s]")
      .field(
          "phase_margin", [](const LoopMargins& l) { return at(l.m.phase, false); }, "[deg]")
      .field(
          "gain_crossover", [](const LoopMargins& l) { return at(l.m.phase, true); }, "[rad/s]")
      .field(
          "delay_margin", [](const LoopMargins& l) { return at(l.m.delay, false); }, "[s]")
      .field(
          "delay_margin_frequency", [](const LoopMargins& l) { return at(l.m.delay, true); }, "[rad/s]")
      .field("delay_margin_samples",
             [](const LoopMargins& l) {
               return l.T && l.m.delay ? std::optional<double>(l.m.delay->margin / *l.T) : std::nullopt;
             })
      .field(
          "all_gain_margins", [](const LoopMargins& l) { return pairs(l.m.all_gain); }, "(frequency, margin)")
      .field("all_phase_margins", [](const LoopMargins& l) { return pairs(l.m.all_phase); })
      .field("all_delay_margins", [](const LoopMargins& l) { return pairs(l.m.all_delay); })
      .field("frequency_range", [](const LoopMargins& l) { return std::make_pair(l.m.w_min, l.m.w_max); })
      .field("closed_loop_stable", [](const LoopMargins& l) { return l.stable; })
      .field("T", [](const LoopMargins& l) { return l.T; })
      .field("loop", [](const LoopMargins& l) { return l.loop; })
      .field("plant", [](const LoopMargins& l) { return l.plant; })
      .done();
  Record<MarginsResult>(m, "Margins", "The loop without predictor: continuous and sampled (ZOH, eq. (3)).")
      .field("continuous", [](const MarginsResult& r) { return r.continuous; })
      .field("sampled", [](const MarginsResult& r) { return r.sampled; })
      .done();

  m.def(
      "margins",
      [](const py::object& system, const std::string& model_name) {
        const System sys = system_from_config(as_system(system).cfg);
        const std::optional<PiModel> model = pi_model_from_name(model_name);
        if (!model)
          throw py::value_error(fmt::format("model must be one of {}, got '{}'", kPiModelChoices, model_name));
        return nogil([&] {
          // the PI the boards run (as-built: Ki / T per second), as analyze margins computes it (lib/freq)
          const freq::PiLoopMargins pl = freq::pi_loop_margins(sys, *model);
          MarginsResult r;
          r.continuous.m = pl.mc;
          r.continuous.stable = pl.stable_c;
          r.continuous.loop = fmt::format("({:.6g} + {:.6g}/s) G(s)", sys.pi.kp, pl.ki_c);
          r.continuous.plant = freq::continuous_tf_string(sys.plant.tf, sys.plant.dead_time);
          r.sampled.m = pl.md;
          r.sampled.T = sys.T;
          r.sampled.stable = pl.stable_d;
          r.sampled.loop = fmt::format("({:.6g} + {:.6g}/(z - 1)) G(z)", sys.pi.kp, sys.pi.ki);
          r.sampled.plant = freq::discrete_tf_string(pl.g.num, pl.g.den, sys.T);
          return r;
        });
      },
      py::arg("system"), py::arg("model") = std::string("as-built"),
      "margins(system, model='as-built') -> Margins\n\n"
      "Gain, phase and delay margins of the loop without predictor (`wncs analyze margins`): continuous, the PI "
      "the boards run Kp + (Ki/T)/s times G(s) e^{-theta s} (model='dde16-as-printed': Kp + Ki/s, eq. 15 as the "
      "paper prints it), and sampled as the boards run it (ZOH G(z), the PI of "
      "eq. (3)), every crossing listed, closed-loop stability without extra delay.");

  Record<freq::StepInfo>(m, "StepInfo", "Step-response characteristics (MATLAB's stepinfo); None: undefined.")
      .field(
          "rise_time", [](const freq::StepInfo& s) { return s.rise_time; }, "10-90 % [s]")
      .field(
          "settling_time", [](const freq::StepInfo& s) { return s.settling_time; }, "[s]")
      .field("settling_min", [](const freq::StepInfo& s) { return s.settling_min; })
      .field("settling_max", [](const freq::StepInfo& s) { return s.settling_max; })
      .field(
          "overshoot", [](const freq::StepInfo& s) { return s.overshoot; }, "[%]")
      .field(
          "undershoot", [](const freq::StepInfo& s) { return s.undershoot; }, "[%]")
      .field("peak", [](const freq::StepInfo& s) { return s.peak; })
      .field(
          "peak_time", [](const freq::StepInfo& s) { return s.peak_time; }, "[s]")
      .field("steady_state_value", [](const freq::StepInfo& s) { return s.steady_state_value; })
      .field("steady_state_error", [](const freq::StepInfo& s) { return s.steady_state_error; })
      .done();
  m.def(
      "step_info",
      [](const py::object& t, const py::object& y, double settling_band, double rise_low, double rise_high,
         std::optional<double> y_final, double y_init, std::optional<double> target, bool interpolate) {
        freq::StepInfoOptions o;
        o.settling_band = settling_band;
        o.rise_low = rise_low;
        o.rise_high = rise_high;
        o.y_final = y_final;
        o.y_init = y_init;
        o.target = target;
        o.interpolate = interpolate;
        return freq::step_info(vector_of(t, "t"), vector_of(y, "y"), o);
      },
      py::arg("t"), py::arg("y"), py::kw_only(), py::arg("settling_band") = 0.02, py::arg("rise_low") = 0.1,
      py::arg("rise_high") = 0.9, py::arg("y_final") = py::none(), py::arg("y_init") = 0.0,
      py::arg("target") = py::none(), py::arg("interpolate") = true,
      "step_info(t, y, *, settling_band=0.02, rise_low=0.1, rise_high=0.9, y_final=None, y_init=0.0, "
      "target=None, interpolate=True) -> StepInfo\n\n"
      "Rise time, settling time, overshoot, undershoot, peak of samples y(t) of a step response from y_init, as "
      "MATLAB's stepinfo and python-control's step_info define them; interpolate=False for a discrete-time "
      "(held) signal.");
}

}  // namespace wncs::python
