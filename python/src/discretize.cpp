// wncs.discretize: the plant's c2d methods (`wncs discretize plant`) and the Smith predictor's coefficients,
// exact in the delay (`wncs discretize predictor`, eqs. (9)-(12)).
#include <fmt/format.h>

#include "common.hpp"
#include "wncs/approx/series.hpp"
#include "wncs/discretize/options.hpp"
#include "wncs/discretize/plant.hpp"
#include "wncs/discretize/predictor.hpp"
#include "wncs/sim/options.hpp"

namespace wncs::python {
namespace {

struct C2d {
  discretize::DiscreteTf g;
  discretize::C2dOptions opt;
};

struct Predictor {
  discretize::ExactPredictor ex;
  discretize::TauRationalFilter filter;
  std::optional<discretize::Coefficients> at;
  std::optional<double> tau;
};

/// Coefficient k of z^-k of each polynomial in tau, ascending powers of tau.
std::vector<py::array_t<double>> tau_polys(const discretize::QPoly& q) {
  std::vector<py::array_t<double>> out;
  for (int k = 0; k <= q.degree(); ++k) out.push_back(array(q.at(k).to_double().c));
  return out;
}
std::vector<std::string> tau_polys_exact(const discretize::QPoly& q) {
  std::vector<std::string> out;
  for (int k = 0; k <= q.degree(); ++k) out.push_back(discretize::to_string(q.at(k)));
  return out;
}
py::array_t<double> constants(const discretize::QPoly& q) {
  std::vector<double> c;
  for (int k = 0; k <= q.degree(); ++k) c.push_back(q.at(k).eval(0.0));
  return array(c);
}

const std::vector<std::string> kPredictorSkip{"allow_implausible", "emit", "output", "c_prefix"};

}  // namespace

void bind_discretize(py::module_& top) {
  py::module_ m = top.def_submodule("discretize", "Plant discretization (c2d) and the predictor's coefficients.");

  Record<C2d>(m, "DiscreteTf",
              "H(z) = sum num[k] z^-k / sum den[k] z^-k, den[0] = 1 (`wncs discretize plant --format json`).")
      .field("method", [](const C2d& c) { return discretize::method_name(c.g.method); })
      .field(
          "T", [](const C2d& c) { return c.g.T; }, "[s]")
      .field(
          "num", [](const C2d& c) { return array(c.g.num); }, "coefficients of z^-k")
      .field(
          "den", [](const C2d& c) { return array(c.g.den); }, "coefficients of z^-k, den[0] = 1")
      .field("alpha",
             [](const C2d& c) {
               return c.g.method == discretize::Method::gbt ? std::optional<double>(c.opt.alpha) : std::nullopt;
             })
      .field("prewarp",
             [](const C2d& c) {
               return c.g.method == discretize::Method::tustin && c.opt.prewarp != 0.0
                          ? std::optional<double>(c.opt.prewarp)
                          : std::nullopt;
             })
      .done()
      .def("poles", [](const C2d& c) { return c.g.poles(); })
      .def("dc_gain", [](const C2d& c) { return c.g.dc_gain(); })
      .def(
          "__call__", [](const C2d& c, std::complex<double> z) { return c.g(z); }, py::arg("z"), "H(z)");

  m.def(
      "c2d",
      [](const py::object& system, const std::string& method, const py::object& T, const py::object& prewarp,
         const py::object& alpha) {
        const PySystem s = as_system(system);
        double t = s.sys.T;
        if (!T.is_none()) t = option_value(OptionType::duration, Range::positive(), T, "T").number;
        const auto m = discretize::method_from_name(method, "method");
        C2d c;
        if (!prewarp.is_none()) {
          if (m != discretize::Method::tustin) throw InputError("prewarp applies to method tustin only");
          c.opt.prewarp = option_value(OptionType::number, Range::any(), prewarp, "prewarp").number;
        }
        if (!alpha.is_none()) {
          if (m != discretize::Method::gbt) throw InputError("alpha applies to method gbt only");
          c.opt.alpha = option_value(OptionType::number, Range::any(), alpha, "alpha").number;
        }
        c.g = discretize::discretize_plant(s.sys.plant, t, m, c.opt);
        return c;
      },
      py::arg("system"), py::arg("method") = "zoh", py::kw_only(), py::arg("T") = py::none(),
      py::arg("prewarp") = py::none(), py::arg("alpha") = py::none(),
      "c2d(system, method='zoh', *, T=None, prewarp=None, alpha=None) -> DiscreteTf\n\n"
      "The plant G(s) e^{-theta s} discretized at T (default the system's) as `wncs discretize plant`: zoh (any "
      "dead time, by the modified z-transform), foh, tustin (alias bilinear; prewarp w in (0, pi/T) rad/s), "
      "euler, backward_diff, impulse, matched, gbt (alpha in [0, 1]): the names and conventions of "
      "python-control's c2d and scipy's cont2discrete.");
  m.def(
      "methods",
      [] {
        std::vector<std::string> v;
        for (auto x : {discretize::Method::zoh, discretize::Method::foh, discretize::Method::tustin,
                       discretize::Method::euler, discretize::Method::backward_diff, discretize::Method::impulse,
                       discretize::Method::matched, discretize::Method::gbt})
          v.push_back(discretize::method_name(x));
        return v;
      },
      "The c2d method names (`--method all`'s order).");

  Record<Predictor>(m, "Predictor",
                    "G_sp(z) = (1 - G_dm(z)) G_hat(z) of eqs. (9)-(11), every coefficient a polynomial in tau "
                    "(`wncs discretize predictor --emit json`).")
      .field("series", [](const Predictor& p) { return p.ex.series; })
      .field(
          "T", [](const Predictor& p) { return p.ex.T_value; }, "[s]")
      .field("series_method", [](const Predictor& p) { return p.ex.series_method; })
      .field("plant_method", [](const Predictor& p) { return p.ex.plant_method; })
      .field(
          "series_num", [](const Predictor& p) { return array(p.ex.series_num.to_double().c); },
          "the approximant's numerator in x = s tau, ascending")
      .field("series_den", [](const Predictor& p) { return array(p.ex.series_den.to_double().c); })
      .field(
          "gdm_num", [](const Predictor& p) { return tau_polys(p.ex.gdm.num); }, "G_dm(z), eq. (10)")
      .field("gdm_den", [](const Predictor& p) { return tau_polys(p.ex.gdm.den); })
      .field(
          "ghat_num", [](const Predictor& p) { return constants(p.ex.ghat.num); }, "G_hat(z), eq. (2)")
      .field("ghat_den", [](const Predictor& p) { return constants(p.ex.ghat.den); })
      .field(
          "num", [](const Predictor& p) { return tau_polys(p.ex.sp.num); },
          "G_sp: num[k] the coefficient of z^-k as a polynomial in tau (ascending)")
      .field("den", [](const Predictor& p) { return tau_polys(p.ex.sp.den); })
      .field(
          "exact_num", [](const Predictor& p) { return tau_polys_exact(p.ex.sp.num); }, "exact rationals")
      .field("exact_den", [](const Predictor& p) { return tau_polys_exact(p.ex.sp.den); })
      .field("tau", [](const Predictor& p) { return p.tau; })
      .field(
          "coefficients",
          [](const Predictor& p) {
            return p.at ? py::make_tuple(array(p.at->num), array(p.at->den)) : py::object(py::none());
          },
          "(num, den) at tau, den[0] = 1: the difference equation (12); None without tau")
      .done()
      .def(
          "evaluate",
          [](const Predictor& p, double tau) {
            const auto c = discretize::evaluate(p.filter, tau);
            return py::make_tuple(array(c.num), array(c.den));
          },
          py::arg("tau"), "(num, den) of G_sp(z) at delay tau >= 0 [s], den[0] = 1 (coefficients of z^-k).");

  const std::string doc =
      "predictor(system, **options) -> Predictor\n\n"
      "The Smith predictor's filter G_sp(z) derived exactly in tau for the system's plant at T (`wncs discretize "
      "predictor`): the series (Table 2, pade(m,n), the file's [approx.series.NAME]) by Tustin, the plant by "
      "plant_method; the file's [predictor] keys first, then the keywords.\n\n" +
      kwargs_doc(discretize::predictor_option_table(), discretize::PredictorSettings{}, kPredictorSkip);
  m.def(
      "predictor",
      [](const py::object& system, const py::kwargs& kw) {
        const PySystem s = as_system(system);
        discretize::PredictorSettings st =
            discretize::predictor_settings_from_config(s.cfg, option_keys(sim::sim_option_table(), "predictor"));
        const System sys = system_from_config(s.cfg);
        apply_kwargs(discretize::predictor_option_table(), st, kw, kPredictorSkip, "predictor");
        const double T = st.T.value_or(sys.T);
        const auto series = approx::series_by_name(st.series, &s.cfg);
        discretize::PredictorOptions opt;
        opt.series_method = st.series_method;
        Predictor p;
        if (st.plant_method == "given") {
          if (!st.ghat_num || !st.ghat_den)
            throw InputError("plant_method given needs ghat_num and ghat_den (descending powers of z)");
          p.ex =
              discretize::derive_predictor(series, discretize::exact_discrete_tf(*st.ghat_num, *st.ghat_den), T, opt);
        } else {
          opt.plant_method = discretize::method_from_name(st.plant_method, "plant_method");
          p.ex = discretize::derive_predictor(series, sys.plant, T, opt);
        }
        p.filter = discretize::to_filter(p.ex);
        p.tau = st.tau;
        if (st.tau) p.at = discretize::evaluate(p.filter, *st.tau);
        return p;
      },
      py::arg("system"), doc.c_str());
}

}  // namespace wncs::python
