#include "wncs/tds/options.hpp"

#include <fmt/format.h>

#include "wncs/core/pi_model.hpp"
#include "wncs/core/text.hpp"

namespace wncs::tds {
namespace {

using T = OptionType;
using RRow = OptionRow<RootsSettings>;
using CRow = OptionRow<TcritSettings>;

std::string none(const RootsSettings&) { return "none"; }

const RRow kRootsRows[] = {
    {nullptr, "tau,t", T::duration, "T", Range::non_negative(), nullptr,
     "one delay [s], >= 0 (default: [dde] delays, else 0.2 s of network delay)",
     "one delay (default: the `[dde]` delays, else 0.2 s of network delay)",
     [](RootsSettings& o, const OptionValue& v, std::string_view) { o.tau = v.number; }, none},
    {nullptr, "sweep", T::duration_grid, "START:STOP:STEP", Range::non_negative(), nullptr,
     "a grid of delays [s] (Fig. 9)", "a grid of delays (Fig. 9)",
     [](RootsSettings& o, const OptionValue& v, std::string_view) { o.sweep = v.list; }, none},
    {nullptr, "count,k", T::integer, "K", Range::closed(1, 1000), nullptr,
     "rightmost roots wanted, >= 1 (a cut conjugate pair is completed)",
     "rightmost roots wanted (a cut conjugate pair is completed)",
     [](RootsSettings& o, const OptionValue& v, std::string_view) { o.roots.count = static_cast<int>(v.integer); },
     [](const RootsSettings& o) { return fmt::format("{}", o.roots.count); }, true, "4"},
    {nullptr, "order,N", T::integer, "N", Range::closed(0, 2000), "0, or an integer in [2, 2000]",
     "collocation order N >= 2; 0 = raise N until the roots agree",
     "collocation order N; 0: raised until two orders agree",
     [](RootsSettings& o, const OptionValue& v, std::string_view what) {
       if (v.integer == 1)
         throw InputError(fmt::format("{} must be 0 (automatic) or in [2, 2000], got {}", what, v.integer));
       o.roots.order = static_cast<int>(v.integer);
     },
     [](const RootsSettings& o) { return fmt::format("{}", o.roots.order); }, true, "0"},
    {nullptr, "threads", T::integer, "N", Range::closed(1, 64), nullptr, "worker threads of a sweep, 1..64",
     "worker threads of a sweep (the result does not depend on it)",
     [](RootsSettings& o, const OptionValue& v, std::string_view) { o.threads = static_cast<int>(v.integer); },
     [](const RootsSettings& o) { return fmt::format("{}", o.threads); }, true, "2"},
    {nullptr,
     "quiet,q",
     T::boolean,
     nullptr,
     {},
     nullptr,
     "no progress line on stderr for a sweep (shown only on a terminal, after 1 s)",
     "no progress line on stderr for a sweep (shown only on a terminal, after 1 s)",
     [](RootsSettings& o, const OptionValue& v, std::string_view) { o.quiet = v.boolean; },
     [](const RootsSettings&) { return std::string("false"); }},
    {nullptr,
     "method",
     T::choice,
     "M",
     {},
     "dense, sparse, auto",
     "eigenvalue solver: dense (all eigenvalues), sparse (structured shift-invert Arnoldi) or auto",
     "eigenvalue solver: dense (all eigenvalues), sparse (structured shift-invert Arnoldi) or auto",
     [](RootsSettings& o, const OptionValue& v, std::string_view what) {
       if (v.text == "dense")
         o.roots.path = Path::dense;
       else if (v.text == "sparse")
         o.roots.path = Path::sparse;
       else if (v.text == "auto")
         o.roots.path = Path::automatic;
       else
         throw InputError(fmt::format("{} must be dense, sparse or auto, got '{}'", what, echo(v.text)));
     },
     [](const RootsSettings&) { return std::string("auto"); },
     true,
     "auto"},
    {nullptr,
     "plot",
     T::text,
     "FILE",
     {},
     "a file name",
     "draw the spectrum (one delay) or Fig. 9 (sweep, t_crit marked) to FILE.svg, FILE.png or FILE.pdf",
     "plot file: the spectrum (one delay) or Fig. 9 (a sweep, t_crit marked)",
     [](RootsSettings& o, const OptionValue& v, std::string_view) { o.plot = v.text; },
     none},
    {nullptr,
     "model",
     T::choice,
     "M",
     {},
     kPiModelChoices,
     kPiModelHelp,
     kPiModelDoc,
     [](RootsSettings& o, const OptionValue& v, std::string_view what) {
       const auto m = pi_model_from_name(v.text);
       if (!m) throw InputError(fmt::format("{} must be as-built or dde16-as-printed, got '{}'", what, echo(v.text)));
       o.model = *m;
     },
     [](const RootsSettings& o) { return std::string(pi_model_name(o.model)); },
     true,
     "as-built"},
};

const CRow kTcritRows[] = {
    {nullptr, "max-tau", T::duration, "T", Range{0, 1e6, true, false}, nullptr,
     "list crossings for delays in [0, T] [s], 0 < T <= 1e6 (at most 1000 crossings are listed; default: 10 time "
     "scales of the loop, widened to its first crossing, at most 1e6 s)",
     "crossings are listed for delays in [0, T] (at most 1000); default: 10 time scales of the loop (the inverse "
     "of its slowest non-zero pole at zero delay), widened until the first crossing, at most 1e6 s",
     [](TcritSettings& o, const OptionValue& v, std::string_view) { o.max_tau = v.number; },
     [](const TcritSettings&) { return std::string("from the system"); }},
    {nullptr, "require-tcrit", T::duration, "X", Range::positive(), nullptr,
     "design requirement: exit 3 (requirement not met) when t_crit < X [s]",
     "design requirement: exit 3 (requirement not met) when t_crit < X",
     [](TcritSettings& o, const OptionValue& v, std::string_view) { o.require_tcrit = v.number; },
     [](const TcritSettings&) { return std::string("none"); }},
    {nullptr,
     "model",
     T::choice,
     "M",
     {},
     kPiModelChoices,
     kPiModelHelp,
     kPiModelDoc,
     [](TcritSettings& o, const OptionValue& v, std::string_view what) {
       const auto m = pi_model_from_name(v.text);
       if (!m) throw InputError(fmt::format("{} must be as-built or dde16-as-printed, got '{}'", what, echo(v.text)));
       o.model = *m;
     },
     [](const TcritSettings& o) { return std::string(pi_model_name(o.model)); },
     true,
     "as-built"},
};

}  // namespace

std::span<const OptionRow<RootsSettings>> roots_option_table() { return kRootsRows; }
std::span<const OptionRow<TcritSettings>> tcrit_option_table() { return kTcritRows; }

}  // namespace wncs::tds
