#include "wncs/sim/options.hpp"

#include <fmt/format.h>

#include <cstdint>

#include "wncs/core/error.hpp"
#include "wncs/core/number.hpp"
#include "wncs/core/text.hpp"

namespace wncs::sim {
namespace {

using Row = OptionRow<SimOptions>;
using T = OptionType;
constexpr Range kSeconds{0, 3600, false, false};

std::string num(double v) { return fmt::format("{}", v); }
std::string quoted(const std::string& s) { return "`\"" + s + "\"`"; }

const Row kRows[] = {
    {"sim.predictor",
     "predictor",
     T::choice,
     "KIND",
     {},
     "none, csp, asp, dsp",
     "none | csp (classical, fixed --tm) | asp (adaptive, t_m from the estimator) | dsp (digital: ZOH plant model and "
     "a delay line of its outputs, d = round(t_m / T))  (default: asp)",
     "Smith predictor",
     [](SimOptions& o, const OptionValue& v, std::string_view what) {
       o.predictor = predictor_from_name(v.text, what);
     },
     [](const SimOptions& o) { return quoted(predictor_name(o.predictor)); }},
    {"sim.series",
     "series",
     T::text,
     "NAME",
     {},
     "any `approx` series name",
     "delay approximant of the predictor: dfr, pade, product, laguerre, paynter, marshall, pade(m,n) or a user series "
     "(default: dfr)",
     "delay approximant of the predictor",
     [](SimOptions& o, const OptionValue& v, std::string_view) { o.series = v.text; },
     [](const SimOptions& o) { return quoted(o.series); }},
    {"sim.tm_fixed", "tm", T::duration, "SECONDS", kSeconds, nullptr, "CSP fixed delay t_m (default: 0.06)",
     "CSP delay t_m", [](SimOptions& o, const OptionValue& v, std::string_view) { o.tm_fixed = v.number; },
     [](const SimOptions& o) { return num(o.tm_fixed); }},
    {"sim.tm_min", nullptr, T::duration, nullptr, kSeconds, nullptr, "",
     "lower clamp of the estimate used by the ASP and the DSP (<= tm_max)",
     [](SimOptions& o, const OptionValue& v, std::string_view) { o.tm_min = v.number; },
     [](const SimOptions& o) { return num(o.tm_min); }},
    {"sim.tm_initial", "tm-initial", T::duration, "SECONDS", kSeconds, nullptr,
     "ASP: t_m before the first measurement (default: 0, as Table 1; section 7 suggests starting with a delay)",
     "estimate before the first measurement",
     [](SimOptions& o, const OptionValue& v, std::string_view) { o.tm_initial = v.number; },
     [](const SimOptions& o) { return num(o.tm_initial); }},
    {"sim.tm_max", "tm-max", T::duration, "SECONDS", kSeconds, nullptr,
     "ASP/DSP: the estimate is clamped to at most this; DSP: the delay line holds ceil(tm_max / T) samples "
     "(default: [sim] tm_max, 1)",
     "upper clamp of the estimate used by the ASP and the DSP (>= tm_min); DSP: line of ceil(tm_max / T) samples",
     [](SimOptions& o, const OptionValue& v, std::string_view) { o.tm_max = v.number; },
     [](const SimOptions& o) { return num(o.tm_max); }},
    {"predictor.fractional",
     "fractional",
     T::boolean,
     nullptr,
     {},
     nullptr,
     "DSP: interpolate the line linearly at t_m / T instead of rounding to whole samples "
     "(default: [predictor] fractional, false)",
     "DSP: interpolate the delay line linearly at t_m / T instead of rounding to whole samples",
     [](SimOptions& o, const OptionValue& v, std::string_view) { o.fractional = v.boolean; },
     [](const SimOptions& o) { return std::string(o.fractional ? "true" : "false"); }},
    {"sim.delay",
     "delay",
     T::text,
     "SPEC",
     {},
     "a spec as `--delay`",
     "network round-trip delay: uniform:MIN:MAX, constant:RTT, bursty:MIN:MAX:BURST_MAX (s; each direction gets half) "
     "or trace:FILE (CSV forward,backward in s)  (default: uniform:0.03:0.13)",
     "network RTT model",
     [](SimOptions& o, const OptionValue& v, std::string_view what) {
       o.network = parse_delay_spec(v.text, o.network, what);
     },
     [](const SimOptions& o) { return quoted(fmt::format("uniform:{}:{}", o.network.rtt_min, o.network.rtt_max)); }},
    {"sim.loss", "loss", T::number, "P", Range::closed(0, 1), nullptr,
     "packet loss probability per message and direction, [0, 1] (default: 0)",
     "loss probability per message and direction",
     [](SimOptions& o, const OptionValue& v, std::string_view) { o.network.loss = v.number; },
     [](const SimOptions& o) { return num(o.network.loss); }},
    {"sim.duplicate", "duplicate", T::number, "P", Range::closed(0, 1), nullptr,
     "probability per message and direction that the network delivers a second copy too, [0, 1] (default: 0)",
     "probability per message and direction of a second, later copy",
     [](SimOptions& o, const OptionValue& v, std::string_view) { o.network.duplicate = v.number; },
     [](const SimOptions& o) { return num(o.network.duplicate); }},
    {"sim.timing",
     "timing",
     T::choice,
     "MODE",
     {},
     "periodic, per-arrival",
     "periodic (one controller step per period on the newest sample, the plant applies the newest drive) | "
     "per-arrival (Algorithm 1 as printed: one step per feedback arrival)  (default: per-arrival)",
     "when the controller steps",
     [](SimOptions& o, const OptionValue& v, std::string_view what) {
       o.timing = design::timing_from_name(v.text, what);
     },
     [](const SimOptions& o) { return quoted(design::timing_name(o.timing)); }},
    {nullptr, "setpoint", T::number, "R", Range::any(), nullptr,
     "set-point r in the plant output's unit (default: [controller] setpoint, 100)", "",
     [](SimOptions& o, const OptionValue& v, std::string_view) { o.setpoint = v.number; }, nullptr},
    {"sim.duration", "duration", T::duration, "S", Range{0, kMaxDuration, true, false}, nullptr,
     "simulated time [s], (0, 604800] (a week), at most 5e6 periods (a day at T = 20 ms is 4.32e6); over 200000 "
     "periods --csv and --plot keep every ceil(periods / 200000)-th period, the metrics every one (default: [sim] "
     "duration; a user's file without it: the loop's time scale, stated in the output; the built-in paper system and "
     "--scenario: 20)",
     "simulated time, at most 5e6 periods (a user's file without it: the loop's time scale, docs/system-file.md)",
     [](SimOptions& o, const OptionValue& v, std::string_view) { o.duration = v.number; },
     [](const SimOptions& o) { return num(o.duration); }},
    {"sim.seed", "seed", T::integer, "N", Range::non_negative(), nullptr, "random seed (default: 1)", "random seed",
     [](SimOptions& o, const OptionValue& v, std::string_view) { o.seed = static_cast<std::uint64_t>(v.integer); },
     [](const SimOptions& o) { return fmt::format("{}", o.seed); }},
    {nullptr, "settling-band", T::number, "B", Range{0, 1, true, true}, nullptr,
     "step info (MATLAB stepinfo) of the run and of each Monte Carlo run: settling band, a fraction of the step, in "
     "(0, 1)",
     "", [](SimOptions& o, const OptionValue& v, std::string_view) { o.settling_band = v.number; }, nullptr, true,
     "0.02"},
    {nullptr, "runs", T::integer, "N", Range::closed(1, 1000000), nullptr,
     "Monte Carlo: N runs seeded from --seed; prints median/p95 (default: one run)", "",
     [](SimOptions& o, const OptionValue& v, std::string_view) { o.runs = static_cast<int>(v.integer); }, nullptr},
    {nullptr, "threads", T::integer, "N", Range::closed(0, 1024), nullptr,
     "Monte Carlo threads (default: all cores); the result does not depend on it", "",
     [](SimOptions& o, const OptionValue& v, std::string_view) { o.threads = static_cast<unsigned>(v.integer); },
     nullptr},
    {nullptr, "noise", T::number, "SIGMA", Range::non_negative(), nullptr,
     "white Gaussian measurement noise of standard deviation SIGMA on the output the controller sees (the "
     "metrics use the true output; its own random stream of --seed) (default: 0)",
     "", [](SimOptions& o, const OptionValue& v, std::string_view) { o.noise = v.number; }, nullptr},
    {nullptr,
     "outage",
     T::text,
     "START:DURATION",
     {},
     nullptr,
     "a link outage: every message sent in [START, START + DURATION) s is lost, both directions (seconds or with a "
     "unit: 5:2 or 5s:1500ms); the nodes' fail-safe follows [codegen] link_timeout and safe_drive (default: none)",
     "",
     [](SimOptions& o, const OptionValue& v, std::string_view what) {
       const auto colon = v.text.find(':');
       const auto a = colon == std::string::npos ? std::nullopt : parse_duration(v.text.substr(0, colon));
       const auto b = colon == std::string::npos ? std::nullopt : parse_duration(v.text.substr(colon + 1));
       if (!a || !b || !(*a >= 0 && *a <= kMaxDuration) || !(*b > 0 && *b <= kMaxDuration))
         throw InputError(
             fmt::format("{} must be START:DURATION in seconds (START in [0, {}], DURATION in (0, {}]), got '{}'", what,
                         kMaxDuration, kMaxDuration, echo(v.text)));
       o.outage_start = *a;
       o.outage_duration = *b;
     },
     nullptr},
};

using ReplayRow = OptionRow<ReplayOptions>;

const ReplayRow kReplayRows[] = {
    {nullptr, "T", T::duration, "SECONDS", Range{0, 60, true, false}, nullptr,
     "sampling period, seconds or with a unit (20ms) (default: [sampling] T of the system, 0.02 s)", "",
     [](ReplayOptions& o, const OptionValue& v, std::string_view) { o.T = v.number; }, nullptr},
    {nullptr, "tm-initial", T::duration, "SECONDS", kSeconds, nullptr,
     "t_m before the first measurement, seconds or with a unit (default: 0, as Table 1)", "",
     [](ReplayOptions& o, const OptionValue& v, std::string_view) { o.tm_initial = v.number; }, nullptr},
    {nullptr,
     "time-unit",
     T::choice,
     "s|ms",
     {},
     "s, ms",
     "unit of a bare 't' column (default: s); a 't_ms' or 't_s' header names its own unit",
     "",
     [](ReplayOptions& o, const OptionValue& v, std::string_view what) {
       try {
         o.unit = time_unit_from_name(v.text);
       } catch (const InputError& e) {
         throw InputError(std::string(what) + ": " + e.what());
       }
     },
     nullptr},
};

}  // namespace

std::span<const OptionRow<SimOptions>> sim_option_table() { return kRows; }
std::span<const OptionRow<ReplayOptions>> replay_option_table() { return kReplayRows; }

}  // namespace wncs::sim
