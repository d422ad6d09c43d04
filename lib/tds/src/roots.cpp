// Rightmost roots: Chebyshev collocation of the infinitesimal generator, dense or sparse eigenvalues,
// Newton refinement on det Delta(s), order raised until the requested roots agree.
#include "wncs/tds/roots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "spectral.hpp"
#include "wncs/core/error.hpp"

namespace wncs::tds {

const char* path_name(Path p) {
  switch (p) {
    case Path::automatic: return "automatic";
    case Path::dense: return "dense";
    case Path::sparse: return "sparse";
  }
  return "?";
}

namespace detail {

ChebGrid cheb_grid(int N, double tau) {
  ChebGrid g;
  g.x.resize(N + 1);
  for (int j = 0; j <= N; ++j) g.x[j] = std::cos(std::numbers::pi * j / N);
  g.D = Eigen::MatrixXd::Zero(N + 1, N + 1);
  auto c = [N](int j) { return (j == 0 || j == N ? 2.0 : 1.0) * ((j % 2) ? -1.0 : 1.0); };
  for (int i = 0; i <= N; ++i) {
    double diag = 0;
    for (int j = 0; j <= N; ++j) {
      if (i == j) continue;
      g.D(i, j) = c(i) / c(j) / (g.x[i] - g.x[j]);
      diag += g.D(i, j);
    }
    g.D(i, i) = -diag;  // negative-sum trick: rows of D annihilate constants exactly
  }
  g.D *= 2.0 / tau;  // x in [-1, 1] -> theta = tau (x - 1) / 2 in [-tau, 0]
  g.tau = tau;
  return g;
}

Eigen::VectorXd lagrange_at(const ChebGrid& g, double theta) {
  const int N = static_cast<int>(g.x.size()) - 1;
  const double x = 2.0 * theta / g.tau + 1.0;
  Eigen::VectorXd l = Eigen::VectorXd::Zero(N + 1);
  for (int j = 0; j <= N; ++j)
    if (std::abs(x - g.x[j]) <= 1e-14) {
      l[j] = 1.0;
      return l;
    }
  double sum = 0;
  for (int j = 0; j <= N; ++j) {
    const double w = ((j % 2) ? -1.0 : 1.0) * (j == 0 || j == N ? 0.5 : 1.0);
    l[j] = w / (x - g.x[j]);
    sum += l[j];
  }
  return l / sum;
}

std::vector<Eigen::Triplet<double>> collocation_triplets(const Dde& d, int N) {
  const int n = d.dim();
  const ChebGrid g = cheb_grid(N, d.max_delay());
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(n) * n * (d.A.size() + 1) * 2 + static_cast<std::size_t>(n) * N * (N + 1));
  // Block row 0: x'(0) = A0 u_0 + sum_k A_k p(-tau_k), p the interpolant through the nodes.
  Eigen::MatrixXd row0 = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(n) * (N + 1));
  row0.leftCols(n) += d.A0;
  for (std::size_t k = 0; k < d.A.size(); ++k) {
    const Eigen::VectorXd l = lagrange_at(g, -d.delays[k]);
    for (int j = 0; j <= N; ++j)
      if (l[j] != 0.0) row0.middleCols(static_cast<Eigen::Index>(j) * n, n) += l[j] * d.A[k];
  }
  for (int r = 0; r < n; ++r)
    for (Eigen::Index c = 0; c < row0.cols(); ++c)
      if (row0(r, c) != 0.0) t.emplace_back(r, static_cast<int>(c), row0(r, c));
  // Block rows 1..N: u'(theta_i) = sum_j D_ij u_j (the generator is d/dtheta away from 0).
  for (int i = 1; i <= N; ++i)
    for (int j = 0; j <= N; ++j)
      if (g.D(i, j) != 0.0)
        for (int r = 0; r < n; ++r) t.emplace_back(i * n + r, j * n + r, g.D(i, j));
  return t;
}

}  // namespace detail

Eigen::MatrixXd collocation_matrix(const Dde& d, int order) {
  const int n = d.dim();
  const int size = n * (order + 1);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(size, size);
  for (const auto& t : detail::collocation_triplets(d, order)) M(t.row(), t.col()) += t.value();
  return M;
}

