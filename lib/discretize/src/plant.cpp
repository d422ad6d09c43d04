#include "wncs/discretize/plant.hpp"
#include "wncs/core/text.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "wncs/core/error.hpp"

namespace wncs::discretize {

Method method_from_name(std::string_view name, std::string_view what) {
  if (name == "zoh") return Method::zoh;
  if (name == "foh") return Method::foh;
  if (name == "tustin" || name == "bilinear") return Method::tustin;
  if (name == "euler" || name == "forward_euler" || name == "forward_diff") return Method::euler;
  if (name == "backward_diff" || name == "backward_euler") return Method::backward_diff;
  if (name == "impulse") return Method::impulse;
  if (name == "matched") return Method::matched;
  if (name == "gbt") return Method::gbt;
  throw InputError(
      fmt::format("{} must be one of zoh, foh, tustin (bilinear), euler (forward_euler), "
                  "backward_diff (backward_euler), impulse, matched, gbt; got '{}'",
                  what, echo(name)));
}

std::string method_name(Method m) {
  switch (m) {
    case Method::zoh: return "zoh";
    case Method::tustin: return "tustin";
    case Method::euler: return "euler";
    case Method::backward_diff: return "backward_diff";
    case Method::foh: return "foh";
    case Method::impulse: return "impulse";
    case Method::matched: return "matched";
    case Method::gbt: return "gbt";
  }
  return "?";
}

namespace {

void require_T(double T) {
  if (!std::isfinite(T) || !(T > 0)) throw InputError(fmt::format("sample time T must be > 0, got {}", T));
}

// (a + b q)^k as a QPoly with constant coefficients.
QPoly binomial_power(const Rational& a, const Rational& b, int k) {
  QPoly r({RPoly::constant(1)});
  const QPoly f({RPoly::constant(a), RPoly::constant(b)});
  for (int i = 0; i < k; ++i) r = r * f;
  return r;
}

QPoly q_power(int k) {
  std::vector<RPoly> c(static_cast<std::size_t>(k) + 1);
  c.back() = RPoly::constant(1);
  return QPoly(std::move(c));
}

// Real coefficients (descending, monic) of prod (z - l_i) for the eigenvalues of M.
std::vector<double> charpoly(const Eigen::MatrixXd& M) {
  std::vector<std::complex<double>> c{1.0};
  if (M.rows() > 0) {
    Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      const std::complex<double> l = es.eigenvalues()(i);
      std::vector<std::complex<double>> n(c.size() + 1, 0.0);
      for (std::size_t j = 0; j < c.size(); ++j) {
        n[j] += c[j];
        n[j + 1] -= l * c[j];
      }
      c = std::move(n);
    }
  }
  std::vector<double> r;
  for (auto v : c) r.push_back(v.real());
  return r;
}

void validate_plant(const Plant& plant) {
  if (plant.tf.den.is_zero()) throw InputError("plant.den must not be zero");
  if (plant.tf.num.degree() > plant.tf.den.degree())
    throw InputError(fmt::format("plant must be proper (deg num <= deg den), got deg num {} > deg den {}",
                                 plant.tf.num.degree(), plant.tf.den.degree()));
}

// The dead time theta = d T + delta, 0 <= delta < T (delta snapped to 0 within 1e-9 of a multiple of T).
struct DeadTime {
  int d = 0;
  double delta = 0.0;
};

DeadTime split_dead_time(const Plant& plant, double T) {
  const double k = plant.dead_time / T;
  if (!std::isfinite(k) || k < 0 || k > 1000)
    throw InputError(fmt::format("plant.dead_time must be >= 0 and at most 1000 T = {} s to be discretized, got {}",
                                 1000 * T, plant.dead_time));
  const double r = std::round(k);
  if (std::abs(k - r) <= 1e-9 * std::max(1.0, k)) return {static_cast<int>(r), 0.0};
  const double d = std::floor(k);
  return {static_cast<int>(d), plant.dead_time - d * T};
}

int dead_time_steps(const Plant& plant, double T, Method m) {
  const DeadTime dt = split_dead_time(plant, T);
  if (dt.delta != 0.0)
    throw InputError(
        fmt::format("plant.dead_time = {} is not a whole number of samples T = {}: only zoh discretizes "
                    "a fractional dead time (modified z-transform), not {}",
                    plant.dead_time, T, method_name(m)));
  return dt.d;
}

// Controllable canonical realisation of the proper num/den: x' = A x + B u, y = C x + D u.
struct Realisation {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  double D = 0.0;
};

Realisation realise(const Plant& plant) {
  const auto& den = plant.tf.den.c;
  const int n = plant.tf.den.degree();
  const double lead = den.back();
  std::vector<double> a(den.begin(), den.end()), b(static_cast<std::size_t>(n) + 1, 0.0);
  for (auto& v : a) v /= lead;
  for (std::size_t i = 0; i < plant.tf.num.c.size(); ++i) b[i] = plant.tf.num.c[i] / lead;
  Realisation r;
  r.D = b[static_cast<std::size_t>(n)];
  r.A = Eigen::MatrixXd::Zero(n, n);
  r.B = Eigen::VectorXd::Zero(n);
  r.C = Eigen::RowVectorXd::Zero(n);
  for (int i = 0; i + 1 < n; ++i) r.A(i, i + 1) = 1.0;
  for (int j = 0; j < n; ++j) r.A(n - 1, j) = -a[static_cast<std::size_t>(j)];
  if (n > 0) r.B(n - 1) = 1.0;
  for (int j = 0; j < n; ++j) r.C(j) = b[static_cast<std::size_t>(j)] - r.D * a[static_cast<std::size_t>(j)];
  return r;
}

// exp([[A B]; [0 0]] h) = [[e^{Ah}, int_0^h e^{As} ds B]; [0 1]].
std::pair<Eigen::MatrixXd, Eigen::VectorXd> hold_exp(const Realisation& r, double h) {
  const Eigen::Index n = r.A.rows();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = r.A;
  M.topRightCorner(n, 1) = r.B;
  Eigen::MatrixXd E = (M * h).exp();
  return {E.topLeftCorner(n, n), E.topRightCorner(n, 1)};
}

// The transfer function of the discrete state space (Ad, Bd, Cd, Dd) in negative powers of z:
// C adj(zI - Ad) B = det(zI - Ad + B C) - det(zI - Ad) (matrix determinant lemma).
DiscreteTf discrete_ss_tf(Method m, double T, const Eigen::MatrixXd& Ad, const Eigen::VectorXd& Bd,
                          const Eigen::RowVectorXd& Cd, double Dd) {
  DiscreteTf out{m, T, {}, {}};
  auto pa = charpoly(Ad);
  auto pc = charpoly(Ad - Bd * Cd);
  out.den = pa;
  out.num.resize(pa.size());
  for (std::size_t k = 0; k < pa.size(); ++k) out.num[k] = pc[k] - pa[k] + Dd * pa[k];
  out.num[0] = Dd;  // exact: the leading terms cancel
  return out;
}

DiscreteTf zoh(const Plant& plant, double T, double delta = 0.0) {
  const Realisation r = realise(plant);
  const Eigen::Index n = r.A.rows();
  if (n == 0) {
    DiscreteTf out{Method::zoh, T, {r.D}, {1.0}};
    if (delta > 0) out = {Method::zoh, T, {0.0, r.D}, {1.0, 0.0}};
    return out;
  }
  if (delta == 0.0) {
    auto [Ad, Bd] = hold_exp(r, T);
    return discrete_ss_tf(Method::zoh, T, Ad, Bd, r.C, r.D);
  }
  // Modified z-transform: over [kT, kT + delta) the plant sees u[k-1], over [kT + delta, (k+1)T) u[k]:
  // x[k+1] = e^{AT} x[k] + G1 u[k] + G0 u[k-1], G1 = int_0^{T-delta} e^{As} ds B,
  // G0 = e^{A(T-delta)} int_0^{delta} e^{As} ds B, y[k] = C x[k] + D u[k-1]. State [x; u[k-1]].
  auto [P1, G1] = hold_exp(r, T - delta);
  auto [Pd, Gd] = hold_exp(r, delta);
  Eigen::MatrixXd Aa = Eigen::MatrixXd::Zero(n + 1, n + 1);
  Aa.topLeftCorner(n, n) = P1 * Pd;
  Aa.topRightCorner(n, 1) = P1 * Gd;
  Eigen::VectorXd Ba(n + 1);
  Ba << G1, 1.0;
  Eigen::RowVectorXd Ca(n + 1);
  Ca << r.C, r.D;
  return discrete_ss_tf(Method::zoh, T, Aa, Ba, Ca, 0.0);
}

// Triangle hold: M = [[A T, B T, 0], [0, 0, 1], [0, 0, 0]], E = e^M; Ad = E11, G1 = E12, G2 = E13;
// Bd = G1 + (Ad - I) G2, Dd = D + C G2 (Franklin, Powell & Workman, section 6.3.2; scipy's foh).
DiscreteTf foh(const Plant& plant, double T) {
  const Realisation r = realise(plant);
  const Eigen::Index n = r.A.rows();
  if (n == 0) return {Method::foh, T, {r.D}, {1.0}};
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 2, n + 2);
  M.topLeftCorner(n, n) = r.A * T;
  M.block(0, n, n, 1) = r.B * T;
  M(n, n + 1) = 1.0;
  Eigen::MatrixXd E = M.exp();
  Eigen::MatrixXd Ad = E.topLeftCorner(n, n);
  Eigen::VectorXd G1 = E.block(0, n, n, 1), G2 = E.block(0, n + 1, n, 1);
  Eigen::VectorXd Bd = G1 + (Ad - Eigen::MatrixXd::Identity(n, n)) * G2;
  const double Dd = r.D + (r.C * G2)(0);
  return discrete_ss_tf(Method::foh, T, Ad, Bd, r.C, Dd);
}

