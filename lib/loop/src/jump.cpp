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
  const double samples = std::ceil(top / T - 1e-9);  // compared as a double: a huge delay must not overflow the int
  if (!(samples <= max_samples))
    throw InputError(fmt::format("the round trip reaches {:.4g} samples (> {}): too long for the jump-linear analysis",
                                 samples, max_samples));
  const int dmax = static_cast<int>(samples);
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

/// The start-up wait, P(D0 = k): D0 the plant tick from which the first drive is applied. The plant sends a
/// sample at every j T, each arrival makes the controller send a drive at once, and the plant applies the
/// first drive to arrive: D0 = min_j (j + d_j), d_j the i.i.d. round trip of sample j's answer, so
/// P(D0 > k) = prod_{i=0..k} P(d > i) (the first j + d_j > k for every j <= k).
/// With a Markov channel the round trip of sample j depends on the state s_j of message j (the channels start in
/// their `init` state, lib/sim's good one, and move by P per message), and given the states the round trips are
/// independent: P(D0 > k) = init^T prod_{j=0..k} (P diag_s P(d > k - j | s)) 1, the hidden chain's forward
/// recursion (the correlation of the first round trips included). message_law(j) = init^T P^(j+1) q.
std::vector<double> message_law(const RoundTripDistribution& r, int j) {
  if (!r.markov()) return r.p;
  Eigen::RowVectorXd s = r.channel.init.transpose();
  for (int i = 0; i <= j; ++i) s = s * r.channel.P;
  const Eigen::RowVectorXd p = s * r.channel.q;
  return std::vector<double>(p.data(), p.data() + p.size());
}

std::vector<double> start_wait(const RoundTripDistribution& r) {
  std::vector<double> w;
  double none = 1.0;  // P(D0 > k - 1)
  for (int k = 0; none > 1e-15; ++k) {
    double after = 1;  // P(D0 > k) = P(j + d_j > k for every j <= k)
    if (!r.markov()) {
      for (int j = 0; j <= k; ++j) {
        double gt = 0;  // P(d > k - j)
        for (std::size_t i = 0; i < r.d.size(); ++i)
          if (r.d[i] > k - j) gt += r.p[i];
        after *= gt;
      }
    } else {
      const auto& ch = r.channel;
      Eigen::RowVectorXd f = ch.init.transpose();
      for (int j = 0; j <= k; ++j) {
        f = f * ch.P;  // message j's state
        for (long s = 0; s < ch.q.rows(); ++s) {
          double gt = 0;  // P(d > k - j | s)
          for (std::size_t i = 0; i < r.d.size(); ++i)
            if (r.d[i] > k - j) gt += ch.q(s, static_cast<long>(i));
          f(s) *= gt;
        }
      }
      after = f.sum();
    }
    w.push_back(none - after);
    none = after;
  }
  return w;
}