std::vector<cplx> collocation_eigenvalues(const Dde& d, int order) {
  validate(d);
  if (d.max_delay() == 0.0) {
    Eigen::MatrixXd M = d.A0;
    for (const auto& a : d.A) M += a;
    Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
    return {es.eigenvalues().begin(), es.eigenvalues().end()};
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(collocation_matrix(d, order), false);
  return {es.eigenvalues().begin(), es.eigenvalues().end()};
}

namespace {

/// Largest exponent -Re(s) tau_k a root check accepts: beyond it e^{-L} (sI - A0) underflows and the check can
/// no longer see the undelayed part (such residuals read 0 although s is no root).
constexpr double kMaxExponent = 700.0;

/// L = max(0, max_k -Re(s) tau_k): every matrix below is Delta(s) e^{-L}, so nothing overflows.
double log_scale(const Dde& d, cplx s) {
  double L = 0.0;
  for (double t : d.delays) L = std::max(L, -s.real() * t);
  return L;
}

/// e^{-L} Delta(s), e^{-L} Delta'(s) (optional) and e^{-L} (|s| + ||A0|| + sum ||A_k|| |e^{-s tau_k}|).
/// Returns false when the exponent exceeds kMaxExponent or s is not finite: s cannot be checked.
template <class Mat>
bool scaled_characteristic(const Dde& d, cplx s, Mat& M, Mat* Ms, double* scale) {
  if (!std::isfinite(s.real()) || !std::isfinite(s.imag())) return false;
  const double L = log_scale(d, s);
  if (!(L <= kMaxExponent)) return false;
  const double f = std::exp(-L);
  const auto n = d.A0.rows();
  M = (-f) * d.A0.cast<cplx>();
  M.diagonal().array() += f * s;
  if (Ms) {
    Ms->setIdentity(n, n);
    *Ms *= f;
  }
  double sc = f * (std::abs(s) + d.A0.norm());
  for (std::size_t k = 0; k < d.A.size(); ++k) {
    const double tau = d.delays[k];
    const cplx e = std::exp(cplx(-s.real() * tau - L, -s.imag() * tau));  // e^{-s tau_k - L}, |e| <= 1
    M -= e * d.A[k].cast<cplx>();
    if (Ms) *Ms += (tau * e) * d.A[k].cast<cplx>();
    if (scale) sc += d.A[k].norm() * std::abs(e);
  }
  if (scale) *scale = sc;
  return true;
}

using Small = Eigen::Matrix<cplx, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;

template <class Mat>
double residual_impl(const Dde& d, cplx s) {
  Mat M;
  double scale = 0;
  if (!scaled_characteristic<Mat>(d, s, M, nullptr, &scale)) return INFINITY;
  double smin = 0;
  if (M.rows() <= 16) {
    Eigen::JacobiSVD<Mat> svd(M);
    smin = svd.singularValues()(svd.singularValues().size() - 1);
  } else {
    // Inverse iteration on (M^H M)^{-1} with one LU: a few steps suffice near a (simple) root.
    Eigen::PartialPivLU<Mat> lu(M);
    Eigen::VectorXcd v = Eigen::VectorXcd::Ones(M.rows()) / std::sqrt(static_cast<double>(M.rows()));
    double nrm = 0;
    for (int it = 0; it < 4; ++it) {
      Eigen::VectorXcd w = lu.adjoint().solve(lu.solve(v));
      nrm = w.norm();
      if (!std::isfinite(nrm)) return 0.0;  // M singular to working precision (exponent bounded above)
      if (!(nrm > 0)) return INFINITY;
      v = w / nrm;
    }
    smin = 1.0 / std::sqrt(nrm);
  }
  if (!(scale > 0)) return smin == 0.0 ? 0.0 : INFINITY;  // A0 = A_k = 0 and s = 0: Delta(0) = 0 exactly
  return smin / scale;
}

}  // namespace

double root_residual(const Dde& d, cplx s) {
  if (d.A0.rows() <= 4) return residual_impl<Small>(d, s);  // no heap: DDE (16) and other small systems
  return residual_impl<Eigen::MatrixXcd>(d, s);
}

namespace {

/// arg det of e^{-L} Delta(s) (the positive scale does not change the argument); false when not computable.
template <class Mat>
bool det_arg(const Dde& d, cplx s, double& arg) {
  Mat M;
  if (!scaled_characteristic<Mat>(d, s, M, nullptr, nullptr)) return false;
  Eigen::PartialPivLU<Mat> lu(M);
  double a = lu.permutationP().determinant() < 0 ? std::numbers::pi : 0.0;
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    const cplx u = lu.matrixLU()(i, i);
    if (u == 0.0 || !std::isfinite(u.real()) || !std::isfinite(u.imag())) return false;
    a += std::arg(u);
  }
  arg = a;
  return true;
}

/// Roots of det Delta inside the circle |z - c| = rho by the argument principle (winding number of det Delta),
/// -1 when it cannot be computed (a root on the circle, an exponent beyond the bound).
template <class Mat>
int winding_count(const Dde& d, cplx c, double rho, int points = 64) {
  double a0 = 0, prev = 0, total = 0;
  if (!det_arg<Mat>(d, c + rho, a0)) return -1;
  prev = a0;
  for (int i = 1; i <= points; ++i) {
    const double phi = 2.0 * std::numbers::pi * i / points;
    double a = 0;
    if (!det_arg<Mat>(d, c + std::polar(rho, phi), a)) return -1;
    double da = std::remainder(a - prev, 2.0 * std::numbers::pi);
    if (std::abs(da) > 0.75 * std::numbers::pi) return -1;  // under-sampled: refuse rather than guess
    total += da;
    prev = a;
  }
  return static_cast<int>(std::lround(total / (2.0 * std::numbers::pi)));
}

// Newton on det Delta(s): s <- s - m / tr(Delta^{-1} Delta'), with the multiplicity m estimated from linear
// convergence (plain Newton contracts by (m - 1) / m at a root of multiplicity m) and confirmed by the argument
// principle on a small circle. Everything is evaluated as e^{-L} Delta (scaled_characteristic): a non-finite
// iterate or trace is never "converged". Templated on the matrix type so that small systems (n <= 4, e.g.
// DDE (16)) run without heap allocation.
template <class Mat>
NewtonResult newton_impl(const Dde& d, cplx s0, double tol, int max_iter) {
  NewtonResult r;
  r.root.s = s0;
  r.root.residual = INFINITY;
  cplx s = s0;
  const bool real_start = s0.imag() == 0.0;
  Mat M, Ms;
  int m = 1;
  double prev_step = INFINITY, prev_ratio = -1;
  cplx best = s;
  double best_step = INFINITY;
  for (int it = 1; it <= max_iter; ++it) {
    r.root.newton_iterations = it;
    if (!scaled_characteristic<Mat>(d, s, M, &Ms, nullptr)) return r;  // not checkable: not converged
    Eigen::PartialPivLU<Mat> lu(M);
    const cplx tr = lu.solve(Ms).trace();  // (det Delta)' / det Delta
    if (!std::isfinite(tr.real()) || !std::isfinite(tr.imag()) || std::abs(tr) > 1e300) {
      // Delta(s) singular to working precision: s is a root only if its (bounded, scaled) residual says so.
      if (log_scale(d, s) <= 300.0 && root_residual(d, s) <= 1e-15) r.converged = true;
      best = s;
      break;
    }
    const cplx step = static_cast<double>(m) / tr;
    const double as = std::abs(step);
    if (as < best_step) best_step = as, best = s - step;
    if (m == 1 && std::isfinite(prev_step) && prev_step > 0) {
      // Linear convergence with a steady ratio: a multiple root. m = 1 / (1 - ratio).
      const double ratio = as / prev_step;
      if (ratio > 0.3 && ratio < 0.95 && prev_ratio > 0 && std::abs(ratio - prev_ratio) < 0.05 && it >= 4) {
        m = std::clamp(static_cast<int>(std::lround(1.0 / (1.0 - ratio))), 2, 8);
        prev_ratio = -1;
        prev_step = INFINITY;
        s -= step * static_cast<double>(m);  // the multiple-root step from here
        if (real_start) s = cplx(s.real(), 0.0);
        continue;
      }
      prev_ratio = ratio;
    }
    s -= step;
    if (real_start) s = cplx(s.real(), 0.0);
    if (!std::isfinite(s.real()) || !std::isfinite(s.imag())) return r;
    const double scale = root_unit(d) + std::abs(s);
    if (as <= tol * scale) {
      r.converged = true;
      best = s;
      break;
    }
    // A multiple root is determined only to about eps^{1/m}: stop when the steps stop shrinking there.
    if (m > 1 && as >= 0.5 * prev_step && best_step <= std::pow(tol, 1.0 / m) * scale * 100.0) {
      r.converged = true;
      break;
    }
    prev_step = as;
  }
  s = real_start ? cplx(best.real(), 0.0) : best;
  r.root.s = s;
  r.root.multiplicity = 1;
  if (r.converged && m > 1) {
    // Confirm (and count) with the argument principle on a circle much wider than the cluster's spread.
    const double rho =
        std::clamp(1e3 * best_step, 1e-7 * (root_unit(d) + std::abs(s)), 1e-3 * (root_unit(d) + std::abs(s)));
    const int w = winding_count<Mat>(d, s, rho);
    if (w < 1)
      r.converged = false;
    else
      r.root.multiplicity = w;
  }
  r.root.residual = root_residual(d, s);
  if (!std::isfinite(r.root.residual)) r.converged = false;
  return r;
}
}  // namespace

