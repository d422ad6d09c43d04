#include <fmt/format.h>
#include <nlopt.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "engine.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/system.hpp"
#include "wncs/core/text.hpp"
#include "wncs/discretize/plant.hpp"
#include "wncs/sysid/fit.hpp"

namespace wncs::sysid {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct ModelRow {
  Model model;
  std::string_view name;
  bool delay;
};
constexpr ModelRow kModels[] = {
    {Model::first_order, "first-order", false},
    {Model::first_order_delay, "first-order-delay", true},
};

/// "line 12" when the data came from a file, else "sample 12" (1-based).
std::string where(const IoData& d, std::size_t i) {
  return d.line.size() == d.size() ? fmt::format("line {}", d.line[i]) : fmt::format("sample {}", i + 1);
}

double median_step(const IoData& d, IndexRange r) {
  std::vector<double> h;
  for (std::size_t i = r.first; i + 1 < r.last; ++i) h.push_back(d.t[i + 1] - d.t[i]);
  if (h.empty()) return 1.0;
  std::nth_element(h.begin(), h.begin() + static_cast<long>(h.size() / 2), h.end());
  return h[h.size() / 2];
}

/// K and c by linear least squares for fixed a and theta (the model is linear in them).
void linear_gain_offset(FirstOrder& p, const IoData& d, Initial init, IndexRange r, bool offset) {
  FirstOrder unit = p;
  unit.K = 1.0;
  unit.offset = 0.0;
  std::vector<double> x(d.size());
  detail::run<0>(unit, d, init, r.last, r, &x, nullptr, nullptr);
  double sxx = 0, sx = 0, sy = 0, sxy = 0, n = static_cast<double>(r.size());
  for (std::size_t i = r.first; i < r.last; ++i) {
    sxx += x[i] * x[i];
    sx += x[i];
    sy += d.y[i];
    sxy += x[i] * d.y[i];
  }
  if (offset) {
    const double det = n * sxx - sx * sx;
    if (det > 1e-300 * std::max(1.0, n * sxx)) {
      p.K = (n * sxy - sx * sy) / det;
      p.offset = (sy - p.K * sx) / n;
      return;
    }
  } else if (sxx > 0) {
    p.K = sxy / sxx;
    p.offset = 0;
    return;
  }
}

struct Search {
  const IoData* d = nullptr;
  Initial init = Initial::rest;
  IndexRange r;
  std::vector<int> active;  // indices into K, a, theta, c
  double Ks = 1, Ts = 1, Cs = 1, sst = 1;
  int evals = 0;
  const std::function<void(int)>* progress = nullptr;  // FitOptions::progress
  double best_f = HUGE_VAL;
  FirstOrder best;
  FirstOrder base;  // values of inactive parameters