/// The start-up ramp's clock: ramp[c] = t_c - t_0, the time of the controller's step c after its first, in
/// the fluid approximation of the arrivals: the samples sent at j T (j >= 0) with i.i.d. backward delays
/// (pieces `bwd`) have arrived Lambda(t) = sum_j F_b(t - j T) times by t on average, and step c is the
/// (c + 1)-th arrival, Lambda(t_c) = c + 1 (bisection). While the arrivals thicken (t below the largest
/// backward delay) the steps come slower than one per T, so the estimator's vacant-sampling ramp, which
/// counts ticks, is ahead of the step count: ramp[c] - c T tends to E[b] - t_0 + T / 2.
std::vector<double> fluid_ramp(const std::vector<Piece>& bwd, double T, int steps) {
  auto Fb = [&](double x) {
    double v = 0;
    for (const auto& b : bwd)
      v += b.w *
           (b.hi - b.lo <= 1e-15 ? (x >= b.lo - 1e-12 ? 1.0 : 0.0) : std::clamp((x - b.lo) / (b.hi - b.lo), 0.0, 1.0));
    return v;
  };
  auto Lambda = [&](double t) {
    double v = 0;
    for (int j = 0; j * T <= t + 1e-12; ++j) v += Fb(t - j * T);
    return v;
  };
  double bmax = 0;
  for (const auto& b : bwd) bmax = std::max(bmax, b.hi);
  std::vector<double> t;
  double lo = 0;
  for (int c = 0; c < steps; ++c) {
    double a = lo, b = bmax + (c + 2) * T;
    for (int it = 0; it < 100 && b - a > 1e-12 * (1 + b); ++it) {
      const double mid = 0.5 * (a + b);
      (Lambda(mid) >= c + 1 ? b : a) = mid;
    }
    t.push_back(b);
    lo = b;
  }
  std::vector<double> r;
  for (double v : t) r.push_back(v - t.front());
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
  /// States at rest in every mode (ClosedLoop::at_rest of all modes, with no input from the other states: a
  /// tau filter with a zero numerator whenever t_m is 0 in every mode, csp at t_m = 0 or asp with every round
  /// trip 0). They start at zero (the runtime's reset_filter) and stay there, so the spectral radius is that of
  /// the operator on the second moments with zero rows and columns there (an invariant subspace).
  std::vector<long> rest;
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
    // The destination classes: block a receives sum_b w_ba F_b W_b F_b^T; blocks whose weight vectors
    // (w_ba over b) are proportional, w_ba = p_a c_bk, share Q_k = sum_b c_bk F_b W_b F_b^T (i.i.d.: one class,
    // w_ba = p_a; the channel's Markov chain: one per channel state s', w = P_ss' q_s'a).
    const long nb = blocks();
    std::vector<Eigen::VectorXd> v(static_cast<std::size_t>(nb), Eigen::VectorXd::Zero(nb));
    for (const auto& t : terms) v[static_cast<std::size_t>(t.to)](t.from) += t.w;
    dest_class.assign(static_cast<std::size_t>(nb), -1);
    dest_scale.assign(static_cast<std::size_t>(nb), 0.0);
    class_src.clear();
    for (long a = 0; a < nb; ++a) {
      const auto& va = v[static_cast<std::size_t>(a)];
      const double top = va.cwiseAbs().maxCoeff();
      if (!(top > 0)) continue;  // no term into this block
      std::size_t k = 0;
      for (; k < class_src.size(); ++k) {
        const auto& c = class_src[k];
        const double sc = va.dot(c) / c.squaredNorm();
        if ((va - sc * c).cwiseAbs().maxCoeff() <= 1e-13 * top) {
          dest_scale[static_cast<std::size_t>(a)] = sc;
          break;
        }
      }
      if (k == class_src.size()) {  // a new class, scaled to a largest entry of 1 (i.i.d.: c_b = 1, p_a as is)
        class_src.push_back(va / top);
        dest_scale[static_cast<std::size_t>(a)] = top;
      }
      dest_class[static_cast<std::size_t>(a)] = static_cast<int>(k);
    }
    groups = std::move(gs);
  }
  std::vector<int> dest_class;             // per block: its class k (-1: no term into it)
  std::vector<double> dest_scale;          // per block: p_a
  std::vector<Eigen::VectorXd> class_src;  // per class: c_bk over the source blocks b
  long classes() const { return static_cast<long>(class_src.size()); }

  /// `rest`: the states at rest in every mode's ClosedLoop::at_rest that no mode drives from outside the set
  /// (A_m(i, j) = 0 for j outside, B_m(i) = 0, not the state y_d reads), found as a fixed point.
  void find_rest(const std::vector<std::vector<long>>& sets, const std::vector<long>& yd) {
    rest.clear();
    if (sets.empty()) return;
    std::vector<long> r = sets.front();
    for (const auto& s : sets) {
      std::vector<long> keep;
      for (long i : r)
        if (std::find(s.begin(), s.end(), i) != s.end()) keep.push_back(i);
      r = keep;
    }
    for (bool changed = true; changed && !r.empty();) {
      changed = false;
      auto in = [&](long i) { return std::find(r.begin(), r.end(), i) != r.end(); };
      for (std::size_t k = 0; k < r.size() && !changed; ++k) {
        const long i = r[k];
        for (std::size_t mi = 0; mi < A.size() && !changed; ++mi) {
          bool driven = B[mi](i) != 0.0 || yd[mi] == i;
          for (long c = 0; c < A[mi].outerSize() && !driven; ++c)
            for (Eigen::SparseMatrix<double>::InnerIterator it(A[mi], c); it; ++it)
              if (it.row() == i && it.value() != 0.0 && !in(it.col())) driven = true;
          if (driven) {
            r.erase(r.begin() + static_cast<long>(k));
            changed = true;
          }
        }
      }
    }
    rest = r;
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
    std::vector<Eigen::MatrixXd> Qsum(class_src.size(), Eigen::MatrixXd::Zero(n, n));
    for (const auto& g : groups) {
      Eigen::Map<const Eigen::MatrixXd> X(x + static_cast<long>(g.from) * nn, n, n);
      H.noalias() = g.F * X;                            // F W
      Q.noalias() = (g.F * H.transpose()).transpose();  // F W F^T (W symmetric)
      for (std::size_t k = 0; k < class_src.size(); ++k)
        if (class_src[k](g.from) != 0.0) Qsum[k] += class_src[k](g.from) * Q;  // block a gets p_a Q_k(a)
      for (const auto& mb : g.members) {
        Eigen::Map<Eigen::MatrixXd> Y(y + static_cast<long>(mb.to) * nn, n, n);
        const auto& b = B[static_cast<std::size_t>(mb.mode)];
        u.noalias() = X(mb.c, mb.c) * b - H.col(mb.c);
        Y.noalias() += (mb.w * u) * b.transpose();
        Y.noalias() -= (mb.w * b) * H.col(mb.c).transpose();
      }
    }
    for (long a = 0; a < blocks(); ++a)
      if (const int k = dest_class[static_cast<std::size_t>(a)]; k >= 0)
        Eigen::Map<Eigen::MatrixXd>(y + a * nn, n, n) +=
            dest_scale[static_cast<std::size_t>(a)] * Qsum[static_cast<std::size_t>(k)];
  }
  mutable Eigen::VectorXd sym_;  // the symmetrised input

  /// The operator on its range (grouped, several blocks). With A_m = F_b - B_m e_c^T and the weights of the
  /// terms into block a w_ba = p_a c_bk (k = its class, group()), L(W)_a = p_a Q_k + sum_m w (W_cc B_m B_m^T -
  /// h B_m^T - B_m h^T), Q_k = sum_b c_bk F_b W_b F_b^T, h = F_b W_b e_c (i.i.d.: one class, c_b = 1; the
  /// channel's Markov chain: one per channel state). Below, with one class: Q, p_a Q, n^2 unknowns for Q. With B_m = U
  /// beta_m (U an orthonormal basis of the span of the B_m, r columns: 1 for dsp, whose t_m only moves the delay line's
  /// tap), L = G o H: H(W) = (Q, per block a: G_a = sum_m w h beta_m^T (n x r), Gamma_a = sum_m w W_cc beta_m beta_m^T
  /// (r x r)), G(z)_a = p_a Q + U Gamma_a U^T - G_a U^T - U G_a^T. H o G has the nonzero spectrum of L (with
  /// multiplicities) on n^2 + blocks (n r + r^2) unknowns instead of blocks n^2 (dsp with a 1 s line: 8,614 instead of
  /// 103,544), so the Krylov vectors of Arnoldi and GMRES are that much shorter; the operator's own work is the same F
  /// W F^T per block. (I - L) S = X0 becomes S = X0 + G(z), (I - H G) z = H(X0).
  long rank = 0;                      // r; 0: no reduced form (apply on the blocks)
  Eigen::MatrixXd U;                  // n x r
  std::vector<Eigen::VectorXd> beta;  // per mode: B_m = U beta_m
  long reduced_size() const { return classes() * n * n + blocks() * (n * rank + rank * rank); }

  /// Set up the reduced form when the grouped path holds with several blocks and it is smaller.
  void reduce_setup() {
    if (groups.empty() || blocks() < 2) return;
    Eigen::MatrixXd Bs(n, static_cast<long>(B.size()));
    for (std::size_t m = 0; m < B.size(); ++m) Bs.col(static_cast<long>(m)) = B[m];
    const double scale = std::max(1.0, Bs.cwiseAbs().maxCoeff());
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(Bs, Eigen::ComputeThinU);
    long r = 0;
    while (r < svd.singularValues().size() && svd.singularValues()(r) > 1e-12 * scale * std::sqrt(Bs.cols())) ++r;
    if (r == 0) r = 1;
    const Eigen::MatrixXd Ur = svd.matrixU().leftCols(r);
    std::vector<Eigen::VectorXd> bt;
    for (const auto& b : B) {
      bt.push_back(Ur.transpose() * b);
      if (!((Ur * bt.back() - b).cwiseAbs().maxCoeff() <= 1e-13 * scale)) return;  // not in the span: blocks
    }
    rank = r;
    if (reduced_size() >= size()) {
      rank = 0;  // no gain
      return;
    }
    U = Ur;
    beta = std::move(bt);
  }

  /// W_b = G(z)_b (symmetric n x n); Q is z's symmetrised first part.
  void lift_block(const std::vector<Eigen::MatrixXd>& Qs, const double* z, long b, Eigen::MatrixXd& W) const {
    const long nn = classes() * n * n, per = n * rank + rank * rank;
    Eigen::Map<const Eigen::MatrixXd> Ga(z + nn + b * per, n, rank), Gm(z + nn + b * per + n * rank, rank, rank);
    // U Gamma U^T - G U^T - U G^T = -(M U^T + U M^T) with M = G - U Gamma / 2 (Gamma symmetric): one pass
    // over W, 2 r column axpys per column.
    const Eigen::MatrixXd M = Ga - U * (0.25 * (Gm + Gm.transpose()));
    const int cls = dest_class[static_cast<std::size_t>(b)];
    const double p = dest_scale[static_cast<std::size_t>(b)];
    for (long j = 0; j < n; ++j) {
      auto w = W.col(j);
      if (cls >= 0)
        w = p * Qs[static_cast<std::size_t>(cls)].col(j);
      else
        w.setZero();
      for (long k = 0; k < rank; ++k) w -= U(j, k) * M.col(k) + M(j, k) * U.col(k);
    }
  }
  /// x = G(z) on the blocks.
  /// z's first parts, the Q_k, symmetrised.
  std::vector<Eigen::MatrixXd> class_q(const double* z) const {
    std::vector<Eigen::MatrixXd> Qs;
    for (long k = 0; k < classes(); ++k) {
      Eigen::Map<const Eigen::MatrixXd> Qz(z + k * n * n, n, n);
      Qs.push_back(0.5 * (Qz + Qz.transpose()));
    }
    return Qs;
  }
  void lift(const double* z, double* x) const {
    const long nn = static_cast<long>(n) * n;
    const auto Q = class_q(z);
    Eigen::MatrixXd W(n, n);
    for (long b = 0; b < blocks(); ++b) {
      lift_block(Q, z, b, W);
      Eigen::Map<Eigen::MatrixXd>(x + b * nn, n, n) = W;
    }
  }
  /// z = H(W), W_b given by `block(b, W)` (symmetric).
  template <class Block>
  void compress(Block&& block, double* z) const {
    const long nn = classes() * n * n, per = n * rank + rank * rank;
    std::fill(z, z + reduced_size(), 0.0);
    Eigen::MatrixXd W(n, n), H(n, n), Ht(n, n), FWF(n, n);
    for (const auto& g : groups) {
      block(static_cast<long>(g.from), W);
      // Dense times the transposed row-major F: column axpys over contiguous columns (F times a column-major
      // dense matrix would walk its rows).
      Ht.noalias() = W * g.F.transpose();   // W F^T = (F W)^T
      H = Ht.transpose();                   // F W
      FWF.noalias() = H * g.F.transpose();  // F W F^T
      for (long k = 0; k < classes(); ++k)
        if (const double c = class_src[static_cast<std::size_t>(k)](g.from); c != 0.0)
          Eigen::Map<Eigen::MatrixXd>(z + k * n * n, n, n) += c * FWF;
      for (const auto& mb : g.members) {
        Eigen::Map<Eigen::MatrixXd> Ga(z + nn + static_cast<long>(mb.to) * per, n, rank);
        Eigen::Map<Eigen::MatrixXd> Gm(z + nn + static_cast<long>(mb.to) * per + n * rank, rank, rank);
        const auto& bt = beta[static_cast<std::size_t>(mb.mode)];
        Ga.noalias() += (mb.w * H.col(mb.c)) * bt.transpose();
        Gm.noalias() += (mb.w * W(mb.c, mb.c)) * bt * bt.transpose();
      }
    }
  }
  /// z = H(x), x on the blocks (symmetrised).
  void compress_blocks(const double* x, double* z) const {
    const long nn = static_cast<long>(n) * n;
    compress(
        [&](long b, Eigen::MatrixXd& W) {
          Eigen::Map<const Eigen::MatrixXd> X(x + b * nn, n, n);
          W = 0.5 * (X + X.transpose());
        },
        z);
  }
  /// z_out = H(G(z)).
  void apply_reduced(const double* z, double* z_out) const {
    const auto Q = class_q(z);
    compress([&](long b, Eigen::MatrixXd& W) { lift_block(Q, z, b, W); }, z_out);
  }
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
  // Bound on the work: the second moments are modes x n^2 doubles and the Arnoldi iteration
  // keeps about 30 such vectors; uniform:3:13 (a few hundred samples) used to run out of memory.
  const int S = dist.markov() ? static_cast<int>(dist.channel.P.rows()) : 1;
  if (dist.markov() && (dist.channel.P.cols() != S || dist.channel.q.rows() != S || dist.channel.q.cols() != K ||
                        dist.channel.pi.size() != S))
    throw InputError("round-trip distribution: the channel's matrices do not match its states and round trips");
  // The unknowns are the blocks' second moments (one block per previous round trip for asp/dsp, per channel
  // state for the bursty chain), not one per mode.
  const double blocks = static_cast<double>(pair ? K : 1) * S;
  const double size = blocks * j.n * j.n;
  if (size > 2e6)
    throw InputError(
        fmt::format("the jump-linear analysis needs {:.3g} second moments ({:.0f} blocks x {} states^2; at "
                    "most 2e6, about 0.5 GB): narrow the delay range or use a longer sampling period",
                    size, blocks, j.n));
  std::vector<long> yd;
  std::vector<std::vector<long>> rest_sets;
  auto add = [&](int d, double tm, double pi) {
    const ClosedLoop cl = m.closed_loop(d, tm, lb);
    rest_sets.push_back(cl.at_rest);
    j.A.push_back(cl.A.sparseView());
    j.B.push_back(cl.B);
    j.Ce.push_back(cl.Ce);
    j.Cu.push_back(cl.Cu);
    j.Du.push_back(cl.Du);
    j.modes.push_back({d, m.options().predictor == Predictor::none ? 0.0 : m.effective_tm(tm), pi});
    yd.push_back(cl.yd_state);
  };
  if (dist.markov()) {
    // The channel's Markov chain (Costa-Fragoso with the transition matrix P(s -> s') q(s', a)): the full mode is
    // (s_k, d_k, d_{k-1}) (asp/dsp) or (s_k, d_k); d_k depends on the past only through s_k, so the second
    // moments reduce to the blocks W_(s, b) = E[x x^T 1{s_{k-1} = s, d_{k-1} = b}] (or W_s), one per previous
    // channel state (and round trip): W'_(s', a) = sum_(s, b) P_ss' q_s'a A_ab W_(s, b) A_ab^T. With equal rows
    // of P this is the i.i.d. operator on S times the blocks (same nonzero spectrum). The matrices are the
    // i.i.d. case's (one per (d_k, t_m)); pi of a mode: its stationary probability.
    const auto& ch = dist.channel;
    const int KB = pair ? K : 1;
    for (int a = 0; a < K; ++a)
      for (int b = 0; b < KB; ++b) {
        double pm = 0;  // P(d_k = a, d_{k-1} = b) in the stationary chain
        for (int s0 = 0; s0 < S; ++s0)
          for (int s1 = 0; s1 < S; ++s1) pm += ch.pi(s0) * (pair ? ch.q(s0, b) : 1.0) * ch.P(s0, s1) * ch.q(s1, a);
        add(dist.d[a], pair ? dist.d[b] * m.T() : 0.0, pm);
      }
    for (int s0 = 0; s0 < S; ++s0)
      for (int b = 0; b < KB; ++b)
        for (int s1 = 0; s1 < S; ++s1)
          for (int a = 0; a < K; ++a) {
            const double w = ch.P(s0, s1) * ch.q(s1, a);
            if (w > 0) j.terms.push_back({s0 * KB + b, s1 * KB + a * (pair ? 1 : 0), w, a * KB + b});
          }
    for (int s0 = 0; s0 < S; ++s0)
      for (int b = 0; b < KB; ++b) j.pi.push_back(ch.pi(s0) * (pair ? ch.q(s0, b) : 1.0));
    j.index_rows();
    j.group(yd);  // the destination classes: one per channel state s' (w = P_ss' q_s'a)
    j.reduce_setup();
    j.find_rest(rest_sets, yd);
    return j;
  }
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
  j.reduce_setup();
  j.find_rest(rest_sets, yd);
  return j;
}

