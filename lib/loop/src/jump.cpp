// GCC 12 reports a false -Wuse-after-free inside Eigen's Memory.h when inlining Spectra's Hessenberg code
// (the same known false positive as lib/tds/src/sparse.cpp); silenced before Eigen is first included.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic ignored "-Wuse-after-free"
#endif
#include "wncs/loop/jump.hpp"

#include <fmt/format.h>

#include <Spectra/GenEigsSolver.h>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include "wncs/core/error.hpp"

namespace wncs::loop {

namespace {

/// P(X + Y <= t) for independent X ~ U[a, b], Y ~ U[c, e] (a point mass when a width is zero).
double cdf_uniform_sum(double a, double b, double c, double e, double t) {
  const double eps = 1e-15;
  const double wx = b - a, wy = e - c;
  if (wx <= eps && wy <= eps) return t >= a + c - 1e-12 ? 1.0 : 0.0;
  if (wx <= eps) return std::clamp((t - a - c) / wy, 0.0, 1.0);
  if (wy <= eps) return std::clamp((t - c - a) / wx, 0.0, 1.0);
  // integral over x in [a, b] of clamp(t - x - c, 0, wy) dx, divided by wx wy; G is the antiderivative of clamp.
  auto G = [&](double u) { return u <= 0 ? 0.0 : u <= wy ? 0.5 * u * u : 0.5 * wy * wy + wy * (u - wy); };
  const double s = t - c;
  return std::clamp((G(s - a) - G(s - b)) / (wx * wy), 0.0, 1.0);
}

struct Piece {
  double lo, hi, w;  // one direction's delay: uniform on [lo, hi] with weight w
};

RoundTripDistribution from_pieces(const std::vector<Piece>& fwd, const std::vector<Piece>& bwd, double T,
                                  int max_samples, std::string method) {
  double top = 0;
  for (const auto& f : fwd)
    for (const auto& b : bwd) top = std::max(top, f.hi + b.hi);
  const int dmax = static_cast<int>(std::ceil(top / T - 1e-9));
  if (dmax > max_samples)
    throw InputError(fmt::format("the round trip reaches {} samples (> {}): too long for the jump-linear analysis",
                                 dmax, max_samples));
  RoundTripDistribution r;
  r.method = std::move(method);
  auto F = [&](double t) {
    double s = 0;
    for (const auto& f : fwd)
      for (const auto& b : bwd) s += f.w * b.w * cdf_uniform_sum(f.lo, f.hi, b.lo, b.hi, t);
    return s;
  };
  double prev = F(-0.5 * T);  // mass at RTT = 0 belongs to d = 0
  for (int d = 0; d <= dmax; ++d) {
    const double cur = F(d * T + 1e-12 * T);
    const double p = cur - prev;
    prev = cur;
    if (p > 1e-14) {
      r.d.push_back(d);
      r.p.push_back(p);
    }
  }
  double sum = 0;
  for (double p : r.p) sum += p;
  for (double& p : r.p) p /= sum;
  return r;
}

/// The second-moment operator of the Markov jump-linear system, matrix-free and reduced.
///
/// With the mode sigma_k = (d_k, d_{k-1}) and d_k i.i.d. (independent of x(k), which depends on d_0..d_{k-1}
/// only), X_(a,b)(k) = E[x x^T 1{sigma_k = (a, b)}] = p_a W_b(k) with W_b(k) = E[x x^T 1{d_{k-1} = b}]: the
/// Costa-Fragoso operator on K^2 blocks L(X)_(a',a) = p_a' sum_b A_(a,b) X_(a,b) A_(a,b)^T acts on the
/// K blocks W as W'_a = p_a sum_b A_(a,b) W_b A_(a,b)^T. Same nonzero spectrum (every X after one step is of
/// that product form), K times fewer unknowns and no K^3 sum over edges. Without a model delay (none, csp)
/// the blocks collapse further to one: W' = sum_a p_a A_a W A_a^T. In general: blocks with stationary
/// probabilities `pi`, and terms (from, to, w, matrix) meaning W'_to += w A_m W_from A_m^T.
struct Jump {
  int n = 0;
  std::vector<Eigen::SparseMatrix<double>> A;  // one per mode
  std::vector<Eigen::VectorXd> B;
  std::vector<Eigen::RowVectorXd> Ce, Cu;
  std::vector<double> Du;
  struct Term {
    int from, to;
    double w;
    int mode;
  };
  std::vector<Term> terms;
  /// The fast path: the terms grouped by source block with one F per group, A_m = F - B_m e_c^T (see
  /// ClosedLoop::yd_state). Per group one F W F^T and F W; per term two rank-1 updates.
  struct Member {
    int to;
    double w;
    long c;  // yd_state
    int mode;
  };
  struct Group {
    int from;
    Eigen::SparseMatrix<double, Eigen::RowMajor> F;
    std::vector<Member> members;
  };
  std::vector<Group> groups;
  std::vector<double> pi;       // per block: P(block) in the stationary regime
  std::vector<JumpMode> modes;  // the (d_k, t_m) modes, for reports