  FirstOrder from_q(const double* q) const {
    FirstOrder p = base;
    for (std::size_t k = 0; k < active.size(); ++k) {
      switch (active[k]) {
        case 0: p.K = q[k] * Ks; break;
        case 1: p.a = std::exp(q[k]); break;
        case 2: p.theta = std::max(0.0, q[k] * Ts); break;
        default: p.offset = q[k] * Cs; break;
      }
    }
    return p;
  }
  void to_q(const FirstOrder& p, double* q) const {
    for (std::size_t k = 0; k < active.size(); ++k) {
      switch (active[k]) {
        case 0: q[k] = p.K / Ks; break;
        case 1: q[k] = std::log(p.a); break;
        case 2: q[k] = p.theta / Ts; break;
        default: q[k] = p.offset / Cs; break;
      }
    }
  }
};

double objective(unsigned n, const double* q, double* g, void* data) {
  auto& s = *static_cast<Search*>(data);
  ++s.evals;
  if (s.progress && *s.progress) (*s.progress)(s.evals);
  const FirstOrder p = s.from_q(q);
  detail::Vec4 gr{};
  double sse = detail::run<1>(p, *s.d, s.init, s.r.last, s.r, nullptr, &gr, nullptr);
  const double f = sse / s.sst;
  if (!std::isfinite(f)) {
    if (g) std::fill(g, g + n, 0.0);
    return HUGE_VAL;
  }
  if (g) {
    for (unsigned k = 0; k < n; ++k) {
      switch (s.active[k]) {
        case 0: g[k] = gr[0] * s.Ks / s.sst; break;
        case 1: g[k] = gr[1] * p.a / s.sst; break;
        case 2: g[k] = gr[2] * s.Ts / s.sst; break;
        default: g[k] = gr[3] * s.Cs / s.sst; break;
      }
    }
  }
  if (f < s.best_f) {
    s.best_f = f;
    s.best = p;
  }
  return f;
}

struct LocalResult {
  FirstOrder p;
  double f = HUGE_VAL;
  Termination termination = Termination::failure;
  int evals = 0;
};

LocalResult local_search(Search& s, const FirstOrder& start, const FitOptions& opt, const std::vector<double>& lo,
                         const std::vector<double>& hi) {
  const unsigned n = static_cast<unsigned>(s.active.size());
  nlopt_opt o = nlopt_create(opt.algorithm == Algorithm::lbfgs ? NLOPT_LD_LBFGS : NLOPT_LN_BOBYQA, n);
  if (!o) throw InputError("NLopt: cannot create the optimizer");
  nlopt_set_min_objective(o, objective, &s);
  nlopt_set_lower_bounds(o, lo.data());
  nlopt_set_upper_bounds(o, hi.data());
  nlopt_set_xtol_rel(o, opt.xtol_rel);
  nlopt_set_ftol_rel(o, opt.ftol_rel);
  nlopt_set_maxeval(o, opt.max_evaluations);
  std::vector<double> q(n);
  s.to_q(start, q.data());
  for (unsigned k = 0; k < n; ++k) q[k] = std::clamp(q[k], lo[k], hi[k]);
  if (opt.algorithm == Algorithm::bobyqa) {
    std::vector<double> step(n);
    for (unsigned k = 0; k < n; ++k) step[k] = std::min(0.1 * std::max(1.0, std::abs(q[k])), 0.25 * (hi[k] - lo[k]));
    nlopt_set_initial_step(o, step.data());
  }
  s.best_f = HUGE_VAL;
  const int before = s.evals;
  double f = HUGE_VAL;
  nlopt_result res = nlopt_optimize(o, q.data(), &f);
  nlopt_destroy(o);
  LocalResult out;
  out.termination = static_cast<Termination>(res);  // the same codes (wncs/core/status.hpp)
  out.evals = s.evals - before;
  out.f = s.best_f;  // the best point seen, also when NLopt stopped on a failure
  out.p = s.best;
  if (out.f == HUGE_VAL) out.p = start;
  return out;
}

}  // namespace

std::string_view model_name(Model m) {
  for (const auto& r : kModels)
    if (r.model == m) return r.name;
  return "?";
}

Model parse_model(std::string_view name) {
  for (const auto& r : kModels)
    if (r.name == name) return r.model;
  throw InputError(fmt::format("model must be one of first-order, first-order-delay; got '{}'", echo(name)));
}

std::string_view algorithm_name(Algorithm a) { return a == Algorithm::lbfgs ? "LD_LBFGS" : "LN_BOBYQA"; }

Algorithm parse_algorithm(std::string_view name) {
  if (name == "lbfgs" || name == "LD_LBFGS") return Algorithm::lbfgs;
  if (name == "bobyqa" || name == "LN_BOBYQA") return Algorithm::bobyqa;
  throw InputError(fmt::format("algorithm must be one of lbfgs, bobyqa; got '{}'", echo(name)));
}

std::string_view initial_name(Initial i) { return i == Initial::rest ? "rest" : "steady"; }

