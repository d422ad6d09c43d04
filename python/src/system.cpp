// wncs.System: a system file (TOML, docs/system-file.md) or arrays. Arrays are written as the system file's
// keys and read by the same reader (system_from_config), so the checks and messages are the file's: a
// message names the key ("plant.den ..."), the source "wncs.System(...)".
#include <fmt/format.h>

#include <cmath>

#include "common.hpp"
#include "wncs/core/poly.hpp"

namespace wncs::python {
namespace {

/// A number as TOML writes it (shortest round trip; inf and nan are TOML's own words).
std::string toml_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{}", x);
}

std::string toml_array(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + toml_number(v[i]);
  return s + "]";
}

/// A duration argument: a number [s] or a string with a unit ("20ms"), written in seconds (no text of the
/// caller reaches the TOML).
std::string toml_duration(const py::handle& v, const char* what) {
  if (py::isinstance<py::str>(v)) {
    const std::string s = py::str(v);
    if (auto d = parse_duration(s)) return toml_number(*d);
    throw InputError(fmt::format("{} must be a duration: seconds or a number with s, ms or us, got '{}'", what, s));
  }
  return toml_number(as_double(v, what));
}

std::string toml_scalar(const py::handle& v, const char* what) { return toml_number(as_double(v, what)); }

/// The [sampling] and [controller] tables of the keyword arguments (None: the key absent).
std::string controller_tables(const py::object& T, const py::object& kp, const py::object& ki,
                              const py::object& i_thres, const py::object& drive_min, const py::object& drive_max,
                              const py::object& setpoint) {
  std::string s = "[sampling]\nT = " + toml_duration(T, "T") + "\n[controller]\n";
  s += "kp = " + toml_scalar(kp, "kp") + "\n";
  s += "ki = " + toml_scalar(ki, "ki") + "\n";
  const std::pair<const char*, const py::object*> opt[] = {
      {"i_thres", &i_thres}, {"drive_min", &drive_min}, {"drive_max", &drive_max}, {"setpoint", &setpoint}};
  for (const auto& [k, v] : opt)
    if (!v->is_none()) s += std::string(k) + " = " + toml_scalar(*v, k) + "\n";
  return s;
}

PySystem from_text(const std::string& text, const std::string& source) {
  PySystem s{Config::from_string(text, source), {}};
  s.sys = system_from_config(s.cfg, /*allow_biproper=*/true);
  return s;
}

std::vector<std::vector<double>> matrix_of(const py::handle& o, const char* what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(o);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 2) throw py::type_error(std::string(what) + " must be a 2-D array (rows)");
  std::vector<std::vector<double>> m(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (py::ssize_t j = 0; j < a.shape(1); ++j) m[static_cast<std::size_t>(i)].push_back(a.at(i, j));
  return m;
}

}  // namespace