  /// Row-major copy of each A for apply: row i holds (column, value) pairs rows[m][start[m][i] ..).
  std::vector<std::vector<int>> start, col;
  std::vector<std::vector<double>> val;

  /// Group the terms by source block when every A_m of a group is F - B_m e_c^T with one F (checked to
  /// 1e-13 relative); otherwise leave `groups` empty (apply_terms).
  void group(const std::vector<long>& yd) {
    std::vector<Group> gs;
    std::vector<Eigen::MatrixXd> Fd;
    for (const auto& t : terms) {
      const auto mi = static_cast<std::size_t>(t.mode);
      Eigen::MatrixXd F(A[mi]);
      F.col(yd[mi]) += B[mi];
      std::size_t g = 0;
      while (g < gs.size() && gs[g].from != t.from) ++g;
      if (g == gs.size()) {
        gs.push_back({t.from, F.sparseView(), {}});
        Fd.push_back(F);
      } else if (!((F - Fd[g]).cwiseAbs().maxCoeff() <= 1e-13 * (1.0 + Fd[g].cwiseAbs().maxCoeff()))) {
        return;  // not of that form: the per-term path
      }
      gs[g].members.push_back({t.to, t.w, yd[mi], t.mode});
    }
    pair_weight.assign(static_cast<std::size_t>(blocks()), 0.0);
    for (const auto& t : terms) {
      auto& pw = pair_weight[static_cast<std::size_t>(t.to)];
      if (pw != 0.0 && pw != t.w) return;  // the destination weights differ within a block: per-term path
      pw = t.w;
    }
    groups = std::move(gs);
  }