Initial parse_initial(std::string_view name) {
  if (name == "rest") return Initial::rest;
  if (name == "steady") return Initial::steady;
  throw InputError(fmt::format("initial state must be one of rest, steady; got '{}'", echo(name)));
}

std::vector<double> simulate(const FirstOrder& p, const IoData& d, Initial init) {
  std::vector<double> y(d.size());
  if (d.size() == 0) return y;
  detail::run<0>(p, d, init, d.size(), {0, d.size()}, &y, nullptr, nullptr);
  return y;
}

Quality quality(const std::vector<double>& y, const std::vector<double>& yhat, IndexRange r) {
  Quality q;
  q.n = r.size();
  if (q.n == 0) return q;
  double mean = 0;
  for (std::size_t i = r.first; i < r.last; ++i) mean += y[i];
  mean /= static_cast<double>(q.n);
  double sst = 0, sse = 0;
  for (std::size_t i = r.first; i < r.last; ++i) {
    sse += (y[i] - yhat[i]) * (y[i] - yhat[i]);
    sst += (y[i] - mean) * (y[i] - mean);
  }
  q.sse = sse;
  q.rmse = std::sqrt(sse / static_cast<double>(q.n));
  const double nrmse = sst > 0 ? std::sqrt(sse / sst) : (sse > 0 ? HUGE_VAL : 0.0);
  q.fit_percent = (1.0 - nrmse) * 100.0;
  q.r2 = sst > 0 ? 1.0 - sse / sst : (sse > 0 ? -HUGE_VAL : 1.0);
  return q;
}

Discrete discretize(const FirstOrder& p, double T) {
  if (!(T > 0) || !std::isfinite(T)) throw InputError(fmt::format("T must be > 0, got {}", T));
  // The ZOH of K e^{-theta s}/(s + a) is lib/discretize's (the modified z-transform for a fractional dead
  // time): num = z^-(d+1) (b1 + b2 z^-1), den = 1 - p z^-1 (times z^-1 when l > 0, a pole at z = 0).
  const Plant plant{TransferFunction{Poly{p.K}, Poly{p.a, 1.0}}, p.theta};
  const discretize::DiscreteTf g = discretize::discretize_plant(plant, T, discretize::Method::zoh);
  Discrete z;
  z.T = T;
  std::size_t first = 0;
  while (first < g.num.size() && g.num[first] == 0.0) ++first;
  z.d = first > 0 ? static_cast<int>(first) - 1 : 0;
  z.l = std::max(0.0, p.theta / T - z.d);
  if (g.den.size() < 3) z.l = 0;  // a whole number of samples (lib/discretize snaps within 1e-9)
  z.p_zoh = -g.den[1];
  z.b1_zoh = first < g.num.size() ? g.num[first] : 0.0;
  z.b2_zoh = first + 1 < g.num.size() ? g.num[first + 1] : 0.0;
  z.p_euler = 1 - p.a * T;
  z.b_euler = p.K * T;
  return z;
}

