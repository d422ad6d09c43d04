#include <fmt/format.h>

#include "wncs/core/text.hpp"
#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/sysid/fit.hpp"

namespace wncs::sysid {

FitOptions fit_options_from_config(const Config& cfg) {
  cfg.require_known_keys("sysid", {"model", "offset", "initial", "algorithm", "restarts", "max_evaluations"});
  FitOptions o;
  auto named = [&](const char* key, auto parse, auto fallback, const char* choices) {
    auto s = cfg.string_opt(key);
    if (!s) return fallback;
    try {
      return parse(*s);
    } catch (const InputError&) {
      cfg.fail(key, fmt::format("must be one of {}, got '{}'", choices, echo(*s)));
    }
  };
  o.model = named("sysid.model", parse_model, o.model, "first-order, first-order-delay");
  o.initial = named("sysid.initial", parse_initial, o.initial, "rest, steady");
  o.algorithm = named("sysid.algorithm", parse_algorithm, o.algorithm, "lbfgs, bobyqa");
  o.offset = cfg.boolean("sysid.offset", o.offset);
  o.restarts = static_cast<int>(cfg.integer("sysid.restarts", o.restarts, Range::closed(0, 50)));
  o.max_evaluations = static_cast<int>(cfg.integer("sysid.max_evaluations", o.max_evaluations, Range::closed(1, 1e6)));
  return o;
}

}  // namespace wncs::sysid
