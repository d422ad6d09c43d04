#include "wncs/loop/switched.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include "sdp.hpp"
#include "wncs/core/error.hpp"
#include "wncs/loop/constant.hpp"

namespace wncs::loop {

namespace {

using MatL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

bool pair_modes(const LoopModel& m) {
  return m.options().predictor == Predictor::asp || m.options().predictor == Predictor::dsp;
}

double norm2(const Eigen::MatrixXd& A) {
  if (A.size() == 0) return 0.0;
  return Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues()(0);
}

const SwitchedSystem::Edge* find_edge(const SwitchedSystem& s, int from_age, int to_age) {
  for (const auto& e : s.edges)
    if (s.ages[static_cast<std::size_t>(e.from)] == from_age && s.ages[static_cast<std::size_t>(e.to)] == to_age)
      return &e;
  return nullptr;
}

}  // namespace

const char* switching_name(Switching s) { return s == Switching::newest_wins ? "newest-wins" : "arbitrary"; }

Switching switching_from_name(const std::string& s) {
  if (s == "newest-wins") return Switching::newest_wins;
  if (s == "arbitrary") return Switching::arbitrary;
  throw InputError(fmt::format("switching must be newest-wins or arbitrary, got '{}'", s));
}

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::certified: return "certified";
    case Verdict::not_stable: return "not_stable";
    case Verdict::undecided: return "undecided";
  }
  return "undecided";
}

SwitchedSystem switched_system(const LoopModel& m, int dmin, int dmax, Switching sw) {
  if (dmin < 0 || dmax < dmin)
    throw InputError(fmt::format("the round-trip range must satisfy 0 <= MIN <= MAX, got {}..{} samples", dmin, dmax));
  if (dmax > 2000) throw InputError(fmt::format("the round trip reaches {} samples (> 2000)", dmax));
  SwitchedSystem s;
  const int K = dmax - dmin + 1;
  for (int d = dmin; d <= dmax; ++d) s.ages.push_back(d);
  const bool pair = pair_modes(m);
  s.full_states = m.states(dmax);
  const double mats = static_cast<double>(pair ? K * K : K);
  if (mats * s.full_states * s.full_states > 4e7)
    throw InputError(
        fmt::format("the switched loop needs {:.0f} matrices of {} states (more than 4e7 entries, 320 MB): "
                    "narrow the range or use a longer T",
                    mats, s.full_states));
  // Matrices in the loop's coordinates, one per (to, from) pair used (to only without a model delay).
  std::map<std::pair<int, int>, int> index;
  std::vector<ClosedLoop> cls;
  for (int b = 0; b < K; ++b)
    for (int a = 0; a < K; ++a) {
      if (sw == Switching::newest_wins && s.ages[static_cast<std::size_t>(a)] > s.ages[static_cast<std::size_t>(b)] + 1)
        continue;
      const std::pair<int, int> key{a, pair ? b : -1};
      auto it = index.find(key);
      if (it == index.end()) {
        const int tm_from = pair ? s.ages[static_cast<std::size_t>(b)] : s.ages[static_cast<std::size_t>(a)];
        cls.push_back(m.closed_loop(s.ages[static_cast<std::size_t>(a)], model_delay(m, tm_from), dmax));
        it = index.emplace(key, static_cast<int>(cls.size()) - 1).first;
      }
      s.edges.push_back({b, a, it->second});
    }
  const long N = s.full_states;
  // At rest in every mode: in every ClosedLoop::at_rest, and read by no state outside the set, no input.
  std::vector<char> rest(static_cast<std::size_t>(N), 1);
  for (const auto& cl : cls) {
    std::vector<char> here(static_cast<std::size_t>(N), 0);
    for (long i : cl.at_rest) here[static_cast<std::size_t>(i)] = 1;
    for (long i = 0; i < N; ++i) rest[static_cast<std::size_t>(i)] &= here[static_cast<std::size_t>(i)];
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (long i = 0; i < N; ++i) {
      if (!rest[static_cast<std::size_t>(i)]) continue;
      bool driven = false;
      for (const auto& cl : cls) {
        if (cl.B(i) != 0.0) driven = true;
        for (long j = 0; j < N && !driven; ++j)
          if (!rest[static_cast<std::size_t>(j)] && cl.A(i, j) != 0.0) driven = true;
        if (driven) break;
      }
      if (driven) {
        rest[static_cast<std::size_t>(i)] = 0;
        changed = true;
      }
    }
  }
  // The unread tail: a state that no other kept state reads and that does not read itself. Removed one at a
  // time, the removed block is strictly triangular with one pattern for every mode (each removed state is read
  // only by states removed before it), so every product of its length vanishes there: its JSR is 0 and the
  // system's is the kept block's (a block-triangular family).
  std::vector<char> keep(static_cast<std::size_t>(N), 1);
  for (long i = 0; i < N; ++i)
    if (rest[static_cast<std::size_t>(i)]) {
      keep[static_cast<std::size_t>(i)] = 0;
      ++s.at_rest;
    }
  for (bool changed = true; changed;) {
    changed = false;
    for (long j = 0; j < N; ++j) {
      if (!keep[static_cast<std::size_t>(j)]) continue;
      bool read = false;
      for (const auto& cl : cls) {
        for (long i = 0; i < N && !read; ++i)
          if (keep[static_cast<std::size_t>(i)] && cl.A(i, j) != 0.0) read = true;
        if (read) break;
      }
      if (!read) {
        keep[static_cast<std::size_t>(j)] = 0;
        ++s.unread_tail;
        changed = true;
      }
    }
  }
  std::vector<long> kept;
  for (long i = 0; i < N; ++i)
    if (keep[static_cast<std::size_t>(i)]) kept.push_back(i);
  s.states = static_cast<int>(kept.size());
  for (const auto& cl : cls) {
    Eigen::MatrixXd A(s.states, s.states);
    for (int r = 0; r < s.states; ++r)
      for (int c = 0; c < s.states; ++c)
        A(r, c) = cl.A(kept[static_cast<std::size_t>(r)], kept[static_cast<std::size_t>(c)]);
    s.A.push_back(std::move(A));
  }
  return s;
}