ArxGuess arx_guess(const IoData& d, IndexRange r, bool offset, int max_delay, Initial init) {
  ArxGuess best;
  best.residual = HUGE_VAL;
  const double h = median_step(d, r);
  const double up = init == Initial::rest ? 0.0 : d.u[0];
  const int m = offset ? 3 : 2;
  // Sums that do not depend on the delay.
  double syy = 0, sy = 0, sy1y = 0, sy1 = 0, sy1y1 = 0, n = 0;
  for (std::size_t k = r.first; k + 1 < r.last; ++k) {
    syy += d.y[k] * d.y[k];
    sy += d.y[k];
    sy1y += d.y[k + 1] * d.y[k];
    sy1 += d.y[k + 1];
    sy1y1 += d.y[k + 1] * d.y[k + 1];
    n += 1;
  }
  for (int dl = 0; dl <= max_delay; ++dl) {
    const std::size_t ds = static_cast<std::size_t>(dl);
    double syu = 0, sy1u = 0, suu = 0, su = 0;
    for (std::size_t k = r.first; k + 1 < r.last; ++k) {
      const double uk = k >= ds ? d.u[k - ds] : up;
      syu += d.y[k] * uk;
      sy1u += d.y[k + 1] * uk;
      suu += uk * uk;
      su += uk;
    }
    Eigen::Matrix3d A;
    A << syy, syu, sy, syu, suu, su, sy, su, n;
    const Eigen::Vector3d b(sy1y, sy1u, sy1);
    Eigen::Vector3d th = Eigen::Vector3d::Zero();
    const Eigen::MatrixXd Am = A.topLeftCorner(m, m);
    const Eigen::VectorXd bm = b.head(m);
    Eigen::LDLT<Eigen::MatrixXd> ldlt(Am);
    if (ldlt.info() != Eigen::Success) continue;
    const Eigen::VectorXd sol = ldlt.solve(bm);
    if (!sol.allFinite()) continue;
    th.head(m) = sol;
    const double res = sy1y1 - 2 * th.dot(b) + th.dot(A * th);
    if (res < best.residual) {
      best.residual = res;
      best.d = dl;
      const double alpha = th[0], beta = th[1], gamma = th[2];
      best.valid = alpha > 0 && alpha < 1;
      const double al = best.valid ? alpha : 0.5;
      best.params.a = -std::log(al) / h;
      best.params.K = best.params.a * beta / (1 - al);
      best.params.offset = gamma / (1 - al);
      best.params.theta = dl * h;
    }
  }
  return best;
}

namespace {

// ---- fit(), in its steps: check the data, search (plain model, then the dead time), evidence, status.

void check_options(const FitOptions& opt) {
  if (opt.restarts < 0) throw InputError(fmt::format("restarts must be >= 0, got {}", opt.restarts));
  if (opt.max_evaluations < 1)
    throw InputError(fmt::format("max evaluations must be >= 1, got {}", opt.max_evaluations));
}

void check_samples(const IoData& d, const std::string& src) {
  if (d.u.size() != d.t.size() || d.y.size() != d.t.size())
    throw InputError(fmt::format("{}: t, u and y must have the same length, got {}, {}, {}", src, d.t.size(),
                                 d.u.size(), d.y.size()));
  if (d.size() < 2) throw InputError(fmt::format("{}: too few samples ({})", src, d.size()));
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!std::isfinite(d.t[i]) || !std::isfinite(d.u[i]) || !std::isfinite(d.y[i]))
      throw InputError(fmt::format("{}: t, u and y must be finite ({})", src, where(d, i)));
    if (i > 0 && !(d.t[i] > d.t[i - 1]))
      throw InputError(fmt::format("{}: time must be strictly increasing ({})", src, where(d, i)));
  }
}

/// The estimation window identifies the model: enough samples, a varying input and output.
void check_window(const IoData& d, const FitOptions& opt, IndexRange r, int n_params, const std::string& src) {
  const bool whole = opt.estimate.start <= d.t.front() && opt.estimate.stop >= d.t.back();
  if (r.size() < static_cast<std::size_t>(n_params + 1))
    throw InputError(fmt::format(
        "{}: too few samples: {} {}, but the {} model{} has {} parameters and needs at least {}", src, r.size(),
        whole ? std::string("in the data")
              : fmt::format("in the estimation window [{}, {}]", opt.estimate.start, opt.estimate.stop),
        model_name(opt.model), opt.offset ? " with offset" : "", n_params, n_params + 1));
  const double first = opt.initial == Initial::rest ? 0.0 : d.u[0];
  bool u_varies = false;
  for (std::size_t i = 0; i < r.last && !u_varies; ++i) u_varies = d.u[i] != first;
  if (!u_varies)
    throw InputError(fmt::format(
        "{}: the input is constant (u = {} on every sample up to {}{}): K and a are unidentifiable; the data "
        "need a step, PWM levels or PRBS",
        src, d.u[0], where(d, r.last - 1),
        opt.initial == Initial::rest ? ", starting from rest" : ", and --initial steady holds it before t_0 too"));
  bool y_varies = false;
  for (std::size_t i = r.first + 1; i < r.last && !y_varies; ++i) y_varies = d.y[i] != d.y[r.first];
  if (!y_varies)
    throw InputError(fmt::format("{}: the output is constant (y = {} from {} to {}): nothing to identify", src,
                                 d.y[r.first], where(d, r.first), where(d, r.last - 1)));
}