NewtonResult newton_refine(const Dde& d, cplx s0, double tol, int max_iter) {
  if (d.A0.rows() <= 4) return newton_impl<Small>(d, s0, tol, max_iter);
  return newton_impl<Eigen::MatrixXcd>(d, s0, tol, max_iter);
}

int count_roots_in_circle(const Dde& d, cplx c, double rho, int points) {
  if (d.A0.rows() <= 4) return winding_count<Small>(d, c, rho, points);
  return winding_count<Eigen::MatrixXcd>(d, c, rho, points);
}

namespace {

// Refinement of a large system's root from the Arnoldi eigenpair (n = 1000 spent 90 % of its time in
// the n x n complex LUs and n right-hand sides of Newton on det Delta). The eigenvector v makes every step O(n^2):
// s from the Rayleigh functional v^H Delta(s) v = 0 (a scalar equation), and the backward error of the pair
// ||Delta(s) v|| / (scale ||v||), which bounds sigma_min(Delta(s)) / scale (Root::residual) from above. Only when
// that is not yet small does one complex LU at the Arnoldi value serve inverse iteration with a frozen shift
// v <- Delta(sigma)^{-1} Delta'(s) v, which converges linearly at a rate O(|sigma - s|).

/// A0 v and A_k v for the current v, with v^H v and the norms of the scale.
struct PairProducts {
  Eigen::VectorXcd v, A0v;
  std::vector<Eigen::VectorXcd> Akv;
  double a0_norm = 0;
  std::vector<double> ak_norm;
};

Eigen::VectorXcd apply_real(const Eigen::MatrixXd& A, const Eigen::VectorXcd& v) {
  Eigen::VectorXcd y(A.rows());
  y.real() = A * v.real();
  y.imag() = A * v.imag();
  return y;
}

void set_vector(const Dde& d, PairProducts& p, Eigen::VectorXcd v) {
  p.v = std::move(v);
  p.A0v = apply_real(d.A0, p.v);
  p.Akv.resize(d.A.size());
  for (std::size_t k = 0; k < d.A.size(); ++k) p.Akv[k] = apply_real(d.A[k], p.v);
}

/// e^{-L} Delta(s) v (L = log_scale(d, s)); false when not computable (as scaled_characteristic).
bool scaled_apply(const Dde& d, const PairProducts& p, cplx s, Eigen::VectorXcd& r, double* scale) {
  if (!std::isfinite(s.real()) || !std::isfinite(s.imag())) return false;
  const double L = log_scale(d, s);
  if (!(L <= kMaxExponent)) return false;
  const double f = std::exp(-L);
  r = (f * s) * p.v - f * p.A0v;
  double sc = f * (std::abs(s) + p.a0_norm);
  for (std::size_t k = 0; k < d.A.size(); ++k) {
    const double tau = d.delays[k];
    const cplx e = std::exp(cplx(-s.real() * tau - L, -s.imag() * tau));
    r -= e * p.Akv[k];
    sc += p.ak_norm[k] * std::abs(e);
  }
  if (scale) *scale = sc;
  return true;
}

/// e^{-L} Delta'(s) v = e^{-L} (v + sum_k tau_k e^{-s tau_k} A_k v); false when not computable.
bool scaled_apply_derivative(const Dde& d, const PairProducts& p, cplx s, Eigen::VectorXcd& r) {
  if (!std::isfinite(s.real()) || !std::isfinite(s.imag())) return false;
  const double L = log_scale(d, s);
  if (!(L <= kMaxExponent)) return false;
  r = std::exp(-L) * p.v;
  for (std::size_t k = 0; k < d.A.size(); ++k) {
    const double tau = d.delays[k];
    r += (tau * std::exp(cplx(-s.real() * tau - L, -s.imag() * tau))) * p.Akv[k];
  }
  return true;
}

/// Backward error of the pair (s, v); +inf when not computable.
double pair_residual(const Dde& d, const PairProducts& p, cplx s) {
  Eigen::VectorXcd r;
  double scale = 0;
  if (!scaled_apply(d, p, s, r, &scale)) return INFINITY;
  const double vn = p.v.norm();
  if (!(scale > 0) || !(vn > 0)) return INFINITY;
  const double e = r.norm() / (scale * vn);
  return std::isfinite(e) ? e : INFINITY;
}

/// s <- the root near s of the Rayleigh functional g(s) = v^H Delta(s) v (scalar Newton, everything scaled by
/// e^{-L}); kept real when `real`. False when it does not settle.
bool rayleigh_update(const Dde& d, const PairProducts& p, cplx& s, bool real) {
  const cplx b = p.v.squaredNorm();
  const cplx a0 = p.v.dot(p.A0v);  // v^H A0 v
  std::vector<cplx> ak(d.A.size());
  for (std::size_t k = 0; k < d.A.size(); ++k) ak[k] = p.v.dot(p.Akv[k]);
  for (int it = 0; it < 30; ++it) {
    const double L = log_scale(d, s);
    if (!(L <= kMaxExponent)) return false;
    const double f = std::exp(-L);
    cplx g = f * (s * b - a0), dg = f * b;
    for (std::size_t k = 0; k < d.A.size(); ++k) {
      const double tau = d.delays[k];
      const cplx e = std::exp(cplx(-s.real() * tau - L, -s.imag() * tau));
      g -= e * ak[k];
      dg += tau * e * ak[k];
    }
    if (!(std::abs(dg) > 0)) return false;
    cplx step = g / dg;
    if (real) step = cplx(step.real(), 0.0);
    if (!std::isfinite(step.real()) || !std::isfinite(step.imag())) return false;
    s -= step;
    if (std::abs(step) <= 4e-16 * (root_unit(d) + std::abs(s))) return true;
  }
  return false;
}

/// The pair path's answer for one candidate: converged when its backward error is at most `keep`.
NewtonResult refine_pair(const Dde& d, const detail::EigenPair& pair, double keep) {
  NewtonResult out;
  out.root.s = pair.value;
  out.root.residual = INFINITY;
  const double unit = root_unit(d);
  const bool real = std::abs(pair.value.imag()) <= 1e-10 * (unit + std::abs(pair.value));
  cplx s = real ? cplx(pair.value.real(), 0.0) : pair.value;
  const double vn = pair.x0.norm();
  if (!(vn > 0) || !pair.x0.allFinite()) return out;
  PairProducts p;
  p.a0_norm = d.A0.norm();
  for (const auto& a : d.A) p.ak_norm.push_back(a.norm());
  set_vector(d, p, pair.x0 / vn);
  if (!rayleigh_update(d, p, s, real)) return out;
  // Close to the floor of double precision: no LU needed.
  constexpr double target = 1e-14;
  double eta = pair_residual(d, p, s);
  int it = 0;
  if (eta > target) {
    const cplx sigma = s;
    Eigen::MatrixXcd M;
    if (!scaled_characteristic<Eigen::MatrixXcd>(d, sigma, M, nullptr, nullptr)) return out;
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
    for (it = 1; it <= 12 && eta > target; ++it) {
      // Inverse iteration with the frozen shift: v <- Delta(sigma)^{-1} Delta'(s) v (scaled; only the direction
      // matters). Not the residual form v - Delta(sigma)^{-1} Delta(s) v, which cancels to noise when s = sigma.
      Eigen::VectorXcd dv;
      if (!scaled_apply_derivative(d, p, s, dv)) break;
      const Eigen::VectorXcd w = lu.solve(dv);
      const double wn = w.norm();
      if (!(wn > 0) || !w.allFinite()) break;
      set_vector(d, p, w / wn);
      cplx s_new = s;
      const double eta_new = rayleigh_update(d, p, s_new, real) ? pair_residual(d, p, s_new) : INFINITY;
      if (!(eta_new < eta)) break;  // no progress: keep the best (s, eta)
      const bool stalled = eta_new > 0.5 * eta && it >= 3;
      s = s_new, eta = eta_new;
      if (stalled) break;
    }
  }
  out.root.s = s;
  out.root.residual = eta;
  out.root.newton_iterations = it;
  out.root.multiplicity = 1;
  out.converged = std::isfinite(eta) && eta <= keep;
  return out;
}

bool before(const Root& a, const Root& b) {
  if (a.s.real() != b.s.real()) return a.s.real() > b.s.real();
  return a.s.imag() > b.s.imag();
}

int total_multiplicity(const std::vector<Root>& r) {
  int t = 0;
  for (const auto& x : r) t += x.multiplicity;
  return t;
}

/// Two refined roots are the same when closer than what their multiplicity allows (eps^{1/m} accuracy).
bool same_root(const Root& a, const Root& b, double unit) {
  const double tol = std::max(a.multiplicity, b.multiplicity) > 1 ? 1e-5 : 1e-8;
  return std::abs(a.s - b.s) <= tol * (unit + std::abs(a.s));
}

}  // namespace