/// Spectra's operator concept around Jump::apply, or Jump::apply_reduced on the operator's range.
struct SpectraOp {
  using Scalar = double;
  const Jump* j;
  Eigen::Index rows() const { return j->rank > 0 ? j->reduced_size() : j->size(); }
  Eigen::Index cols() const { return rows(); }
  void perform_op(const double* x, double* y) const {
    if (j->rank > 0)
      j->apply_reduced(x, y);
    else
      j->apply(x, y);
  }
};

/// The operator on the second moments whose rows and columns of the at-rest states (Jump::rest) are zero: the
/// invariant subspace the loop moves in. Arnoldi on the full operator would leave it (a Krylov space that closes
/// early is refilled with random vectors) and find the at-rest recursion's own poles.
struct RestOp {
  using Scalar = double;
  const Jump* j;
  std::vector<long> idx;  // positions in the block vector of the entries kept
  mutable Eigen::VectorXd x, y;
  explicit RestOp(const Jump& jj) : j(&jj), x(Eigen::VectorXd::Zero(jj.size())), y(jj.size()) {
    std::vector<int> moving;
    for (int k = 0; k < jj.n; ++k)
      if (std::find(jj.rest.begin(), jj.rest.end(), k) == jj.rest.end()) moving.push_back(k);
    const long nn = static_cast<long>(jj.n) * jj.n;
    for (long b = 0; b < jj.blocks(); ++b)
      for (int c : moving)
        for (int r : moving) idx.push_back(b * nn + static_cast<long>(c) * jj.n + r);
  }
  Eigen::Index rows() const { return static_cast<Eigen::Index>(idx.size()); }
  Eigen::Index cols() const { return rows(); }
  void perform_op(const double* in, double* out) const {
    for (std::size_t i = 0; i < idx.size(); ++i) x(idx[i]) = in[i];
    j->apply(x.data(), y.data());
    for (std::size_t i = 0; i < idx.size(); ++i) out[i] = y(idx[i]);
  }
};