// Impulse invariance with the T scaling of MATLAB and scipy: h[k] = T C e^{AkT} B, k >= 0, i.e.
// Ad = e^{AT}, Bd = Ad B T, Cd = C, Dd = C B T.
DiscreteTf impulse(const Plant& plant, double T) {
  const Realisation r = realise(plant);
  if (r.D != 0.0)
    throw InputError(
        "impulse invariance needs a strictly proper plant: the direct feed-through D delta(t) of a "
        "biproper plant has no sampled impulse response (scipy refuses it too)");
  const Eigen::Index n = r.A.rows();
  Eigen::MatrixXd Ad = (r.A * T).exp();
  Eigen::VectorXd Bd = Ad * r.B * T;
  const double Dd = n == 0 ? 0.0 : (r.C * r.B)(0) * T;
  return discrete_ss_tf(Method::impulse, T, Ad, Bd, r.C, Dd);
}

// Pole-zero matching as python-control's c2d(method='matched'): every finite pole and zero r -> e^{rT}
// (zeros at infinity stay there: the relative degree is kept), gain set so that G(z) and G(s) agree at
// z = 1, s = 0. A root at s = 0 (integrator, differentiator) maps to z = 1 and takes the low-frequency
// asymptote instead: its factor (1 - e^{rT}) of the gain match is replaced by T (z - 1 ~ s T).
DiscreteTf matched(const Plant& plant, double T) {
  using C = std::complex<double>;
  auto zeros = plant.tf.num.roots(), poles = plant.tf.den.roots();
  // s-plane gain without the roots at s = 0: lowest nonzero coefficients.
  auto lowest = [](const Poly& p) {
    for (double v : p.c)
      if (v != 0.0) return v;
    return 0.0;
  };
  C zgain = 1.0;
  auto image = [&](const std::vector<C>& roots, bool numerator) {
    std::vector<C> poly{1.0};  // descending in z
    for (C r : roots) {
      const bool origin = std::abs(r) < 1e-12 * std::max(1.0, 1.0 / T);
      const C e = origin ? C(1.0) : std::exp(r * T);
      const C f = origin ? C(T) : 1.0 - e;
      zgain *= numerator ? f : 1.0 / f;
      std::vector<C> n(poly.size() + 1, 0.0);
      for (std::size_t j = 0; j < poly.size(); ++j) {
        n[j] += poly[j];
        n[j + 1] -= e * poly[j];
      }
      poly = std::move(n);
    }
    std::vector<double> out;
    for (C v : poly) out.push_back(v.real());
    return out;
  };
  auto nz = image(zeros, true), dz = image(poles, false);
  // G(s) ~ sgain s^(zeros at 0 - poles at 0) for s -> 0: the lowest nonzero coefficients.
  const C sgain = lowest(plant.tf.num) / lowest(plant.tf.den);
  const double k = (sgain / zgain).real();
  DiscreteTf out{Method::matched, T, {}, {}};
  const std::size_t n = dz.size();
  out.den = dz;
  out.num.assign(n - nz.size(), 0.0);
  for (double v : nz) out.num.push_back(k * v);
  return out;
}

}  // namespace