/// The searches of one fit: the box, the starts, the local searches with their restarts.
struct Fitter {
  const IoData& d;
  const FitOptions& opt;
  IndexRange r;
  SearchBounds b;
  Search s;
  FitResult& res;

  Fitter(const IoData& d_, const FitOptions& opt_, IndexRange r_, FitResult& res_)
      : d(d_), opt(opt_), r(r_), res(res_) {
    const double dur = d.t[r.last - 1] - d.t[0];
    b.step = median_step(d, r);
    b.a_min = 1e-3 / dur;
    b.a_max = 100.0 / b.step;
    b.theta_max = 0.5 * dur;
    s.d = &d;
    s.progress = &opt.progress;
    s.init = opt.initial;
    s.r = r;
    double mean = 0, sst = 0;
    for (std::size_t i = r.first; i < r.last; ++i) mean += d.y[i];
    mean /= static_cast<double>(r.size());
    for (std::size_t i = r.first; i < r.last; ++i) sst += (d.y[i] - mean) * (d.y[i] - mean);
    s.sst = sst > 0 ? sst : 1.0;
    s.Cs = std::max(std::sqrt(sst / static_cast<double>(r.size())), std::abs(mean));
    if (!(s.Cs > 0)) s.Cs = 1;
  }

  /// A start inside the box, with K and c by least squares for its a and theta.
  FirstOrder sane(FirstOrder p) const {
    const double dur = d.t[r.last - 1] - d.t[0];
    if (!(p.a > b.a_min && p.a < b.a_max) || !std::isfinite(p.a)) p.a = std::clamp(5.0 / dur, b.a_min, b.a_max);
    p.theta = std::clamp(p.theta, 0.0, b.theta_max);
    if (!opt.offset) p.offset = 0;
    linear_gain_offset(p, d, opt.initial, r, opt.offset);
    if (!std::isfinite(p.K) || p.K == 0) p.K = 1;
    if (!std::isfinite(p.offset)) p.offset = 0;
    return p;
  }

  /// Restarts: the pole moved by factors around the guess, the DC gain K/a kept.
  FirstOrder perturbed(const FirstOrder& p, int k) const {
    static constexpr double factors[] = {0.3, 3.0, 0.1, 10.0, 0.5, 2.0};
    FirstOrder q = p;
    const double f = factors[k % 6] * (k >= 6 ? 0.7 : 1.0);
    q.a = std::clamp(p.a * f, b.a_min * 1.01, b.a_max * 0.99);
    q.K = p.K * q.a / p.a;
    return q;
  }

  /// Local searches from `starts` in order; they stop early once one lands on the best minimum found so
  /// far (it is confirmed).
  LocalResult search(const std::vector<FirstOrder>& starts, bool with_delay) {
    s.active = {0, 1};
    if (with_delay) s.active.push_back(2);
    if (opt.offset) s.active.push_back(3);
    s.base = FirstOrder{1, 1, 0, 0};
    s.Ks = std::max(std::abs(starts.front().K), 1e-300);
    s.Ts = std::max(b.step, 1e-300);
    std::vector<double> lo, hi;
    for (int k : s.active) {
      switch (k) {
        case 1:
          lo.push_back(std::log(b.a_min));
          hi.push_back(std::log(b.a_max));
          break;
        case 2:
          lo.push_back(0.0);
          hi.push_back(b.theta_max / s.Ts);
          break;
        default:
          lo.push_back(-HUGE_VAL);
          hi.push_back(HUGE_VAL);
          break;  // K, c free
      }
    }
    LocalResult best;
    for (std::size_t k = 0; k < starts.size(); ++k) {
      LocalResult lr = local_search(s, starts[k], opt, lo, hi);
      ++res.local_searches;
      res.evaluations += lr.evals;
      const bool same = k > 0 && std::abs(lr.f - best.f) <= 1e-9 * std::max(best.f, 1e-300);
      if (lr.f < best.f) best = lr;
      if (same) break;
    }
    return best;
  }

