// wncs.approx: rational approximations of the delay e^{-s tau} (Table 2, Pade (m,n), user series), their exact
// ISE, the comparison of `wncs approx compare` and the ISE-optimal fit of `wncs approx fit` (lib/approx).
#include <fmt/format.h>

#include "common.hpp"
#include "wncs/approx/compare.hpp"
#include "wncs/approx/fit.hpp"
#include "wncs/approx/ise.hpp"
#include "wncs/approx/options.hpp"
#include "wncs/approx/series.hpp"
#include "wncs/core/status.hpp"

namespace wncs::python {
namespace {

struct Series {
  approx::Approximant a;
  approx::Analysis an;
};

Series series_of(const approx::Approximant& a) { return {a, approx::analyse(a)}; }

/// A series argument: a Series or a name (with the system file's [approx.series.NAME] when given).
approx::Approximant approximant(const py::object& o, const py::object& system) {
  if (py::isinstance<Series>(o)) return o.cast<Series>().a;
  if (!py::isinstance<py::str>(o)) throw py::type_error("series must be a wncs.approx.Series or a name");
  if (system.is_none()) return approx::series_by_name(std::string(py::str(o)));
  const PySystem s = as_system(system);
  return approx::series_by_name(std::string(py::str(o)), &s.cfg);
}

/// A list of names given as a Python list: the flag's comma-separated text.
void join_list(py::dict& kw, const char* key) {
  if (!kw.contains(key)) return;
  const py::object v = kw[key];
  if (py::isinstance<py::str>(v) || !py::isinstance<py::sequence>(v)) return;
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + std::string(py::str(x));
  kw[key] = s;
}

const std::vector<std::string> kCompareSkip{"plot", "plot_tau"};
const std::vector<std::string> kFitSkip{"plot", "plot_tau", "taus"};

}  // namespace

void bind_approx(py::module_& top) {
  py::module_ m = top.def_submodule("approx", "Rational approximations of the delay and their exact ISE (lib/approx).");

  Record<Series>(m, "Series", "e^{-s tau} ~ num(s tau)/den(s tau), coefficients ascending in x = s tau.")
      .field("name", [](const Series& s) { return s.a.name; })
      .field("num", [](const Series& s) { return array(s.a.num.c); })
      .field("den", [](const Series& s) { return array(s.a.den.c); })
      .field(
          "poles", [](const Series& s) { return s.an.poles; }, "roots of den(x)")
      .field("zeros", [](const Series& s) { return s.an.zeros; })
      .field("stability", [](const Series& s) { return std::string(approx::to_string(s.an.stability)); })
      .field("dc_gain", [](const Series& s) { return s.an.dc_gain; })
      .field("all_pass", [](const Series& s) { return s.an.all_pass; })
      .done()
      .def(
          "step_response",
          [](const Series& s, double tau, const py::object& t) {
            return array(approx::step_response(s.a, tau, vector_of(t, "t")));
          },
          py::arg("tau"), py::arg("t"), "The approximant's step response at delay tau, at the times t [s].");

  m.def(
      "series",
      [](const std::string& name, const py::object& system) { return series_of(approximant(py::str(name), system)); },
      py::arg("name"), py::arg("system") = py::none(),
      "series(name, system=None) -> Series\n\nA series by name: Table 2's pade, marshall, product, laguerre, "
      "paynter, dfr; pade(m,n); ise2, ise(m,n), ise_allpass(n) (fitted on first use); a system file's "
      "[approx.series.NAME].");
  m.def(
      "series_names",
      [](const py::object& system) {
        if (system.is_none()) return approx::series_names();
        const PySystem s = as_system(system);
        return approx::series_names(&s.cfg);
      },
      py::arg("system") = py::none(), "Every name series() accepts (Table 2 first, then the file's own).");
  m.def(
      "pade", [](int mm, int n) { return series_of(approx::pade(mm, n)); }, py::arg("m"), py::arg("n"),
      "pade(m, n) -> Series: the (m, n) Pade approximant of e^{-x} from its closed form.");

  Record<approx::IseResult>(m, "Ise", "The ISE of the step error of an approximant (exact: Lyapunov).")
      .field(
          "value", [](const approx::IseResult& r) { return r.value; }, "None: it does not exist (see reason)")
      .field(
          "horizon", [](const approx::IseResult& r) { return r.horizon; }, "[s] (inf: the infinite horizon)")
      .field("reason", [](const approx::IseResult& r) { return r.reason; })
      .field("finite_value", [](const approx::IseResult& r) { return r.finite_value; })
      .field("finite_horizon", [](const approx::IseResult& r) { return r.finite_horizon; })
      .field("head", [](const approx::IseResult& r) { return r.head; })
      .field("lyapunov_residual", [](const approx::IseResult& r) { return r.lyapunov_residual; })
      .field("stability", [](const approx::IseResult& r) { return std::string(approx::to_string(r.stability)); })
      .done();
  m.def(
      "ise",
      [](const py::object& series, double tau, const py::object& horizon, double fallback_horizon,
         const py::object& system) {
        approx::IseOptions o;
        if (!horizon.is_none()) {
          const double h =
              option_value(OptionType::duration, Range{0.0, INFINITY, true, false}, horizon, "horizon").number;
          if (!std::isinf(h)) o.horizon = h;
        }
        o.fallback_horizon =
            option_value(OptionType::duration, Range::positive(), py::float_(fallback_horizon), "fallback_horizon")
                .number;
        const double t = option_value(OptionType::duration, Range::non_negative(), py::float_(tau), "tau").number;
        const auto a = approximant(series, system);
        return nogil([&] { return approx::ise(a, t, o); });
      },
      py::arg("series"), py::arg("tau"), py::kw_only(), py::arg("horizon") = py::none(),
      py::arg("fallback_horizon") = 20.0, py::arg("system") = py::none(),
      "ise(series, tau, *, horizon=None, fallback_horizon=20.0, system=None) -> Ise\n\nThe exact ISE of the step "
      "error e^{-s tau} - G_dm(s) over [0, horizon] (None: infinite) at delay tau [s]: section 4.1.1, Table 3.");

  Record<approx::CompareCell>(m, "CompareCell", "One series at one delay.")
      .field("tau", [](const approx::CompareCell& c) { return c.tau; })
      .field("ise", [](const approx::CompareCell& c) { return c.ise; })
      .field(
          "paper", [](const approx::CompareCell& c) { return c.paper; }, "Table 3's value, when there is one")
      .field("ratio", [](const approx::CompareCell& c) { return c.ratio; })
      .done();
  Record<approx::CompareRow>(m, "CompareRow", "One series of a comparison.")
      .field("series", [](const approx::CompareRow& r) { return series_of(r.approximant); })
      .field("cells", [](const approx::CompareRow& r) { return r.cells; })
      .field("average", [](const approx::CompareRow& r) { return r.average; })
      .field("average_finite", [](const approx::CompareRow& r) { return r.average_finite; })
      .field("paper_average", [](const approx::CompareRow& r) { return r.paper_average; })
      .field("rank", [](const approx::CompareRow& r) { return r.rank; })
      .field("paper_rank", [](const approx::CompareRow& r) { return r.paper_rank; })
      .field(
          "wtau_5deg", [](const approx::CompareRow& r) { return r.wtau_5deg; }, "phase bandwidth (5 degrees)")
      .done();
  Record<approx::CompareResult>(m, "Compare", "The series' ISE at each delay and their average (Table 3).")
      .field("taus", [](const approx::CompareResult& r) { return array(r.taus); })
      .field("average_taus", [](const approx::CompareResult& r) { return array(r.average_taus); })
      .field("rows", [](const approx::CompareResult& r) { return r.rows; })
      .field("ranking_differs", [](const approx::CompareResult& r) { return r.ranking_differs; })
      .done();
  const std::string compare_doc =
      "compare(system=None, **options) -> Compare\n\nThe exact ISE of each series at each delay, its average, "
      "rank and phase bandwidth beside the paper's Table 3 (`wncs approx compare`); series: a list of names or "
      "the flag's comma-separated text; system: a system file for its [approx.series.NAME].\n\n" +
      kwargs_doc(approx::compare_option_table(), approx::CompareSettings{}, kCompareSkip);
  m.def(
      "compare",
      [](const py::object& system, const py::kwargs& kwargs) {
        py::dict kw(kwargs);
        join_list(kw, "series");
        approx::CompareSettings s;
        apply_kwargs(approx::compare_option_table(), s, py::kwargs(kw), kCompareSkip, "compare");
        std::optional<PySystem> sys;
        if (!system.is_none()) sys = as_system(system);
        return nogil([&] { return approx::compare(s.compare, sys ? &sys->cfg : nullptr); });
      },
      py::arg("system") = py::none(), compare_doc.c_str());

  Record<approx::FitResult>(m, "Fit", "An ISE-optimal series (`wncs approx fit`).")
      .field("series", [](const approx::FitResult& r) { return series_of(r.approximant); })
      .field(
          "ise", [](const approx::FitResult& r) { return r.ise; }, "at tau = 1 (multiply by tau)")
      .field(
          "start_ise", [](const approx::FitResult& r) { return r.start_ise; }, "the Pade start's")
      .field("params", [](const approx::FitResult& r) { return array(r.params); })
      .field("status", [](const approx::FitResult& r) { return std::string(termination_name(r.status)); })
      .field("evaluations", [](const approx::FitResult& r) { return r.evaluations; })
      .field("restarts", [](const approx::FitResult& r) { return r.restarts; })
      .field("gradient_norm", [](const approx::FitResult& r) { return r.gradient_norm; })
      .done();
  const std::string fit_doc =
      "fit(**options) -> Fit\n\nThe series of the given form with the smallest exact infinite-horizon ISE (NLopt "
      "Nelder-Mead from Pade, restarted): all-pass of order N (order=N) or general M,N (general='M,N').\n\n" +
      kwargs_doc(approx::fit_option_table(), approx::FitSettings{}, kFitSkip);
  m.def(
      "fit",
      [](const py::kwargs& kw) {
        approx::FitSettings s;
        apply_kwargs(approx::fit_option_table(), s, kw, kFitSkip, "fit");
        return nogil([&] { return approx::fit(s.fit); });
      },
      fit_doc.c_str());
}

}  // namespace wncs::python
