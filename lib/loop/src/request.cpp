#include "wncs/loop/request.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "wncs/core/error.hpp"
#include "wncs/core/number.hpp"
#include "wncs/core/options.hpp"
#include "wncs/core/text.hpp"

namespace wncs::loop {

std::string flag_name(std::string_view arg) { return "--" + std::string(arg); }

LoopOptions loop_options(const sim::SimOptions& o, const Config* cfg) {
  LoopOptions lo;
  lo.config = cfg;
  lo.predictor = o.predictor;
  lo.series = o.series;
  lo.tm_fixed = o.tm_fixed;
  lo.tm_min = o.tm_min;
  lo.tm_max = o.tm_max;
  lo.fractional = o.fractional;
  return lo;
}

LoopOptions file_loop_options(const Config& cfg, const System& sys) {
  LoopOptions lo = loop_options(sim::design_settings(cfg, sys), &cfg);
  if (!cfg.has("sim.predictor")) lo.predictor = Predictor::none;
  return lo;
}

LoopSettings loop_settings(LoopOptions file, const LoopRequest& req, const ArgName& name) {
  LoopSettings s;
  LoopOptions& lo = s.options;
  lo = std::move(file);
  if (req.predictor) lo.predictor = predictor_from_name(*req.predictor, name("predictor"));
  const bool has_series = lo.predictor == Predictor::csp || lo.predictor == Predictor::asp;
  const bool measured = lo.predictor == Predictor::asp || lo.predictor == Predictor::dsp;
  if (req.series) {
    if (!has_series) throw InputError(fmt::format("{} applies to {} csp or asp", name("series"), name("predictor")));
    lo.series = *req.series;
  }
  if (req.tm) {
    if (lo.predictor != Predictor::csp)
      throw InputError(
          fmt::format("{} applies to {} csp (asp/dsp: {})", name("tm"), name("predictor"), name("tm-error")));
    check_option_value(OptionType::duration, Range::non_negative(), *req.tm, name("tm"));
    lo.tm_fixed = *req.tm;
  }
  if (req.tm_error) {
    if (!measured) throw InputError(fmt::format("{} applies to {} asp or dsp", name("tm-error"), name("predictor")));
    if (!std::isfinite(*req.tm_error))
      throw InputError(fmt::format("{} must be a finite duration, got {}", name("tm-error"), *req.tm_error));
    s.tm_error = *req.tm_error;
  }
  if (req.tm_max) {
    check_option_value(OptionType::duration, Range::closed(0, 3600), *req.tm_max, name("tm-max"));
    lo.tm_max = *req.tm_max;
  }
  if (req.fractional) {
    if (lo.predictor != Predictor::dsp)
      throw InputError(fmt::format("{} applies to {} dsp", name("fractional"), name("predictor")));
    lo.fractional = true;
  }
  if (req.model) {
    if (lo.predictor != Predictor::dsp)
      throw InputError(fmt::format("{} applies to {} dsp", name("model"), name("predictor")));
    if (*req.model != "zoh" && *req.model != "euler")
      throw InputError(fmt::format("{} must be zoh or euler, got '{}'", name("model"), echo(*req.model)));
    lo.dsp_model = discretize::method_from_name(*req.model, name("model"));
  }
  return s;
}

namespace {

/// One bound of a delay spec in samples: a duration acts as d samples when it lies in ((d-1)T, dT]; with
/// `samples` a whole number of samples.
int delay_samples(const std::string& s, double T, bool samples, std::string_view what) {
  auto v = samples ? parse_finite(s) : parse_duration(s);
  if (!v)
    throw InputError(fmt::format("{}: '{}' is not {}", what, echo(s),
                                 samples ? "a whole number of samples" : "a duration (seconds, or 0.64s, 640ms)"));
  if (*v < 0) throw InputError(fmt::format("{}: a delay must be >= 0, got '{}'", what, echo(s)));
  const double d = samples ? *v : std::ceil(*v / T - 1e-9);
  if (samples && std::abs(d - std::round(d)) > 1e-9)
    throw InputError(fmt::format("{}: '{}' samples is not a whole number", what, echo(s)));
  if (d > 100000) throw InputError(fmt::format("{}: '{}' is more than 100000 samples", what, echo(s)));
  return static_cast<int>(std::lround(d));
}

}  // namespace

std::vector<int> parse_delays(std::string s, double T, std::string_view what) {
  constexpr std::string_view kSamples = "samples";
  const bool samples = s.size() > kSamples.size() && s.ends_with(kSamples);
  const std::string spec = s;
  if (samples) s.resize(s.size() - kSamples.size());
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    auto c = s.find(':', start);
    parts.push_back(s.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  if (parts.size() > 3 || s.empty())
    throw InputError(
        fmt::format("{} must be D, A:B or A:B:STEP (seconds, or samples: 0:30samples), got '{}'", what, echo(spec)));
  int a = 0, b = 0, step = 1;
  if (parts.size() == 1) {
    b = delay_samples(parts[0], T, samples, what);
  } else {
    a = delay_samples(parts[0], T, samples, what);
    b = delay_samples(parts[1], T, samples, what);
    if (parts.size() == 3) step = delay_samples(parts[2], T, samples, fmt::format("{} STEP", what));
  }
  if (step < 1) throw InputError(fmt::format("{}: STEP must be >= 1 sample, got '{}'", what, echo(spec)));
  if (b < a) throw InputError(fmt::format("{}: the end must be >= the start, got '{}'", what, echo(spec)));
  std::vector<int> d;
  for (int x = a; x <= b; x += step) d.push_back(x);
  return d;
}

void check_delays(const std::vector<int>& d, std::string_view what) {
  if (d.empty()) throw InputError(fmt::format("{} must not be empty", what));
  for (int x : d)
    if (x < 0 || x > 100000)
      throw InputError(fmt::format("{}: a round trip must be in [0, 100000] samples, got {}", what, x));
}

int search_max(const std::vector<int>& delays, std::optional<int> given, const ArgName& name) {
  if (!given) return std::max(250, delays.empty() ? 0 : delays.back());
  check_option_value(OptionType::integer, Range::closed(0, 5000), *given, name("search-max"));
  return *given;
}

std::vector<double> map_grid(const std::vector<int>& delays, double T, const std::optional<std::vector<double>>& given,
                             const ArgName& name) {
  std::vector<double> tm;
  if (given) {
    tm = *given;
    if (tm.empty()) throw InputError(fmt::format("{} must not be empty", name("tm-range")));
    if (tm.front() < 0) throw InputError(fmt::format("{} must start at >= 0 s", name("tm-range")));
    for (std::size_t i = 1; i < tm.size(); ++i)
      if (!(tm[i] > tm[i - 1])) throw InputError(fmt::format("{} must be ascending", name("tm-range")));
    if (tm.size() > 2000) throw InputError(fmt::format("{}: more than 2000 model delays", name("tm-range")));
  } else {
    const double top = std::max(2.0 * delays.back() * T, 4 * T);
    for (int j = 0; j * T / 2 <= top + 1e-12; ++j) tm.push_back(j * T / 2);
  }
  if (delays.size() * tm.size() > 400000)
    throw InputError(fmt::format("{}: more than 400000 (d, t_m) points; narrow {} or {}", name("map"), name("delays"),
                                 name("tm-range")));
  return tm;
}

JumpOptions jump_options(const System& sys, const JumpRequest& req, const ArgName& name) {
  JumpOptions jo;
  if (req.noise) {
    check_option_value(OptionType::number, Range::non_negative(), *req.noise, name("noise"));
    jo.noise = *req.noise;
  }
  if (req.cost_weights) {
    check_option_value(OptionType::number, Range::non_negative(), *req.cost_weights, name("cost-weights"));
    jo.rho = *req.cost_weights;
  }
  if (req.setpoint && !std::isfinite(*req.setpoint))
    throw InputError(fmt::format("{} must be a finite number, got {}", name("setpoint"), *req.setpoint));
  jo.setpoint = req.setpoint ? *req.setpoint : sys.pi.setpoint;
  jo.startup = !req.no_startup;
  if (req.tm_initial) {
    check_option_value(OptionType::duration, Range::closed(0, 3600), *req.tm_initial, name("tm-initial"));
    jo.tm_initial = *req.tm_initial;
  }
  return jo;
}

double mean_start_wait(const RoundTripDistribution& dist) {
  double mean = 0;
  for (std::size_t k = 0; k < dist.start.size(); ++k) mean += static_cast<double>(k) * dist.start[k];
  return mean;
}

bool is_bounded_delay(std::string_view spec) { return spec.starts_with("bounded:"); }

}  // namespace wncs::loop