std::vector<Root> cut_roots(std::vector<Root> all, int count) {
  std::size_t k = 0;
  int total = 0;
  while (k < all.size() && total < count) total += all[k++].multiplicity;
  if (k > 0 && k < all.size() && all[k - 1].s.imag() > 0 && all[k].s == std::conj(all[k - 1].s)) ++k;
  all.resize(k);
  return all;
}

namespace {

/// Refine candidates (upper half plane), drop bad and duplicate ones, add conjugates, sort, cut at K (counted
/// with multiplicity). `refine(i)` refines candidate i; `from_pair` says it used the eigenpair path, whose roots
/// are simple by construction: a second candidate landing near a kept one then gets the argument principle on a
/// small circle around both, which counts the multiplicity (a double root shows up in Arnoldi as two close
/// eigenvalues, 1e-8 apart when defective). `tried_all` is set when
/// every candidate was refined (none skipped by the early stop).
template <class Refine>
std::vector<Root> refine_each(const Dde& d, const std::vector<cplx>& cand, const RootsOptions& opt, Refine refine,
                              bool from_pair, bool* tried_all) {
  std::vector<Root> kept;
  const double unit = root_unit(d);
  if (tried_all) *tried_all = true;
  for (std::size_t i = 0; i < cand.size(); ++i) {
    if (cand[i].imag() < 0) continue;
    NewtonResult nr = refine(i);
    if (!nr.converged || !(nr.root.residual <= opt.keep_residual)) continue;
    Root r = nr.root;
    if (std::abs(r.s.imag()) <= 1e-12 * (unit + std::abs(r.s))) r.s = cplx(r.s.real(), 0.0);
    if (r.s.imag() < 0) r.s = std::conj(r.s);
    bool dup = false;
    for (auto& k : kept) {
      const double gap = std::abs(k.s - r.s);
      if (from_pair && k.multiplicity == 1 && gap <= 1e-5 * (unit + std::abs(r.s))) {
        // Two eigenpairs at (nearly) one point: count the roots of det Delta there (argument principle).
        const double rho = std::max(10.0 * gap, 1e-7 * (unit + std::abs(r.s)));
        const int w = count_roots_in_circle(d, 0.5 * (k.s + r.s), rho);
        if (w >= 1) {
          if (r.residual < k.residual) k.s = r.s, k.residual = r.residual;
          k.multiplicity = w;
          dup = true;
          break;
        }
      }
      if (same_root(k, r, unit)) {
        dup = true;
        if (r.multiplicity > k.multiplicity) k = r;
      }
    }
    if (!dup) kept.push_back(r);
    int with_conj = 0;
    for (const auto& k : kept) with_conj += (k.s.imag() != 0.0 ? 2 : 1) * k.multiplicity;
    // Candidates come sorted by real part: two beyond K are enough (agreement across orders guards the rest).
    if (with_conj >= opt.count + 2) {
      if (tried_all) *tried_all = false;
      break;
    }
  }
  std::vector<Root> all;
  for (const auto& r : kept) {
    all.push_back(r);
    if (r.s.imag() != 0.0) {
      Root c = r;
      c.s = std::conj(r.s);
      all.push_back(c);
    }
  }
  std::sort(all.begin(), all.end(), before);
  return cut_roots(std::move(all), opt.count);
}

/// Newton on det Delta from each candidate.
std::vector<Root> refine_candidates(const Dde& d, const std::vector<cplx>& cand, const RootsOptions& opt,
                                    bool* tried_all = nullptr) {
  return refine_each(
      d, cand, opt, [&](std::size_t i) { return newton_refine(d, cand[i], opt.tol, 40); }, false, tried_all);
}

/// Systems above this many states refine from Arnoldi's eigenpairs (O(n^2) steps) rather than by Newton on det
/// Delta (an n x n complex LU and n solves per step); small systems keep Newton, whose cost is negligible there.
constexpr int kPairRefineStates = 16;
/// Largest collocation matrix the dense path factors.
constexpr long kMaxDenseSize = 2500;
/// First order of the automatic search on the sparse path.
constexpr int kSparseFirstOrder = 10;

std::vector<cplx> dense_candidates(const Dde& d, int N) {
  std::vector<cplx> ev = collocation_eigenvalues(d, N);
  std::vector<cplx> up;
  for (cplx e : ev)
    if (e.imag() >= 0) up.push_back(e);
  std::sort(up.begin(), up.end(),
            [](cplx a, cplx b) { return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag(); });
  return up;  // all of them: refine_candidates stops once K + 2 roots are kept
}

std::vector<Root> roots_at_order(const Dde& d, int N, const RootsOptions& opt, Path path, bool* tried_all) {
  std::vector<cplx> cand;
  if (path == Path::sparse) {
    int nev = opt.sparse_nev > 0 ? opt.sparse_nev : std::max(3 * opt.count + 6, 16);
    std::vector<detail::EigenPair> pairs = detail::sparse_eigenpairs(d, N, nev, opt.sparse_shift);
    std::sort(pairs.begin(), pairs.end(), [](const detail::EigenPair& a, const detail::EigenPair& b) {
      return a.value.real() != b.value.real() ? a.value.real() > b.value.real() : a.value.imag() > b.value.imag();
    });
    for (const auto& p : pairs) cand.push_back(p.value);
    std::vector<Root> r;
    if (d.dim() > kPairRefineStates) {
      r = refine_each(
          d, cand, opt,
          [&](std::size_t i) {
            NewtonResult pr = refine_pair(d, pairs[i], opt.keep_residual);
            return pr.converged ? pr : newton_refine(d, cand[i], opt.tol, 40);
          },
          true, nullptr);
    } else {
      r = refine_candidates(d, cand, opt);
    }
    if (tried_all) *tried_all = false;  // Arnoldi returns a few eigenvalues only: never proof of "no more roots"
    return r;
  }
  // Bounded work: Eigen's dense eigenvalues cost O((n (N + 1))^3), about 0.4 s at 550 and minutes
  // beyond a few thousand; the automatic path never goes dense above sparse_threshold (600).
  if (const long size = static_cast<long>(d.dim()) * (N + 1); size > kMaxDenseSize)
    throw InputError(
        fmt::format("the dense path at n (N + 1) = {} exceeds {} (its cost grows as the cube of that); use "
                    "--method sparse or a lower --order",
                    size, kMaxDenseSize));
  cand = dense_candidates(d, N);
  return refine_candidates(d, cand, opt, tried_all);
}

/// The requested roots (with multiplicity) agree between two orders.
bool agree(const std::vector<Root>& a, const std::vector<Root>& b, double tol, double unit) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].multiplicity != b[i].multiplicity) return false;
    const double t = a[i].multiplicity > 1 ? std::max(tol, 1e-6) : tol;
    if (std::abs(a[i].s - b[i].s) > t * (unit + std::abs(a[i].s))) return false;
  }
  return true;
}

