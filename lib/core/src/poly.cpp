#include "wncs/core/poly.hpp"

#include <Eigen/Dense>
#include <algorithm>

namespace wncs {

Poly Poly::from_descending(const std::vector<double>& desc) {
  return Poly(std::vector<double>(desc.rbegin(), desc.rend()));
}

std::vector<double> Poly::descending() const { return {c.rbegin(), c.rend()}; }

void Poly::trim() {
  while (!c.empty() && c.back() == 0.0) c.pop_back();
}

double Poly::operator()(double x) const {
  double r = 0.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) r = r * x + *it;
  return r;
}

std::complex<double> Poly::operator()(std::complex<double> x) const {
  std::complex<double> r = 0.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) r = r * x + *it;
  return r;
}

Poly Poly::derivative() const {
  std::vector<double> d;
  for (std::size_t k = 1; k < c.size(); ++k) d.push_back(static_cast<double>(k) * c[k]);
  return Poly(std::move(d));
}

Poly Poly::scaled_argument(double k) const {
  std::vector<double> d(c);
  double f = 1.0;
  for (auto& v : d) {
    v *= f;
    f *= k;
  }
  return Poly(std::move(d));
}

std::vector<std::complex<double>> Poly::roots() const {
  const int n = degree();
  if (n < 1) return {};
  // Leading zero roots are exact; strip them for a better-conditioned companion matrix.
  int z = 0;
  while (z < n && c[static_cast<std::size_t>(z)] == 0.0) ++z;
  std::vector<std::complex<double>> out(static_cast<std::size_t>(z), 0.0);
  const int m = n - z;
  if (m == 0) return out;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(m, m);
  for (int i = 1; i < m; ++i) C(i, i - 1) = 1.0;
  for (int i = 0; i < m; ++i) C(i, m - 1) = -c[static_cast<std::size_t>(z + i)] / lead();
  Eigen::EigenSolver<Eigen::MatrixXd> es(C, false);
  for (int i = 0; i < m; ++i) out.push_back(es.eigenvalues()(i));
  std::sort(out.begin(), out.end(),
            [](auto a, auto b) { return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag(); });
  return out;
}

Poly operator+(const Poly& a, const Poly& b) {
  std::vector<double> r(std::max(a.c.size(), b.c.size()), 0.0);
  for (std::size_t i = 0; i < a.c.size(); ++i) r[i] += a.c[i];
  for (std::size_t i = 0; i < b.c.size(); ++i) r[i] += b.c[i];
  return Poly(std::move(r));
}

Poly operator-(const Poly& a, const Poly& b) { return a + (-1.0) * b; }

Poly operator*(const Poly& a, const Poly& b) {
  if (a.is_zero() || b.is_zero()) return {};
  std::vector<double> r(a.c.size() + b.c.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.c.size(); ++i)
    for (std::size_t j = 0; j < b.c.size(); ++j) r[i + j] += a.c[i] * b.c[j];
  return Poly(std::move(r));
}

Poly operator*(double k, const Poly& a) {
  std::vector<double> r(a.c);
  for (auto& v : r) v *= k;
  return Poly(std::move(r));
}

}  // namespace wncs
