#include "wncs/tds/dde.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "wncs/core/error.hpp"

namespace wncs::tds {

double Dde::max_delay() const {
  double m = 0.0;
  for (double t : delays) m = std::max(m, t);
  return m;
}

Dde Dde::with_delay(double tau) const {
  Dde d = *this;
  for (double& t : d.delays) t = tau;
  return d;
}

void validate(const Dde& d, const std::string& what) {
  const auto n = d.A0.rows();
  if (n < 1 || d.A0.cols() != n)
    throw InputError(
        fmt::format("{}: A0 must be a non-empty square matrix, got {}x{}", what, d.A0.rows(), d.A0.cols()));
  if (!d.A0.allFinite()) throw InputError(fmt::format("{}: A0 must hold finite numbers", what));
  if (d.A.size() != d.delays.size())
    throw InputError(fmt::format("{}: A must hold one matrix per delay, got {} matrices and {} delays", what,
                                 d.A.size(), d.delays.size()));
  if (d.A.empty()) throw InputError(fmt::format("{}: needs at least one delay", what));
  for (std::size_t k = 0; k < d.A.size(); ++k) {
    if (d.A[k].rows() != n || d.A[k].cols() != n)
      throw InputError(
          fmt::format("{}: A[{}] must be {}x{} like A0, got {}x{}", what, k + 1, n, n, d.A[k].rows(), d.A[k].cols()));
    if (!d.A[k].allFinite()) throw InputError(fmt::format("{}: A[{}] must hold finite numbers", what, k + 1));
    if (!std::isfinite(d.delays[k]) || d.delays[k] < 0)
      throw InputError(fmt::format("{}: delay {} must be finite and >= 0, got {}", what, k + 1, d.delays[k]));
  }
}

Eigen::MatrixXcd characteristic_matrix(const Dde& d, cplx s) {
  const auto n = d.A0.rows();
  Eigen::MatrixXcd M = -d.A0.cast<cplx>();
  M.diagonal().array() += s;
  for (std::size_t k = 0; k < d.A.size(); ++k) M -= std::exp(-s * d.delays[k]) * d.A[k].cast<cplx>();
  (void)n;
  return M;
}

Eigen::MatrixXcd characteristic_matrix_ds(const Dde& d, cplx s) {
  const auto n = d.A0.rows();
  Eigen::MatrixXcd M = Eigen::MatrixXcd::Identity(n, n);
  for (std::size_t k = 0; k < d.A.size(); ++k) M += (d.delays[k] * std::exp(-s * d.delays[k])) * d.A[k].cast<cplx>();
  return M;
}

Dde loop_dde(const System& sys, double tau, PiModel model) {
  if (!std::isfinite(tau) || tau < 0) throw InputError(fmt::format("tau must be finite and >= 0, got {}", tau));
  const Poly s_poly{0.0, 1.0};
  const Poly P = s_poly * sys.plant.tf.den;                                      // s den(s)
  const Poly Q = Poly{continuous_ki(sys, model), sys.pi.kp} * sys.plant.tf.num;  // (Kp s + ki_c) num(s)
  const int m = P.degree();
  if (m < 1) throw InputError("plant.den: the loop has no dynamics (den is the zero polynomial)");
  if (Q.degree() >= m)
    throw InputError(
        fmt::format("plant: the loop DDE would be neutral (deg (Kp s + Ki) num = {} >= deg s den = {}); "
                    "only retarded DDEs are supported",
                    Q.degree(), m));
  const double lead = P.lead();
  Dde d;
  d.A0 = Eigen::MatrixXd::Zero(m, m);
  Eigen::MatrixXd A1 = Eigen::MatrixXd::Zero(m, m);
  for (int i = 0; i + 1 < m; ++i) d.A0(i, i + 1) = 1.0;
  for (int j = 0; j < m; ++j) d.A0(m - 1, j) = -P.c[static_cast<std::size_t>(j)] / lead;
  for (int j = 0; j <= Q.degree(); ++j) A1(m - 1, j) = -Q.c[static_cast<std::size_t>(j)] / lead;
  d.A = {A1};
  d.delays = {tau};
  return d;
}

Dde DdeSpec::at(double tau) const {
  if (!std::isfinite(tau) || tau < 0) throw InputError(fmt::format("tau must be finite and >= 0, got {}", tau));
  if (!single_delay())
    throw InputError(
        fmt::format("--tau/--sweep replace the delay of a single-delay system, but [dde] of {} has {} "
                    "delays; give them in [dde].delays",
                    source, dde.delays.size()));
  return dde.with_delay(tau + (from_loop ? dead_time : 0.0));
}

namespace {
Eigen::MatrixXd to_matrix(const std::vector<std::vector<double>>& rows) {
  Eigen::MatrixXd M(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.front().size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < rows[i].size(); ++j)
      M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
  return M;
}
}  // namespace

bool is_paper_system(const System& s) {
  return s.plant.tf.num == Poly{4.159} && s.plant.tf.den == Poly{3.888, 1.0} && s.pi.kp == 1.69 && s.pi.ki == 0.1488 &&
         s.T == 0.02 && s.plant.dead_time == 0.0;
}

DdeSpec dde_from_config(const Config& cfg, double default_tau, PiModel model) {
  const System sys = system_from_config(cfg);
  DdeSpec spec;
  spec.source = cfg.source();
  if (cfg.has("dde")) {
    cfg.require_known_keys("dde", {"A0", "A", "delays"});
    auto a0 = cfg.matrix("dde.A0");
    if (!a0) cfg.fail("dde.A0", "is required in [dde] (the n x n matrix of x(t))");
    auto a = cfg.matrices("dde.A");
    if (!a) cfg.fail("dde.A", "is required in [dde] (one n x n matrix per delay)");
    auto delays = cfg.numbers("dde.delays");
    if (!delays) cfg.fail("dde.delays", "is required in [dde] (one delay per matrix in A)");
    Dde d;
    d.A0 = to_matrix(*a0);
    if (d.A0.rows() != d.A0.cols())
      cfg.fail("dde.A0", fmt::format("must be square, got {}x{}", d.A0.rows(), d.A0.cols()));
    // Bounds on the work: analyze roots handles n = 1000 in seconds (structured shift-invert);
    // analyze tcrit, whose scan costs n^3 per point, has its own, lower bound (kMaxCrossingStates).
    if (d.A0.rows() > kMaxDdeStates)
      cfg.fail("dde.A0", fmt::format("has {} states; at most {} are supported", d.A0.rows(), kMaxDdeStates));
    if (a->size() > kMaxDdeDelays)
      cfg.fail("dde.A", fmt::format("holds {} delay matrices; at most {} are supported", a->size(), kMaxDdeDelays));
    if (a->empty()) cfg.fail("dde.A", "must hold at least one matrix");
    for (std::size_t k = 0; k < a->size(); ++k) {
      const auto& mk = (*a)[k];
      if (mk.empty() || mk.front().empty()) cfg.fail("dde.A", fmt::format("matrix {} is empty", k + 1));
      for (const auto& row : mk)
        if (row.size() != mk.front().size())
          cfg.fail("dde.A", fmt::format("matrix {} has rows of different lengths", k + 1));
      Eigen::MatrixXd M = to_matrix(mk);
      if (M.rows() != d.A0.rows() || M.cols() != d.A0.cols())
        cfg.fail("dde.A", fmt::format("matrix {} must be {}x{} like A0, got {}x{}", k + 1, d.A0.rows(), d.A0.cols(),
                                      M.rows(), M.cols()));
      d.A.push_back(std::move(M));
    }
    if (delays->size() != d.A.size())
      cfg.fail("dde.delays",
               fmt::format("must hold one delay per matrix in A ({}), got {}", d.A.size(), delays->size()));
    for (std::size_t k = 0; k < delays->size(); ++k)
      if (!((*delays)[k] >= 0))
        cfg.fail("dde.delays", fmt::format("must be >= 0, got {} (element {})", (*delays)[k], k + 1));
    d.delays = *delays;
    validate(d, fmt::format("[dde] of {}", cfg.source()));
    spec.dde = std::move(d);
    spec.from_loop = false;
    return spec;
  }
  spec.dead_time = sys.plant.dead_time;
  spec.model = model;
  spec.kp = sys.pi.kp;
  spec.ki_c = continuous_ki(sys, model);
  spec.dde = loop_dde(sys, default_tau + spec.dead_time, model);
  spec.is_paper = is_paper_system(sys);
  return spec;
}

}  // namespace wncs::tds