void bind_system(py::module_& m) {
  py::class_<PySystem> c(m, "System",
                         "A networked loop: the plant G(s) e^{-theta s}, the sampling period T and the PI controller "
                         "(paper sections 2 and 7). From a system file (System.from_file, every section a command "
                         "reads), TOML text, arrays (System(num, den, T=..., kp=..., ki=...)), state space "
                         "(System.from_state_space) or the paper's motor (System.paper()). Checked as the CLI checks "
                         "the file: a bad value raises ValueError with the CLI's message.");
  c.def(py::init([](const py::object& num, const py::object& den, const py::object& T, const py::object& kp,
                    const py::object& ki, const py::object& dead_time, const py::object& i_thres,
                    const py::object& drive_min, const py::object& drive_max, const py::object& setpoint) {
          std::string text = "[plant]\nnum = " + toml_array(vector_of(num, "num")) +
                             "\nden = " + toml_array(vector_of(den, "den")) + "\n";
          if (!dead_time.is_none()) text += "dead_time = " + toml_duration(dead_time, "dead_time") + "\n";
          text += controller_tables(T, kp, ki, i_thres, drive_min, drive_max, setpoint);
          return from_text(text, "wncs.System(...)");
        }),
        py::arg("num"), py::arg("den"), py::kw_only(), py::arg("T"), py::arg("kp"), py::arg("ki"),
        py::arg("dead_time") = py::none(), py::arg("i_thres") = py::none(), py::arg("drive_min") = py::none(),
        py::arg("drive_max") = py::none(), py::arg("setpoint") = py::none(),
        "G(s) = num(s)/den(s) (descending powers of s, as numpy and python-control write them) with dead time "
        "dead_time [s], sampled every T [s] (a number or '20ms'), PI gains kp, ki of eq. (3); i_thres, "
        "drive_min, drive_max and setpoint default as in a system file without them (docs/system-file.md).");
  c.def_static(
      "from_state_space",
      [](const py::object& A, const py::object& B, const py::object& C, double D, const py::object& T,
         const py::object& kp, const py::object& ki, const py::object& dead_time, const py::object& i_thres,
         const py::object& drive_min, const py::object& drive_max, const py::object& setpoint) {
        std::string text = "[plant]\nA = [";
        const auto a = matrix_of(A, "A");
        for (std::size_t i = 0; i < a.size(); ++i) text += (i ? ", " : "") + toml_array(a[i]);
        text += "]\nB = " + toml_array(vector_of(B, "B")) + "\nC = " + toml_array(vector_of(C, "C")) +
                "\nD = " + toml_number(D) + "\n";
        if (!dead_time.is_none()) text += "dead_time = " + toml_duration(dead_time, "dead_time") + "\n";
        text += controller_tables(T, kp, ki, i_thres, drive_min, drive_max, setpoint);
        return from_text(text, "wncs.System.from_state_space(...)");
      },
      py::arg("A"), py::arg("B"), py::arg("C"), py::arg("D") = 0.0, py::kw_only(), py::arg("T"), py::arg("kp"),
      py::arg("ki"), py::arg("dead_time") = py::none(), py::arg("i_thres") = py::none(),
      py::arg("drive_min") = py::none(), py::arg("drive_max") = py::none(), py::arg("setpoint") = py::none(),
      "A SISO plant x' = A x + B u, y = C x + D u, converted exactly to num/den (plant.A, B, C, D of a system "
      "file); the other arguments as System(...).");
  c.def_static(
      "from_file", [](const py::object& path) { return as_system(path); }, py::arg("path"),
      "Read a system file (TOML, docs/system-file.md): errors name the key and file:line.");
  c.def_static("from_toml", &from_text, py::arg("text"), py::arg("source") = "<string>",
               "A system file's text; `source` names it in messages.");
  c.def_static(
      "paper",
      [] { return from_text(std::string(Config::builtin_default_text()), Config::builtin_default().source()); },
      "The paper's DC motor (examples/paper.toml, built in): G(s) = 4.159/(s + 3.888), T = 20 ms, Kp = 1.69, "
      "Ki = 0.1488.");
  c.def_property_readonly(
      "num", [](const PySystem& s) { return array(s.sys.plant.tf.num.descending()); },
      "numerator of G(s), descending powers of s");
  c.def_property_readonly(
      "den", [](const PySystem& s) { return array(s.sys.plant.tf.den.descending()); },
      "denominator of G(s), descending powers of s");
  c.def_property_readonly(
      "dead_time", [](const PySystem& s) { return s.sys.plant.dead_time; }, "theta [s]");
  c.def_property_readonly(
      "T", [](const PySystem& s) { return s.sys.T; }, "sampling period [s]");
  c.def_property_readonly("kp", [](const PySystem& s) { return s.sys.pi.kp; });
  c.def_property_readonly("ki", [](const PySystem& s) { return s.sys.pi.ki; });
  c.def_property_readonly("i_thres", [](const PySystem& s) { return s.sys.pi.i_thres; });
  c.def_property_readonly("drive_min", [](const PySystem& s) { return s.sys.pi.drive_min; });
  c.def_property_readonly("drive_max", [](const PySystem& s) { return s.sys.pi.drive_max; });
  c.def_property_readonly("setpoint", [](const PySystem& s) { return s.sys.pi.setpoint; });
  c.def_property_readonly(
      "source", [](const PySystem& s) { return s.sys.source; }, "where it came from");
  c.def(
      "poles", [](const PySystem& s) { return s.sys.plant.tf.poles(); }, "poles of G(s)");
  c.def(
      "zeros", [](const PySystem& s) { return s.sys.plant.tf.zeros(); }, "zeros of G(s)");
  c.def("__repr__", [](const PySystem& s) {
    auto list = [](const std::vector<double>& v) {
      std::string r;
      for (double x : v) r += (r.empty() ? "" : ", ") + fmt::format("{:.10g}", x);
      return "[" + r + "]";
    };
    return fmt::format("System(num={}, den={}, dead_time={:.10g}, T={:.10g}, kp={:.10g}, ki={:.10g}, source={})",
                       list(s.sys.plant.tf.num.descending()), list(s.sys.plant.tf.den.descending()),
                       s.sys.plant.dead_time, s.sys.T, s.sys.pi.kp, s.sys.pi.ki,
                       std::string(py::repr(py::str(s.sys.source))));
  });
}

}  // namespace wncs::python
