// Delay sweeps (Fig. 9): the grid is cut into contiguous chunks computed by std::threads; at every delay the
// spectral method (fixed order, chosen once) gives candidates that Newton refines, so no root is missed; a
// sequential pass then continues each root's identity from one delay to the next by matching.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <thread>

#include "spectral.hpp"
#include "wncs/core/error.hpp"
#include "wncs/tds/roots.hpp"

namespace wncs::tds {

namespace {

/// Assign branch ids to b.roots by matching its upper-half-plane roots (Im >= 0) against the predicted positions
/// of the previous point's (greedy on distance); a root in the lower half plane shares its conjugate's id.
void match(const std::vector<cplx>& pred, const std::vector<int>& pred_id, SweepPoint& b, int& next_id) {
  const std::size_t m = b.roots.size();
  b.branch.assign(m, -1);
  struct Pair {
    double dist;
    std::size_t i, j;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < pred.size(); ++i)
    for (std::size_t j = 0; j < m; ++j)
      if (b.roots[j].s.imag() >= 0) pairs.push_back({std::abs(pred[i] - b.roots[j].s), i, j});
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.dist != y.dist ? x.dist < y.dist : (x.i != y.i ? x.i < y.i : x.j < y.j);
  });
  std::vector<bool> used(pred.size(), false);
  for (const auto& p : pairs) {
    if (used[p.i] || b.branch[p.j] >= 0) continue;
    used[p.i] = true;
    b.branch[p.j] = pred_id[p.i];
  }
  for (std::size_t j = 0; j < m; ++j)
    if (b.roots[j].s.imag() >= 0 && b.branch[j] < 0) b.branch[j] = next_id++;
  for (std::size_t j = 0; j < m; ++j) {
    if (b.roots[j].s.imag() >= 0) continue;
    for (std::size_t q = 0; q < m; ++q)
      if (b.roots[q].s == std::conj(b.roots[j].s)) b.branch[j] = b.branch[q];
    if (b.branch[j] < 0) b.branch[j] = next_id++;  // its partner was cut off at K
  }
}

/// Newton from the previous delay's roots (upper half plane, linearly extrapolated when `extrapolate`).
/// Returns an empty list when any root fails, two meet, or fewer than wanted remain: the caller then uses
/// the spectral method.
std::vector<Root> continue_roots(const Dde& d, const std::vector<Root>& prev, const std::vector<Root>& prev2,
                                 double ratio, bool extrapolate, const RootsOptions& opt) {
  // A Newton step longer than a third of the distance between two tracked roots may have jumped branches.
  double spacing = INFINITY;
  for (std::size_t a = 0; a < prev.size(); ++a)
    for (std::size_t b = a + 1; b < prev.size(); ++b) spacing = std::min(spacing, std::abs(prev[a].s - prev[b].s));
  std::vector<Root> up;
  for (std::size_t j = 0; j < prev.size(); ++j) {
    if (prev[j].s.imag() < 0) continue;
    cplx s0 = prev[j].s;
    if (extrapolate && !prev2.empty()) {  // velocity from the nearest root of the delay before
      cplx near = prev2.front().s;
      for (const auto& q : prev2)
        if (std::abs(q.s - prev[j].s) < std::abs(near - prev[j].s)) near = q.s;
      s0 += (prev[j].s - near) * ratio;
    }
    if (prev[j].s.imag() == 0.0) s0 = cplx(s0.real(), 0.0);
    NewtonResult nr = newton_refine(d, s0, opt.tol, 12);
    if (!nr.converged || !(nr.root.residual <= opt.keep_residual)) return {};
    Root r = nr.root;
    if (std::abs(r.s - prev[j].s) > spacing / 3) return {};
    if (std::abs(r.s.imag()) <= 1e-12 * (root_unit(d) + std::abs(r.s))) r.s = cplx(r.s.real(), 0.0);
    if ((r.s.imag() == 0.0) != (prev[j].s.imag() == 0.0)) return {};  // a pair met the real axis: recompute
    for (const auto& u : up)
      if (std::abs(u.s - r.s) <= 1e-8 * (root_unit(d) + std::abs(r.s))) return {};
    up.push_back(r);
  }
  std::vector<Root> all;
  for (const auto& r : up) {
    all.push_back(r);
    if (r.s.imag() != 0.0) all.push_back(Root{std::conj(r.s), r.residual, r.newton_iterations});
  }
  std::sort(all.begin(), all.end(), [](const Root& a, const Root& b) {
    return a.s.real() != b.s.real() ? a.s.real() > b.s.real() : a.s.imag() > b.s.imag();
  });
  if (all.size() < prev.size()) return {};
  return all;
}

}  // namespace