Eigen::MatrixXd pattern_product(const SwitchedSystem& s, const std::vector<int>& d) {
  if (d.empty()) throw InputError("empty round-trip pattern");
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(s.states, s.states);
  const std::size_t p = d.size();
  for (std::size_t i = 0; i < p; ++i) {
    const auto* e = find_edge(s, d[(i + p - 1) % p], d[i]);
    if (!e)
      throw InputError(
          fmt::format("round trip {} after {} is not admissible in this switching model", d[i], d[(i + p - 1) % p]));
    P = s.A[static_cast<std::size_t>(e->mat)] * P;
  }
  return P;
}

std::optional<Certificate> verify_certificate(const SwitchedSystem& s, const std::vector<Eigen::MatrixXd>& P,
                                              bool mode_dependent, double rel_margin) {
  const std::size_t K = s.ages.size();
  if (P.size() != (mode_dependent ? K : 1)) return std::nullopt;
  auto Pof = [&](int node) -> const Eigen::MatrixXd& { return P[mode_dependent ? static_cast<std::size_t>(node) : 0]; };
  // 1. Every P symmetric positive definite, its smallest eigenvalue (long double) with margin.
  std::vector<long double> mu(P.size()), pnorm(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (P[i].rows() != s.states || P[i].cols() != s.states || !P[i].allFinite()) return std::nullopt;
    const MatL Pl = (0.5 * (P[i] + P[i].transpose())).cast<long double>();
    Eigen::SelfAdjointEigenSolver<MatL> es(Pl, Eigen::EigenvaluesOnly);
    mu[i] = es.eigenvalues()(0);
    pnorm[i] = es.eigenvalues()(es.eigenvalues().size() - 1);
    if (!(mu[i] > rel_margin * pnorm[i])) return std::nullopt;
  }
  // 2. The gamma this P supports: per edge, gamma^2 >= lambda_max(P_from^-1 A^T P_to A), with a margin that
  // leaves every LMI's smallest eigenvalue >= 4 rel_margin times its scale.
  long double g2 = 0;
  std::vector<MatL> Q(s.edges.size());
  for (std::size_t k = 0; k < s.edges.size(); ++k) {
    const auto& e = s.edges[k];
    const MatL A = s.A[static_cast<std::size_t>(e.mat)].cast<long double>();
    const MatL Pt = (0.5 * (Pof(e.to) + Pof(e.to).transpose())).cast<long double>();
    const MatL Pf = (0.5 * (Pof(e.from) + Pof(e.from).transpose())).cast<long double>();
    Q[k] = A.transpose() * Pt * A;
    Q[k] = 0.5L * (Q[k] + Q[k].transpose()).eval();
    Eigen::LLT<MatL> llt(Pf);
    if (llt.info() != Eigen::Success) return std::nullopt;
    const MatL Linv = llt.matrixL().solve(MatL::Identity(s.states, s.states));
    MatL G = Linv * Q[k] * Linv.transpose();
    G = 0.5L * (G + G.transpose()).eval();
    Eigen::SelfAdjointEigenSolver<MatL> es(G, Eigen::EigenvaluesOnly);
    const long double lmax = std::max<long double>(es.eigenvalues()(es.eigenvalues().size() - 1), 0.0L);
    const std::size_t fi = mode_dependent ? static_cast<std::size_t>(e.from) : 0;
    Eigen::SelfAdjointEigenSolver<MatL> eq(Q[k], Eigen::EigenvaluesOnly);
    const long double qn = std::abs(eq.eigenvalues()(eq.eigenvalues().size() - 1));
    const long double need = lmax * (1 + 1e-9L) + 8 * rel_margin * (lmax * pnorm[fi] + qn) / mu[fi];
    g2 = std::max(g2, need);
  }
  // 3. The check itself, at that gamma: the smallest eigenvalue of every LMI in long double.
  Certificate c;
  c.P = P;
  c.mode_dependent = mode_dependent;
  c.min_eig = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < s.edges.size(); ++k) {
    const auto& e = s.edges[k];
    const MatL Pf = (0.5 * (Pof(e.from) + Pof(e.from).transpose())).cast<long double>();
    const MatL S = g2 * Pf - Q[k];
    Eigen::SelfAdjointEigenSolver<MatL> es(S, Eigen::EigenvaluesOnly);
    const std::size_t fi = mode_dependent ? static_cast<std::size_t>(e.from) : 0;
    Eigen::SelfAdjointEigenSolver<MatL> eq(Q[k], Eigen::EigenvaluesOnly);
    const long double scale = g2 * pnorm[fi] + std::abs(eq.eigenvalues()(eq.eigenvalues().size() - 1));
    const long double rel = es.eigenvalues()(0) / scale;
    if (!(rel >= rel_margin)) return std::nullopt;
    c.min_eig = std::min(c.min_eig, static_cast<double>(rel));
  }
  // Round the reported gamma up so that it is never below the checked one.
  c.gamma = std::nextafter(static_cast<double>(std::sqrt(g2)), std::numeric_limits<double>::infinity());
  return c;
}