  /// The plain model from the ARX guess without delay; with a dead time, the search of theta starts from
  /// the plain optimum (so the delay model is never worse than the plain one), from the ARX's best
  /// whole-sample delay and the plain optimum shifted by it; restarts perturb the ARX start.
  LocalResult run(bool delay) {
    const FirstOrder start0 = [&] {
      FirstOrder p = sane(arx_guess(d, r, opt.offset, 0, opt.initial).params);
      p.theta = 0;
      return p;
    }();
    res.initial_guess = start0;
    std::vector<FirstOrder> starts{start0};
    for (int k = 0; k < opt.restarts; ++k) starts.push_back(perturbed(start0, k));
    LocalResult best = search(starts, false);
    if (!delay) return best;
    const int max_d = static_cast<int>(std::min<double>(std::floor(b.theta_max / b.step), 100.0));
    const ArxGuess gd = arx_guess(d, r, opt.offset, max_d, opt.initial);
    res.arx_delay = gd.d;
    const FirstOrder sd = sane(gd.params);
    res.initial_guess = sd;
    FirstOrder plain = best.p;
    plain.theta = 0;
    FirstOrder plain_shift = best.p;
    plain_shift.theta = gd.d * b.step;
    std::vector<FirstOrder> ds{plain, sd, sane(plain_shift)};
    for (int k = 0; k < opt.restarts; ++k) ds.push_back(perturbed(sd, k));
    return search(ds, true);
  }
};

/// The model output, the quality on both windows and the standard errors at res.params.
void evidence(FitResult& res, const IoData& d, const FitOptions& opt, IndexRange r, bool delay) {
  std::vector<detail::Vec4> jac(d.size());
  res.yhat.assign(d.size(), 0.0);
  detail::run<2>(res.params, d, opt.initial, d.size(), {0, d.size()}, &res.yhat, nullptr, &jac);
  res.estimation = quality(d.y, res.yhat, r);
  if (opt.has_validate) res.validation = quality(d.y, res.yhat, res.validate_range);
  std::vector<std::size_t> act{0, 1};
  if (delay) act.push_back(2);
  if (opt.offset) act.push_back(3);
  const int np = static_cast<int>(act.size());
  Eigen::MatrixXd JtJ = Eigen::MatrixXd::Zero(np, np);
  for (std::size_t i = r.first; i < r.last; ++i)
    for (int p = 0; p < np; ++p)
      for (int q = 0; q < np; ++q)
        JtJ(p, q) += jac[i][act[static_cast<std::size_t>(p)]] * jac[i][act[static_cast<std::size_t>(q)]];
  res.std_errors = FirstOrder{kNaN, kNaN, kNaN, kNaN};
  const double s2 = res.estimation.sse / static_cast<double>(r.size() - static_cast<std::size_t>(np));
  // Scale to unit diagonal before inverting (the columns differ by orders of magnitude).
  Eigen::VectorXd dsc = JtJ.diagonal().cwiseSqrt();
  if (!(dsc.array() > 0).all()) return;
  Eigen::MatrixXd Jn = dsc.cwiseInverse().asDiagonal() * JtJ * dsc.cwiseInverse().asDiagonal();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jn);
  const auto& sv = svd.singularValues();
  if (!(sv(np - 1) > 1e-13 * sv(0))) return;
  Eigen::MatrixXd cov = Jn.inverse();
  double* se[4] = {&res.std_errors.K, &res.std_errors.a, &res.std_errors.theta, &res.std_errors.offset};
  for (int p = 0; p < np; ++p) *se[act[static_cast<std::size_t>(p)]] = std::sqrt(cov(p, p) * s2) / dsc(p);
}

