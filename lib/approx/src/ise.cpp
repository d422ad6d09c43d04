#include "wncs/approx/ise.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>

#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"

namespace wncs::approx {

namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

Mat to_mat(const StateSpace& ss) {
  Mat A(ss.n, ss.n);
  for (int i = 0; i < ss.n; ++i)
    for (int j = 0; j < ss.n; ++j) A(i, j) = ss.A[static_cast<std::size_t>(i * ss.n + j)];
  return A;
}
Vec to_vec(const std::vector<double>& v) {
  return Eigen::Map<const Vec>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// The step-driven system as an autonomous one: z = [x; u], u = 1, z' = F z, z(0) = [0; 1].
Mat augmented(const Mat& A, const Vec& B) {
  const Eigen::Index n = A.rows();
  Mat F = Mat::Zero(n + 1, n + 1);
  F.topLeftCorner(n, n) = A;
  F.topRightCorner(n, 1) = B;
  return F;
}

// Van Loan (1978): with M = [[-F^T, Q], [0, F]] l, exp(M) = [[., E12], [0, E22]], E22 = e^{F l} and
// integral_0^l e^{F^T s} Q e^{F s} ds = E22^T E12. The -F^T block grows like e^{|lambda| l}, so the
// exponential is taken over a short piece l = L / 2^k (||F l||_1 <= 1/2) and doubled k times:
// W(2l) = W(l) + e^{F^T l} W(l) e^{F l}, e^{2 F l} = (e^{F l})^2.
struct VanLoan {
  Mat gram;  // the integral
  Mat phi;   // e^{F L}
};
VanLoan van_loan(const Mat& F, const Mat& Q, double L) {
  const Eigen::Index N = F.rows();
  const double norm = F.cwiseAbs().colwise().sum().maxCoeff() * L;
  // Callers keep norm <= kMaxSpan (ise_ss refuses longer horizons), so k <= 31 and the int cast is exact.
  int k = 0;
  if (norm > 0.5) k = static_cast<int>(std::ceil(std::log2(std::min(norm, 0.5 * std::ldexp(1.0, 60)) / 0.5)));
  const double l = std::ldexp(L, -k);
  Mat M = Mat::Zero(2 * N, 2 * N);
  M.topLeftCorner(N, N) = -F.transpose() * l;
  M.topRightCorner(N, N) = Q * l;
  M.bottomRightCorner(N, N) = F * l;
  Mat E = M.exp();
  VanLoan r;
  r.phi = E.bottomRightCorner(N, N);
  r.gram = r.phi.transpose() * E.topRightCorner(N, N);
  for (int i = 0; i < k; ++i) {
    r.gram += r.phi.transpose() * r.gram * r.phi;
    r.phi = r.phi * r.phi;
  }
  r.gram = 0.5 * (r.gram + r.gram.transpose());
  return r;
}

void check_tau(double tau) {
  if (!std::isfinite(tau) || tau < 0) throw InputError(fmt::format("tau must be a finite delay >= 0 s, got {}", tau));
}

// The longest span ||F||_1 h integrated by doubling: each of the k = log2(2 ||F|| h) squarings of
// e^{F l} at most doubles its relative error, so 2^31 eps ~ 5e-7 bounds it.
constexpr double kMaxSpan = 0.5 * 2147483648.0;

void check_options(const IseOptions& opt) {
  if (opt.horizon && !(*opt.horizon > 0) && !std::isinf(*opt.horizon))
    throw InputError(fmt::format("the ISE horizon must be > 0 s (or inf), got {}", *opt.horizon));
  if (opt.horizon && std::isnan(*opt.horizon)) throw InputError("the ISE horizon must be > 0 s (or inf), got nan");
  if (!(opt.fallback_horizon > 0) || !std::isfinite(opt.fallback_horizon))
    throw InputError(
        fmt::format("the fallback ISE horizon must be a finite number > 0 s, got {}", opt.fallback_horizon));
}

std::string pole_list(const std::vector<std::complex<double>>& p, double tol) {
  std::string s;
  for (const auto& z : p) {
    if (std::abs(z.real()) > tol * std::max(1.0, std::abs(z))) continue;
    if (!s.empty()) s += ", ";
    s += fmt::format("{:.4g}{:+.4g}j", z.real() == 0 ? 0.0 : z.real(), z.imag());
  }
  return s;
}

constexpr double kAxisTol = 1e-9;

// The ISE of a realisation; `poles` (of the realisation, in s) decide stability.
IseResult ise_ss(const StateSpace& ss, const std::vector<std::complex<double>>& poles, double tau,
                 const IseOptions& opt) {
  check_tau(tau);
  check_options(opt);
  IseResult r;
  r.stability = classify(poles);
  const bool infinite = !opt.horizon || std::isinf(*opt.horizon);
  r.horizon = infinite ? std::numeric_limits<double>::infinity() : *opt.horizon;
  if (tau == 0.0) {  // G_dm(s) = num(0)/den(0) = 1: the delay-free step is reproduced exactly
    r.value = 0.0;
    return r;
  }
  const Mat A = to_mat(ss);
  const Vec B = to_vec(ss.B), C = to_vec(ss.C);
  const Eigen::Index n = ss.n;
  const Mat F = augmented(A, B);
  Vec Cz(n + 1);
  Cz << C, ss.D;
  Vec z0 = Vec::Zero(n + 1);
  z0(n) = 1.0;

  // Finite-horizon value over h (also for unstable or marginal systems): head + Van Loan tail.
  auto finite = [&](double h, double* head_out) {
    if (!(F.cwiseAbs().colwise().sum().maxCoeff() * std::max(tau, h - tau) <= kMaxSpan))
      return std::numeric_limits<double>::quiet_NaN();  // not exact: the caller reports no value
    const double h0 = std::min(h, tau);
    VanLoan head = van_loan(F, Cz * Cz.transpose(), h0);
    const double head_v = z0.dot(head.gram * z0);
    if (head_out) *head_out = head_v;
    if (h <= tau) return head_v;
    Vec Ce = Cz;
    Ce(n) -= 1.0;  // e(t) = y(t) - 1 for t > tau
    VanLoan tail = van_loan(F, Ce * Ce.transpose(), h - tau);
    const Vec zt = head.phi * z0;
    return head_v + zt.dot(tail.gram * zt);
  };

  if (!infinite) {
    // A stable series whose error has decayed by e^-40 (from its slowest pole) before h: the ISE over
    // [0, h] equals the infinite-horizon one to far below double precision, which is computed exactly
    // (Lyapunov) rather than by doubling the exponential over a huge span (that lost all digits at
    // h = 1e15 s and gave a negative ISE).
    double alpha = std::numeric_limits<double>::infinity();
    for (const auto& p : poles) alpha = std::min(alpha, -p.real());
    if (r.stability == Stability::stable && alpha > 0 && (r.horizon - tau) * alpha > 40.0) {
      IseOptions inf_opt = opt;
      inf_opt.horizon.reset();
      IseResult full = ise_ss(ss, poles, tau, inf_opt);
      if (full.value) {
        full.horizon = r.horizon;
        return full;
      }
    }
    const double span = F.cwiseAbs().colwise().sum().maxCoeff() * std::max(tau, r.horizon - tau);
    if (!(span <= kMaxSpan)) {
      r.reason = fmt::format(
          "the ISE over [0, {} s] cannot be computed exactly: the horizon is too long for this "
          "series (use --horizon inf, or a horizon below {:.3g} s)",
          r.horizon, kMaxSpan / F.cwiseAbs().colwise().sum().maxCoeff());
      return r;
    }
    const double v = finite(r.horizon, &r.head);
    if (std::isfinite(v))
      r.value = v;
    else
      r.reason = fmt::format("the ISE over [0, {} s] overflows (an unstable series over a long horizon)", r.horizon);
    return r;
  }
  if (r.stability != Stability::stable) {
    r.reason = r.stability == Stability::marginal
                   ? fmt::format(
                         "marginally stable: poles on the imaginary axis (s = {}), the step error "
                         "oscillates forever and its integral grows without bound",
                         pole_list(poles, kAxisTol))
                   : "unstable: a pole in the right half-plane, the step error grows without bound";
    r.finite_horizon = opt.fallback_horizon;
    const double v = finite(opt.fallback_horizon, &r.head);
    if (std::isfinite(v)) r.finite_value = v;
    return r;
  }
  // Infinite horizon, A Hurwitz. Head over [0, tau] and the state at tau.
  VanLoan head = van_loan(F, Cz * Cz.transpose(), tau);
  r.head = z0.dot(head.gram * z0);
  const Vec zt = head.phi * z0;
  Eigen::PartialPivLU<Mat> luA(A);
  const Vec xss = n > 0 ? Vec(-luA.solve(B)) : Vec();
  const double dc = ss.D + (n > 0 ? C.dot(xss) : 0.0);
  if (std::abs(dc - 1.0) > 1e-9) {
    r.reason =
        fmt::format("DC gain {} != 1: the step error tends to {} and its integral grows without bound", dc, dc - 1.0);
    r.finite_horizon = opt.fallback_horizon;
    const double v = finite(opt.fallback_horizon, nullptr);
    if (std::isfinite(v)) r.finite_value = v;
    return r;
  }
  if (n == 0) {
    r.value = r.head;
    return r;
  }
  const Vec w = zt.head(n) - xss;
  // Lyapunov A^T P + P A + C C^T = 0 by its Kronecker form (n is small: the approximant's order).
  const Mat I = Mat::Identity(n, n);
  const Mat At = A.transpose();
  Mat K(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      // vec(A^T P + P A) = (I (x) A^T + A^T (x) I) vec(P), column-major vec.
      K.block(i * n, j * n, n, n) = I(i, j) * At + At(i, j) * I;
    }
  const Mat Q = C * C.transpose();
  Vec q = Eigen::Map<const Vec>(Q.data(), n * n);
  Vec p = K.partialPivLu().solve(-q);
  Mat P = Eigen::Map<Mat>(p.data(), n, n);
  P = 0.5 * (P + P.transpose());
  const double qn = Q.norm();
  r.lyapunov_residual = qn > 0 ? (At * P + P * A + Q).norm() / qn : 0.0;
  r.value = r.head + w.dot(P * w);
  return r;
}

}  // namespace

const char* to_string(Stability s) {
  switch (s) {
    case Stability::stable: return "stable";
    case Stability::marginal: return "marginal";
    case Stability::unstable: return "unstable";
  }
  return "?";
}

Stability classify(const std::vector<std::complex<double>>& poles) {
  Stability s = Stability::stable;
  for (const auto& p : poles) {
    const double tol = kAxisTol * std::max(1.0, std::abs(p));
    if (p.real() > tol) return Stability::unstable;
    if (p.real() >= -tol) s = Stability::marginal;
  }
  return s;
}

namespace {
// Controllable canonical form of a proper G(p): x1' = x2, ..., xn' = -a0 x1 - ... - a_{n-1} xn + u,
// y = sum r_k x_{k+1} + D u.
StateSpace companion(const Poly& num, const Poly& den) {
  const int n = den.degree();
  const double lead = den.lead();
  StateSpace ss;
  ss.n = n;
  auto numc = [&](int k) { return k <= num.degree() ? num.c[static_cast<std::size_t>(k)] : 0.0; };
  ss.D = numc(n) / lead;
  ss.A.assign(static_cast<std::size_t>(n * n), 0.0);
  ss.B.assign(static_cast<std::size_t>(n), 0.0);
  ss.C.assign(static_cast<std::size_t>(n), 0.0);
  if (n == 0) return ss;
  for (int i = 0; i + 1 < n; ++i) ss.A[static_cast<std::size_t>(i * n + i + 1)] = 1.0;
  for (int k = 0; k < n; ++k) {
    const double ak = den.c[static_cast<std::size_t>(k)] / lead;
    ss.A[static_cast<std::size_t>((n - 1) * n + k)] = -ak;
    ss.C[static_cast<std::size_t>(k)] = numc(k) / lead - ss.D * ak;
  }
  ss.B[static_cast<std::size_t>(n - 1)] = 1.0;
  return ss;
}
}  // namespace

StateSpace realise(const TransferFunction& g) {
  if (g.den.is_zero()) throw InputError("the transfer function's denominator must not be zero");
  for (double c : g.num.c)
    if (!std::isfinite(c)) throw InputError("the transfer function's numerator coefficients must be finite");
  for (double c : g.den.c)
    if (!std::isfinite(c)) throw InputError("the transfer function's denominator coefficients must be finite");
  if (g.num.degree() > g.den.degree())
    throw InputError(fmt::format("the transfer function must be proper (deg num <= deg den), got degrees {} and {}",
                                 g.num.degree(), g.den.degree()));
  // Realise in p = s / sigma, sigma = |den0/den_n|^{1/n} (the geometric mean of the pole moduli), which
  // balances the companion matrix (its coefficients become O(1) for any delay); then s = sigma p gives
  // A = sigma A_p, B = sigma B_p.
  const int n = g.den.degree();
  double sigma = 1.0;
  if (n > 0 && g.den.c.front() != 0.0) sigma = std::pow(std::abs(g.den.c.front() / g.den.lead()), 1.0 / n);
  if (!std::isfinite(sigma) || sigma <= 0) sigma = 1.0;
  StateSpace ss = companion(g.num.scaled_argument(sigma), g.den.scaled_argument(sigma));
  for (double& v : ss.A) v *= sigma;
  for (double& v : ss.B) v *= sigma;
  return ss;
}

StateSpace realise(const Approximant& a, double tau) {
  check_tau(tau);
  if (!(tau > 0)) throw InputError(fmt::format("tau must be > 0 s to realise {}, got {}", a.name, tau));
  // Exact time scaling: G_dm(s) = G1(s tau), so A = A1 / tau, B = B1 / tau with (A1, B1, C1, D1) realising G1.
  StateSpace ss = realise(TransferFunction{a.num, a.den});
  for (double& v : ss.A) v /= tau;
  for (double& v : ss.B) v /= tau;
  return ss;
}

IseResult ise(const Approximant& a, double tau, const IseOptions& opt) {
  check_tau(tau);
  auto px = a.den.roots();
  if (tau == 0.0) return ise_ss(StateSpace{}, px, tau, opt);
  for (auto& p : px) p /= tau;
  return ise_ss(realise(a, tau), px, tau, opt);
}

IseResult ise(const TransferFunction& g, double tau, const IseOptions& opt) {
  return ise_ss(realise(g), g.den.roots(), tau, opt);
}

Analysis analyse(const Approximant& a) {
  Analysis r;
  r.poles = a.den.roots();
  r.zeros = a.num.roots();
  r.stability = classify(r.poles);
  r.dc_gain = a.num(0.0) / a.den(0.0);
  // All-pass: num(x) == den(-x) (same degree, coefficients alternate in sign).
  r.all_pass = a.num.degree() == a.den.degree();
  for (std::size_t k = 0; r.all_pass && k < a.den.c.size(); ++k) {
    const double want = (k % 2 ? -1.0 : 1.0) * a.den.c[k];
    r.all_pass = std::abs(a.num.c[k] - want) <= 1e-12 * std::max(1.0, std::abs(want));
  }
  return r;
}

namespace {
// arg P(j x), continuous in x (each root factor unwrapped on its own).
double arg_poly(const Poly& p, const std::vector<std::complex<double>>& roots, double x) {
  double phase = p.lead() < 0 ? std::numbers::pi : 0.0;
  for (const auto& r : roots) {
    const double a = -r.real(), b = x - r.imag();  // j x - r = a + j b
    phase += a > 0 || a == 0 ? std::atan2(b, a) : std::numbers::pi - std::atan2(b, -a);
  }
  return phase;
}
}  // namespace

FrequencyError frequency_error(const Approximant& a, const std::vector<double>& wtau) {
  for (double x : wtau)
    if (!std::isfinite(x) || x < 0)
      throw InputError(fmt::format("frequencies w tau must be finite and >= 0, got {}", x));
  const auto zn = a.num.roots(), zd = a.den.roots();
  const double dc_arg = a.num(0.0) / a.den(0.0) < 0 ? std::numbers::pi : 0.0;
  const double offset = arg_poly(a.num, zn, 0.0) - arg_poly(a.den, zd, 0.0) - dc_arg;
  FrequencyError r;
  r.wtau = wtau;
  for (double x : wtau) {
    const double ph = arg_poly(a.num, zn, x) - arg_poly(a.den, zd, x) - offset;
    r.phase_err.push_back(ph + x);
    r.gain.push_back(std::abs(a.num(std::complex<double>(0, x)) / a.den(std::complex<double>(0, x))));
  }
  return r;
}

std::optional<double> phase_bandwidth(const Approximant& a, double tol_rad) {
  if (!(tol_rad > 0) || !std::isfinite(tol_rad))
    throw InputError(fmt::format("the phase tolerance must be a finite angle > 0 rad, got {}", tol_rad));
  const auto zn = a.num.roots(), zd = a.den.roots();
  const double dc_arg = a.num(0.0) / a.den(0.0) < 0 ? std::numbers::pi : 0.0;
  const double offset = arg_poly(a.num, zn, 0.0) - arg_poly(a.den, zd, 0.0) - dc_arg;
  auto err = [&](double x) { return std::abs(arg_poly(a.num, zn, x) - arg_poly(a.den, zd, x) - offset + x); };
  double lo = 0.0;
  for (int i = 1; i <= 5000; ++i) {
    double hi = 0.01 * i;
    if (err(hi) >= tol_rad) {
      for (int k = 0; k < 200 && hi - lo > 1e-12; ++k) {
        const double mid = 0.5 * (lo + hi);
        if (err(mid) >= tol_rad)
          hi = mid;
        else
          lo = mid;
      }
      return hi;
    }
    lo = hi;
  }
  return std::nullopt;
}

std::vector<double> step_response(const Approximant& a, double tau, const std::vector<double>& t) {
  const StateSpace ss = realise(a, tau);
  const Mat F = augmented(to_mat(ss), to_vec(ss.B));
  Vec Cz(ss.n + 1);
  Cz << to_vec(ss.C), ss.D;
  std::vector<double> y;
  y.reserve(t.size());
  for (double ti : t) {
    if (!std::isfinite(ti) || ti < 0) throw InputError(fmt::format("step response times must be >= 0, got {}", ti));
    const Mat E = (F * ti).exp();
    y.push_back(Cz.dot(E.col(ss.n)));
  }
  return y;
}

}  // namespace wncs::approx