/// The spectral radius of a small operator from its dense matrix (N applications to the unit vectors).
template <class Op>
double dense_radius(const Op& op, long N) {
  Eigen::MatrixXd D(N, N);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(N), y(N);
  for (long c = 0; c < N; ++c) {
    e.setZero();
    e(c) = 1;
    op.perform_op(e.data(), y.data());
    D.col(c) = y;
  }
  return D.eigenvalues().cwiseAbs().maxCoeff();
}

double rest_radius(const Jump& j, double tol) {
  RestOp op(j);
  const long N = op.rows();
  if (N <= 600) {  // small (one block): the dense restricted operator's eigenvalues
    return dense_radius(op, N);
  }
  Spectra::GenEigsSolver<RestOp> eigs(op, 1, std::min<Eigen::Index>(N, 40));
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(N);
  const long per = N / j.blocks(), m = static_cast<long>(std::lround(std::sqrt(static_cast<double>(per))));
  for (long b = 0; b < j.blocks(); ++b)
    for (long k = 0; k < m; ++k) v0(b * per + k * m + k) = j.pi[static_cast<std::size_t>(b)];
  eigs.init(v0.data());
  eigs.compute(Spectra::SortRule::LargestMagn, 2000, tol);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw InputError("mean-square spectral radius: the Arnoldi iteration did not converge");
  return eigs.eigenvalues().cwiseAbs().maxCoeff();
}

double operator_radius(const Jump& j, double tol) {
  if (!j.rest.empty()) return rest_radius(j, tol);
  SpectraOp op{&j};
  const long N = op.rows();
  if (N <= 40) {
    return dense_radius(op, N);
  }
  // nev = 1: the spectral radius of this positive (cone-preserving) operator is itself an eigenvalue (Krein-Rutman);
  // asking for more (3) cost three times the applications on fig12 (close moduli, 0.9647 and 0.9619), 40 vectors the
  // fewest.
  const Eigen::Index nev = 1;
  const Eigen::Index ncv = std::min<Eigen::Index>(N, 40);
  Spectra::GenEigsSolver<SpectraOp> eigs(op, nev, ncv);
  // Start from the identity in every block, weighted by its probability (inside the cone of positive
  // second moments, so with a component along the Perron eigenvector); on the range, its image H(v0).
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(j.size());
  const long nn = static_cast<long>(j.n) * j.n;
  for (long i = 0; i < j.blocks(); ++i)
    for (int k = 0; k < j.n; ++k) v0(i * nn + k * j.n + k) = j.pi[static_cast<std::size_t>(i)];
  if (j.rank > 0) {
    Eigen::VectorXd z0(N);
    j.compress_blocks(v0.data(), z0.data());
    v0 = z0;
  }
  eigs.init(v0.data());
  eigs.compute(Spectra::SortRule::LargestMagn, 2000, tol);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw InputError("mean-square spectral radius: the Arnoldi iteration did not converge");
  return eigs.eigenvalues().cwiseAbs().maxCoeff();
}

