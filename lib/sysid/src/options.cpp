#include "wncs/sysid/options.hpp"

#include <fmt/format.h>

#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/text.hpp"

namespace wncs::sysid {
namespace {

using Row = OptionRow<FitOptions>;
using T = OptionType;

std::string quoted(std::string_view s) { return "`\"" + std::string(s) + "\"`"; }

/// A choice parsed by the library's parser. The words of the message: on the command line (`what` a flag,
/// "--model") the parser's own, after the flag; in the file (`what` the key) "<key> must be one of ..., got
/// '...'" (read_options adds the file and line).
template <class Parse>
auto choice(const OptionValue& v, std::string_view what, const char* choices, Parse parse) {
  try {
    return parse(v.text);
  } catch (const InputError& e) {
    if (what.substr(0, 2) == "--") throw InputError(fmt::format("{}: {}", what, e.what()));
    throw InputError(fmt::format("{} must be one of {}, got '{}'", what, choices, v.text));
  }
}

const Row kRows[] = {
    {"sysid.model",
     "model,m",
     T::choice,
     "MODEL",
     {},
     "`\"first-order\"`, `\"first-order-delay\"`",
     "first-order: K/(s+a);  first-order-delay: K e^{-theta s}/(s+a)  (default: [sysid] model, else first-order)",
     "the model: K/(s + a), or K e^{-theta s}/(s + a)",
     [](FitOptions& o, const OptionValue& v, std::string_view what) {
       o.model = choice(v, what, "first-order, first-order-delay", [](const std::string& s) { return parse_model(s); });
     },
     [](const FitOptions& o) { return quoted(model_name(o.model)); }},
    {"sysid.offset",
     "no-offset",
     T::boolean,
     nullptr,
     {},
     nullptr,
     "no output offset c (default: y = model output + c, c estimated)",
     "estimate the output offset c",
     [](FitOptions& o, const OptionValue& v, std::string_view) { o.offset = v.boolean; },
     [](const FitOptions& o) { return std::string(o.offset ? "true" : "false"); },
     false},
    {"sysid.initial",
     "initial",
     T::choice,
     "STATE",
     {},
     "`\"rest\"`, `\"steady\"`",
     "rest: x(t0) = 0, u = 0 before t0;  steady: in steady state with u(t0)  (default: rest)",
     "the state at the first sample: at rest, or steady with u(t0)",
     [](FitOptions& o, const OptionValue& v, std::string_view what) {
       o.initial = choice(v, what, "rest, steady", [](const std::string& s) { return parse_initial(s); });
     },
     [](const FitOptions& o) { return quoted(initial_name(o.initial)); }},
    {"sysid.algorithm",
     "algorithm",
     T::choice,
     "ALG",
     {},
     "`\"lbfgs\"`, `\"bobyqa\"`",
     "lbfgs (NLopt LD_LBFGS, exact gradient) or bobyqa (LN_BOBYQA)  (default: lbfgs)",
     "NLopt's local search: LD_LBFGS (exact gradient) or LN_BOBYQA",
     [](FitOptions& o, const OptionValue& v, std::string_view what) {
       o.algorithm = choice(v, what, "lbfgs, bobyqa", [](const std::string& s) { return parse_algorithm(s); });
     },
     [](const FitOptions& o) { return quoted(o.algorithm == Algorithm::lbfgs ? "lbfgs" : "bobyqa"); }},
    {"sysid.restarts", "restarts", T::integer, "N", Range::closed(0, 50), nullptr,
     "extra local searches from perturbed starts (default: 3)", "extra local searches from perturbed starts",
     [](FitOptions& o, const OptionValue& v, std::string_view) { o.restarts = static_cast<int>(v.integer); },
     [](const FitOptions& o) { return fmt::format("{}", o.restarts); }},
    {"sysid.max_evaluations", nullptr, T::integer, nullptr, Range::closed(1, 1e6), nullptr,
     "objective evaluations per local search", "objective evaluations per local search",
     [](FitOptions& o, const OptionValue& v, std::string_view) { o.max_evaluations = static_cast<int>(v.integer); },
     [](const FitOptions& o) { return fmt::format("{}", o.max_evaluations); }},
};

}  // namespace

std::span<const OptionRow<FitOptions>> fit_option_table() { return kRows; }

FitOptions fit_options_from_config(const Config& cfg) {
  const auto table = fit_option_table();
  cfg.require_known_keys("sysid", option_keys(table, "sysid"));
  FitOptions o;
  read_options(cfg, table, o);
  return o;
}

}  // namespace wncs::sysid