  long blocks() const { return static_cast<long>(pi.size()); }
  long size() const { return blocks() * n * n; }
  void index_rows() {
    for (const auto& a : A) {
      const Eigen::SparseMatrix<double, Eigen::RowMajor> r(a);
      std::vector<int> s(static_cast<std::size_t>(n) + 1), c;
      std::vector<double> v;
      for (int i = 0; i < n; ++i) {
        s[static_cast<std::size_t>(i)] = static_cast<int>(c.size());
        for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(r, i); it; ++it) {
          c.push_back(static_cast<int>(it.col()));
          v.push_back(it.value());
        }
      }
      s[static_cast<std::size_t>(n)] = static_cast<int>(c.size());
      start.push_back(std::move(s));
      col.push_back(std::move(c));
      val.push_back(std::move(v));
    }
  }
  /// y = L(x), grouped: Y_to += w (F W F^T - h B^T - B h^T + W_cc B B^T), h = F W e_c = (F W)(:, c).
  /// The operator on symmetric second moments: x is first projected onto symmetric matrices (the Krylov
  /// vectors drift off them by rounding, and the formulas below use X = X^T). The spectral radius is the
  /// same: L maps symmetric matrices to symmetric ones, and its Perron eigenvector is positive semidefinite.
  void apply(const double* x_in, double* y) const {
    const long nn = static_cast<long>(n) * n;
    sym_.resize(size());
    for (long b = 0; b < blocks(); ++b) {
      Eigen::Map<const Eigen::MatrixXd> X(x_in + b * nn, n, n);
      Eigen::Map<Eigen::MatrixXd>(sym_.data() + b * nn, n, n) = 0.5 * (X + X.transpose());
    }
    const double* x = sym_.data();
    if (groups.empty()) return apply_terms(x, y);
    std::fill(y, y + size(), 0.0);
    Eigen::MatrixXd H(n, n), Q(n, n);
    Eigen::VectorXd u(n);
    std::vector<double> wsum(static_cast<std::size_t>(blocks()));
    Eigen::MatrixXd Qsum = Eigen::MatrixXd::Zero(n, n);
    const bool one_dest = blocks() == 1;
    for (const auto& g : groups) {
      Eigen::Map<const Eigen::MatrixXd> X(x + static_cast<long>(g.from) * nn, n, n);
      H.noalias() = g.F * X;                            // F W
      Q.noalias() = (g.F * H.transpose()).transpose();  // F W F^T (W symmetric)
      if (one_dest) {
        double ws = 0;
        for (const auto& mb : g.members) ws += mb.w;
        Qsum += ws * Q;
      } else {
        Qsum += Q;  // pair: every destination a receives p_a sum_b Q_b
      }
      for (const auto& mb : g.members) {
        Eigen::Map<Eigen::MatrixXd> Y(y + static_cast<long>(mb.to) * nn, n, n);
        const auto& b = B[static_cast<std::size_t>(mb.mode)];
        u.noalias() = X(mb.c, mb.c) * b - H.col(mb.c);
        Y.noalias() += (mb.w * u) * b.transpose();
        Y.noalias() -= (mb.w * b) * H.col(mb.c).transpose();
      }
    }
    if (one_dest) {
      Eigen::Map<Eigen::MatrixXd>(y, n, n) += Qsum;
    } else {
      for (long a = 0; a < blocks(); ++a)
        Eigen::Map<Eigen::MatrixXd>(y + a * nn, n, n) += pair_weight[static_cast<std::size_t>(a)] * Qsum;
    }
  }
  mutable Eigen::VectorXd sym_;     // the symmetrised input
  std::vector<double> pair_weight;  // pair: the weight p_a of every term into block a
  /// y = L(x). Per term Y_to += w A X A^T with X symmetric, as two passes of column axpys (contiguous):
  /// Z = X A^T (Z(:, i) = sum_k A_ik X(:, k)), then Y(:, j) += w sum_k A_jk Z(k, :)^T via Z^T.
  void apply_terms(const double* x, double* y) const {
    const long nn = static_cast<long>(n) * n;
    std::fill(y, y + size(), 0.0);
    Eigen::MatrixXd Z(n, n), Zt(n, n);
    for (const auto& t : terms) {
      Eigen::Map<const Eigen::MatrixXd> X(x + static_cast<long>(t.from) * nn, n, n);
      Eigen::Map<Eigen::MatrixXd> Y(y + static_cast<long>(t.to) * nn, n, n);
      const auto m = static_cast<std::size_t>(t.mode);
      const int* s = start[m].data();
      const int* c = col[m].data();
      const double* v = val[m].data();
      for (int i = 0; i < n; ++i) {
        auto zi = Z.col(i);
        zi.setZero();
        for (int q = s[i]; q < s[i + 1]; ++q) zi.noalias() += v[q] * X.col(c[q]);
      }
      Zt.noalias() = Z.transpose();
      for (int j = 0; j < n; ++j) {
        auto yj = Y.col(j);
        for (int q = s[j]; q < s[j + 1]; ++q) yj.noalias() += (t.w * v[q]) * Zt.col(c[q]);
      }
    }
  }
};

Jump build(const LoopModel& m, const RoundTripDistribution& dist) {
  if (dist.d.empty() || dist.d.size() != dist.p.size()) throw InputError("empty round-trip distribution");
  const int lb = *std::max_element(dist.d.begin(), dist.d.end());
  const bool pair = m.options().predictor == Predictor::asp || m.options().predictor == Predictor::dsp;
  const int K = static_cast<int>(dist.d.size());
  Jump j;
  j.n = m.states(lb);
  // Bound on the work (issue 12): the second moments are modes x n^2 doubles and the Arnoldi iteration
  // keeps about 30 such vectors; uniform:3:13 (a few hundred samples) used to run out of memory.
  const double modes = pair ? static_cast<double>(K) * K : K;
  const double size = modes * j.n * j.n;
  if (size > 2e6)
    throw InputError(
        fmt::format("the jump-linear analysis needs {:.3g} second moments ({:.0f} modes x {} states^2; at "
                    "most 2e6, about 0.5 GB): narrow the delay range or use a longer sampling period",
                    size, modes, j.n));
  std::vector<long> yd;
  auto add = [&](int d, double tm, double pi) {
    const ClosedLoop cl = m.closed_loop(d, tm, lb);
    j.A.push_back(cl.A.sparseView());
    j.B.push_back(cl.B);
    j.Ce.push_back(cl.Ce);
    j.Cu.push_back(cl.Cu);
    j.Du.push_back(cl.Du);
    j.modes.push_back({d, m.options().predictor == Predictor::none ? 0.0 : m.effective_tm(tm), pi});
    yd.push_back(cl.yd_state);
  };
  if (pair) {
    // mode (a, b): round trip d_a, t_m = d_b T (measured at the previous step); block b = d_{k-1}.
    for (int a = 0; a < K; ++a)
      for (int b = 0; b < K; ++b) {
        add(dist.d[a], dist.d[b] * m.T(), dist.p[a] * dist.p[b]);
        j.terms.push_back({b, a, dist.p[a], a * K + b});
      }
    j.pi = dist.p;
  } else {
    for (int a = 0; a < K; ++a) {
      add(dist.d[a], 0.0, dist.p[a]);
      j.terms.push_back({0, 0, dist.p[a], a});
    }
    j.pi = {1.0};
  }
  j.index_rows();
  j.group(yd);
  return j;
}

/// Spectra's operator concept around Jump::apply.
struct SpectraOp {
  using Scalar = double;
  const Jump* j;
  Eigen::Index rows() const { return j->size(); }
  Eigen::Index cols() const { return j->size(); }
  void perform_op(const double* x, double* y) const { j->apply(x, y); }
};

double operator_radius(const Jump& j, double tol) {
  const long N = j.size();
  if (N <= 40) {
    Eigen::MatrixXd D(N, N);
    Eigen::VectorXd e = Eigen::VectorXd::Zero(N), y(N);
    for (long c = 0; c < N; ++c) {
      e.setZero();
      e(c) = 1;
      j.apply(e.data(), y.data());
      D.col(c) = y;
    }
    return D.eigenvalues().cwiseAbs().maxCoeff();
  }
  SpectraOp op{&j};
  // nev = 1: the spectral radius of this positive (cone-preserving) operator is itself an eigenvalue (Krein-Rutman);
  // asking for more (3) cost three times the applications on fig12 (close moduli, 0.9647 and 0.9619), 40 vectors the
  // fewest.
  const Eigen::Index nev = 1;
  const Eigen::Index ncv = std::min<Eigen::Index>(N, 40);
  Spectra::GenEigsSolver<SpectraOp> eigs(op, nev, ncv);
  // Start from the identity in every block, weighted by its probability (inside the cone of positive
  // second moments, so with a component along the Perron eigenvector).
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(N);
  const long nn = static_cast<long>(j.n) * j.n;
  for (long i = 0; i < j.blocks(); ++i)
    for (int k = 0; k < j.n; ++k) v0(i * nn + k * j.n + k) = j.pi[static_cast<std::size_t>(i)];
  eigs.init(v0.data());
  eigs.compute(Spectra::SortRule::LargestMagn, 2000, tol);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw InputError("mean-square spectral radius: the Arnoldi iteration did not converge");
  return eigs.eigenvalues().cwiseAbs().maxCoeff();
}

/// Solve (I - L) X = b by restarted GMRES, matrix-free.
Eigen::VectorXd solve_i_minus_l(const Jump& j, const Eigen::VectorXd& b, double tol, int& iterations) {
  const long N = j.size();
  const int m = 80;
  Eigen::VectorXd x = b, tmp(N);
  auto op = [&](const Eigen::VectorXd& v) {
    j.apply(v.data(), tmp.data());
    return Eigen::VectorXd(v - tmp);
  };
  const double bn = b.norm();
  if (bn == 0) return Eigen::VectorXd::Zero(N);
  iterations = 0;
  for (int restart = 0; restart < 200; ++restart) {
    Eigen::VectorXd r = b - op(x);
    double beta = r.norm();
    if (beta <= tol * bn) return x;
    Eigen::MatrixXd V(N, m + 1), H = Eigen::MatrixXd::Zero(m + 1, m);
    V.col(0) = r / beta;
    int k = 0;
    for (; k < m; ++k) {
      Eigen::VectorXd w = op(V.col(k));
      ++iterations;
      for (int i = 0; i <= k; ++i) {
        H(i, k) = V.col(i).dot(w);
        w -= H(i, k) * V.col(i);
      }
      H(k + 1, k) = w.norm();
      if (H(k + 1, k) > 1e-300) V.col(k + 1) = w / H(k + 1, k);
      // Residual of the least-squares problem so far.
      Eigen::VectorXd g = Eigen::VectorXd::Zero(k + 2);
      g(0) = beta;
      Eigen::VectorXd y = H.topLeftCorner(k + 2, k + 1).colPivHouseholderQr().solve(g);
      const double res = (g - H.topLeftCorner(k + 2, k + 1) * y).norm();
      if (res <= tol * bn || H(k + 1, k) <= 1e-300) {
        x += V.leftCols(k + 1) * y;
        if ((b - op(x)).norm() <= 10 * tol * bn) return x;
        k = -1;
        break;
      }
    }
    if (k == m) {
      Eigen::VectorXd g = Eigen::VectorXd::Zero(m + 1);
      g(0) = beta;
      Eigen::VectorXd y = H.colPivHouseholderQr().solve(g);
      x += V.leftCols(m) * y;
    }
  }
  throw InputError("expected cost: GMRES did not converge on (I - L) X = X0");
}

}  // namespace