QRational substitute(const std::vector<RPoly>& num_s, const std::vector<RPoly>& den_s, Method m, const Rational& T) {
  if (m != Method::tustin && m != Method::euler && m != Method::backward_diff)
    throw InputError(
        fmt::format("the substitution for s must be tustin, euler or backward_diff ({} is not a "
                    "substitution rational in tau)",
                    method_name(m)));
  if (T <= 0) throw InputError(fmt::format("sample time T must be > 0, got {}", to_string(T)));
  const int n = static_cast<int>(std::max(num_s.size(), den_s.size())) - 1;
  auto apply = [&](const std::vector<RPoly>& p) {
    QPoly acc;
    for (int k = 0; k < static_cast<int>(p.size()); ++k) {
      QPoly basis;
      switch (m) {
        case Method::tustin:  // s^k -> (2/T)^k (1-q)^k (1+q)^(n-k)
          basis = binomial_power(1, -1, k) * binomial_power(1, 1, n - k);
          basis = RPoly::constant(rpow(Rational(2) / T, k)) * basis;
          break;
        case Method::euler:  // s^k -> T^-k (1-q)^k q^(n-k)
          basis = binomial_power(1, -1, k) * q_power(n - k);
          basis = RPoly::constant(rpow(Rational(1) / T, k)) * basis;
          break;
        case Method::backward_diff:  // s^k -> T^-k (1-q)^k
          basis = binomial_power(1, -1, k);
          basis = RPoly::constant(rpow(Rational(1) / T, k)) * basis;
          break;
        default: break;
      }
      acc = acc + p[static_cast<std::size_t>(k)] * basis;
    }
    return acc;
  };
  return {apply(num_s), apply(den_s)};
}

