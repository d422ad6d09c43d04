#include "wncs/discretize/options.hpp"

#include <fmt/format.h>

#include "wncs/core/text.hpp"

namespace wncs::discretize {
namespace {

using Row = OptionRow<PredictorSettings>;
using T = OptionType;

std::string quoted(const std::string& s) { return "`\"" + s + "\"`"; }

const Row kRows[] = {
    {nullptr,
     "allow-implausible",
     T::boolean,
     nullptr,
     {},
     nullptr,
     "proceed (with a warning) when T is more than 20 times the plant's slowest time constant",
     "proceed (with a warning) when T is more than 20 times the plant's slowest time constant",
     [](PredictorSettings& o, const OptionValue& v, std::string_view) { o.allow_implausible = v.boolean; },
     [](const PredictorSettings&) { return std::string("false"); }},
    {"predictor.series",
     "series,s",
     T::text,
     "NAME",
     {},
     "any `approx` series name",
     "delay series: pade, marshall, product, laguerre, paynter, dfr (Table 2), pade(m,n), a fitted ise2, or "
     "[approx.series.NAME] of the system file; default: [predictor] series, else dfr",
     "delay series name",
     [](PredictorSettings& o, const OptionValue& v, std::string_view) { o.series = v.text; },
     [](const PredictorSettings& o) { return quoted(o.series); }},
    {nullptr, "T", T::duration, "SECONDS", Range::positive(), nullptr,
     "sample time, seconds or with a unit (20ms); default: [sampling] T (0.02)", "sample time",
     [](PredictorSettings& o, const OptionValue& v, std::string_view) { o.T = v.number; },
     [](const PredictorSettings&) { return std::string("`[sampling] T`"); }},
    {nullptr,
     "emit,e",
     T::choice,
     "KIND",
     {},
     "text, json, c, latex",
     "text (default) | json | c | latex: the symbolic derivation",
     "the symbolic derivation's form",
     [](PredictorSettings& o, const OptionValue& v, std::string_view what) {
       if (v.text != "text" && v.text != "json" && v.text != "c" && v.text != "latex")
         throw InputError(fmt::format("{} must be one of text, json, c, latex; got '{}'", what, echo(v.text)));
       o.emit = v.text;
     },
     [](const PredictorSettings&) { return std::string("text"); }},
    {nullptr, "tau,t", T::duration, "SECONDS", Range::non_negative(), nullptr,
     "print the numeric coefficients at this delay instead (table, or --format json|csv)",
     "the numeric coefficients at this delay instead",
     [](PredictorSettings& o, const OptionValue& v, std::string_view) { o.tau = v.number; },
     [](const PredictorSettings&) { return std::string("none"); }},
    {"predictor.series_method",
     "series-method",
     T::choice,
     "M",
     {},
     "tustin, euler, backward_diff",
     "how G_dm is discretized: tustin (default, as in the paper), euler, backward_diff",
     "discretization of G_dm",
     [](PredictorSettings& o, const OptionValue& v, std::string_view what) {
       o.series_method = method_from_name(v.text, what);
     },
     [](const PredictorSettings& o) { return quoted(method_name(o.series_method)); }},
    {"predictor.plant_method",
     "plant-method",
     T::choice,
     "M",
     {},
     "euler, zoh, tustin, backward_diff, foh, impulse, matched, gbt, given",
     "how G_hat is obtained: euler (default: gives the paper's eq. (2)), zoh, tustin, backward_diff, or given "
     "([predictor] ghat_num/ghat_den of the system file, descending powers of z)",
     "G_hat: a plant discretization method, or given (`ghat_num`, `ghat_den`)",
     [](PredictorSettings& o, const OptionValue& v, std::string_view what) {
       if (v.text != "given") method_from_name(v.text, what);  // a known method, or the error naming `what`
       o.plant_method = v.text;
     },
     [](const PredictorSettings& o) { return quoted(o.plant_method); }},
    {"predictor.ghat_num", nullptr, T::number_list, nullptr, Range::any(), nullptr, "",
     "with `plant_method = \"given\"`: G_hat(z)'s numerator, descending powers of z",
     [](PredictorSettings& o, const OptionValue& v, std::string_view) { o.ghat_num = v.list; },
     [](const PredictorSettings&) { return std::string("none"); }},
    {"predictor.ghat_den", nullptr, T::number_list, nullptr, Range::any(), nullptr, "",
     "with `plant_method = \"given\"`: G_hat(z)'s denominator, descending powers of z",
     [](PredictorSettings& o, const OptionValue& v, std::string_view) { o.ghat_den = v.list; },
     [](const PredictorSettings&) { return std::string("none"); }},
    {"predictor.c_prefix",
     "prefix",
     T::text,
     "ID",
     {},
     "a C identifier, at most 41 characters",
     "C identifier prefix for --emit c; default wncs_sp",
     "identifier prefix of `--emit c`",
     [](PredictorSettings& o, const OptionValue& v, std::string_view) { o.c_prefix = v.text; },
     [](const PredictorSettings& o) { return quoted(o.c_prefix); }},
    {nullptr,
     "output,o",
     T::text,
     "FILE",
     {},
     "a file name",
     "write the result to FILE (atomically) instead of stdout",
     "write the result to this file (atomically) instead of stdout",
     [](PredictorSettings& o, const OptionValue& v, std::string_view) { o.output = v.text; },
     [](const PredictorSettings&) { return std::string("stdout"); }},
};

}  // namespace

std::span<const OptionRow<PredictorSettings>> predictor_option_table() { return kRows; }

PredictorSettings predictor_settings_from_config(const Config& cfg, const std::vector<std::string>& also_known) {
  const auto table = predictor_option_table();
  std::vector<std::string> known = option_keys(table, "predictor");
  known.insert(known.end(), also_known.begin(), also_known.end());
  cfg.require_known_keys("predictor", known);
  PredictorSettings s;
  read_options(cfg, table, s);
  return s;
}

}  // namespace wncs::discretize