RoundTripDistribution round_trip_distribution(const sim::NetworkOptions& net, double T, int max_samples) {
  sim::validate(net);
  if (net.loss > 0)
    throw InputError("analyze loop --delay: packet loss is not modelled by the jump-linear analysis (use --loss 0)");
  if (net.duplicate > 0)
    throw InputError("analyze loop --delay: duplication is not modelled by the jump-linear analysis");
  const double lo = 0.5 * net.rtt_min, hi = 0.5 * net.rtt_max;
  switch (net.model) {
    case sim::DelayModel::constant: return from_pieces({{lo, lo, 1}}, {{lo, lo, 1}}, T, max_samples, "constant");
    case sim::DelayModel::uniform:
      return from_pieces(
          {{lo, hi, 1}}, {{lo, hi, 1}}, T, max_samples,
          "exact: each direction uniform on half the RTT range, their sum's distribution in closed form");
    case sim::DelayModel::bursty: {
      const double pb = net.p_good_to_bad / (net.p_good_to_bad + net.p_bad_to_good);
      std::vector<Piece> dir = {{lo, hi, 1 - pb}, {hi, 0.5 * net.burst_max, pb}};
      return from_pieces(dir, dir, T, max_samples,
                         fmt::format("bursty as i.i.d. draws from the Gilbert-Elliott stationary mixture (bad with "
                                     "probability {:.4g} per direction); the burst correlation is not modelled",
                                     pb));
    }
    case sim::DelayModel::trace: {
      std::map<int, double> h;
      const std::size_t n = std::min(net.trace_forward.size(), net.trace_backward.size());
      if (n == 0) throw InputError("trace delay model without samples");
      for (std::size_t i = 0; i < n; ++i) {
        const double rtt = net.trace_forward[i] + net.trace_backward[i];
        const int d = std::max(0, static_cast<int>(std::ceil(rtt / T - 1e-9)));
        if (d > max_samples)
          throw InputError(fmt::format("trace round trip {} s is more than {} samples", rtt, max_samples));
        h[d] += 1.0 / static_cast<double>(n);
      }
      RoundTripDistribution r;
      r.method = fmt::format("histogram of the trace's {} (forward, backward) pairs, taken as i.i.d.", n);
      for (auto [d, p] : h) {
        r.d.push_back(d);
        r.p.push_back(p);
      }
      return r;
    }
  }
  throw InputError("unknown delay model");
}