void check_options(const RootsOptions& opt) {
  if (opt.count < 1) throw InputError(fmt::format("count must be >= 1, got {}", opt.count));
  if (opt.order != 0 && opt.order < 2)
    throw InputError(fmt::format("order must be >= 2 (or 0 for automatic), got {}", opt.order));
  if (opt.order > 5000) throw InputError(fmt::format("order must be <= 5000, got {}", opt.order));
}

}  // namespace

double root_unit(const Dde& d) {
  const double t = d.max_delay();
  return t > 1.0 ? 1.0 / t : 1.0;
}

double delay_stiffness(const Dde& d) {
  double rho = detail::spectral_radius(d.A0);
  for (const auto& a : d.A) rho += a.norm();
  return d.max_delay() * rho;
}

int automatic_max_order(const Dde& d, const RootsOptions& opt) {
  // Chebyshev collocation on [-tau_max, 0] resolves a root s when N is a few times |s| tau_max / pi; the roots
  // of interest have |s| up to about rho(A0) + sum ||A_k||. Raise the bound with tau_max times that, capped by
  // the matrix size n (N + 1) <= 20000 and N <= 600.
  double rho = detail::spectral_radius(d.A0);
  for (const auto& a : d.A) rho += a.norm();
  // K roots need about K / n well-resolved eigenvalues per state in the discretisation's upper half plane.
  const double want = std::max(1.5 * d.max_delay() * rho, 5.0 * opt.count / d.dim()) + 40.0;
  const int cap = std::max(opt.max_order, std::min(600, 20000 / std::max(1, d.dim()) - 1));
  return static_cast<int>(std::clamp(want, static_cast<double>(opt.max_order), static_cast<double>(cap)));
}

