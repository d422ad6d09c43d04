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

double root_residual(const Dde& d, cplx s) {
  if (d.A0.rows() <= 4) {  // no heap: sigma_min by SVD of the small matrix
    using Small = Eigen::Matrix<cplx, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;
    Small M = -d.A0.cast<cplx>();
    M.diagonal().array() += s;
    double scale = std::abs(s) + d.A0.norm();
    for (std::size_t k = 0; k < d.A.size(); ++k) {
      M -= std::exp(-s * d.delays[k]) * d.A[k].cast<cplx>();
      scale += d.A[k].norm() * std::exp(-s.real() * d.delays[k]);
    }
    Eigen::JacobiSVD<Small> svd(M);
    return svd.singularValues()(svd.singularValues().size() - 1) / std::max(scale, 1e-300);
  }
  const Eigen::MatrixXcd M = characteristic_matrix(d, s);
  double scale = std::abs(s) + d.A0.norm();
  for (std::size_t k = 0; k < d.A.size(); ++k) scale += d.A[k].norm() * std::exp(-s.real() * d.delays[k]);
  double smin = 0;
  if (M.rows() <= 16) {
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
    smin = svd.singularValues()(svd.singularValues().size() - 1);
  } else {
    // Inverse iteration on (M^H M)^{-1} with one LU: a few steps suffice near a (simple) root.
    Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
    Eigen::VectorXcd v = Eigen::VectorXcd::Ones(M.rows()) / std::sqrt(static_cast<double>(M.rows()));
    double nrm = 0;
    for (int it = 0; it < 4; ++it) {
      Eigen::VectorXcd w = lu.adjoint().solve(lu.solve(v));
      nrm = w.norm();
      if (!(nrm > 0) || !std::isfinite(nrm)) return 0.0;
      v = w / nrm;
    }
    smin = 1.0 / std::sqrt(nrm);
  }
  return smin / std::max(scale, 1e-300);
}

namespace {
// Newton on det Delta(s): s <- s - 1 / tr(Delta^{-1} Delta'). Templated on the matrix type so that small
// systems (n <= 4, e.g. DDE (16)) run without heap allocation.
template <class Mat>
NewtonResult newton_impl(const Dde& d, cplx s0, double tol, int max_iter) {
  NewtonResult r;
  cplx s = s0;
  const auto n = d.A0.rows();
  Mat M(n, n), Ms(n, n);
  for (int it = 1; it <= max_iter; ++it) {
    M = -d.A0.cast<cplx>();
    M.diagonal().array() += s;
    Ms.setIdentity();
    for (std::size_t k = 0; k < d.A.size(); ++k) {
      const cplx e = std::exp(-s * d.delays[k]);
      M -= e * d.A[k].cast<cplx>();
      Ms += (d.delays[k] * e) * d.A[k].cast<cplx>();
    }
    Eigen::PartialPivLU<Mat> lu(M);
    const cplx tr = lu.solve(Ms).trace();  // (det Delta)' / det Delta
    r.root.newton_iterations = it;
    if (!std::isfinite(tr.real()) || !std::isfinite(tr.imag()) || std::abs(tr) > 1e300) {
      r.converged = true;  // Delta(s) numerically singular: s is a root to working precision
      break;
    }
    const cplx step = 1.0 / tr;
    s -= step;
    if (!std::isfinite(s.real()) || !std::isfinite(s.imag())) break;
    if (std::abs(step) <= tol * (1.0 + std::abs(s))) {
      r.converged = true;
      break;
    }
  }
  if (s0.imag() == 0.0) s = cplx(s.real(), 0.0);
  r.root.s = s;
  r.root.residual = std::isfinite(s.real()) && std::isfinite(s.imag()) ? root_residual(d, s) : INFINITY;
  return r;
}
}  // namespace

NewtonResult newton_refine(const Dde& d, cplx s0, double tol, int max_iter) {
  if (d.A0.rows() <= 4)
    return newton_impl<Eigen::Matrix<cplx, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>>(d, s0, tol, max_iter);
  return newton_impl<Eigen::MatrixXcd>(d, s0, tol, max_iter);
}

