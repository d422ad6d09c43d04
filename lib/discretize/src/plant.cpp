#include "wncs/discretize/plant.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "wncs/core/error.hpp"

namespace wncs::discretize {

Method method_from_name(std::string_view name, std::string_view what) {
  if (name == "zoh") return Method::zoh;
  if (name == "tustin" || name == "bilinear") return Method::tustin;
  if (name == "euler" || name == "forward_euler") return Method::euler;
  if (name == "backward_diff" || name == "backward_euler") return Method::backward_diff;
  throw InputError(fmt::format("{} must be one of zoh, tustin (bilinear), euler (forward_euler), "
                               "backward_diff (backward_euler); got '{}'",
                               what, name));
}

std::string method_name(Method m) {
  switch (m) {
    case Method::zoh: return "zoh";
    case Method::tustin: return "tustin";
    case Method::euler: return "euler";
    case Method::backward_diff: return "backward_diff";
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

int dead_time_steps(const Plant& plant, double T) {
  const double k = plant.dead_time / T;
  if (!std::isfinite(k) || k < 0 || std::abs(k - std::round(k)) > 1e-9 * std::max(1.0, k) || k > 1000)
    throw InputError(fmt::format("plant.dead_time must be a non-negative integer multiple of T = {} (at most 1000 T) "
                                 "to be discretized, got {}",
                                 T, plant.dead_time));
  return static_cast<int>(std::round(k));
}

DiscreteTf zoh(const Plant& plant, double T) {
  const auto& den = plant.tf.den.c;
  const int n = plant.tf.den.degree();
  const double lead = den.back();
  std::vector<double> a(den.begin(), den.end()), b(static_cast<std::size_t>(n) + 1, 0.0);
  for (auto& v : a) v /= lead;
  for (std::size_t i = 0; i < plant.tf.num.c.size(); ++i) b[i] = plant.tf.num.c[i] / lead;
  const double D = b[static_cast<std::size_t>(n)];
  DiscreteTf out{Method::zoh, T, {}, {}};
  if (n == 0) {
    out.num = {D};
    out.den = {1.0};
    return out;
  }
  // Controllable canonical form of (b - D a)/a; matrix exponential of [[A B]; [0 0]] T.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, n + 1);
  for (int i = 0; i + 1 < n; ++i) M(i, i + 1) = 1.0;
  for (int j = 0; j < n; ++j) M(n - 1, j) = -a[static_cast<std::size_t>(j)];
  M(n - 1, n) = 1.0;
  Eigen::RowVectorXd C(n);
  for (int j = 0; j < n; ++j) C(j) = b[static_cast<std::size_t>(j)] - D * a[static_cast<std::size_t>(j)];
  Eigen::MatrixXd E = (M * T).exp();
  Eigen::MatrixXd Ad = E.topLeftCorner(n, n);
  Eigen::VectorXd Bd = E.topRightCorner(n, 1);
  // Matrix determinant lemma: C adj(zI - Ad) Bd = det(zI - Ad + Bd C) - det(zI - Ad).
  auto pa = charpoly(Ad);
  Eigen::MatrixXd Acl = Ad - Bd * C;
  auto pc = charpoly(Acl);
  out.den = pa;
  out.num.resize(pa.size());
  for (std::size_t k = 0; k < pa.size(); ++k) out.num[k] = pc[k] - pa[k] + D * pa[k];
  out.num[0] = D;  // exact: the leading terms cancel
  return out;
}

}  // namespace

QRational substitute(const std::vector<RPoly>& num_s, const std::vector<RPoly>& den_s, Method m, const Rational& T) {
  if (m == Method::zoh)
    throw InputError("the substitution for s must be tustin, euler or backward_diff (zoh is not a substitution "
                     "and is not rational in tau)");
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
        case Method::zoh: break;
      }
      acc = acc + p[static_cast<std::size_t>(k)] * basis;
    }
    return acc;
  };
  return {apply(num_s), apply(den_s)};
}

QRational exact_plant(const Plant& plant, double T, Method m) {
  require_T(T);
  validate_plant(plant);
  const int d = dead_time_steps(plant, T);
  QRational g;
  if (m == Method::zoh) {
    auto tf = zoh(plant, T);
    std::vector<RPoly> num, den;
    for (double v : tf.num) num.push_back(RPoly::constant(exact_decimal(v)));
    for (double v : tf.den) den.push_back(RPoly::constant(exact_decimal(v)));
    g = {QPoly(num), QPoly(den)};
  } else {
    std::vector<RPoly> num, den;
    for (double v : plant.tf.num.c) num.push_back(RPoly::constant(exact_decimal(v)));
    for (double v : plant.tf.den.c) den.push_back(RPoly::constant(exact_decimal(v)));
    g = substitute(num, den, m, exact_decimal(T));
  }
  const Rational d0 = g.den.at(0).at(0);
  if (d0 == 0)
    throw InputError(fmt::format("the {} discretization of the plant at T = {} is not causal (the plant has a pole "
                                 "at s = {}/T)",
                                 method_name(m), T, m == Method::tustin ? "2" : "1"));
  g.num = RPoly::constant(Rational(1) / d0) * g.num;
  g.den = RPoly::constant(Rational(1) / d0) * g.den;
  if (d > 0) g.num = q_power(d) * g.num;
  return g;
}

DiscreteTf discretize_plant(const Plant& plant, double T, Method m) {
  require_T(T);
  validate_plant(plant);
  if (m == Method::zoh) {
    const int d = dead_time_steps(plant, T);
    auto tf = zoh(plant, T);
    tf.num.insert(tf.num.begin(), static_cast<std::size_t>(d), 0.0);
    return tf;
  }
  auto g = exact_plant(plant, T, m);
  DiscreteTf out{m, T, {}, {}};
  for (int k = 0; k <= g.num.degree(); ++k) out.num.push_back(to_double(g.num.at(k).at(0)));
  for (int k = 0; k <= g.den.degree(); ++k) out.den.push_back(to_double(g.den.at(k).at(0)));
  return out;
}

QRational exact_discrete_tf(const std::vector<double>& num_desc_z, const std::vector<double>& den_desc_z) {
  Poly nz = Poly::from_descending(num_desc_z), dz = Poly::from_descending(den_desc_z);
  if (dz.is_zero()) throw InputError("discrete plant denominator must not be zero");
  if (nz.degree() > dz.degree())
    throw InputError(fmt::format("discrete plant must be causal (deg num <= deg den in z), got {} > {}", nz.degree(),
                                 dz.degree()));
  const int n = dz.degree();
  // H(z) = sum nz_i z^i / sum dz_i z^i; times z^-n: coefficient of q^k is the z^(n-k) coefficient.
  std::vector<RPoly> num(static_cast<std::size_t>(n) + 1), den(static_cast<std::size_t>(n) + 1);
  for (int k = 0; k <= n; ++k) {
    const int i = n - k;
    if (i < static_cast<int>(nz.c.size())) num[static_cast<std::size_t>(k)] = RPoly::constant(exact_decimal(nz.c[static_cast<std::size_t>(i)]));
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