SweepResult sweep_roots(const Dde& d, const std::vector<double>& taus, const SweepOptions& opt) {
  validate(d);
  if (d.delays.size() != 1)
    throw InputError(fmt::format("a delay sweep needs a single-delay DDE, got {} delays", d.delays.size()));
  if (taus.empty()) throw InputError("the delay grid is empty");
  for (double t : taus)
    if (!std::isfinite(t) || t < 0)
      throw InputError(fmt::format("every delay of the sweep must be finite and >= 0, got {}", t));
  if (opt.threads < 1) throw InputError(fmt::format("threads must be >= 1, got {}", opt.threads));

  SweepResult res;
  RootsOptions ro = opt.roots;
  if (ro.order == 0) {
    // Choose the order once, as the larger of the orders the two ends of the grid need.
    const double tmax = *std::max_element(taus.begin(), taus.end());
    const double tmin = *std::min_element(taus.begin(), taus.end());
    const RootsResult r1 = rightmost_roots(d.with_delay(tmax > 0 ? tmax : 1.0), ro);
    const RootsResult r0 = rightmost_roots(d.with_delay(tmin > 0 ? tmin : tmax), ro);
    ro.order = std::max({r0.order, r1.order, 2});
  }
  res.order = ro.order;
  res.points.resize(taus.size());

  const std::size_t total = taus.size();
  // Fixed chunks (independent of the thread count, so the output is too): each chunk starts with the spectral
  // method and continues by Newton from the previous delay's roots, extrapolated; a failed or duplicate Newton
  // falls back to the spectral method at that delay.
  const std::size_t chunk = static_cast<std::size_t>(std::max(1, opt.recheck));
  const std::size_t nchunks = (total + chunk - 1) / chunk;
  const std::size_t nthreads = std::min<std::size_t>(static_cast<std::size_t>(opt.threads), nchunks);
  RootsOptions wide = ro;  // track a few more roots than reported, so that overtaking ones are seen
  wide.count = ro.count + 4;
  std::atomic<std::size_t> done{0};
  std::vector<std::exception_ptr> errors(nthreads);
  auto spectral = [&](double tau) {
    RootsResult r = rightmost_roots(d.with_delay(tau), wide);
    if (static_cast<int>(r.roots.size()) < ro.count) {  // the fixed order was not enough here: search
      RootsOptions auto_order = wide;
      auto_order.order = 0;
      r = rightmost_roots(d.with_delay(tau), auto_order);
    }
    return r.roots;
  };
  auto work = [&](std::size_t t) {
    try {
      for (std::size_t c = t; c < nchunks; c += nthreads) {
        std::vector<Root> prev, prev2;
        for (std::size_t i = c * chunk; i < std::min(total, (c + 1) * chunk); ++i) {
          std::vector<Root> cur;
          // Continue only over small relative steps (roots of the delay chains scale like 1 / tau).
          const bool small_step = i > 0 && std::abs(taus[i] - taus[i - 1]) <= 0.05 * taus[i - 1];
          if (!prev.empty() && small_step)
            cur = continue_roots(d.with_delay(taus[i]), prev, prev2,
                                 i >= 2 ? (taus[i] - taus[i - 1]) / (taus[i - 1] - taus[i - 2]) : 0.0,
                                 i >= c * chunk + 2, wide);
          if (cur.empty()) cur = spectral(taus[i]);
          prev2 = std::move(prev);
          prev = cur;
          SweepPoint& p = res.points[i];
          p.tau = taus[i];
          p.roots = cut_roots(std::move(cur), ro.count);
          p.converged = static_cast<int>(p.roots.size()) >= ro.count;
          const std::size_t k = ++done;
          if (t == 0 && opt.progress) opt.progress(k, total);
        }
      }
    } catch (...) {
      errors[t] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < nthreads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);

  // Identity: predict each branch linearly from its last two positions, then match.
  int next_id = 0;
  std::vector<cplx> last, before;
  std::vector<int> ids;
  for (std::size_t i = 0; i < total; ++i) {
    SweepPoint& p = res.points[i];
    res.converged = res.converged && p.converged;
    std::vector<cplx> pred = last;
    if (i >= 2) {
      const double h1 = taus[i] - taus[i - 1], h0 = taus[i - 1] - taus[i - 2];
      for (std::size_t j = 0; j < pred.size(); ++j)
        if (j < before.size() && h0 > 0) pred[j] = last[j] + (last[j] - before[j]) * (h1 / h0);
    }
    match(pred, ids, p, next_id);
    // Carry the upper-half-plane roots (with their previous positions) to the next step.
    std::vector<cplx> nlast, nbefore;
    std::vector<int> nids;
    for (std::size_t j = 0; j < p.roots.size(); ++j) {
      if (p.roots[j].s.imag() < 0) continue;
      nids.push_back(p.branch[j]);
      nlast.push_back(p.roots[j].s);
      cplx prev = p.roots[j].s;
      for (std::size_t q = 0; q < ids.size(); ++q)
        if (ids[q] == p.branch[j]) prev = last[q];
      nbefore.push_back(prev);
    }
    ids = std::move(nids);
    last = std::move(nlast);
    before = std::move(nbefore);
  }
  res.branches = next_id;
  return res;
}

}  // namespace wncs::tds