Path choose_path(const Dde& d, int N, const RootsOptions& opt) {
  if (opt.path != Path::automatic) return opt.path;
  return d.dim() * (N + 1) > opt.sparse_threshold ? Path::sparse : Path::dense;
}

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::stable: return "stable";
    case Verdict::marginal: return "marginally stable";
    case Verdict::unstable: return "unstable";
  }
  return "?";
}

Stability classify(const std::vector<Root>& roots, double tol, double unit) {
  Stability st;
  st.tolerance = tol;
  st.unit = unit;
  if (roots.empty()) {
    st.verdict = Verdict::unstable;
    st.reason = "no roots";
    return st;
  }
  st.rightmost = roots.front().s.real();
  bool on_axis = false, multiple_on_axis = false, right = false;
  for (const auto& r : roots) {
    const double t = tol * (unit + std::abs(r.s));
    if (r.s.real() > t)
      right = true;
    else if (r.s.real() >= -t) {
      on_axis = true;
      multiple_on_axis = multiple_on_axis || r.multiplicity > 1;
    }
  }
  if (right) {
    st.verdict = Verdict::unstable;
    st.reason = "a root in the right half plane";
  } else if (multiple_on_axis) {
    st.verdict = Verdict::unstable;
    st.reason = "a multiple root on the imaginary axis";
  } else if (on_axis) {
    st.verdict = Verdict::marginal;
    st.reason = "simple roots on the imaginary axis, none right of it";
  } else {
    st.verdict = Verdict::stable;
    st.reason = "every root in the open left half plane";
  }
  return st;
}

