#pragma once
// The binding's plumbing, shared by every submodule's file: the system (a parsed system file and the System
// read from it), the results as typed records (fields as properties, a readable repr, to_dict), numpy
// conversions, and the option tables of lib/* as keyword arguments (the same range checks and messages as the
// CLI's flags, the docstrings from the tables' help texts).
#include <pybind11/complex.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <complex>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/number.hpp"
#include "wncs/core/options.hpp"
#include "wncs/core/system.hpp"

namespace wncs::python {

namespace py = pybind11;

/// A system as the CLI sees it: the system file (every section a command reads) and its [plant], [sampling]
/// and [controller] read and validated by system_from_config.
struct PySystem {
  Config cfg;
  System sys;
};

/// A system argument: a System, or a path to a system file (str or os.PathLike).
PySystem as_system(const py::object& o);

/// A numpy copy of a vector.
py::array_t<double> array(const std::vector<double>& v);
/// A 1-D sequence of finite or non-finite numbers (list, tuple, numpy array) as a vector; TypeError otherwise.
std::vector<double> vector_of(const py::handle& o, const char* what);

/// A number argument (int, float, numpy scalar); TypeError naming `what` otherwise (also for a bool or str).
double as_double(const py::handle& v, const std::string& what);

/// A result type: its fields become read-only properties, repr shows them, to_dict() returns them as a dict
/// (nested records as dicts, numpy arrays as lists: what json.dumps takes).
template <class T>
class Record {
 public:
  Record(py::module_& m, const char* name, const char* doc)
      : cls_(m, name, doc), fields_(std::make_shared<Fields>()), name_(name) {}
  template <class F>
  Record& field(const char* name, F get, const char* doc = nullptr) {
    std::function<py::object(const T&)> g = [get](const T& t) -> py::object {
      using R = std::decay_t<decltype(get(t))>;
      if constexpr (std::is_base_of_v<py::handle, R>)
        return get(t);
      else
        return py::cast(get(t));
    };
    fields_->push_back({name, g});
    cls_.def_property_readonly(name, g, doc);
    return *this;
  }
  /// Define __repr__ and to_dict (call once, after the fields).
  py::class_<T>& done();

 private:
  using Fields = std::vector<std::pair<std::string, std::function<py::object(const T&)>>>;
  py::class_<T> cls_;
  std::shared_ptr<Fields> fields_;
  std::string name_;
};

/// repr of a field value: numpy arrays longer than 6 shown by their shape, long lists by their length.
std::string short_repr(const py::handle& v);
/// to_dict's conversion of a field value.
py::object plain(const py::handle& v);

template <class T>
py::class_<T>& Record<T>::done() {
  auto fields = fields_;
  std::string name = name_;
  cls_.def("__repr__", [fields, name](const T& t) {
    std::string s = name + "(";
    bool first = true;
    for (const auto& [n, g] : *fields) {
      if (!first) s += ", ";
      first = false;
      s += n + "=" + short_repr(g(t));
    }
    return s + ")";
  });
  cls_.def(
      "to_dict",
      [fields](const T& t) {
        py::dict d;
        for (const auto& [n, g] : *fields) d[py::str(n)] = plain(g(t));
        return d;
      },
      "The fields as a dict (nested results as dicts, arrays as lists): json.dumps takes it.");
  return cls_;
}

/// The keyword name of a row: its flag's long name with '_' for '-', or the last part of its key.
std::string keyword_of(const char* flag, const char* key);

/// One keyword argument's value for a row of `type`, checked as the CLI checks its flag (the message names the
/// keyword). Numbers: int or float; durations: also a string with a unit ("20ms"); lists: a sequence.
OptionValue option_value(OptionType type, const Range& range, const py::handle& v, const std::string& what);

/// Store the keyword arguments `kw` into `o` through the rows of `rows` (table order), each as its row's type and
/// range; rows whose keyword is in `skip` (the CLI's own outputs: plot, quiet) are not arguments. A keyword
/// without a row is a TypeError naming the known ones.
template <class Opts>
void apply_kwargs(std::span<const OptionRow<Opts>> rows, Opts& o, const py::kwargs& kw,
                  const std::vector<std::string>& skip, const char* function) {
  std::vector<std::string> known;
  for (const auto& r : rows) {
    const std::string k = keyword_of(r.flag, r.key);
    if (k.empty() || std::find(skip.begin(), skip.end(), k) != skip.end()) continue;
    known.push_back(k);
  }
  for (const auto& item : kw) {
    const std::string k = py::str(item.first);
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" + k + "' (known: " + list +
                           ")");
    }
  }
  for (const auto& r : rows) {
    const std::string k = keyword_of(r.flag, r.key);
    if (k.empty() || !kw.contains(py::str(k))) continue;
    if (std::find(skip.begin(), skip.end(), k) != skip.end()) continue;
    const py::handle v = kw[py::str(k)];
    if (v.is_none()) continue;  // None: the default
    if (r.type == OptionType::boolean) {
      if (!py::isinstance<py::bool_>(v)) throw py::type_error(k + " must be True or False");
      if (!v.cast<bool>()) continue;  // False: the flag not given
      OptionValue ov;
      ov.boolean = r.flag_sets;
      r.set(o, ov, k);
      continue;
    }
    r.set(o, option_value(r.type, r.range, v, k), k);
  }
}

/// The docstring block of a table's keyword arguments: "name: help (range; default X)" per row.
template <class Opts>
std::string kwargs_doc(std::span<const OptionRow<Opts>> rows, const Opts& defaults,
                       const std::vector<std::string>& skip) {
  std::string s = "Keyword arguments (the command's flags and system-file keys, the same ranges and checks):\n";
  for (const auto& r : rows) {
    const std::string k = keyword_of(r.flag, r.key);
    if (k.empty() || std::find(skip.begin(), skip.end(), k) != skip.end()) continue;
    const std::string def = r.show ? r.show(defaults) : r.flag_default ? r.flag_default : "-";
    const std::string range =
        r.type == OptionType::boolean ? "True/False" : option_range_text(r.type, r.range, r.choices);
    s += "    " + k + ": " + (r.help ? r.help : r.doc ? r.doc : "") + " [" + range + "; default " + def + "]\n";
  }
  return s;
}

/// A library request's argument name as the keyword: the flag's name with '_' for '-' ("tm-error" -> "tm_error"),
/// for lib/loop's and lib/tune's messages (loop::ArgName).
std::string keyword_name(std::string_view flag);
/// An optional duration keyword: None, a number of seconds, or a str with a unit ("60ms"); ValueError otherwise.
std::optional<double> seconds_arg(const py::object& v, const std::string& what);

/// A plausibility check's problem (lib/design plausible.hpp): ValueError naming allow_implausible unless `allow`,
/// else a Python warning.
void implausible(const std::optional<std::string>& problem, bool allow);

/// Run `f` without the GIL (the libraries never call back into Python).
template <class F>
auto nogil(F&& f) -> decltype(f()) {
  py::gil_scoped_release release;
  return f();
}

void bind_system(py::module_& m);
void bind_tds(py::module_& m);
void bind_discretize(py::module_& m);
void bind_freq(py::module_& m);
void bind_sim(py::module_& m);
void bind_loop(py::module_& m);
void bind_design(py::module_& m);

}  // namespace wncs::python