namespace {

bool numeric_method(Method m) {
  return m == Method::zoh || m == Method::foh || m == Method::impulse || m == Method::matched;
}

void validate_options(double T, Method m, const C2dOptions& opt) {
  if (m == Method::tustin && opt.prewarp != 0.0 && !(opt.prewarp > 0 && opt.prewarp < M_PI / T))
    throw InputError(fmt::format("--prewarp must be in (0, pi/T) = (0, {:.6g}) rad/s (below Nyquist), got {}", M_PI / T,
                                 opt.prewarp));
  if (m == Method::gbt && !(opt.alpha >= 0.0 && opt.alpha <= 1.0))
    throw InputError(
        fmt::format("--alpha must be in [0, 1] (0 forward Euler, 0.5 tustin, 1 backward Euler), got {}", opt.alpha));
}

DiscreteTf numeric(const Plant& plant, double T, Method m, double delta) {
  switch (m) {
    case Method::zoh: return zoh(plant, T, delta);
    case Method::foh: return foh(plant, T);
    case Method::impulse: return impulse(plant, T);
    case Method::matched: return matched(plant, T);
    default: break;
  }
  throw InputError("internal: not a numeric method");
}

// s -> (1 - q)/(T (alpha + (1 - alpha) q)) (gbt), or Tustin with the constant c = w/tan(wT/2): exact in the
// decimals of alpha and c.
QRational substitute_general(const std::vector<RPoly>& num_s, const std::vector<RPoly>& den_s, Method m,
                             const Rational& T, const C2dOptions& opt, double Td) {
  const int n = static_cast<int>(std::max(num_s.size(), den_s.size())) - 1;
  const Rational alpha = exact_decimal(opt.alpha);
  const Rational c = m == Method::tustin ? exact_decimal(opt.prewarp / std::tan(opt.prewarp * Td / 2)) : Rational(0);
  auto apply = [&](const std::vector<RPoly>& p) {
    QPoly acc;
    for (int k = 0; k < static_cast<int>(p.size()); ++k) {
      QPoly basis;
      if (m == Method::gbt) {  // s^k -> T^-k (1-q)^k (alpha + (1-alpha) q)^(n-k)
        basis = binomial_power(1, -1, k) * binomial_power(alpha, 1 - alpha, n - k);
        basis = RPoly::constant(rpow(Rational(1) / T, k)) * basis;
      } else {  // prewarped tustin: s^k -> c^k (1-q)^k (1+q)^(n-k)
        basis = binomial_power(1, -1, k) * binomial_power(1, 1, n - k);
        basis = RPoly::constant(rpow(c, k)) * basis;
      }
      acc = acc + p[static_cast<std::size_t>(k)] * basis;
    }
    return acc;
  };
  return {apply(num_s), apply(den_s)};
}

}  // namespace

