// The critical delay of the paper's loop (DDE (16)) through the installed wncs::tds, and the same
// number from the closed form of the crossing conditions: exits 1 unless they agree to 1e-9 s.
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>

#include "wncs/tds/crossing.hpp"

int main() {
  // Plant K/(s + a), PI Kp + Ki/s (paper section 2): s^2 + a s + (Kp K s + Ki K) e^{-s tau} = 0 (eq. 15),
  // as x = (y, y'): x' = A0 x + A1 x(t - tau).
  const double K = 4.159, a = 3.888, Kp = 1.69, Ki = 0.1488;
  wncs::tds::Dde dde;
  dde.A0 = Eigen::MatrixXd{{0.0, 1.0}, {0.0, -a}};
  dde.A = {Eigen::MatrixXd{{0.0, 0.0}, {-Ki * K, -Kp * K}}};
  dde.delays = {0.2};
  const wncs::tds::CriticalResult c = wncs::tds::critical_delay(dde);
  if (!c.tau_crit) {
    std::puts("no critical delay found");
    return 1;
  }
  // Closed form: |P(i w)| = |Q(i w)| with P = s^2 + a s, Q = Kp K s + Ki K gives
  // w^4 + (a^2 - (Kp K)^2) w^2 - (Ki K)^2 = 0, and e^{-i w tau} = -P(i w) / Q(i w).
  const double b = a * a - Kp * K * Kp * K, c0 = Ki * K * Ki * K;
  const double w = std::sqrt((-b + std::sqrt(b * b + 4 * c0)) / 2);
  const std::complex<double> iw(0.0, w), P = iw * iw + a * iw, Q = Kp * K * iw + Ki * K;
  double theta = -std::arg(-P / Q);
  while (theta < 0) theta += 2 * std::numbers::pi;
  const double tau = theta / w;
  std::printf("t_crit = %.6f s at omega = %.6f rad/s (wncs::tds)\n", *c.tau_crit, c.omega);
  std::printf("t_crit = %.6f s at omega = %.6f rad/s (closed form)\n", tau, w);
  return std::abs(*c.tau_crit - tau) < 1e-9 && std::abs(c.omega - w) < 1e-9 ? 0 : 1;
}