namespace {

/// The LMIs at a fixed gamma as CSDP's dual form: variables the upper triangles of the P's, then t;
/// maximise t subject to P_v - I >= 0, gamma^2 P_from - A^T P_to A - t I >= 0 on every edge, 1 - t >= 0.
std::optional<std::vector<Eigen::MatrixXd>> solve_lmis(const SwitchedSystem& s, bool mode_dependent, double gamma,
                                                       double* t_out, std::string* status) {
  const int n = s.states;
  const int nP = mode_dependent ? static_cast<int>(s.ages.size()) : 1;
  const int per = n * (n + 1) / 2;
  detail::SdpProblem p;
  p.m = nP * per + 1;
  const int tvar = p.m;
  p.c.assign(static_cast<std::size_t>(p.m), 0.0);
  p.c.back() = -1.0;                        // min -t
  auto var = [&](int node, int i, int j) {  // 0-based i <= j
    const int pi = mode_dependent ? node : 0;
    return pi * per + j * (j + 1) / 2 + i + 1;
  };
  // Blocks 1..nP: P_v - I.
  for (int v = 0; v < nP; ++v) {
    p.block_size.push_back(n);
    p.diagonal.push_back(false);
    const int b = static_cast<int>(p.block_size.size());
    for (int i = 0; i < n; ++i) p.C.push_back({0, b, i + 1, i + 1, 1.0});
    for (int j = 0; j < n; ++j)
      for (int i = 0; i <= j; ++i) p.F.push_back({var(v, i, j), b, i + 1, j + 1, 1.0});
  }
  // One block per edge.
  const double g2 = gamma * gamma;
  for (const auto& e : s.edges) {
    p.block_size.push_back(n);
    p.diagonal.push_back(false);
    const int b = static_cast<int>(p.block_size.size());
    const Eigen::MatrixXd& A = s.A[static_cast<std::size_t>(e.mat)];
    const bool same = !mode_dependent || e.from == e.to;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i <= j; ++i) {
        // -A^T E_ij A, E_ij the symmetric unit (e_i e_j^T + e_j e_i^T, or e_i e_i^T).
        Eigen::MatrixXd Mij = A.row(i).transpose() * A.row(j);
        if (i != j) Mij += Mij.transpose().eval();
        Mij = -Mij;
        if (same) {
          Mij(i, j) += g2;
          if (i != j) Mij(j, i) += g2;
        } else {
          p.F.push_back({var(e.from, i, j), b, i + 1, j + 1, g2});
        }
        const int vt = var(e.to, i, j);
        for (int c = 0; c < n; ++c)
          for (int r = 0; r <= c; ++r)
            if (Mij(r, c) != 0.0) p.F.push_back({vt, b, r + 1, c + 1, Mij(r, c)});
      }
    for (int i = 0; i < n; ++i) p.F.push_back({tvar, b, i + 1, i + 1, -1.0});
  }
  // 1 - t >= 0.
  p.block_size.push_back(1);
  p.diagonal.push_back(true);
  const int bt = static_cast<int>(p.block_size.size());
  p.C.push_back({0, bt, 1, 1, -1.0});
  p.F.push_back({tvar, bt, 1, 1, -1.0});
  const detail::SdpSolution sol = detail::solve_sdp(p);
  if (status) *status = sol.status_text();
  for (double v : sol.y)
    if (!std::isfinite(v)) return std::nullopt;
  std::vector<Eigen::MatrixXd> P(static_cast<std::size_t>(nP), Eigen::MatrixXd::Zero(n, n));
  for (int v = 0; v < nP; ++v)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i <= j; ++i) {
        const double x = sol.y[static_cast<std::size_t>(var(v, i, j) - 1)];
        P[static_cast<std::size_t>(v)](i, j) = x;
        P[static_cast<std::size_t>(v)](j, i) = x;
      }
  if (t_out) *t_out = sol.y.back();
  return P;
}