QRational exact_plant(const Plant& plant, double T, Method m, const C2dOptions& opt) {
  require_T(T);
  validate_plant(plant);
  validate_options(T, m, opt);
  const int d = dead_time_steps(plant, T, m);
  QRational g;
  if (numeric_method(m)) {
    auto tf = numeric(plant, T, m, 0.0);
    std::vector<RPoly> num, den;
    for (double v : tf.num) num.push_back(RPoly::constant(exact_decimal(v)));
    for (double v : tf.den) den.push_back(RPoly::constant(exact_decimal(v)));
    g = {QPoly(num), QPoly(den)};
  } else {
    std::vector<RPoly> num, den;
    for (double v : plant.tf.num.c) num.push_back(RPoly::constant(exact_decimal(v)));
    for (double v : plant.tf.den.c) den.push_back(RPoly::constant(exact_decimal(v)));
    if (m == Method::gbt || (m == Method::tustin && opt.prewarp != 0.0))
      g = substitute_general(num, den, m, exact_decimal(T), opt, T);
    else
      g = substitute(num, den, m, exact_decimal(T));
  }
  const Rational d0 = g.den.at(0).at(0);
  if (d0 == 0)
    throw InputError(
        fmt::format("the {} discretization of the plant at T = {} is not causal (the plant has a pole "
                    "where the substitution's denominator vanishes, e.g. s = {}/T)",
                    method_name(m), T, m == Method::tustin ? "2" : "1"));
  g.num = RPoly::constant(Rational(1) / d0) * g.num;
  g.den = RPoly::constant(Rational(1) / d0) * g.den;
  if (d > 0) g.num = q_power(d) * g.num;
  return g;
}

DiscreteTf discretize_plant(const Plant& plant, double T, Method m, const C2dOptions& opt) {
  require_T(T);
  validate_plant(plant);
  validate_options(T, m, opt);
  if (numeric_method(m)) {
    const DeadTime dt = m == Method::zoh ? split_dead_time(plant, T) : DeadTime{dead_time_steps(plant, T, m), 0.0};
    auto tf = numeric(plant, T, m, dt.delta);
    tf.num.insert(tf.num.begin(), static_cast<std::size_t>(dt.d), 0.0);
    return tf;
  }
  auto g = exact_plant(plant, T, m, opt);
  DiscreteTf out{m, T, {}, {}};
  for (int k = 0; k <= g.num.degree(); ++k) out.num.push_back(to_double(g.num.at(k).at(0)));
  for (int k = 0; k <= g.den.degree(); ++k) out.den.push_back(to_double(g.den.at(k).at(0)));
  return out;
}

QRational exact_discrete_tf(const std::vector<double>& num_desc_z, const std::vector<double>& den_desc_z) {
  Poly nz = Poly::from_descending(num_desc_z), dz = Poly::from_descending(den_desc_z);
  if (dz.is_zero()) throw InputError("discrete plant denominator must not be zero");
  if (nz.degree() > dz.degree())
    throw InputError(
        fmt::format("discrete plant must be causal (deg num <= deg den in z), got {} > {}", nz.degree(), dz.degree()));
  const int n = dz.degree();
  // H(z) = sum nz_i z^i / sum dz_i z^i; times z^-n: coefficient of q^k is the z^(n-k) coefficient.
  std::vector<RPoly> num(static_cast<std::size_t>(n) + 1), den(static_cast<std::size_t>(n) + 1);
  for (int k = 0; k <= n; ++k) {
    const int i = n - k;
    if (i < static_cast<int>(nz.c.size()))
      num[static_cast<std::size_t>(k)] = RPoly::constant(exact_decimal(nz.c[static_cast<std::size_t>(i)]));
    den[static_cast<std::size_t>(k)] = RPoly::constant(exact_decimal(dz.c[static_cast<std::size_t>(i)]));
  }
  QRational g{QPoly(num), QPoly(den)};
  const Rational d0 = g.den.at(0).at(0);
  g.num = RPoly::constant(Rational(1) / d0) * g.num;
  g.den = RPoly::constant(Rational(1) / d0) * g.den;
  return g;
}

std::complex<double> DiscreteTf::operator()(std::complex<double> z) const {
  const std::complex<double> q = 1.0 / z;
  std::complex<double> n = 0, d = 0;
  for (auto it = num.rbegin(); it != num.rend(); ++it) n = n * q + *it;
  for (auto it = den.rbegin(); it != den.rend(); ++it) d = d * q + *it;
  return n / d;
}

std::vector<std::complex<double>> DiscreteTf::poles() const {
  // den[k] multiplies z^-k; times z^(len-1) it is the descending polynomial in z.
  return Poly::from_descending(den).roots();
}

double DiscreteTf::dc_gain() const {
  double n = 0, d = 0;
  for (double v : num) n += v;
  for (double v : den) d += v;
  return n / d;
}

}  // namespace wncs::discretize