JumpResult analyze_jump(const LoopModel& m, const RoundTripDistribution& dist, const JumpOptions& opt) {
  const Jump j = build(m, dist);
  JumpResult r;
  r.modes = j.modes;
  r.states = j.n;
  const double T = m.T();
  r.ms_spectral_radius = operator_radius(j, opt.tol);
  r.ms_stable = r.ms_spectral_radius < 1.0;
  r.decay_rate = -std::log(r.ms_spectral_radius) / (2 * T);
  r.method = fmt::format(
      "Markov jump-linear, {} modes of {} states; second-moment operator on {} blocks (one per previous round trip), "
      "matrix-free, "
      "Spectra Arnoldi for its spectral radius, GMRES for the cost and variances",
      j.modes.size(), j.n, j.blocks());
  if (!r.ms_stable) {
    r.cost = r.cost_error = r.cost_drive = std::numeric_limits<double>::quiet_NaN();
    r.variance_error = r.variance_drive = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  const long nn = static_cast<long>(j.n) * j.n;
  // The step's equilibrium, shared by every mode (the predictors' DC gain is 0).
  const double rr = opt.setpoint != 0 ? opt.setpoint : m.system().pi.setpoint;
  std::size_t best = 0;
  for (std::size_t i = 1; i < j.modes.size(); ++i)
    if (j.modes[i].pi > j.modes[best].pi) best = i;
  const Eigen::MatrixXd Ab(j.A[best]);
  const Eigen::VectorXd xss = (Eigen::MatrixXd::Identity(j.n, j.n) - Ab).fullPivLu().solve(j.B[best] * rr);
  for (std::size_t i = 0; i < j.modes.size(); ++i) {
    const double res = (j.A[i] * xss + j.B[i] * rr - xss).norm();
    if (!(res <= 1e-7 * (xss.norm() + std::abs(rr))))
      throw InputError(
          fmt::format("the set-point equilibrium differs between modes (residual {:.3g}): the predictor's "
                      "DC gain is not 0",
                      res));
  }
  // Cost: S = sum_k W(k) solves (I - L) S = W(0), W_b(0) = pi_b xi0 xi0^T, xi0 = -x_ss (from rest); the
  // expected e^2 of a step is sum over the terms (mode (a, b), from block b, weight p_a) of w Ce W_b Ce^T.
  Eigen::VectorXd X0(j.size());
  const Eigen::MatrixXd xx = xss * xss.transpose();
  for (long i = 0; i < j.blocks(); ++i)
    Eigen::Map<Eigen::MatrixXd>(X0.data() + i * nn, j.n, j.n) = j.pi[static_cast<std::size_t>(i)] * xx;
  int it = 0;
  const Eigen::VectorXd S = solve_i_minus_l(j, X0, opt.tol, it);
  r.solver_iterations = it;
  auto quad = [&](const Eigen::VectorXd& X, const std::vector<Eigen::RowVectorXd>& C) {
    double s = 0;
    for (const auto& t : j.terms) {
      Eigen::Map<const Eigen::MatrixXd> Xi(X.data() + static_cast<long>(t.from) * nn, j.n, j.n);
      const auto& c = C[static_cast<std::size_t>(t.mode)];
      s += t.w * (c * Xi * c.transpose())(0, 0);
    }
    return s;
  };
  r.cost_error = quad(S, j.Ce) * T;
  r.cost_drive = quad(S, j.Cu) * T;
  r.cost = r.cost_error + opt.rho * r.cost_drive;
  // Stationary variance under white measurement noise v (std opt.noise) on y_d: it enters the state as
  // -v through B of the step's mode, and the drive directly through -Du v.
  if (opt.noise > 0) {
    Eigen::VectorXd W = Eigen::VectorXd::Zero(j.size());
    const double s2 = opt.noise * opt.noise;
    for (const auto& t : j.terms) {
      Eigen::Map<Eigen::MatrixXd> Wj(W.data() + static_cast<long>(t.to) * nn, j.n, j.n);
      const auto m = static_cast<std::size_t>(t.mode);
      Wj += t.w * j.pi[static_cast<std::size_t>(t.from)] * s2 * j.B[m] * j.B[m].transpose();
    }
    int it2 = 0;
    const Eigen::VectorXd X = solve_i_minus_l(j, W, opt.tol, it2);
    r.solver_iterations += it2;
    double du2 = 0;
    for (const auto& t : j.terms) {
      const auto m = static_cast<std::size_t>(t.mode);
      du2 += t.w * j.pi[static_cast<std::size_t>(t.from)] * j.Du[m] * j.Du[m] * s2;
    }
    r.variance_error = quad(X, j.Ce);
    r.variance_drive = quad(X, j.Cu) + du2;
  }
  return r;
}

Eigen::MatrixXd dense_second_moment_operator(const LoopModel& m, const RoundTripDistribution& dist) {
  // The full Costa-Fragoso operator over every mode (not the reduced one analyze_jump iterates): an
  // independent form for the tests. Mode i = a K + b (asp/dsp) or a; next mode (a', a) or a', weight p_a'.
  const Jump j = build(m, dist);
  const long nn = static_cast<long>(j.n) * j.n;
  const long M = static_cast<long>(j.modes.size());
  const int K = static_cast<int>(dist.d.size());
  const bool pair = M == static_cast<long>(K) * K && K > 1;
  struct Edge {
    long from, to;
    double w;
  };
  std::vector<Edge> edges;
  if (pair) {
    for (int a = 0; a < K; ++a)
      for (int b = 0; b < K; ++b)
        for (int a2 = 0; a2 < K; ++a2) edges.push_back({a * K + b, a2 * K + a, dist.p[static_cast<std::size_t>(a2)]});
  } else {
    for (long a = 0; a < M; ++a)
      for (long a2 = 0; a2 < M; ++a2) edges.push_back({a, a2, dist.p[static_cast<std::size_t>(a2)]});
  }
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(M * nn, M * nn);
  for (const auto& e : edges) {
    const Eigen::MatrixXd A(j.A[static_cast<std::size_t>(e.from)]);
    // vec(A X A^T) = (A kron A) vec(X), column-major vec.
    for (long r1 = 0; r1 < j.n; ++r1)
      for (long c1 = 0; c1 < j.n; ++c1)
        D.block(e.to * nn + 0, e.from * nn + 0, nn, nn).block(r1 * j.n, c1 * j.n, j.n, j.n) += e.w * A(r1, c1) * A;
  }
  return D;
}

}  // namespace wncs::loop