/// CSDP's work per interior-point iteration, roughly: the Schur complement's assembly (per block, the square of
/// the variables it touches times its size squared) and its Cholesky factorisation (m^3 / 3).
double sdp_work(const SwitchedSystem& s, bool mode_dependent) {
  const double n = s.states, per = n * (n + 1) / 2;
  const double nP = mode_dependent ? static_cast<double>(s.ages.size()) : 1.0;
  const double m = nP * per + 1;
  const double touch = (mode_dependent ? 2 * per : per) + 1;
  return static_cast<double>(s.edges.size()) * touch * touch * n * n + nP * per * per * n * n + m * m * m / 3;
}

/// The periodic patterns: every cycle of the graph up to `len` steps (a cycle through its smallest node once per
/// starting rotation), then the two-level ones (i steps at x, j at y) and the ramps of newest-wins (x, x+1, .., y
/// held j steps), as long as the product budget lasts.
struct Search {
  const SwitchedSystem& s;
  long budget;
  long products = 0;
  Pattern best;
  std::vector<std::vector<int>> out;  // per node: edge indices leaving it

  void consider(const Eigen::MatrixXd& P, const std::vector<int>& nodes) {
    const double len = static_cast<double>(nodes.size());
    // ||P||_F >= radius: skip the eigenvalues when even the norm cannot beat the best.
    if (best.d.size() > 0 && std::pow(P.norm(), 1.0 / len) <= best.rate) return;
    const double r = spectral_radius(P);
    const double rate = std::pow(r, 1.0 / len);
    if (best.d.empty() || rate > best.rate * (1 + 1e-12)) {
      best.d.clear();
      for (int v : nodes) best.d.push_back(s.ages[static_cast<std::size_t>(v)]);
      best.radius = r;
      best.rate = rate;
    }
  }

