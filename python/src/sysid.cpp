// wncs.sysid: the first-order (plus dead time) identification of `wncs sysid fit` from arrays t, u, y
// (lib/sysid: NLopt on the exact ZOH model, standard errors, fit %).
#include <fmt/format.h>

#include "common.hpp"
#include "wncs/sysid/data.hpp"
#include "wncs/sysid/fit.hpp"
#include "wncs/sysid/options.hpp"

namespace wncs::python {
namespace {
const std::vector<std::string> kFitSkip{"quiet", "plot", "write_config", "output"};

/// A time window: "START:STOP" (seconds, units accepted) or a pair (start, stop) [s].
sysid::Window window_of(const py::handle& v, const char* what) {
  if (py::isinstance<py::str>(v)) return sysid::parse_window(std::string(py::str(v)), what);
  const std::vector<double> w = vector_of(v, what);
  if (w.size() != 2) throw InputError(fmt::format("{} must be (start, stop) in seconds or 'START:STOP'", what));
  return sysid::make_window(w[0], w[1], what);
}

py::dict params_dict(const sysid::FirstOrder& p) {
  py::dict d;
  d["K"] = p.K;
  d["a"] = p.a;
  d["theta"] = p.theta;
  d["offset"] = p.offset;
  return d;
}
py::dict quality_dict(const sysid::Quality& q) {
  py::dict d;
  d["n"] = q.n;
  d["fit_percent"] = q.fit_percent;
  d["r2"] = q.r2;
  d["rmse"] = q.rmse;
  d["sse"] = q.sse;
  return d;
}
}  // namespace

void bind_sysid(py::module_& top) {
  py::module_ m = top.def_submodule("sysid", "Identification of a first-order plant with dead time (lib/sysid).");
  Record<sysid::FitResult>(m, "Fit",
                           "G(s) = K/(s + a) e^{-theta s} (+ offset) fitted to a logged step (`wncs sysid fit`).")
      .field("model", [](const sysid::FitResult& r) { return std::string(sysid::model_name(r.model)); })
      .field("K", [](const sysid::FitResult& r) { return r.params.K; })
      .field(
          "a", [](const sysid::FitResult& r) { return r.params.a; }, "pole at s = -a [1/s]")
      .field(
          "theta", [](const sysid::FitResult& r) { return r.params.theta; }, "dead time [s]")
      .field("offset", [](const sysid::FitResult& r) { return r.params.offset; })
      .field("std_errors", [](const sysid::FitResult& r) { return params_dict(r.std_errors); })
      .field("estimation", [](const sysid::FitResult& r) { return quality_dict(r.estimation); })
      .field("validation",
             [](const sysid::FitResult& r) {
               return r.validation.n ? py::object(quality_dict(r.validation)) : py::object(py::none());
             })
      .field("status", [](const sysid::FitResult& r) { return std::string(sysid::fit_status_name(r.status)); })
      .field("termination", [](const sysid::FitResult& r) { return std::string(termination_name(r.termination)); })
      .field("evaluations", [](const sysid::FitResult& r) { return r.evaluations; })
      .field("local_searches", [](const sysid::FitResult& r) { return r.local_searches; })
      .field(
          "yhat", [](const sysid::FitResult& r) { return array(r.yhat); }, "the model's output on every sample")
      .done()
      .def(
          "num", [](const sysid::FitResult& r) { return array({r.params.K}); }, "[K]: G(s)'s numerator")
      .def(
          "den",
          [](const sysid::FitResult& r) {
            return array({1.0, r.params.a});
          },
          "[1, a]");

  const std::string doc =
      "fit(t, u, y, *, estimate=None, validate=None, **options) -> Fit\n\nFit K/(s + a) (model 'first-order') or "
      "K/(s + a) e^{-theta s} ('first-order-delay') to samples y(t) of the response to the input u (held between "
      "samples), as `wncs sysid fit`: ARX start, NLopt on the exact ZOH model, standard errors. Raises "
      "RuntimeError when the fit does not converge (the CLI's exit 1, with its reason).\n\n"
      "    estimate: the time window fitted, (start, stop) [s] or 'START:STOP' (default: all samples)\n"
      "    validate: the time window of the validation fit % (Fit.validation; default: none)\n" +
      kwargs_doc(sysid::fit_option_table(), sysid::FitOptions{}, kFitSkip);
  m.def(
      "fit",
      [](const py::object& t, const py::object& u, const py::object& y, const py::kwargs& kw) {
        sysid::FitOptions opt;
        py::kwargs rest;  // the windows are not table rows (the CLI's --estimate, --validate)
        for (const auto& item : kw) {
          const std::string k = py::str(item.first);
          if ((k == "estimate" || k == "validate") && !item.second.is_none()) {
            if (k == "estimate") opt.estimate = window_of(item.second, "estimate");
            if (k == "validate") {
              opt.validate = window_of(item.second, "validate");
              opt.has_validate = true;
            }
          } else if (k != "estimate" && k != "validate") {
            rest[item.first] = item.second;
          }
        }
        apply_kwargs(sysid::fit_option_table(), opt, rest, kFitSkip, "fit");
        sysid::IoData d;
        d.t = vector_of(t, "t");
        d.u = vector_of(u, "u");
        d.y = vector_of(y, "y");
        if (d.u.size() != d.t.size() || d.y.size() != d.t.size())
          throw InputError(fmt::format("t, u and y must have the same length, got {}, {} and {}", d.t.size(),
                                       d.u.size(), d.y.size()));
        for (std::size_t i = 0; i < d.t.size(); ++i) d.line.push_back(static_cast<int>(i + 1));
        d.source = "wncs.sysid.fit(t, u, y)";
        sysid::FitResult r = nogil([&] { return sysid::fit(d, opt); });
        if (!r.converged()) throw std::runtime_error(fmt::format("{}: {}", d.source, sysid::describe(r)));
        if (opt.has_validate && r.validation.n == 0)
          throw InputError(fmt::format("validate: no samples in that window (t = {} .. {})", d.t.front(), d.t.back()));
        return r;
      },
      py::arg("t"), py::arg("u"), py::arg("y"), doc.c_str());
}

}  // namespace wncs::python
