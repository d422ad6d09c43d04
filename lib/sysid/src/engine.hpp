#pragma once
// The exact simulator with its parameter sensitivities, shared by simulate(), the objective and the
// Jacobian of the standard errors. Internal to lib/sysid.
#include <array>
#include <cmath>
#include <vector>

#include "wncs/sysid/fit.hpp"

namespace wncs::sysid::detail {

/// Parameter order of gradients and Jacobian rows: K, a, theta, c.
using Vec4 = std::array<double, 4>;

/// Segment propagator for a piece of length h with constant input: e = e^{-a h}, g = (1 - e)/a,
/// dg = dg/da. A two-entry cache makes regular sampling (one or two piece lengths) cost one exp.
class Segments {
 public:
  explicit Segments(double a) : a_(a) {}
  struct Piece {
    double h = -1, e = 0, g = 0, dg = 0;
  };
  const Piece& get(double h) {
    if (h == c_[0].h) return c_[0];
    if (h == c_[1].h) return c_[1];
    Piece& p = c_[next_];
    next_ ^= 1;
    p.h = h;
    const double ah = a_ * h;
    p.e = std::exp(-ah);
    if (std::abs(ah) < 1e-5) {
      p.g = h * (1.0 - ah / 2.0 + ah * ah / 6.0);
      p.dg = h * h * (-0.5 + ah / 3.0);
    } else {
      p.g = -std::expm1(-ah) / a_;
      p.dg = (h * p.e - p.g) / a_;
    }
    return p;
  }

 private:
  double a_;
  Piece c_[2];
  int next_ = 0;
};

/// Simulate samples 0..last-1. Mode: 0 = output only, 1 = SSE and gradient over `cost`,
/// 2 = output and Jacobian rows (for every sample 0..last-1).
/// Returns the SSE over `cost` (mode 1), else 0.
template <int Mode>
double run(const FirstOrder& p, const IoData& d, Initial init, std::size_t last, IndexRange cost,
           std::vector<double>* yhat, Vec4* grad, std::vector<Vec4>* jac) {
  const auto& t = d.t;
  const auto& u = d.u;
  const double K = p.K, a = p.a, th = p.theta, c = p.offset;
  const double up = init == Initial::rest ? 0.0 : u[0];
  double x = init == Initial::rest ? 0.0 : K * up / a;
  double xK = init == Initial::rest ? 0.0 : up / a;
  double xa = init == Initial::rest ? 0.0 : -K * up / (a * a);
  double xt = 0.0;
  double sse = 0.0;
  Vec4 gr{0, 0, 0, 0};
  Segments seg(a);
  std::size_t j = 0;  // next breakpoint s_j = t_j + theta not yet passed
  const std::size_t n = d.size();
  double tau = t[0];
  double v = up;
  auto pass_breakpoints = [&](double now) {
    while (j < n && t[j] + th <= now) {
      if constexpr (Mode != 0) xt -= K * (u[j] - v);
      v = u[j];
      ++j;
    }
  };
  auto emit = [&](std::size_t i) {
    const double yh = x + c;
    if constexpr (Mode == 0) {
      (*yhat)[i] = yh;
    } else if constexpr (Mode == 1) {
      if (i >= cost.first && i < cost.last) {
        const double r = d.y[i] - yh;
        sse += r * r;
        gr[0] -= 2 * r * xK;
        gr[1] -= 2 * r * xa;
        gr[2] -= 2 * r * xt;
        gr[3] -= 2 * r;
      }
    } else {
      (*yhat)[i] = yh;
      (*jac)[i] = Vec4{xK, xa, xt, 1.0};
    }
  };
  pass_breakpoints(tau);
  emit(0);
  for (std::size_t i = 0; i + 1 < last; ++i) {
    const double tn = t[i + 1];
    while (true) {
      double tend = tn;
      bool bp = false;
      if (j < n && t[j] + th < tn) {
        tend = t[j] + th;
        bp = true;
      }
      const double h = tend - tau;
      if (h > 0) {
        const auto& s = seg.get(h);
        if constexpr (Mode != 0) {
          xa = s.e * xa - h * s.e * x + K * v * s.dg;
          xK = s.e * xK + s.g * v;
          xt = s.e * xt;
        }
        x = s.e * x + K * s.g * v;
      }
      tau = tend;
      if (!bp) break;
      pass_breakpoints(tau);
    }
    tau = tn;
    pass_breakpoints(tau);
    emit(i + 1);
  }
  if constexpr (Mode == 1) *grad = gr;
  return sse;
}

}  // namespace wncs::sysid::detail
