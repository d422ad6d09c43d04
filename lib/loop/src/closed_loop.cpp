#include "wncs/loop/closed_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "wncs/approx/series.hpp"
#include "wncs/core/error.hpp"

namespace wncs::loop {

namespace {

/// Observable canonical realisation of a strictly proper H(q) = sum_{k>=1} n_k q^k / (1 + sum a_k q^k):
/// x(k+1) = A x(k) + B u(k), y(k) = x_1(k).
struct Realisation {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
};

Realisation realise(const QTf& h, std::string_view what) {
  if (h.den.empty() || h.den[0] != 1.0) throw InputError(fmt::format("{}: denominator must start with 1", what));
  if (!h.num.empty() && h.num[0] != 0.0)
    throw InputError(fmt::format("{} must be strictly proper in z (no direct feedthrough)", what));
  const std::size_t m = std::max<std::size_t>(std::max(h.num.size(), h.den.size()), 2) - 1;
  Realisation r{Eigen::MatrixXd::Zero(static_cast<long>(m), static_cast<long>(m)),
                Eigen::VectorXd::Zero(static_cast<long>(m))};
  for (std::size_t i = 0; i < m; ++i) {
    const auto ii = static_cast<long>(i);
    if (i + 1 < h.den.size()) r.A(ii, 0) = -h.den[i + 1];
    if (i + 1 < m) r.A(ii, ii + 1) = 1.0;
    if (i + 1 < h.num.size()) r.B(ii) = h.num[i + 1];
  }
  return r;
}

QTf to_q(const discretize::DiscreteTf& g) { return {g.num, g.den}; }

}  // namespace

LoopModel::LoopModel(const System& sys, const LoopOptions& opt) : sys_(sys), opt_(opt) {
  if (!(sys.T > 0) || !std::isfinite(sys.T)) throw InputError(fmt::format("sampling.T must be > 0, got {}", sys.T));
  if (!(opt.tm_fixed >= 0) || !std::isfinite(opt.tm_fixed))
    throw InputError(fmt::format("--tm must be finite and >= 0, got {}", opt.tm_fixed));
  if (!(opt.tm_min >= 0) || !(opt.tm_max >= opt.tm_min) || !(opt.tm_max <= 3600))
    throw InputError(
        fmt::format("t_m range must satisfy 0 <= tm_min <= tm_max <= 3600 s, got [{}, {}]", opt.tm_min, opt.tm_max));
  plant_ = to_q(discretize::discretize_plant(sys.plant, sys.T, discretize::Method::zoh));
  realise(plant_, "the ZOH plant");  // validates
  if (opt.predictor == Predictor::csp || opt.predictor == Predictor::asp) {
    filter_ = discretize::predictor_filter(approx::series_by_name(opt.series, opt.config), sys.plant, sys.T);
    nb_ = static_cast<int>(filter_.num.size());
    na_ = static_cast<int>(filter_.den.size());
    predictor_filter(effective_tm(opt.tm_min));  // validates the filter at one delay
  } else if (opt.predictor == Predictor::dsp) {
    model_ = to_q(discretize::discretize_plant(sys.plant, sys.T, opt.dsp_model));
    realise(model_, "the dsp plant model (use zoh or euler)");
    line_ = static_cast<int>(std::ceil(opt.tm_max / sys.T - 1e-9));
    if (line_ > 100000)
      throw InputError(fmt::format("t_m max {} s makes a delay line of {} samples (> 100000)", opt.tm_max, line_));
  }
}

double LoopModel::effective_tm(double tm) const {
  if (opt_.predictor == Predictor::csp) return opt_.tm_fixed;
  if (!std::isfinite(tm)) throw InputError(fmt::format("t_m must be finite, got {}", tm));
  return std::clamp(tm, opt_.tm_min, opt_.tm_max);
}

QTf LoopModel::predictor_filter(double tm) const {
  const double t = effective_tm(tm);
  switch (opt_.predictor) {
    case Predictor::none: return {};
    case Predictor::csp:
    case Predictor::asp: {
      auto c = discretize::evaluate(filter_, t);
      // controller.c predictor_step: y(k+1) = b0 u(k) + sum_{j>=1} b_j u(k+1-j) - sum a_j y(k+1-j).
      QTf q;
      q.den = c.den;
      q.num.assign(std::max<std::size_t>(c.num.size(), 2), 0.0);
      for (std::size_t j = 0; j < c.num.size(); ++j) q.num[j == 0 ? 1 : j] += c.num[j];
      return q;
    }
    case Predictor::dsp: {
      // G_hat(q) (1 - delay(q)), delay = q^n or (1 - f) q^n + f q^(n+1).
      const double x = std::clamp(t / sys_.T, 0.0, static_cast<double>(line_));
      std::vector<double> dl;
      if (opt_.fractional) {
        const int n = static_cast<int>(std::floor(x));
        const double f = x - n;
        dl.assign(static_cast<std::size_t>(n) + 2, 0.0);
        dl[static_cast<std::size_t>(n)] = 1.0 - f;
        dl[static_cast<std::size_t>(n) + 1] = f;
      } else {
        const int n = static_cast<int>(std::lround(x));
        dl.assign(static_cast<std::size_t>(n) + 1, 0.0);
        dl[static_cast<std::size_t>(n)] = 1.0;
      }
      std::vector<double> one_minus(dl.size(), 0.0);
      for (std::size_t i = 0; i < dl.size(); ++i) one_minus[i] = (i == 0 ? 1.0 : 0.0) - dl[i];
      QTf q;
      q.den = model_.den;
      q.num.assign(model_.num.size() + one_minus.size() - 1, 0.0);
      for (std::size_t i = 0; i < model_.num.size(); ++i)
        for (std::size_t j = 0; j < one_minus.size(); ++j) q.num[i + j] += model_.num[i] * one_minus[j];
      return q;
    }
  }
  return {};
}

int LoopModel::plant_states() const { return static_cast<int>(realise(plant_, "plant").A.rows()); }

int LoopModel::states(int buffer) const {
  const int np = static_cast<int>(realise(plant_, "plant").A.rows());
  int n = np + buffer + 1;
  if (opt_.predictor == Predictor::csp || opt_.predictor == Predictor::asp)
    n += std::max(nb_ - 2, 0) + std::max(na_ - 1, 1);
  else if (opt_.predictor == Predictor::dsp)
    n += static_cast<int>(realise(model_, "model").A.rows()) + line_ + 1;
  return n;
}

ClosedLoop LoopModel::closed_loop(int d, double tm, int buffer) const {
  if (buffer < 0) buffer = d;
  if (d < 0 || d > buffer) throw InputError(fmt::format("round trip must be 0..{} samples, got {}", buffer, d));
  const Realisation p = realise(plant_, "the ZOH plant");
  const long np = p.A.rows(), lb = buffer;
  const long n = states(buffer);
  const long w0 = np, iI = np + lb, p0 = iI + 1;
  using Row = Eigen::RowVectorXd;
  auto unit = [&](long i) {
    Row r = Row::Zero(n);
    r(i) = 1.0;
    return r;
  };
  ClosedLoop cl;
  cl.A = Eigen::MatrixXd::Zero(n, n);
  cl.B = Eigen::VectorXd::Zero(n);
  const Row cy = unit(0);  // y(k) = xp_1
  const Row yd = d == 0 ? cy : unit(w0 + d - 1);
  Row ysp = Row::Zero(n);

  // Predictor output row (state only: the runtime's y is computed in the previous step).
  long nu = 0, nm = 0;
  double tmv = effective_tm(tm);
  QTf f = predictor_filter(tmv);
  Realisation m;
  if (opt_.predictor == Predictor::csp || opt_.predictor == Predictor::asp) {
    nu = std::max(nb_ - 2, 0);
    ysp = unit(p0 + nu);
  } else if (opt_.predictor == Predictor::dsp) {
    m = realise(model_, "model");
    nm = m.A.rows();
    const long r0 = p0 + nm;  // r_j = m(k - j) at r0 + j - 1
    const double x = std::clamp(tmv / sys_.T, 0.0, static_cast<double>(line_));
    auto past = [&](long j) { return j == 0 ? unit(p0) : unit(r0 + j - 1); };
    if (opt_.fractional) {
      const long k = static_cast<long>(std::floor(x));
      const double fr = x - static_cast<double>(k);
      ysp = unit(p0) - (1.0 - fr) * past(k) - fr * past(k + 1);
    } else {
      ysp = unit(p0) - past(std::lround(x));
    }
  }
  // e2 = r - y_d - y_sp (eq. (13)); u = Kp e2 + Ki I (eq. (3), Algorithm 1 lines 9-14).
  const Row e2 = -yd - ysp;
  const double kp = sys_.pi.kp, ki = sys_.pi.ki;
  const Row u = kp * e2 + ki * unit(iI);
  const double ur = kp;
  // Plant.
  cl.A.block(0, 0, np, np) = p.A;
  cl.A.block(0, 0, np, n) += p.B * u;
  cl.B.segment(0, np) = p.B * ur;
  // Buffer of past outputs.
  if (lb > 0) {
    cl.A.row(w0) = cy;
    for (long j = 1; j < lb; ++j) cl.A(w0 + j, w0 + j - 1) = 1.0;
  }
  // Integral sum.
  cl.A.row(iI) = unit(iI) + e2;
  cl.B(iI) = 1.0;
  if (opt_.predictor == Predictor::csp || opt_.predictor == Predictor::asp) {
    const long ny = std::max(na_ - 1, 1), y0 = p0 + nu;
    if (nu > 0) {
      cl.A.row(p0) = u;
      cl.B(p0) = ur;
      for (long j = 1; j < nu; ++j) cl.A(p0 + j, p0 + j - 1) = 1.0;
    }
    // y(k+1) = n_1 u(k) + sum_{j>=2} n_j u(k+1-j) - sum_{j>=1} a_j y(k+1-j)
    Row row = (f.num.size() > 1 ? f.num[1] : 0.0) * u;
    for (std::size_t j = 2; j < f.num.size(); ++j) row(p0 + static_cast<long>(j) - 2) += f.num[j];
    for (std::size_t j = 1; j < f.den.size(); ++j) row(y0 + static_cast<long>(j) - 1) -= f.den[j];
    cl.A.row(y0) = row;
    cl.B(y0) = (f.num.size() > 1 ? f.num[1] : 0.0) * ur;
    for (long j = 1; j < ny; ++j) cl.A(y0 + j, y0 + j - 1) = 1.0;
    if (std::all_of(f.num.begin(), f.num.end(), [](double v) { return v == 0.0; }))
      for (long j = 0; j < ny; ++j) cl.at_rest.push_back(y0 + j);  // no input: the recursion stays at rest
  } else if (opt_.predictor == Predictor::dsp) {
    const long r0 = p0 + nm;
    cl.A.block(p0, p0, nm, nm) = m.A;
    cl.A.block(p0, 0, nm, n) += m.B * u;
    cl.B.segment(p0, nm) = m.B * ur;
    cl.A.row(r0) = unit(p0);
    for (long j = 1; j <= line_; ++j) cl.A(r0 + j, r0 + j - 1) = 1.0;
  }
  cl.Ce = -cy;
  cl.Cu = u;
  cl.Du = ur;
  cl.yd_state = d == 0 ? 0 : w0 + d - 1;
  return cl;
}

Eigen::MatrixXd moving_part(const ClosedLoop& cl) {
  if (cl.at_rest.empty()) return cl.A;
  std::vector<long> keep;
  for (long i = 0; i < cl.A.rows(); ++i)
    if (std::find(cl.at_rest.begin(), cl.at_rest.end(), i) == cl.at_rest.end()) keep.push_back(i);
  Eigen::MatrixXd M(static_cast<long>(keep.size()), static_cast<long>(keep.size()));
  for (std::size_t r = 0; r < keep.size(); ++r)
    for (std::size_t c = 0; c < keep.size(); ++c)
      M(static_cast<long>(r), static_cast<long>(c)) = cl.A(keep[r], keep[c]);
  return M;
}

double spectral_radius(const Eigen::MatrixXd& A) {
  if (A.rows() == 0) return 0.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

std::vector<std::complex<double>> poles(const Eigen::MatrixXd& A) {
  if (A.rows() == 0) return {};
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  std::vector<std::complex<double>> v(es.eigenvalues().begin(), es.eigenvalues().end());
  std::sort(v.begin(), v.end(), [](auto a, auto b) { return std::abs(a) > std::abs(b); });
  return v;
}

}  // namespace wncs::loop