  void dfs(int start, int node, int depth, int maxlen, const Eigen::MatrixXd& P, std::vector<int>& nodes) {
    for (int ei : out[static_cast<std::size_t>(node)]) {
      const auto& e = s.edges[static_cast<std::size_t>(ei)];
      if (e.to < start) continue;
      if (products >= budget) return;
      ++products;
      const Eigen::MatrixXd Q = s.A[static_cast<std::size_t>(e.mat)] * P;
      nodes.push_back(e.to);
      if (e.to == start) consider(Q, nodes);
      if (depth + 1 < maxlen) dfs(start, e.to, depth + 1, maxlen, Q, nodes);
      nodes.pop_back();
    }
  }
};

/// Walks of length <= L from each start over nodes >= start: the DFS's product count.
double walks(const SwitchedSystem& s, int L) {
  const int K = static_cast<int>(s.ages.size());
  double total = 0;
  for (int st = 0; st < K; ++st) {
    std::vector<double> cnt(static_cast<std::size_t>(K), 0.0);
    cnt[static_cast<std::size_t>(st)] = 1;
    for (int l = 0; l < L; ++l) {
      std::vector<double> nx(static_cast<std::size_t>(K), 0.0);
      for (const auto& e : s.edges)
        if (e.from >= st && e.to >= st) nx[static_cast<std::size_t>(e.to)] += cnt[static_cast<std::size_t>(e.from)];
      for (double v : nx) total += v;
      cnt = nx;
    }
  }
  return total;
}

}  // namespace

