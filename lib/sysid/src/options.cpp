#include "wncs/sysid/options.hpp"

#include <fmt/format.h>

#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"

namespace wncs::sysid {
namespace {

using Type = FitOptionSpec::Type;

constexpr FitOptionSpec kRows[] = {
    {"model", "model,m", Type::choice, "MODEL", "first-order, first-order-delay", 0, 0,
     "first-order: K/(s+a);  first-order-delay: K e^{-theta s}/(s+a)  (default: [sysid] model, else first-order)",
     [](FitOptions& o, const std::string& v) { o.model = parse_model(v); }, nullptr, nullptr},
    {"offset", "no-offset", Type::boolean, nullptr, nullptr, 0, 0,
     "no output offset c (default: y = model output + c, c estimated)", nullptr, &FitOptions::offset, nullptr},
    {"initial", "initial", Type::choice, "STATE", "rest, steady", 0, 0,
     "rest: x(t0) = 0, u = 0 before t0;  steady: in steady state with u(t0)  (default: rest)",
     [](FitOptions& o, const std::string& v) { o.initial = parse_initial(v); }, nullptr, nullptr},
    {"algorithm", "algorithm", Type::choice, "ALG", "lbfgs, bobyqa", 0, 0,
     "lbfgs (NLopt LD_LBFGS, exact gradient) or bobyqa (LN_BOBYQA)  (default: lbfgs)",
     [](FitOptions& o, const std::string& v) { o.algorithm = parse_algorithm(v); }, nullptr, nullptr},
    {"restarts", "restarts", Type::integer, "N", nullptr, 0, 50,
     "extra local searches from perturbed starts (default: 3)", nullptr, nullptr, &FitOptions::restarts},
    {"max_evaluations", nullptr, Type::integer, nullptr, nullptr, 1, 1e6, "objective evaluations per local search",
     nullptr, nullptr, &FitOptions::max_evaluations},
};

}  // namespace

std::span<const FitOptionSpec> fit_option_table() { return kRows; }

std::string flag_name(const FitOptionSpec& s) {
  const std::string f = s.flag ? s.flag : "";
  return f.substr(0, f.find(','));
}

void check_range(const FitOptionSpec& s, long long v, const std::string& what) {
  if (static_cast<double>(v) < s.lo || static_cast<double>(v) > s.hi)
    throw InputError(fmt::format("{} must be in [{}, {}], got {}", what, s.lo, s.hi, v));
}

FitOptions fit_options_from_config(const Config& cfg) {
  std::vector<std::string> keys;
  for (const auto& s : kRows) keys.emplace_back(s.key);
  cfg.require_known_keys("sysid", keys);
  FitOptions o;
  for (const auto& s : kRows) {
    const std::string key = fmt::format("sysid.{}", s.key);
    switch (s.type) {
      case Type::choice:
        if (auto v = cfg.string_opt(key)) {
          try {
            s.set(o, *v);
          } catch (const InputError&) {
            cfg.fail(key, fmt::format("must be one of {}, got '{}'", s.choices, *v));
          }
        }
        break;
      case Type::boolean: o.*s.boolean_member = cfg.boolean(key, o.*s.boolean_member); break;
      case Type::integer:
        o.*s.integer_member = static_cast<int>(cfg.integer(key, o.*s.integer_member, Range::closed(s.lo, s.hi)));
        break;
    }
  }
  return o;
}

}  // namespace wncs::sysid
