#include "wncs/approx/fit.hpp"

#include <fmt/format.h>
#include <nlopt.h>

#include <cmath>
#include <map>
#include <mutex>
#include <nlopt.hpp>
#include <regex>

#include "wncs/approx/ise.hpp"
#include "wncs/core/error.hpp"

namespace wncs::approx {

namespace {

constexpr double kPenalty = 1e3;  // ISE of an unstable candidate (every stable series has ISE < 1 at tau = 1)

void check(const FitOptions& o) {
  if (o.n < 1 || o.n > 6)
    throw InputError(fmt::format("fit order n (denominator degree) must be in [1, 6], got {}", o.n));
  if (!o.all_pass && (o.m < 0 || o.m > o.n))
    throw InputError(fmt::format("fit order m (numerator degree) must be in [0, n] = [0, {}], got {}", o.n, o.m));
  if (!(o.xtol_rel > 0)) throw InputError(fmt::format("fit xtol_rel must be > 0, got {}", o.xtol_rel));
  if (o.max_evaluations < 100)
    throw InputError(fmt::format("fit max_evaluations must be >= 100, got {}", o.max_evaluations));
}

struct Form {
  FitOptions opt;
  int m() const { return opt.all_pass ? opt.n : opt.m; }
  int dim() const { return opt.all_pass ? opt.n : opt.m + opt.n; }
  Approximant make(const std::vector<double>& p, std::string name) const {
    std::vector<double> num(static_cast<std::size_t>(m()) + 1, 0.0), den(static_cast<std::size_t>(opt.n) + 1, 0.0);
    num[0] = den[0] = 1.0;
    if (opt.all_pass) {
      for (int k = 1; k <= opt.n; ++k) {
        den[static_cast<std::size_t>(k)] = p[static_cast<std::size_t>(k - 1)];
        num[static_cast<std::size_t>(k)] = (k % 2 ? -1.0 : 1.0) * p[static_cast<std::size_t>(k - 1)];
      }
    } else {
      for (int k = 1; k <= opt.m; ++k) num[static_cast<std::size_t>(k)] = p[static_cast<std::size_t>(k - 1)];
      for (int k = 1; k <= opt.n; ++k) den[static_cast<std::size_t>(k)] = p[static_cast<std::size_t>(opt.m + k - 1)];
    }
    return {std::move(name), SeriesId::fitted, Poly(num), Poly(den)};
  }
  std::vector<double> start() const {
    const Approximant p = pade(m(), opt.n);  // normalised: num(0) = den(0) = 1
    std::vector<double> x;
    if (!opt.all_pass)
      for (int k = 1; k <= opt.m; ++k) x.push_back(p.num.c[static_cast<std::size_t>(k)]);
    for (int k = 1; k <= opt.n; ++k) x.push_back(p.den.c[static_cast<std::size_t>(k)]);
    return x;
  }
  double objective(const std::vector<double>& p) const {
    for (double v : p)
      if (!std::isfinite(v)) return kPenalty;
    const Approximant a = make(p, "candidate");
    if (a.den.degree() != opt.n) return kPenalty;  // leading coefficient collapsed to zero
    const IseResult r = ise(a, 1.0);
    return r.value && std::isfinite(*r.value) ? *r.value : kPenalty;
  }
};

struct Ctx {
  const Form* form;
  int evaluations = 0;
};

double nlopt_objective(unsigned n, const double* x, double* grad, void* data) {
  auto* c = static_cast<Ctx*>(data);
  (void)grad;  // derivative-free algorithm
  ++c->evaluations;
  return c->form->objective(std::vector<double>(x, x + n));
}

}  // namespace

std::string fit_name(const FitOptions& o) {
  if (o.all_pass) return o.n == 2 ? "ise2" : fmt::format("ise_allpass({})", o.n);
  return fmt::format("ise({},{})", o.m, o.n);
}

FitResult fit(const FitOptions& opt) {
  check(opt);
  const Form form{opt};
  FitResult r;
  std::vector<double> x = form.start();
  r.start_ise = form.objective(x);
  Ctx ctx{&form};
  double best = r.start_ise;
  // Nelder-Mead restarted from its own optimum (a fresh simplex) until a restart no longer improves.
  for (int run = 0; run < 20; ++run) {
    nlopt::opt o(nlopt::LN_NELDERMEAD, static_cast<unsigned>(form.dim()));
    o.set_min_objective(nlopt_objective, &ctx);
    o.set_xtol_rel(opt.xtol_rel);
    o.set_ftol_rel(1e-15);
    o.set_maxeval(opt.max_evaluations);
    std::vector<double> step;
    for (double v : x) step.push_back(0.05 * std::abs(v) + 1e-3);
    o.set_initial_step(step);
    std::vector<double> y = x;
    double f = best;
    nlopt::result res;
    try {
      res = o.optimize(y, f);
    } catch (const nlopt::roundoff_limited&) {
      res = nlopt::ROUNDOFF_LIMITED;
      f = form.objective(y);
    }
    r.status = static_cast<Termination>(res);  // the same codes (wncs/core/status.hpp)
    if (run > 0) ++r.restarts;
    const bool improved = f < best * (1 - 1e-12);
    if (f <= best) {
      x = y;
      best = f;
    }
    if (!improved && run > 0) break;
  }
  r.evaluations = ctx.evaluations;
  r.params = x;
  r.ise = best;
  // Evidence: central-difference gradient at the optimum.
  double g2 = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double h = 1e-5 * std::max(1.0, std::abs(x[i]));
    auto xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const double g = (form.objective(xp) - form.objective(xm)) / (2 * h);
    g2 += g * g;
  }
  r.gradient_norm = std::sqrt(g2);
  r.approximant = form.make(x, fit_name(opt));
  return r;
}

std::optional<Approximant> fitted_by_name(std::string_view name) {
  static const std::regex general(R"(ise\(\s*(\d{1,6})\s*,\s*(\d{1,6})\s*\))");
  static const std::regex allpass(R"(ise_allpass\(\s*(\d{1,6})\s*\))");
  const std::string s(name);
  FitOptions o;
  std::smatch mt;
  if (s == "ise2") {
  } else if (std::regex_match(s, mt, allpass)) {
    o.n = std::stoi(mt[1]);
  } else if (std::regex_match(s, mt, general)) {
    o.all_pass = false;
    o.m = std::stoi(mt[1]);
    o.n = std::stoi(mt[2]);
  } else {
    return std::nullopt;
  }
  static std::mutex mu;
  static std::map<std::string, Approximant> cache;
  const std::string key = fit_name(o);
  {
    std::lock_guard<std::mutex> lock(mu);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
  }
  Approximant a = fit(o).approximant;  // deterministic: the same start, algorithm and tolerances every time
  std::lock_guard<std::mutex> lock(mu);
  return cache.emplace(key, std::move(a)).first->second;
}

}  // namespace wncs::approx