RootsResult rightmost_roots(const Dde& d, const RootsOptions& opt) {
  validate(d);
  check_options(opt);
  RootsResult res;
  if (d.max_delay() == 0.0) {  // an ODE: the eigenvalues of A0 + sum A_k are the roots
    const std::vector<cplx> ev = collocation_eigenvalues(d, 2);
    res.roots = refine_candidates(d, ev, opt);
    // A multiple eigenvalue (the fast first-order loop at tau = 0: (s + 100)^2) refines to one root: count the roots
    // of det Delta around it (argument principle) on a circle that holds only the eigenvalues clustered with it.
    for (auto& r : res.roots) {
      const double scale = root_unit(d) + std::abs(r.s);
      double gap = INFINITY;  // to the nearest eigenvalue outside the cluster
      int near = 0;
      for (const cplx e : ev) {
        const double g = std::abs(e - r.s);
        if (g <= 1e-6 * scale)
          ++near;
        else
          gap = std::min(gap, g);
      }
      if (near > r.multiplicity)
        r.multiplicity = std::max(r.multiplicity, count_roots_in_circle(d, r.s, std::min(0.5 * gap, 1e-3 * scale)));
    }
    res.order = 0;
    res.converged = total_multiplicity(res.roots) >= std::min(opt.count, d.dim());
    res.exhausted = d.dim() < opt.count && res.converged;
    if (!res.converged)
      res.message = fmt::format("only {} of the {} eigenvalues passed Newton refinement", total_multiplicity(res.roots),
                                std::min(opt.count, d.dim()));
    return res;
  }
  if (const double stiff = delay_stiffness(d); !(stiff <= kMaxDelayStiffness)) {
    // The collocation error grows with tau_max times the size of A0 and A_k: beyond the bound it returns genuine
    // roots that are not the rightmost ones (the paper's loop at tau = 1e14). Refuse instead.
    res.converged = false;
    res.message = fmt::format(
        "tau_max (rho(A0) + sum ||A_k||) = {:.3g} exceeds the bound {:.0e} up to which the "
        "collocation finds the rightmost roots reliably",
        stiff, kMaxDelayStiffness);
    return res;
  }
  if (opt.order > 0) {
    res.path = choose_path(d, opt.order, opt);
    res.roots = roots_at_order(d, opt.order, opt, res.path, nullptr);
    res.order = opt.order;
    res.converged = total_multiplicity(res.roots) >= opt.count;
    if (!res.converged)
      res.message = fmt::format(
          "only {} of {} roots passed Newton refinement at order {} (the automatic order may "
          "find them)",
          total_multiplicity(res.roots), opt.count, opt.order);
    return res;
  }
  const int max_order = automatic_max_order(d, opt);
  int N = opt.min_order;
  res.path = choose_path(d, N, opt);
  // The sparse path's cost is Arnoldi's products with the A_k, nearly independent of N (O(n^2 K + n N^2) per
  // solve): start it where the eigenpairs are accurate enough to need no LU in refine_pair.
  if (res.path == Path::sparse) N = std::max(N, kSparseFirstOrder);
  bool tried = false;
  std::vector<Root> prev = roots_at_order(d, N, opt, res.path, &tried);
  std::vector<Root> before_prev;
  bool have_before_prev = false;
  while (true) {
    const int next = N + std::max(4, N / 2);
    if (next > max_order) {
      res.roots = prev;
      res.order = N;
      res.converged = false;
      res.message = total_multiplicity(prev) < opt.count
                        ? fmt::format(
                              "only {} of {} roots were found and verified up to collocation order {} "
                              "(the bound for this system)",
                              total_multiplicity(prev), opt.count, N)
                        : fmt::format("the rightmost roots did not agree between orders up to {}", N);
      return res;
    }
    res.path = choose_path(d, next, opt);
    std::vector<Root> cur = roots_at_order(d, next, opt, res.path, &tried);
    const bool same = agree(prev, cur, opt.agree_tol, root_unit(d));
    if (same && total_multiplicity(cur) >= opt.count) {
      res.roots = cur;
      res.order = next;
      res.converged = true;
      return res;
    }
    // Fewer roots than requested: accepted only when three successive orders (the last >= 40, dense, every
    // eigenvalue of the discretisation refined) give the same list, i.e. the system has no more roots there.
    if (same && !cur.empty() && tried && next >= 40 && have_before_prev &&
        agree(before_prev, prev, opt.agree_tol, root_unit(d))) {
      res.roots = cur;
      res.order = next;
      res.converged = true;
      res.exhausted = true;
      return res;
    }
    before_prev = std::move(prev);
    have_before_prev = true;
    prev = std::move(cur);
    N = next;
  }
}

}  // namespace wncs::tds