namespace {

bool before(const Root& a, const Root& b) {
  if (a.s.real() != b.s.real()) return a.s.real() > b.s.real();
  return a.s.imag() > b.s.imag();
}

/// Refine candidates (upper half plane), drop bad and duplicate ones, add conjugates, sort, cut at K.
std::vector<Root> refine_candidates(const Dde& d, std::vector<cplx> cand, const RootsOptions& opt) {
  std::vector<Root> kept;
  for (cplx c : cand) {
    if (c.imag() < 0) continue;
    NewtonResult nr = newton_refine(d, c, opt.tol, 30);
    if (!nr.converged || !(nr.root.residual <= opt.keep_residual)) continue;
    Root r = nr.root;
    if (std::abs(r.s.imag()) <= 1e-12 * (1.0 + std::abs(r.s))) r.s = cplx(r.s.real(), 0.0);
    if (r.s.imag() < 0) r.s = std::conj(r.s);
    bool dup = false;
    for (const auto& k : kept)
      if (std::abs(k.s - r.s) <= 1e-8 * (1.0 + std::abs(r.s))) dup = true;
    if (!dup) kept.push_back(r);
    std::size_t with_conj = 0;
    for (const auto& k : kept) with_conj += k.s.imag() != 0.0 ? 2 : 1;
    // Candidates come sorted by real part: two beyond K are enough (agreement across orders guards the rest).
    if (with_conj >= static_cast<std::size_t>(opt.count) + 2) break;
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
  std::size_t k = std::min(all.size(), static_cast<std::size_t>(opt.count));
  if (k > 0 && k < all.size() && all[k - 1].s.imag() > 0 && all[k].s == std::conj(all[k - 1].s)) ++k;
  all.resize(k);
  return all;
}

std::vector<cplx> dense_candidates(const Dde& d, int N) {
  std::vector<cplx> ev = collocation_eigenvalues(d, N);
  std::vector<cplx> up;
  for (cplx e : ev)
    if (e.imag() >= 0) up.push_back(e);
  std::sort(up.begin(), up.end(), [](cplx a, cplx b) { return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag(); });
  return up;  // all of them: refine_candidates stops once K + 2 roots are kept
}

std::vector<Root> roots_at_order(const Dde& d, int N, const RootsOptions& opt, Path path) {
  std::vector<cplx> cand;
  if (path == Path::sparse) {
    int nev = opt.sparse_nev > 0 ? opt.sparse_nev : std::max(3 * opt.count + 6, 16);
    cand = detail::sparse_eigenvalues(d, N, nev, opt.sparse_shift);
    std::sort(cand.begin(), cand.end(), [](cplx a, cplx b) { return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag(); });
  } else {
    cand = dense_candidates(d, N);
  }
  return refine_candidates(d, std::move(cand), opt);
}

bool agree(const std::vector<Root>& a, const std::vector<Root>& b, double tol) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::abs(a[i].s - b[i].s) > tol * (1.0 + std::abs(a[i].s))) return false;
  return true;
}

void check_options(const RootsOptions& opt) {
  if (opt.count < 1) throw InputError(fmt::format("count must be >= 1, got {}", opt.count));
  if (opt.order != 0 && opt.order < 2) throw InputError(fmt::format("order must be >= 2 (or 0 for automatic), got {}", opt.order));
  if (opt.order > 5000) throw InputError(fmt::format("order must be <= 5000, got {}", opt.order));
}

}  // namespace

Path choose_path(const Dde& d, int N, const RootsOptions& opt) {
  if (opt.path != Path::automatic) return opt.path;
  return d.dim() * (N + 1) > opt.sparse_threshold ? Path::sparse : Path::dense;
}

RootsResult rightmost_roots(const Dde& d, const RootsOptions& opt) {
  validate(d);
  check_options(opt);
  RootsResult res;
  if (d.max_delay() == 0.0) {  // an ODE: the eigenvalues of A0 + sum A_k are the roots
    RootsOptions o = opt;
    o.count = std::min(opt.count, d.dim());
    res.roots = refine_candidates(d, collocation_eigenvalues(d, 2), o);
    res.order = 0;
    res.converged = true;
    return res;
  }
  if (opt.order > 0) {
    res.path = choose_path(d, opt.order, opt);
    res.roots = roots_at_order(d, opt.order, opt, res.path);
    res.order = opt.order;
    res.converged = static_cast<int>(res.roots.size()) >= opt.count;
    if (!res.converged)
      res.message = fmt::format("only {} of {} roots passed Newton refinement at order {}", res.roots.size(), opt.count, opt.order);
    return res;
  }
  int N = opt.min_order;
  res.path = choose_path(d, N, opt);
  std::vector<Root> prev = roots_at_order(d, N, opt, res.path);
  while (true) {
    const int next = N + std::max(4, N / 2);
    if (next > opt.max_order) {
      res.roots = prev;
      res.order = N;
      res.converged = false;
      res.message = fmt::format("the rightmost roots did not agree between orders up to {}", N);
      return res;
    }
    res.path = choose_path(d, next, opt);
    std::vector<Root> cur = roots_at_order(d, next, opt, res.path);
    if (static_cast<int>(cur.size()) >= opt.count && agree(prev, cur, opt.agree_tol)) {
      res.roots = cur;
      res.order = next;
      res.converged = true;
      return res;
    }
    prev = std::move(cur);
    N = next;
  }
}

}  // namespace wncs::tds