SwitchedResult analyze_switched(const LoopModel& m, const SwitchedOptions& opt) {
  // Before any matrix is formed: the plant, the dmax past outputs (all read: y_d reads w_d, the shift reads the
  // rest) and the integral stay in the reduced state whatever the predictor.
  const long least = static_cast<long>(m.plant_states()) + opt.dmax + 1;
  if (opt.dmax >= opt.dmin && opt.dmin >= 0 && least > opt.max_states)
    throw InputError(fmt::format(
        "the switched loop has at least {} states (round trips up to {} samples); the bound is {} states: narrow "
        "the range or use a longer T",
        least, opt.dmax, opt.max_states));
  SwitchedSystem s = switched_system(m, opt.dmin, opt.dmax, opt.switching);
  if (s.states > opt.max_states)
    throw InputError(fmt::format(
        "the switched loop has {} states after the reduction (round trips {}..{} samples, {} in the realisation); "
        "the bound is {} states: narrow the range, shorten the dsp line (--tm-max) or use a longer T",
        s.states, opt.dmin, opt.dmax, s.full_states, opt.max_states));
  SwitchedResult r;
  r.states = s.states;
  r.full_states = s.full_states;
  r.nodes = static_cast<int>(s.ages.size());
  r.edges = static_cast<int>(s.edges.size());
  r.unread_tail = s.unread_tail;
  r.at_rest = s.at_rest;
  const double cube = std::max(1.0, static_cast<double>(s.states) * s.states * s.states);
  // Lower bound: cycles up to the longest length the budget covers (products of n^3 flops each).
  const long budget = std::max<long>(1000, static_cast<long>(std::min<double>(opt.max_products, 4e9 / cube)));
  Search sr{s, budget, 0, {}, {}};
  sr.out.assign(s.ages.size(), {});
  for (std::size_t k = 0; k < s.edges.size(); ++k)
    sr.out[static_cast<std::size_t>(s.edges[k].from)].push_back(static_cast<int>(k));
  int L = 1;
  while (L < opt.max_pattern_length && walks(s, L + 1) <= static_cast<double>(budget) / 2) ++L;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(s.states, s.states);
  for (int st = 0; st < static_cast<int>(s.ages.size()); ++st) {
    std::vector<int> nodes;
    sr.dfs(st, st, 0, L, I, nodes);
  }
  r.pattern_length = L;
  // Longer structured patterns with the rest of the budget: two levels x^i y^j (i, j up to 3 K) and ramps.
  if (opt.structured_patterns) {
    const int K = static_cast<int>(s.ages.size());
    const int J = std::min(3 * K + 3, 60);
    auto edge_mat = [&](int from, int to) -> const Eigen::MatrixXd* {
      for (int ei : sr.out[static_cast<std::size_t>(from)])
        if (s.edges[static_cast<std::size_t>(ei)].to == to)
          return &s.A[static_cast<std::size_t>(s.edges[static_cast<std::size_t>(ei)].mat)];
      return nullptr;
    };
    for (int x = 0; x < K && sr.products < 2 * budget; ++x)
      for (int y = 0; y < K && sr.products < 2 * budget; ++y) {
        if (x == y) continue;
        const Eigen::MatrixXd* xx = edge_mat(x, x);
        const Eigen::MatrixXd* xy = edge_mat(x, y);
        const Eigen::MatrixXd* yy = edge_mat(y, y);
        const Eigen::MatrixXd* yx = edge_mat(y, x);
        if (!xx || !xy || !yy || !yx) continue;
        // Pattern: y x^i ... : x (i times, the first entered from y), then y (j times, the first from x).
        Eigen::MatrixXd Xi = *yx;  // x entered from y
        std::vector<int> nodes{x};
        for (int i = 1; i <= J; ++i) {
          if (i > 1) {
            Xi = (*xx) * Xi;
            nodes.push_back(x);
          }
          Eigen::MatrixXd Yj = (*xy) * Xi;
          std::vector<int> nj = nodes;
          nj.push_back(y);
          sr.products += 2;
          for (int j = 1; j <= J; ++j) {
            if (j > 1) {
              Yj = (*yy) * Yj;
              nj.push_back(y);
              ++sr.products;
            }
            if (i + j > L) sr.consider(Yj, nj);
          }
        }
      }
    if (opt.switching == Switching::newest_wins)
      for (int x = 0; x < K && sr.products < 3 * budget; ++x)
        for (int y = x + 1; y < K && sr.products < 3 * budget; ++y) {
          // x, x+1, .., y, then y held j - 1 more steps, back to x.
          Eigen::MatrixXd P = *edge_mat(y, x);
          std::vector<int> nodes{x};
          for (int v = x + 1; v <= y; ++v) {
            P = (*edge_mat(v - 1, v)) * P;
            nodes.push_back(v);
            ++sr.products;
          }
          for (int j = 1; j <= J; ++j) {
            if (j > 1) {
              P = (*edge_mat(y, y)) * P;
              nodes.push_back(y);
              ++sr.products;
            }
            if (static_cast<int>(nodes.size()) > L) sr.consider(P, nodes);
          }
        }
  }
  r.products = sr.products;
  r.worst = sr.best;
  r.jsr_lower = sr.best.rate;
  // Upper bound: the largest induced 2-norm (P = I), then the SDP's Lyapunov functions.
  double upper = 0;
  for (const auto& e : s.edges) upper = std::max(upper, norm2(s.A[static_cast<std::size_t>(e.mat)]));
  r.jsr_upper = upper;
  const bool md_ok = sdp_work(s, true) <= opt.max_sdp_work;
  const bool common_ok = sdp_work(s, false) <= opt.max_sdp_work;
  std::string sdp_text;
  if (md_ok || common_ok) {
    const bool md = md_ok;
    double lo = r.jsr_lower, hi = upper;
    int solved = 0;
    std::string last_status;
    std::vector<double> tries;
    auto attempt = [&](double g) {
      double t = 0;
      auto P = solve_lmis(s, md, g, &t, &last_status);
      ++solved;
      tries.push_back(g);
      bool ok = false;
      if (P) {
        if (auto c = verify_certificate(s, *P, md)) {
          if (c->gamma < hi) {
            hi = c->gamma;
            r.cert = c;
          }
          ok = c->gamma <= g * (1 + 1e-6);
        }
      }
      if (!ok) lo = std::max(lo, g);  // no such quadratic function at g (or not verified): search above
    };
    if (r.jsr_lower < 1.0 && hi >= 1.0) attempt(1.0);
    for (int it = 0; it < opt.bisection_steps && hi > lo * (1 + 1e-4); ++it) attempt(0.5 * (lo + hi));
    r.jsr_upper = hi;
    sdp_text =
        fmt::format("{} quadratic Lyapunov function{} by SDP (CSDP, {} solves at gamma {}), re-checked in long double",
                    md ? "mode-dependent" : "common",
                    md ? fmt::format("s (one per previous round trip, {} nodes)", s.ages.size()) : "", solved, [&] {
                      std::string o;
                      for (double g : tries) o += (o.empty() ? "" : ", ") + fmt::format("{:.6g}", g);
                      return o;
                    }());
  } else {
    sdp_text = fmt::format(
        "no SDP: the LMIs of {} states would cost about {:.2g} flops per interior-point iteration (> {:.2g}); upper "
        "bound the largest induced 2-norm",
        s.states, sdp_work(s, false), opt.max_sdp_work);
  }
  if (!r.cert) r.jsr_upper = std::max(r.jsr_upper, 0.0);
  r.method = fmt::format(
      "switched linear system ({}): {} nodes, {} edges, {} states ({} in the realisation, {} unread, {} at rest); "
      "lower bound: every cycle up to {} steps and longer two-level{} patterns ({} products); upper bound: {}",
      switching_name(opt.switching), r.nodes, r.edges, r.states, r.full_states, r.unread_tail, r.at_rest, L,
      opt.switching == Switching::newest_wins ? " and ramp" : "", r.products, sdp_text);
  if (r.cert && r.jsr_upper < 1.0)
    r.verdict = Verdict::certified;
  else if (r.jsr_lower > 1.0 + 1e-9)
    r.verdict = Verdict::not_stable;
  else {
    r.verdict = Verdict::undecided;
    r.undecided_hint = md_ok || common_ok
                           ? "a longer pattern search or a richer Lyapunov function (products of steps, a polynomial "
                             "one) would decide it"
                           : "the SDP is above the work bound: a shorter range or a longer T would let it run";
  }
  if (r.jsr_upper < r.jsr_lower) r.jsr_upper = r.jsr_lower;  // (rounding: a verified upper bound is never below)
  return r;
}

RangeSearch search_range(const LoopModel& m, SwitchedOptions opt, int limit) {
  RangeSearch rs;
  const int dmin = opt.dmin;
  for (int dmax = dmin; dmax <= limit; ++dmax) {
    opt.dmax = dmax;
    SwitchedResult r;
    try {
      r = analyze_switched(m, opt);
    } catch (const InputError& e) {
      rs.limited = true;
      rs.stop_reason = e.what();
      return rs;
    }
    const Verdict v = r.verdict;
    rs.steps.emplace_back(dmax, std::move(r));
    if (v == Verdict::certified && (!rs.certified_max || *rs.certified_max == dmax - 1)) rs.certified_max = dmax;
    if (v == Verdict::not_stable) {
      rs.unstable_min = dmax;
      return rs;
    }
  }
  rs.limited = true;
  rs.stop_reason = fmt::format("no counterexample up to {} samples", limit);
  return rs;
}

}  // namespace wncs::loop
