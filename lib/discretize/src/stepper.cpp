// The plant stepped exactly between ticks (stepper.hpp); moved from lib/sim's event loop unchanged.
#include "wncs/discretize/stepper.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

namespace wncs::discretize {

struct PlantStepper::Impl {
  int n = 0;
  Eigen::VectorXd c;
  struct Step {
    Eigen::MatrixXd ad;
    Eigen::VectorXd bd;
  };
  Step full, first, second;  // over T; over [0, frac); over [frac, T)
  int delay_ticks = 0;       // whole ticks of the plant's own dead time
  bool split = false;
  Eigen::VectorXd x;            // state at the current tick
  std::vector<double> applied;  // applied inputs, newest last; the dead time reads older entries

  static Step make(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double h) {
    const int n = static_cast<int>(a.rows());
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n + 1, n + 1);
    m.topLeftCorner(n, n) = a * h;
    m.topRightCorner(n, 1) = b * h;
    Eigen::MatrixXd e = m.exp();
    return {e.topLeftCorner(n, n), e.topRightCorner(n, 1)};
  }

  Impl(const Plant& p, double T) {
    const Poly& den = p.tf.den;
    const Poly& num = p.tf.num;
    n = den.degree();
    double lead = den.lead();
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i + 1 < n; ++i) a(i, i + 1) = 1.0;
    for (int j = 0; j < n; ++j) a(n - 1, j) = -den.c[static_cast<std::size_t>(j)] / lead;
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
    b(n - 1) = 1.0;
    c = Eigen::VectorXd::Zero(n);
    for (int j = 0; j <= num.degree(); ++j) c(j) = num.c[static_cast<std::size_t>(j)] / lead;
    full = make(a, b, T);
    double ticks = p.dead_time / T;
    delay_ticks = static_cast<int>(std::floor(ticks + 1e-12));
    double frac = p.dead_time - delay_ticks * T;
    if (frac > 1e-12 * T && frac < T * (1 - 1e-12)) {
      split = true;
      first = make(a, b, frac);
      second = make(a, b, T - frac);
    }
    reset();
  }

  void reset() {
    x = Eigen::VectorXd::Zero(n);
    applied.assign(static_cast<std::size_t>(delay_ticks) + 2, 0.0);
  }
  double applied_at(int back) const { return applied[applied.size() - 1 - static_cast<std::size_t>(back)]; }
};

PlantStepper::PlantStepper(const Plant& plant, double T) : impl_(std::make_unique<Impl>(plant, T)) {}
PlantStepper::PlantStepper(const PlantStepper& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}
PlantStepper& PlantStepper::operator=(const PlantStepper& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}
PlantStepper::PlantStepper(PlantStepper&&) noexcept = default;
PlantStepper& PlantStepper::operator=(PlantStepper&&) noexcept = default;
PlantStepper::~PlantStepper() = default;

double PlantStepper::output() const { return impl_->c.dot(impl_->x); }

void PlantStepper::step(double u) {
  Impl& m = *impl_;
  m.applied.erase(m.applied.begin());
  m.applied.push_back(u);
  if (m.split) {
    m.x = m.first.ad * m.x + m.first.bd * m.applied_at(m.delay_ticks + 1);
    m.x = m.second.ad * m.x + m.second.bd * m.applied_at(m.delay_ticks);
  } else {
    m.x = m.full.ad * m.x + m.full.bd * m.applied_at(m.delay_ticks);
  }
}

void PlantStepper::reset() { impl_->reset(); }

}  // namespace wncs::discretize
