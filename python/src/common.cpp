#include "common.hpp"

#include <fmt/format.h>

#include <cmath>

namespace wncs::python {

PySystem as_system(const py::object& o) {
  if (py::isinstance<PySystem>(o)) return o.cast<PySystem>();
  const py::module_ os = py::module_::import("os");
  if (py::isinstance<py::str>(o) || py::isinstance(o, os.attr("PathLike"))) {
    const std::string path = py::str(os.attr("fspath")(o));
    PySystem s{Config::from_file(path), {}};
    s.sys = system_from_config(s.cfg, /*allow_biproper=*/true);
    return s;
  }
  throw py::type_error("expected a wncs.System or the path of a system file, got " +
                       std::string(py::str(py::type::handle_of(o).attr("__name__"))));
}

py::array_t<double> array(const std::vector<double>& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

std::vector<double> vector_of(const py::handle& o, const char* what) {
  if (py::isinstance<py::str>(o) || (!py::isinstance<py::sequence>(o) && !py::isinstance<py::array>(o)))
    throw py::type_error(std::string(what) + " must be a sequence of numbers");
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(o);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1) throw py::type_error(std::string(what) + " must be a 1-D sequence of numbers");
  return std::vector<double>(a.data(), a.data() + a.size());
}

double as_double(const py::handle& v, const std::string& what) {
  if (py::isinstance<py::bool_>(v) || py::isinstance<py::str>(v)) throw py::type_error(what + " must be a number");
  try {
    return v.cast<double>();
  } catch (const py::cast_error&) {
    throw py::type_error(what + " must be a number");
  }
}

std::string short_repr(const py::handle& v) {
  if (py::isinstance<py::array>(v)) {
    const auto a = py::reinterpret_borrow<py::array>(v);
    if (a.size() > 6) return fmt::format("array(shape=({},))", a.size());
    return py::str(py::module_::import("builtins").attr("repr")(a.attr("tolist")()));
  }
  if (py::isinstance<py::list>(v) && py::len(v) > 4) return fmt::format("[... {} items]", py::len(v));
  if (py::isinstance<py::float_>(v)) return fmt::format("{:.10g}", v.cast<double>());
  return py::repr(v);
}

py::object plain(const py::handle& v) {
  if (py::hasattr(v, "to_dict")) return v.attr("to_dict")();
  if (py::isinstance<py::array>(v)) return v.attr("tolist")();
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    py::list out;
    for (const auto& x : v) out.append(plain(x));
    return out;
  }
  if (py::isinstance<py::dict>(v)) {
    py::dict out;
    for (const auto& [k, x] : py::reinterpret_borrow<py::dict>(v)) out[k] = plain(x);
    return out;
  }
  return py::reinterpret_borrow<py::object>(v);
}

std::string keyword_name(std::string_view flag) {
  std::string k(flag);
  for (char& c : k)
    if (c == '-') c = '_';
  return k;
}

std::optional<double> seconds_arg(const py::object& v, const std::string& what) {
  if (v.is_none()) return std::nullopt;
  if (py::isinstance<py::str>(v)) {
    const std::string s = py::str(v);
    if (auto d = parse_duration(s)) return *d;
    throw InputError(fmt::format("{} must be a duration: seconds or a number with s, ms or us, got '{}'", what, s));
  }
  return as_double(v, what);
}

void implausible(const std::optional<std::string>& problem, bool allow) {
  if (!problem) return;
  if (!allow) throw InputError(*problem + "; allow_implausible=True proceeds anyway");
  py::module_::import("warnings").attr("warn")(*problem);
}

std::string keyword_of(const char* flag, const char* key) {
  std::string k;
  if (flag) {
    k = option_flag_name(flag);
  } else if (key) {
    const std::string_view s = key;
    k = s.substr(s.rfind('.') + 1);
  }
  for (char& c : k)
    if (c == '-') c = '_';
  return k;
}

namespace {
double number_of(const py::handle& v, OptionType type, const std::string& what) {
  if (py::isinstance<py::bool_>(v)) throw py::type_error(what + " must be a number, got a bool");
  if (py::isinstance<py::str>(v)) {
    const std::string s = py::str(v);
    if (type == OptionType::duration || type == OptionType::duration_list || type == OptionType::duration_grid) {
      if (auto d = parse_duration(s)) return *d;
      throw InputError(fmt::format("{} must be a duration: seconds or a number with s, ms or us, got '{}'", what, s));
    }
    if (s == "inf") return INFINITY;
    throw py::type_error(what + " must be a number, got a str");
  }
  return as_double(v, what);
}
}  // namespace

OptionValue option_value(OptionType type, const Range& range, const py::handle& v, const std::string& what) {
  OptionValue o;
  switch (type) {
    case OptionType::boolean: o.boolean = v.cast<bool>(); break;
    case OptionType::integer: {
      const double x = number_of(v, type, what);
      check_option_value(type, range, x, what);
      o.integer = static_cast<long long>(x);
      break;
    }
    case OptionType::number:
    case OptionType::duration:
      o.number = number_of(v, type, what);
      check_option_value(type, range, o.number, what);
      break;
    case OptionType::choice:
    case OptionType::text:
      if (!py::isinstance<py::str>(v)) throw py::type_error(what + " must be a str");
      o.text = py::str(v);
      break;
    case OptionType::duration_list:
    case OptionType::duration_grid:
    case OptionType::number_list: {
      if (py::isinstance<py::str>(v) || !py::isinstance<py::iterable>(v))
        throw py::type_error(what + " must be a sequence of numbers");
      for (const auto& x : v) o.list.push_back(number_of(x, type, what));
      if (o.list.empty()) throw InputError(what + " must not be empty");
      for (double x : o.list) check_option_value(type, range, x, what);
      break;
    }
  }
  return o;
}

}  // namespace wncs::python
