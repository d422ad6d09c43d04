#include "wncs/freq/options.hpp"

#include <fmt/format.h>

#include "wncs/core/text.hpp"

namespace wncs::freq {
namespace {

const OptionRow<MarginsSettings> kRows[] = {
    {nullptr,
     "allow-implausible",
     OptionType::boolean,
     nullptr,
     {},
     nullptr,
     "proceed (with a warning) when T is more than 20 times the plant's slowest time constant",
     "proceed (with a warning) when T is more than 20 times the plant's slowest time constant",
     [](MarginsSettings& o, const OptionValue& v, std::string_view) { o.allow_implausible = v.boolean; },
     [](const MarginsSettings&) { return std::string("false"); }},
    {nullptr,
     "plot",
     OptionType::text,
     "FILE",
     {},
     "a file name",
     "draw the Bode diagram (magnitude [dB], phase [deg] vs rad/s) with the margins marked to FILE.svg or FILE.png",
     "plot file: the Bode diagram with the margins marked",
     [](MarginsSettings& o, const OptionValue& v, std::string_view) { o.plot = v.text; },
     [](const MarginsSettings&) { return std::string("none"); }},
    {nullptr,
     "model",
     OptionType::choice,
     "M",
     {},
     kPiModelChoices,
     kPiModelHelp,
     kPiModelDoc,
     [](MarginsSettings& o, const OptionValue& v, std::string_view what) {
       const auto m = pi_model_from_name(v.text);
       if (!m) throw InputError(fmt::format("{} must be as-built or dde16-as-printed, got '{}'", what, echo(v.text)));
       o.model = *m;
     },
     [](const MarginsSettings& o) { return std::string(pi_model_name(o.model)); },
     true,
     "as-built"},
};

}  // namespace

std::span<const OptionRow<MarginsSettings>> margins_option_table() { return kRows; }

}  // namespace wncs::freq
