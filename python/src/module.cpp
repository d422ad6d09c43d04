// The Python module wncs._wncs (imported by the package wncs): one submodule per library. Errors: bad input
// (wncs::InputError, a usage error) is ValueError with the CLI's message; a computation that could not be done
// is RuntimeError.
#include "common.hpp"
#include "wncs/version.hpp"

namespace wncs::python {

void bind_approx(py::module_& m);
void bind_sysid(py::module_& m);

PYBIND11_MODULE(_wncs, m) {
  m.doc() = "wncs: exact delay analyses of networked control loops (the libraries of the wncs CLI).";
  m.attr("__version__") = WNCS_VERSION;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const UsageError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  bind_system(m);
  bind_tds(m);
  bind_discretize(m);
  bind_freq(m);
  bind_sim(m);
  bind_approx(m);
  bind_sysid(m);
  bind_loop(m);
  bind_design(m);
}

}  // namespace wncs::python
