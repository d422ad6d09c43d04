#include "wncs/loop/constant.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "wncs/core/error.hpp"

namespace wncs::loop {

double model_delay(const LoopModel& m, int d, double tm_error) {
  switch (m.options().predictor) {
    case Predictor::none: return 0.0;
    case Predictor::csp: return m.options().tm_fixed;
    case Predictor::asp:
    case Predictor::dsp: return m.effective_tm(std::max(0.0, d * m.T() + tm_error));
  }
  return 0.0;
}

DelayPoint analyze_delay(const LoopModel& m, int d, double tm, bool with_poles) {
  DelayPoint p;
  p.d = d;
  p.tau = d * m.T();
  p.tm = m.options().predictor == Predictor::none ? 0.0 : m.effective_tm(tm);
  const ClosedLoop cl = m.closed_loop(d, tm);
  // The loop from the runtime's start: states that start at rest and have no input (the DFR filter at
  // t_m = 0, ClosedLoop::at_rest) stay at zero, so their poles are listed last and left out of the radius.
  const Eigen::MatrixXd A = moving_part(cl);
  if (with_poles) {
    p.poles = poles(A);
    p.spectral_radius = p.poles.empty() ? 0.0 : std::abs(p.poles.front());
    if (!cl.at_rest.empty()) {
      Eigen::MatrixXd R(static_cast<long>(cl.at_rest.size()), static_cast<long>(cl.at_rest.size()));
      for (std::size_t i = 0; i < cl.at_rest.size(); ++i)
        for (std::size_t j = 0; j < cl.at_rest.size(); ++j)
          R(static_cast<long>(i), static_cast<long>(j)) = cl.A(cl.at_rest[i], cl.at_rest[j]);
      const auto rest = poles(R);
      p.poles.insert(p.poles.end(), rest.begin(), rest.end());
      p.at_rest = static_cast<int>(rest.size());
    }
  } else {
    p.spectral_radius = spectral_radius(A);
  }
  if (!std::isfinite(p.spectral_radius))
    throw InputError(fmt::format("the closed loop at d = {} has no finite eigenvalues", d));
  p.stable = p.spectral_radius < 1.0;
  return p;
}

FirstInstability first_instability(const LoopModel& m, double tm_error, int search_max) {
  if (search_max < 0) throw InputError(fmt::format("search limit must be >= 0 samples, got {}", search_max));
  FirstInstability r;
  for (int d = 0; d <= search_max; ++d) {
    const double rho = analyze_delay(m, d, model_delay(m, d, tm_error), false).spectral_radius;
    r.spectral_radius.push_back(rho);
    if (!(rho < 1.0)) break;
    r.max_stable_delay_samples = d;
  }
  r.limited = r.max_stable_delay_samples == search_max;
  r.max_stable_delay = r.max_stable_delay_samples < 0 ? 0.0 : r.max_stable_delay_samples * m.T();
  return r;
}

StabilityMap stability_map(const LoopModel& m, const std::vector<int>& d, const std::vector<double>& tm) {
  if (m.options().predictor == Predictor::none)
    throw InputError("--map needs a predictor with a model delay (csp, asp or dsp)");
  if (tm.empty() || d.empty()) throw InputError("--map needs at least one delay and one t_m");
  for (std::size_t j = 0; j < tm.size(); ++j)
    if (!(tm[j] >= 0) || (j > 0 && !(tm[j] > tm[j - 1]))) throw InputError("--tm-range must be ascending and >= 0");
  // The map's axis is the runtime's t_m: asp's clamp applies, csp's fixed value is replaced.
  LoopOptions o = m.options();
  if (o.predictor == Predictor::csp) o.predictor = Predictor::asp;
  o.tm_min = 0.0;
  o.tm_max = std::max(o.tm_max, tm.back());
  const LoopModel mm(m.system(), o);
  auto rho = [&](int di, double t) { return spectral_radius(moving_part(mm.closed_loop(di, t))); };
  StabilityMap s;
  s.d = d;
  s.tm = tm;
  for (int di : d) {
    std::vector<double> row;
    row.reserve(tm.size());
    for (double t : tm) row.push_back(rho(di, t));
    TmInterval iv;
    iv.d = di;
    const double truth = di * m.T();
    const double r0 = rho(di, truth);
    if (r0 < 1.0) {
      // Grid points on each side of the truth: walk outwards while stable, then bisect the edge.
      auto edge = [&](int dir) -> std::pair<double, bool> {
        double in = truth;
        std::optional<double> out;
        if (dir < 0) {
          for (std::size_t j = tm.size(); j-- > 0;) {
            if (tm[j] >= truth) continue;
            if (row[j] < 1.0)
              in = tm[j];
            else {
              out = tm[j];
              break;
            }
          }
        } else {
          for (std::size_t j = 0; j < tm.size(); ++j) {
            if (tm[j] <= truth) continue;
            if (row[j] < 1.0)
              in = tm[j];
            else {
              out = tm[j];
              break;
            }
          }
        }
        if (!out) return {in, true};
        double a = in, b = *out;
        for (int it = 0; it < 40 && std::abs(b - a) > 1e-9; ++it) {
          const double c = 0.5 * (a + b);
          if (rho(di, c) < 1.0)
            a = c;
          else
            b = c;
        }
        return {a, false};
      };
      auto lo = edge(-1), hi = edge(+1);
      iv.tm_min = lo.first;
      iv.tm_max = hi.first;
      iv.at_grid_min = lo.second;
      iv.at_grid_max = hi.second;
    }
    s.spectral_radius.push_back(std::move(row));
    s.intervals.push_back(iv);
  }
  return s;
}

}  // namespace wncs::loop
