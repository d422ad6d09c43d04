// GCC 12 reports a false -Wuse-after-free inside Eigen's Memory.h when inlining Spectra's Hessenberg code
// (the same known false positive as lib/tds/src/sparse.cpp); silenced before Eigen is first included.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic ignored "-Wuse-after-free"
#endif
#include "wncs/loop/jump.hpp"

#include <fmt/format.h>

#include <Eigen/Sparse>
#include <Spectra/GenEigsSolver.h>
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

RoundTripDistribution from_pieces(const std::vector<Piece>& fwd, const std::vector<Piece>& bwd, double T, int max_samples,
                                  std::string method) {
  double top = 0;
  for (const auto& f : fwd)
    for (const auto& b : bwd) top = std::max(top, f.hi + b.hi);
  const int dmax = static_cast<int>(std::ceil(top / T - 1e-9));
  if (dmax > max_samples)
    throw InputError(fmt::format("the round trip reaches {} samples (> {}): too long for the jump-linear analysis", dmax, max_samples));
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

/// The second-moment operator of the Markov jump-linear system, matrix-free.
struct Jump {
  int n = 0;
  std::vector<Eigen::SparseMatrix<double>> A;
  std::vector<Eigen::VectorXd> B;
  std::vector<Eigen::RowVectorXd> Ce, Cu;
  std::vector<double> Du;
  struct Edge {
    int from, to;
    double w;
  };
  std::vector<Edge> edges;
  std::vector<JumpMode> modes;

  long size() const { return static_cast<long>(modes.size()) * n * n; }
  void apply(const double* x, double* y) const {
    const long nn = static_cast<long>(n) * n;
    std::fill(y, y + size(), 0.0);
    std::vector<Eigen::MatrixXd> Z(modes.size());
    for (std::size_t i = 0; i < modes.size(); ++i) {
      Eigen::Map<const Eigen::MatrixXd> X(x + static_cast<long>(i) * nn, n, n);
      Eigen::MatrixXd AX = A[i] * X;
      Z[i] = AX * A[i].transpose();
    }
    for (const auto& e : edges) {
      Eigen::Map<Eigen::MatrixXd> Y(y + static_cast<long>(e.to) * nn, n, n);
      Y += e.w * Z[static_cast<std::size_t>(e.from)];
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
    throw InputError(fmt::format("the jump-linear analysis needs {:.3g} second moments ({:.0f} modes x {} states^2; at "
                                 "most 2e6, about 0.5 GB): narrow the delay range or use a longer sampling period",
                                 size, modes, j.n));
  auto add = [&](int d, double tm, double pi) {
    const ClosedLoop cl = m.closed_loop(d, tm, lb);
    j.A.push_back(cl.A.sparseView());
    j.B.push_back(cl.B);
    j.Ce.push_back(cl.Ce);
    j.Cu.push_back(cl.Cu);
    j.Du.push_back(cl.Du);
    j.modes.push_back({d, m.options().predictor == Predictor::none ? 0.0 : m.effective_tm(tm), pi});
  };
  if (pair) {
    // mode (a, b): round trip d_a, t_m = d_b T (measured at the previous step); next mode (a', a).
    for (int a = 0; a < K; ++a)
      for (int b = 0; b < K; ++b) add(dist.d[a], dist.d[b] * m.T(), dist.p[a] * dist.p[b]);
    for (int a = 0; a < K; ++a)
      for (int b = 0; b < K; ++b)
        for (int a2 = 0; a2 < K; ++a2) j.edges.push_back({a * K + b, a2 * K + a, dist.p[a2]});
  } else {
    for (int a = 0; a < K; ++a) add(dist.d[a], 0.0, dist.p[a]);
    for (int a = 0; a < K; ++a)
      for (int a2 = 0; a2 < K; ++a2) j.edges.push_back({a, a2, dist.p[a2]});
  }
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
  if (N <= 4) {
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
  const Eigen::Index nev = std::min<Eigen::Index>(3, N - 2);
  const Eigen::Index ncv = std::min<Eigen::Index>(N, std::max<Eigen::Index>(2 * nev + 1, 30));
  Spectra::GenEigsSolver<SpectraOp> eigs(op, nev, ncv);
  // Start from the identity in every mode (a positive second moment: the Perron vector's cone).
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(N);
  const long nn = static_cast<long>(j.n) * j.n;
  for (std::size_t i = 0; i < j.modes.size(); ++i)
    for (int k = 0; k < j.n; ++k) v0(static_cast<long>(i) * nn + k * j.n + k) = 1.0;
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
  if (net.loss > 0) throw InputError("analyze loop --delay: packet loss is not modelled by the jump-linear analysis (use --loss 0)");
  if (net.duplicate > 0) throw InputError("analyze loop --delay: duplication is not modelled by the jump-linear analysis");
  const double lo = 0.5 * net.rtt_min, hi = 0.5 * net.rtt_max;
  switch (net.model) {
    case sim::DelayModel::constant:
      return from_pieces({{lo, lo, 1}}, {{lo, lo, 1}}, T, max_samples, "constant");
    case sim::DelayModel::uniform:
      return from_pieces({{lo, hi, 1}}, {{lo, hi, 1}}, T, max_samples,
                         "exact: each direction uniform on half the RTT range, their sum's distribution in closed form");
    case sim::DelayModel::bursty: {
      const double pb = net.p_good_to_bad / (net.p_good_to_bad + net.p_bad_to_good);
      std::vector<Piece> dir = {{lo, hi, 1 - pb}, {hi, 0.5 * net.burst_max, pb}};
      return from_pieces(dir, dir, T, max_samples,
                         fmt::format("bursty as i.i.d. draws from the Gilbert-Elliott stationary mixture (bad with "
                                     "probability {:.4g} per direction); the burst correlation is not modelled", pb));
    }
    case sim::DelayModel::trace: {
      std::map<int, double> h;
      const std::size_t n = std::min(net.trace_forward.size(), net.trace_backward.size());
      if (n == 0) throw InputError("trace delay model without samples");
      for (std::size_t i = 0; i < n; ++i) {
        const double rtt = net.trace_forward[i] + net.trace_backward[i];
        const int d = std::max(0, static_cast<int>(std::ceil(rtt / T - 1e-9)));
        if (d > max_samples) throw InputError(fmt::format("trace round trip {} s is more than {} samples", rtt, max_samples));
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
  r.method = fmt::format("Markov jump-linear, {} modes of {} states; second-moment operator matrix-free (sparse A_i), "
                         "Spectra Arnoldi for its spectral radius, GMRES for the cost and variances",
                         j.modes.size(), j.n);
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
      throw InputError(fmt::format("the set-point equilibrium differs between modes (residual {:.3g}): the predictor's "
                                   "DC gain is not 0",
                                   res));
  }
  // Cost: S = sum_k X(k) solves (I - L) S = X(0), X_i(0) = pi_i xi0 xi0^T, xi0 = -x_ss (from rest).
  Eigen::VectorXd X0(j.size());
  const Eigen::MatrixXd xx = xss * xss.transpose();
  for (std::size_t i = 0; i < j.modes.size(); ++i)
    Eigen::Map<Eigen::MatrixXd>(X0.data() + static_cast<long>(i) * nn, j.n, j.n) = j.modes[i].pi * xx;
  int it = 0;
  const Eigen::VectorXd S = solve_i_minus_l(j, X0, opt.tol, it);
  r.solver_iterations = it;
  double je = 0, ju = 0;
  for (std::size_t i = 0; i < j.modes.size(); ++i) {
    Eigen::Map<const Eigen::MatrixXd> Si(S.data() + static_cast<long>(i) * nn, j.n, j.n);
    je += (j.Ce[i] * Si * j.Ce[i].transpose())(0, 0);
    ju += (j.Cu[i] * Si * j.Cu[i].transpose())(0, 0);
  }
  r.cost_error = je * T;
  r.cost_drive = ju * T;
  r.cost = r.cost_error + opt.rho * r.cost_drive;
  // Stationary variance under white measurement noise v (std opt.noise) on y_d: it enters the state as
  // -v through B_i, and the drive directly through -Du v.
  if (opt.noise > 0) {
    Eigen::VectorXd W = Eigen::VectorXd::Zero(j.size());
    const double s2 = opt.noise * opt.noise;
    for (const auto& e : j.edges) {
      Eigen::Map<Eigen::MatrixXd> Wj(W.data() + static_cast<long>(e.to) * nn, j.n, j.n);
      const auto fi = static_cast<std::size_t>(e.from);
      Wj += e.w * j.modes[fi].pi * s2 * j.B[fi] * j.B[fi].transpose();
    }
    int it2 = 0;
    const Eigen::VectorXd X = solve_i_minus_l(j, W, opt.tol, it2);
    r.solver_iterations += it2;
    double ve = 0, vu = 0;
    for (std::size_t i = 0; i < j.modes.size(); ++i) {
      Eigen::Map<const Eigen::MatrixXd> Xi(X.data() + static_cast<long>(i) * nn, j.n, j.n);
      ve += (j.Ce[i] * Xi * j.Ce[i].transpose())(0, 0);
      vu += (j.Cu[i] * Xi * j.Cu[i].transpose())(0, 0) + j.modes[i].pi * j.Du[i] * j.Du[i] * s2;
    }
    r.variance_error = ve;
    r.variance_drive = vu;
  }
  return r;
}

Eigen::MatrixXd dense_second_moment_operator(const LoopModel& m, const RoundTripDistribution& dist) {
  const Jump j = build(m, dist);
  const long nn = static_cast<long>(j.n) * j.n;
  const long M = static_cast<long>(j.modes.size());
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(M * nn, M * nn);
  for (const auto& e : j.edges) {
    const Eigen::MatrixXd A(j.A[static_cast<std::size_t>(e.from)]);
    // vec(A X A^T) = (A kron A) vec(X), column-major vec.
    for (long r1 = 0; r1 < j.n; ++r1)
      for (long c1 = 0; c1 < j.n; ++c1)
        D.block(e.to * nn + 0, e.from * nn + 0, nn, nn).block(r1 * j.n, c1 * j.n, j.n, j.n) += e.w * A(r1, c1) * A;
  }
  return D;
}

}  // namespace wncs::loop
