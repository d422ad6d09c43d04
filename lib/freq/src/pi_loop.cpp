#include "wncs/freq/pi_loop.hpp"

#include <algorithm>
#include <cmath>

#include "wncs/core/poly.hpp"

namespace wncs::freq {

std::optional<bool> closed_loop_stable(const TransferFunction& L, double dead_time) {
  if (dead_time != 0.0) return std::nullopt;
  Poly p = L.den;
  p.c.resize(std::max(L.den.c.size(), L.num.c.size()), 0.0);
  for (std::size_t i = 0; i < L.num.c.size(); ++i) p.c[i] += L.num.c[i];
  for (auto r : Poly(p.c).roots())
    if (!(r.real() < 0)) return false;
  return true;
}

bool closed_loop_stable(const discretize::DiscreteTf& L) {
  std::vector<double> p(std::max(L.den.size(), L.num.size()), 0.0);
  for (std::size_t i = 0; i < L.den.size(); ++i) p[i] += L.den[i];
  for (std::size_t i = 0; i < L.num.size(); ++i) p[i] += L.num[i];
  for (auto r : Poly::from_descending(p).roots())
    if (!(std::abs(r) < 1)) return false;
  return true;
}

PiLoopMargins pi_loop_margins(const System& sys, PiModel model) {
  PiLoopMargins m;
  m.sys = sys;
  m.model = model;
  m.ki_c = continuous_ki(sys, model);
  m.Lc = pi_loop(sys.plant.tf, sys.pi.kp, m.ki_c);
  m.mc = continuous_margins(m.Lc, sys.plant.dead_time);
  m.g = discretize::discretize_plant(sys.plant, sys.T, discretize::Method::zoh);
  m.Ld = sampled_pi_loop(m.g, sys.pi.kp, sys.pi.ki);
  m.md = sampled_margins(m.Ld);
  m.stable_c = closed_loop_stable(m.Lc, sys.plant.dead_time);
  m.stable_d = closed_loop_stable(m.Ld);
  return m;
}

}  // namespace wncs::freq