/// Solve (I - L) x = b by restarted GMRES (restart 80), matrix-free: classical Gram-Schmidt done twice
/// (two matrix-vector products per pass instead of k dot products and axpys: as accurate as the modified
/// one, and one sweep over the basis per pass), the basis allocated once.
Eigen::VectorXd gmres_i_minus_l(const SpectraOp& L, const Eigen::VectorXd& b, double tol, int& iterations) {
  const long N = L.rows();
  const int m = static_cast<int>(std::min<long>(80, N));
  Eigen::VectorXd x = b, tmp(N), w(N), h(m + 1);
  auto residual = [&](const Eigen::VectorXd& v) {  // b - (I - L) v
    L.perform_op(v.data(), tmp.data());
    return Eigen::VectorXd(b - v + tmp);
  };
  const double bn = b.norm();
  if (bn == 0) return Eigen::VectorXd::Zero(N);
  Eigen::MatrixXd V(N, m + 1), H(m + 1, m);
  for (int restart = 0; restart < 200; ++restart) {
    Eigen::VectorXd r = residual(x);
    double beta = r.norm();
    if (beta <= tol * bn) return x;
    H.setZero();
    V.col(0) = r / beta;
    int k = 0;
    for (; k < m; ++k) {
      L.perform_op(V.col(k).data(), tmp.data());
      w = V.col(k) - tmp;
      ++iterations;
      auto Vk = V.leftCols(k + 1);
      auto hk = h.head(k + 1);
      hk.noalias() = Vk.transpose() * w;
      w.noalias() -= Vk * hk;
      H.col(k).head(k + 1) = hk;
      hk.noalias() = Vk.transpose() * w;
      w.noalias() -= Vk * hk;
      H.col(k).head(k + 1) += hk;
      H(k + 1, k) = w.norm();
      if (H(k + 1, k) > 1e-300) V.col(k + 1) = w / H(k + 1, k);
      // Residual of the least-squares problem so far.
      Eigen::VectorXd g = Eigen::VectorXd::Zero(k + 2);
      g(0) = beta;
      Eigen::VectorXd y = H.topLeftCorner(k + 2, k + 1).colPivHouseholderQr().solve(g);
      const double res = (g - H.topLeftCorner(k + 2, k + 1) * y).norm();
      if (res <= tol * bn || H(k + 1, k) <= 1e-300) {
        x += V.leftCols(k + 1) * y;
        if (residual(x).norm() <= 10 * tol * bn) return x;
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

/// Solve (I - L) X = b on the blocks; with the reduced form X = b + G(z), (I - H G) z = H(b).
Eigen::VectorXd solve_i_minus_l(const Jump& j, const Eigen::VectorXd& b, double tol, int& iterations) {
  iterations = 0;
  const SpectraOp op{&j};
  if (j.rank == 0) return gmres_i_minus_l(op, b, tol, iterations);
  Eigen::VectorXd hb(op.rows());
  j.compress_blocks(b.data(), hb.data());
  const Eigen::VectorXd z = gmres_i_minus_l(op, hb, tol, iterations);
  Eigen::VectorXd X(j.size());
  j.lift(z.data(), X.data());
  return X + b;
}

/// The firmware's start (JumpOptions::startup). After the wait D0 (no drive, x = 0), controller step c of the
/// ramp runs with t_m = tm_initial + c T (Table 1's initial value, then the vacant-sampling rule of section 3.1:
/// no drive answered yet) for d_k i.i.d., until the first measured round trip R (distributed as d): after
/// step R - 1 the loop enters the stationary chain's block of d = R (the next step's t_m = R T). none and csp
/// do not depend on t_m: no ramp, the run starts in the single block.
struct Ramp {
  std::vector<double> wait{1.0};  // P(D0 = k)
  struct Step {
    std::vector<Eigen::SparseMatrix<double>> A;  // per round trip a
    std::vector<Eigen::RowVectorXd> Cu;
    std::vector<double> p;  // P(d = d[a]) at this step (the channel's law at message c; i.i.d.: dist.p)
    double leave = 0;       // P(R = c + 1 | R > c)
    /// The blocks of d = c + 1 and the share of each (one block, or one per channel state with P(s | d) of the
    /// stationary chain); empty: none.
    std::vector<std::pair<long, double>> to;
  };
  std::vector<Step> steps;
  std::vector<double> enter;  // initial mass of each block (the rest, 1 - sum, starts the ramp)
  /// The plant's holds of the first drive: P(H = h) extra ticks with the first drive and no controller step
  /// after step 0 (the steps come slower than one per T while the arrivals thicken: H has the mean
  /// lim_c (ramp[c] - c T) / T, split between its two neighbouring integers). Hold tick: x' = Ah x + bh r.
  std::vector<double> hold{1.0};
  Eigen::MatrixXd Ah;
  Eigen::VectorXd bh;
  double u0 = 0;  // the first drive, Kp r (from rest), per unit r
};

Ramp make_ramp(const LoopModel& m, const RoundTripDistribution& dist, const Jump& j, const JumpOptions& opt) {
  Ramp r;
  r.enter.assign(static_cast<std::size_t>(j.blocks()), 0.0);
  if (!opt.startup || dist.start.empty()) {  // the stationary model from step 0
    r.enter = j.pi;
    return r;
  }
  if (!(opt.tm_initial >= 0) || !std::isfinite(opt.tm_initial))
    throw InputError(fmt::format("tm_initial must be finite and >= 0, got {}", opt.tm_initial));
  r.wait = dist.start;
  const int lb = *std::max_element(dist.d.begin(), dist.d.end());
  const std::size_t K = dist.d.size();
  if (dist.ramp.size() >= 2 && lb > 0) {
    const double off = std::max(0.0, (dist.ramp.back() - static_cast<double>(dist.ramp.size() - 1) * m.T()) / m.T());
    const double fl = std::floor(off);
    r.hold.assign(static_cast<std::size_t>(fl) + 2, 0.0);
    r.hold[static_cast<std::size_t>(fl)] = 1 - (off - fl);
    r.hold[static_cast<std::size_t>(fl) + 1] = off - fl;
    // A tick without a controller step: the plant keeps the first drive (u0 r), the buffer shifts, the PI and
    // the predictor stay. From the loop at the largest round trip (its plant rows read no plant state).
    const ClosedLoop cl = m.closed_loop(lb, opt.tm_initial, lb);
    const long np = m.plant_states(), n = cl.A.rows();
    r.Ah = Eigen::MatrixXd::Identity(n, n);
    r.Ah.topRows(np + lb).setZero();
    r.Ah.block(0, 0, np, np) = cl.A.block(0, 0, np, np);
    r.Ah.middleRows(np, lb) = cl.A.middleRows(np, lb);
    r.bh = Eigen::VectorXd::Zero(n);
    r.bh.head(np) = cl.B.head(np);
    r.u0 = cl.Du;
  }
  const long S = dist.markov() ? dist.channel.P.rows() : 1;
  if (j.blocks() == S) {  // no t_m: step 0 from the single block (per channel state), then the block
    Ramp::Step st;
    for (std::size_t a = 0; a < K; ++a) {
      st.A.push_back(j.A[a]);
      st.Cu.push_back(j.Cu[a]);
    }
    st.leave = 1.0;
    st.p = message_law(dist, 0);
    // The state after step 0 from rest (x = 0: B r) does not depend on its round trip, so the channel state s_0 is
    // independent of it: the law of message 0, init^T P.
    const Eigen::VectorXd s0 =
        dist.markov() ? Eigen::VectorXd(dist.channel.P.transpose() * dist.channel.init) : Eigen::VectorXd::Ones(1);
    for (long s = 0; s < S; ++s) st.to.push_back({s, s0(s)});
    r.steps.push_back(std::move(st));
    return r;
  }
  // R, the first measured round trip, is the first drive's (message 0's). The blocks of R = d after step d - 1:
  // (s, d) with P(s_{d-1} = s | d_0 = d) = sum_s0 P(s_0 = s0 | d_0 = d) (P^(d-1))_(s0, s) (the channels from
  // their start); i.i.d.: the block of d.
  const std::vector<double> law0 = message_law(dist, 0);
  auto block_of = [&](int d) {
    std::vector<std::pair<long, double>> to;
    for (std::size_t b = 0; b < K; ++b)
      if (dist.d[b] == d) {
        const auto bl = static_cast<long>(b);
        if (!dist.markov()) return std::vector<std::pair<long, double>>{{bl, 1.0}};
        const auto& ch = dist.channel;
        Eigen::RowVectorXd post = (ch.P.transpose() * ch.init).transpose();  // s_0's law
        if (d == 0) post = ch.init.transpose();  // no step before the chain: the channels' start
        for (long s = 0; s < S; ++s) post(s) *= ch.q(s, bl);
        post /= post.sum();
        for (int i = 1; i < d; ++i) post = post * ch.P;
        for (long s = 0; s < S; ++s) to.push_back({s * static_cast<long>(K) + bl, post(s)});
      }
    return to;
  };
  auto prob = [&](int d) {
    for (std::size_t b = 0; b < K; ++b)
      if (dist.d[b] == d) return law0[b];
    return 0.0;
  };
  double surv = 1.0;  // P(R > c)
  for (const auto& [bl, w] : block_of(0)) r.enter[static_cast<std::size_t>(bl)] = w * prob(0);
  surv -= prob(0);
  for (int c = 0; surv > 1e-14 && c < lb; ++c) {
    Ramp::Step st;
    for (std::size_t a = 0; a < K; ++a) {
      const double since =
          static_cast<std::size_t>(c) < dist.ramp.size() ? dist.ramp[static_cast<std::size_t>(c)] : c * m.T();
      const ClosedLoop cl = m.closed_loop(dist.d[a], opt.tm_initial + since, lb);
      st.A.push_back(cl.A.sparseView());
      st.Cu.push_back(cl.Cu);
    }
    st.p = message_law(dist, c);
    st.to = block_of(c + 1);
    const double pr = prob(c + 1);
    st.leave = c + 1 == lb ? 1.0 : std::min(1.0, pr / surv);
    surv -= pr;
    r.steps.push_back(std::move(st));
  }
  return r;
}

/// The set-point equilibrium x_ss shared by every mode (the predictors' DC gain is 0); throws otherwise.
Eigen::VectorXd equilibrium(const Jump& j, double rr) {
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
  return xss;
}

}  // namespace

RoundTripDistribution round_trip_distribution(const sim::NetworkOptions& net, double T, int max_samples) {
  sim::validate(net);
  if (net.loss > 0)
    throw InputError(fmt::format(
        "packet loss {} is not modelled by the jump-linear analysis of a random delay: analyse the loop without "
        "loss (--loss 0) or simulate the lossy loop (simulate --runs N)",
        net.loss));
  if (net.duplicate > 0)
    throw InputError(fmt::format(
        "duplication {} is not modelled by the jump-linear analysis of a random delay: analyse the loop without it "
        "([sim] duplicate = 0) or simulate it (simulate --runs N)",
        net.duplicate));
  const double lo = 0.5 * net.rtt_min, hi = 0.5 * net.rtt_max;
  switch (net.model) {
    case sim::DelayModel::constant: {
      auto r = from_pieces({{lo, lo, 1}}, {{lo, lo, 1}}, T, max_samples, "constant");
      r.start = start_wait(r);
      r.ramp = fluid_ramp({{lo, lo, 1}}, T, r.d.back() + 1);
      return r;
    }
    case sim::DelayModel::uniform: {
      auto r =
          from_pieces({{lo, hi, 1}}, {{lo, hi, 1}}, T, max_samples,
                      "exact: each direction uniform on half the RTT range, their sum's distribution in closed form");
      r.start = start_wait(r);
      r.ramp = fluid_ramp({{lo, hi, 1}}, T, r.d.back() + 1);
      return r;
    }
    case sim::DelayModel::bursty: {
      // lib/sim's Network::draw: per direction and message, bad' = bad ? !(u < p_bg) : u < p_gb, then the delay
      // uniform on [lo, hi] (good) or [hi, burst_max / 2] (bad). One message each way per step: the pair of
      // channel states moves by P_dir (x) P_dir, lumped to the number of bad directions.
      const double pgb = net.p_good_to_bad, pbg = net.p_bad_to_good;
      const double pb = pgb / (pgb + pbg);
      std::vector<Piece> dir = {{lo, hi, 1 - pb}, {hi, 0.5 * net.burst_max, pb}};
      const Piece good{lo, hi, 1}, bad{hi, 0.5 * net.burst_max, 1};
      RoundTripDistribution r;
      if (pgb == 0) {  // never a burst: the good state's i.i.d. round trips
        r = from_pieces({good}, {good}, T, max_samples, "bursty without bursts (p_good_to_bad = 0): i.i.d. good state");
      } else {
        const RoundTripDistribution per[3] = {from_pieces({good}, {good}, T, max_samples, ""),
                                              from_pieces({good}, {bad}, T, max_samples, ""),
                                              from_pieces({bad}, {bad}, T, max_samples, "")};
        std::map<int, int> index;  // the union of the three supports
        for (const auto& q : per)
          for (int d : q.d) index[d] = 0;
        for (auto& [d, i] : index) {
          i = static_cast<int>(r.d.size());
          r.d.push_back(d);
        }
        auto& ch = r.channel;
        ch.names = {"both directions good", "one direction in a burst", "both directions in a burst"};
        ch.q = Eigen::MatrixXd::Zero(3, static_cast<long>(r.d.size()));
        for (int s = 0; s < 3; ++s)
          for (std::size_t i = 0; i < per[s].d.size(); ++i) ch.q(s, index[per[s].d[i]]) = per[s].p[i];
        // Bin(g, pgb) goods turn bad, Bin(c, 1 - pbg) bads stay bad: s' = their sum.
        auto bin = [](int n, double x, int k) {
          if (k < 0 || k > n) return 0.0;
          const double c = n == 2 && k == 1 ? 2.0 : 1.0;
          return c * std::pow(x, k) * std::pow(1 - x, n - k);
        };
        ch.P = Eigen::MatrixXd::Zero(3, 3);
        for (int c = 0; c < 3; ++c)
          for (int x = 0; x <= 2 - c; ++x)
            for (int y = 0; y <= c; ++y) ch.P(c, x + y) += bin(2 - c, pgb, x) * bin(c, 1 - pbg, y);
        ch.pi = Eigen::Vector3d((1 - pb) * (1 - pb), 2 * pb * (1 - pb), pb * pb);
        ch.init = Eigen::Vector3d(1, 0, 0);  // Network: both directions start good
        const Eigen::VectorXd p = ch.q.transpose() * ch.pi;
        r.p.assign(p.data(), p.data() + p.size());
        r.method = fmt::format(
            "bursty as a Markov chain: the number of directions in a burst (0, 1, 2; per direction and step "
            "good -> bad {:.4g}, bad -> good {:.4g}, in a burst {:.4g} of the time), the round trip given it in "
            "closed form",
            pgb, pbg, pb);
      }
      r.start = start_wait(r);
      r.ramp = fluid_ramp(dir, T, r.d.back() + 1);
      return r;
    }
    case sim::DelayModel::trace: {
      std::map<int, double> h;
      const std::size_t n = std::min(net.trace_forward.size(), net.trace_backward.size());
      if (n == 0) throw InputError("trace delay model without samples");
      for (std::size_t i = 0; i < n; ++i) {
        const double rtt = net.trace_forward[i] + net.trace_backward[i];
        const double samples = std::max(0.0, std::ceil(rtt / T - 1e-9));
        if (!(samples <= max_samples))
          throw InputError(fmt::format("trace round trip {} s is more than {} samples", rtt, max_samples));
        const int d = static_cast<int>(samples);
        h[d] += 1.0 / static_cast<double>(n);
      }
      RoundTripDistribution r;
      r.method = fmt::format("histogram of the trace's {} (forward, backward) pairs, taken as i.i.d.", n);
      for (auto [d, p] : h) {
        r.d.push_back(d);
        r.p.push_back(p);
      }
      r.start = start_wait(r);
      std::vector<Piece> bwd;
      for (std::size_t i = 0; i < n; ++i) bwd.push_back({net.trace_backward[i], net.trace_backward[i], 1.0 / n});
      r.ramp = fluid_ramp(bwd, T, r.d.back() + 1);
      return r;
    }
  }
  throw InputError("unknown delay model");
}

/// The step, the weight and the noise enter squared: beyond 1e100 the moments overflow a double.
static void check_scales(double rr, const JumpOptions& opt) {
  if (!(std::abs(rr) <= 1e100 && opt.noise >= 0 && opt.noise <= 1e100 && opt.rho >= 0 && opt.rho <= 1e100))
    throw InputError(fmt::format(
        "the step r = {}, the cost weight {} and the noise {} must be finite and at most 1e100 (the cost and the "
        "variances grow with their squares), the weight and the noise >= 0",
        rr, opt.rho, opt.noise));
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
  const bool pair = m.options().predictor == Predictor::asp || m.options().predictor == Predictor::dsp;
  const long channels = dist.markov() ? dist.channel.P.rows() : 1;
  const std::string per =
      dist.markov() ? (pair ? "one per previous channel state and round trip" : "one per previous channel state")
                    : (pair ? "one per previous round trip" : "one");
  r.method = fmt::format(
      "Markov jump-linear, {} modes of {} states{}; second-moment operator on {} blocks ({}), matrix-free, "
      "Spectra Arnoldi for its spectral radius, GMRES for the cost and variances",
      static_cast<long>(j.modes.size()) * channels, j.n,
      dist.markov() ? fmt::format(" ({} channel states x {})", channels, j.modes.size()) : "", j.blocks(), per);
  if (!r.ms_stable) {
    r.cost = r.cost_error = r.cost_drive = std::numeric_limits<double>::quiet_NaN();
    r.variance_error = r.variance_drive = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  const long nn = static_cast<long>(j.n) * j.n;
  const double rr = opt.setpoint.value_or(m.system().pi.setpoint);
  check_scales(rr, opt);
  const Eigen::VectorXd xss = equilibrium(j, rr);
  const Ramp ramp = make_ramp(m, dist, j, opt);
  // Cost: S = sum_k W(k) solves (I - L) S = X0, xi = x - x_ss (xi = -x_ss from rest). The start-up ramp is
  // propagated explicitly (it is left for good after at most max d steps): its own terms of the cost, and
  // X0 = what it hands to each block of the stationary chain (the sum over time of a time-invariant
  // recursion's inflows: one solve). Without a ramp X0_b = enter_b xi0 xi0^T.
  const Eigen::MatrixXd xx = xss * xss.transpose();
  Eigen::VectorXd X0 = Eigen::VectorXd::Zero(j.size());
  for (long i = 0; i < j.blocks(); ++i)
    Eigen::Map<Eigen::MatrixXd>(X0.data() + i * nn, j.n, j.n) = ramp.enter[static_cast<std::size_t>(i)] * xx;
  double ramp_e = 0, ramp_u = 0;
  const double uss = (j.Cu[0] * xss)(0) + j.Du[0] * rr;
  {
    double mass = 1;
    for (double v : ramp.enter) mass -= v;
    Eigen::MatrixXd W = mass * xx, Wn(j.n, j.n);
    Eigen::VectorXd mu = -mass * xss, mn(j.n);
    for (std::size_t c = 0; c < ramp.steps.size(); ++c) {
      const auto& st = ramp.steps[c];
      ramp_e += (j.Ce[0] * W * j.Ce[0].transpose())(0, 0);
      Wn.setZero();
      mn.setZero();
      for (std::size_t a = 0; a < st.A.size(); ++a) {
        ramp_u += st.p[a] * (st.Cu[a] * W * st.Cu[a].transpose())(0, 0);
        const Eigen::MatrixXd AW = st.A[a] * W;
        Wn.noalias() += st.p[a] * (st.A[a] * AW.transpose()).transpose();
        mn += st.p[a] * (st.A[a] * mu);
      }
      if (c == 0 && ramp.hold.size() > 1 && mass > 0) {
        // After step 0 the state is the same for every round trip (the buffer is at rest): xi1 = mn / mass. The
        // holds map it affinely, xi' = Ah xi + g, g = Ah x_ss + bh r - x_ss; e = Ce xi, u - u_ss = u0 r - u_ss.
        const Eigen::VectorXd g = ramp.Ah * xss + ramp.bh * rr - xss;
        Eigen::VectorXd xi = mn / mass;
        Wn.setZero();
        mn.setZero();
        for (std::size_t h = 0; h < ramp.hold.size(); ++h) {
          const double w = ramp.hold[h] * mass;
          Wn += w * xi * xi.transpose();
          mn += w * xi;
          if (h + 1 < ramp.hold.size()) {
            double later = 0;  // P(H > h)
            for (std::size_t q = h + 1; q < ramp.hold.size(); ++q) later += ramp.hold[q];
            const double e = (j.Ce[0] * xi)(0), du = ramp.u0 * rr - uss;
            ramp_e += later * mass * e * e;
            ramp_u += later * mass * du * du;
            xi = ramp.Ah * xi + g;
          }
        }
      }
      for (const auto& [bl, w] : st.to) Eigen::Map<Eigen::MatrixXd>(X0.data() + bl * nn, j.n, j.n) += st.leave * w * Wn;
      W = (1 - st.leave) * Wn;
      mu = (1 - st.leave) * mn;
      mass *= 1 - st.leave;
    }
  }
  double mean_wait = 0;
  for (std::size_t k = 0; k < ramp.wait.size(); ++k) mean_wait += static_cast<double>(k) * ramp.wait[k];
  // Near the boundary (I - L) is nearly singular (J grows as 1 / (1 - radius)) and restarted GMRES may stall:
  // say where the loop stands instead of only that the solver stopped.
  auto solve = [&](const Eigen::VectorXd& b, int& iterations) {
    try {
      return solve_i_minus_l(j, b, opt.tol, iterations);
    } catch (const InputError& e) {
      const double gap = 1.0 - r.ms_spectral_radius;
      if (gap < 1e-3)
        throw InputError(fmt::format(
            "{} (mean-square spectral radius {:.6f}, {:.1e} below the stability boundary: the loop is barely "
            "mean-square stable, so its cost and variances are ill-conditioned; move the gains or the delay away "
            "from the boundary)",
            e.what(), r.ms_spectral_radius, gap));
      throw InputError(fmt::format("{} (mean-square spectral radius {:.6f})", e.what(), r.ms_spectral_radius));
    }
  };
  int it = 0;
  const Eigen::VectorXd S = solve(X0, it);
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
  // The wait's D0 ticks: e = r and u = 0 (u - u_ss = -u_ss).
  r.cost_error = (quad(S, j.Ce) + ramp_e + mean_wait * rr * rr) * T;
  r.cost_drive = (quad(S, j.Cu) + ramp_u + mean_wait * uss * uss) * T;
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
    const Eigen::VectorXd X = solve(W, it2);
    r.solver_iterations += it2;
    double du2 = 0;
    for (const auto& t : j.terms) {
      const auto m = static_cast<std::size_t>(t.mode);
      du2 += t.w * j.pi[static_cast<std::size_t>(t.from)] * j.Du[m] * j.Du[m] * s2;
    }
    r.variance_error = quad(X, j.Ce);
    r.variance_drive = quad(X, j.Cu) + du2;
  }
  // The cost scales with r^2 and the variances with the noise's: a step or a weight near the largest double
  // overflows. One error, never an infinite answer.
  for (double v : {r.cost, r.cost_error, r.cost_drive, r.variance_error, r.variance_drive})
    if (!std::isfinite(v))
      throw InputError(
          fmt::format("the expected cost or a variance is not a finite number (step r = {}, cost weight {}, noise {}): "
                      "they scale with r^2, the weight and the noise's variance; use values that fit a double",
                      rr, opt.rho, opt.noise));
  return r;
}

std::vector<double> mean_step_error(const LoopModel& m, const RoundTripDistribution& dist, const JumpOptions& opt,
                                    int steps) {
  if (steps < 1 || steps > 1000000) throw InputError(fmt::format("steps must be in [1, 1e6], got {}", steps));
  const Jump j = build(m, dist);
  const double rr = opt.setpoint.value_or(m.system().pi.setpoint);
  check_scales(rr, opt);
  const Eigen::VectorXd xss = equilibrium(j, rr);
  const Ramp ramp = make_ramp(m, dist, j, opt);
  // First moments of xi = x - x_ss per block, mu_b(k) = E[xi 1{block b}], with the same terms as the second
  // moments: mu'_to += w A mu_from; the ramp's mean nu alongside, and the masses (for the holds' affine
  // term). e = Ce xi (Ce is the same in every mode). One run per number of holds H after step 0.
  const auto B = static_cast<std::size_t>(j.blocks());
  const Eigen::VectorXd g =
      ramp.hold.size() > 1 ? Eigen::VectorXd(ramp.Ah * xss + ramp.bh * rr - xss) : Eigen::VectorXd::Zero(j.n);
  auto run_with = [&](std::size_t H) {
    std::vector<Eigen::VectorXd> mu(B), next(B);
    std::vector<double> mass(B), next_mass(B);
    double ramp_mass = 1;
    for (std::size_t b = 0; b < B; ++b) {
      mu[b] = -ramp.enter[b] * xss;
      mass[b] = ramp.enter[b];
      ramp_mass -= ramp.enter[b];
    }
    Eigen::VectorXd nu = -ramp_mass * xss, nn(j.n);
    std::vector<double> run(static_cast<std::size_t>(steps));
    auto total = [&] {
      Eigen::VectorXd tot = nu;
      for (const auto& v : mu) tot += v;
      return (j.Ce[0] * tot)(0);
    };
    std::size_t c = 0;
    for (int k = 0; k < steps; ++k) {
      run[static_cast<std::size_t>(k)] = total();
      if (c == 1 && H > 0) {  // a hold tick: the plant keeps the first drive, no controller step
        nu = ramp.Ah * nu + ramp_mass * g;
        for (std::size_t b = 0; b < B; ++b) mu[b] = ramp.Ah * mu[b] + mass[b] * g;
        --H;
        continue;
      }
      for (std::size_t b = 0; b < B; ++b) {
        next[b].setZero(j.n);
        next_mass[b] = 0;
      }
      for (const auto& t : j.terms) {
        const auto from = static_cast<std::size_t>(t.from), to = static_cast<std::size_t>(t.to);
        next[to] += t.w * (j.A[static_cast<std::size_t>(t.mode)] * mu[from]);
        next_mass[to] += t.w * mass[from];
      }
      if (c < ramp.steps.size()) {
        const auto& st = ramp.steps[c];
        nn.setZero();
        for (std::size_t a = 0; a < st.A.size(); ++a) nn += st.p[a] * (st.A[a] * nu);
        for (const auto& [bl, w] : st.to) {
          next[static_cast<std::size_t>(bl)] += st.leave * w * nn;
          next_mass[static_cast<std::size_t>(bl)] += st.leave * w * ramp_mass;
        }
        nu = (1 - st.leave) * nn;
        ramp_mass *= 1 - st.leave;
      } else {
        nu.setZero();
        ramp_mass = 0;
      }
      ++c;
      std::swap(mu, next);
      std::swap(mass, next_mass);
    }
    return run;
  };
  std::vector<double> run(static_cast<std::size_t>(steps), 0.0);
  for (std::size_t H = 0; H < ramp.hold.size(); ++H) {
    if (ramp.hold[H] == 0) continue;
    const auto r = run_with(H);
    for (std::size_t k = 0; k < run.size(); ++k) run[k] += ramp.hold[H] * r[k];
  }
  // The wait: E e(k) = sum_D0 P(D0) (k < D0 ? r : run(k - D0)).
  std::vector<double> e(static_cast<std::size_t>(steps), 0.0);
  for (std::size_t d0 = 0; d0 < ramp.wait.size(); ++d0)
    for (std::size_t k = 0; k < e.size(); ++k) e[k] += ramp.wait[d0] * (k < d0 ? rr : run[k - d0]);
  return e;
}

Eigen::MatrixXd dense_second_moment_operator(const LoopModel& m, const RoundTripDistribution& dist) {
  // The full Costa-Fragoso operator over every mode (not the reduced one analyze_jump iterates): an
  // independent form for the tests. i.i.d.: mode i = a K + b (asp/dsp) or a; next mode (a', a) or a', weight
  // p_a'. Markov channel: mode (s, a, b) or (s, a), next (s', a', a) or (s', a') with weight P_ss' q_s'a'; the
  // matrix of (s, a, b) is the one of (a, b).
  const Jump j = build(m, dist);
  const long nn = static_cast<long>(j.n) * j.n;
  const int K = static_cast<int>(dist.d.size());
  const bool pair = m.options().predictor == Predictor::asp || m.options().predictor == Predictor::dsp;
  const int KB = pair ? K : 1;
  const int S = dist.markov() ? static_cast<int>(dist.channel.P.rows()) : 1;
  auto P = [&](int s0, int s1) { return dist.markov() ? dist.channel.P(s0, s1) : 1.0; };
  auto q = [&](int s, int a) { return dist.markov() ? dist.channel.q(s, a) : dist.p[static_cast<std::size_t>(a)]; };
  const long M = static_cast<long>(S) * K * KB;
  auto id = [&](int s, int a, int b) { return (static_cast<long>(s) * K + a) * KB + b; };
  struct Edge {
    long from, to;
    double w;
    std::size_t matrix;
  };
  std::vector<Edge> edges;
  for (int s = 0; s < S; ++s)
    for (int a = 0; a < K; ++a)
      for (int b = 0; b < KB; ++b)
        for (int s2 = 0; s2 < S; ++s2)
          for (int a2 = 0; a2 < K; ++a2)
            edges.push_back(
                {id(s, a, b), id(s2, a2, pair ? a : 0), P(s, s2) * q(s2, a2), static_cast<std::size_t>(a * KB + b)});
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(M * nn, M * nn);
  for (const auto& e : edges) {
    const Eigen::MatrixXd A(j.A[e.matrix]);
    // vec(A X A^T) = (A kron A) vec(X), column-major vec.
    for (long r1 = 0; r1 < j.n; ++r1)
      for (long c1 = 0; c1 < j.n; ++c1)
        D.block(e.to * nn + 0, e.from * nn + 0, nn, nn).block(r1 * j.n, c1 * j.n, j.n, j.n) += e.w * A(r1, c1) * A;
  }
  return D;
}

}  // namespace wncs::loop