/// Divergence: a non-finite result, or the pole (or dead time) at the edge of the search box.
FitStatus classify(const FitResult& res, bool delay, double best_f) {
  const auto& P = res.params;
  const auto& b = res.bounds;
  if (!std::isfinite(P.K) || !std::isfinite(P.a) || !std::isfinite(P.theta) || !std::isfinite(P.offset) ||
      !std::isfinite(res.estimation.sse))
    return FitStatus::output_not_finite;
  if (P.a <= b.a_min * (1 + 1e-6)) return FitStatus::pole_at_slow_bound;
  // e^{-a h} < 0.7 %: the output forgets the state within one step; the objective is flat in a.
  if (P.a * b.step > 5.0) return FitStatus::pole_too_fast;
  if (delay && P.theta >= b.theta_max * (1 - 1e-6)) return FitStatus::dead_time_at_bound;
  if (best_f == HUGE_VAL) return FitStatus::no_finite_objective;
  return FitStatus::converged;
}

}  // namespace

std::string_view fit_status_name(FitStatus s) {
  switch (s) {
    case FitStatus::converged: return "converged";
    case FitStatus::output_not_finite: return "output-not-finite";
    case FitStatus::pole_at_slow_bound: return "pole-at-slow-bound";
    case FitStatus::pole_too_fast: return "pole-too-fast";
    case FitStatus::dead_time_at_bound: return "dead-time-at-bound";
    case FitStatus::no_finite_objective: return "no-finite-objective";
  }
  return "?";
}

std::string describe(const FitResult& r) {
  const auto& b = r.bounds;
  switch (r.status) {
    case FitStatus::converged: return "";
    case FitStatus::output_not_finite: return "the fit diverged: the model output is not finite";
    case FitStatus::pole_at_slow_bound:
      return fmt::format(
          "the fit diverged: the time constant 1/a ran to the search bound {:.6g} s (1000 x the record length); the "
          "data do not determine a (no settling visible, or an integrating process)",
          1 / b.a_min);
    case FitStatus::pole_too_fast:
      return fmt::format(
          "the fit diverged: the time constant 1/a = {:.3g} s is under a fifth of the sampling step {:.3g} s; the "
          "data do not resolve the dynamics (a static gain, or sample faster)",
          1 / r.params.a, b.step);
    case FitStatus::dead_time_at_bound:
      return fmt::format("the fit diverged: the dead time ran to the search bound {:.6g} s (half the record)",
                         b.theta_max);
    case FitStatus::no_finite_objective: return "the fit diverged: no finite objective value was found";
  }
  return "";
}

FitResult fit(const IoData& d, const FitOptions& opt) {
  const auto row =
      std::find_if(std::begin(kModels), std::end(kModels), [&](const ModelRow& m) { return m.model == opt.model; });
  const bool delay = row->delay;
  FitResult res;
  res.model = opt.model;
  res.n_params = 2 + (delay ? 1 : 0) + (opt.offset ? 1 : 0);
  check_options(opt);
  const std::string src = d.source.empty() ? std::string("data") : d.source;
  check_samples(d, src);
  const IndexRange r = select(d, opt.estimate);
  res.estimate_range = r;
  check_window(d, opt, r, res.n_params, src);
  if (opt.has_validate) res.validate_range = select(d, opt.validate);

  Fitter fitter(d, opt, r, res);
  res.bounds = fitter.b;
  const LocalResult best = fitter.run(delay);
  res.params = best.p;
  res.termination = best.termination;
  if (!opt.offset) res.params.offset = 0;
  if (!delay) res.params.theta = 0;
  evidence(res, d, opt, r, delay);
  res.status = classify(res, delay, best.f);
  return res;
}

}  // namespace wncs::sysid
