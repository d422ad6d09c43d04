// lib/loop's jump-linear solvers: the operator on its range (jump.cpp, Jump::rank: the
// Krylov vectors of Arnoldi and GMRES on n^2 + blocks (n r + r^2) unknowns instead of blocks n^2) against
// computations that do not use it: the full Costa-Fragoso form over every mode, as dense matrices. (The spectral
// radius on the range against the dense operator's eigenvalues: loop_test's Jump_Operator, whose case takes it too.)
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <string>

#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/loop/closed_loop.hpp"
#include "wncs/loop/jump.hpp"
#include "wncs/sim/network.hpp"

namespace {

using namespace wncs;
using namespace wncs::loop;

System solver_paper() { return system_from_config(Config::builtin_default()); }

/// The stationary variances of e and of u under white noise of std s on y_d, from the full mode chain:
/// modes i = (a, b) (round trip d_a, t_m = d_b T), stationary pi_i = p_a p_b, next mode (a', a) with P = p_a';
/// X_i = E[x x^T 1{sigma = i}] solves X_i' = sum_{i -> i'} P (A_i X_i A_i^T + pi_i s^2 B_i B_i^T), one dense LU
/// of the Kronecker form (no reduction, no Krylov method).
struct Dense {
  double ve, vu;
};
Dense dense_variances(const LoopModel& m, const RoundTripDistribution& dist, double s) {
  const int K = static_cast<int>(dist.d.size());
  const int lb = dist.d.back();
  std::vector<ClosedLoop> cl;
  for (int a = 0; a < K; ++a)
    for (int b = 0; b < K; ++b) cl.push_back(m.closed_loop(dist.d[a], dist.d[b] * m.T(), lb));
  const long n = cl[0].A.rows(), nn = n * n, M = static_cast<long>(cl.size());
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(M * nn, M * nn);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(M * nn);
  for (int a = 0; a < K; ++a)
    for (int b = 0; b < K; ++b) {
      const long i = a * K + b;
      const double pi = dist.p[a] * dist.p[b];
      const Eigen::MatrixXd kron = [&] {
        Eigen::MatrixXd k(nn, nn);  // vec(A X A^T) = (A kron A) vec(X)
        for (long r = 0; r < n; ++r)
          for (long c = 0; c < n; ++c) k.block(r * n, c * n, n, n) = cl[i].A(r, c) * cl[i].A;
        return k;
      }();
      const Eigen::MatrixXd bb = s * s * pi * cl[i].B * cl[i].B.transpose();
      for (int a2 = 0; a2 < K; ++a2) {
        const long i2 = a2 * K + a;
        D.block(i2 * nn, i * nn, nn, nn) += dist.p[a2] * kron;
        w.segment(i2 * nn, nn) += dist.p[a2] * Eigen::Map<const Eigen::VectorXd>(bb.data(), nn);
      }
    }
  const Eigen::VectorXd X = (Eigen::MatrixXd::Identity(M * nn, M * nn) - D).partialPivLu().solve(w);
  Dense r{0, 0};
  for (long i = 0; i < M; ++i) {
    const Eigen::Map<const Eigen::MatrixXd> Xi(X.data() + i * nn, n, n);
    r.ve += (cl[i].Ce * Xi * cl[i].Ce.transpose())(0, 0);
    r.vu += (cl[i].Cu * Xi * cl[i].Cu.transpose())(0, 0) + dist.p[i / K] * dist.p[i % K] * cl[i].Du * cl[i].Du * s * s;
  }
  return r;
}

TEST(JumpSolver_Reduced, StationaryVarianceEqualsTheDenseSolveOverEveryMode) {
  // asp (the tau filter's input vector moves with t_m: r = 2) and dsp (only the tap moves: r = 1), round
  // trips of 3 to 5 samples (3 blocks, 9 modes): the reduced form is smaller than the blocks there, so
  // analyze_jump takes it.
  const System sys = solver_paper();
  const auto dist = round_trip_distribution(sim::parse_delay_spec("uniform:0.05:0.09"), sys.T);
  ASSERT_EQ(dist.d.size(), 3u);
  for (auto pred : {Predictor::asp, Predictor::dsp}) {
    LoopOptions o;
    o.predictor = pred;
    o.tm_max = 0.12;
    const LoopModel m(sys, o);
    JumpOptions jo;
    jo.noise = 0.5;
    const auto r = analyze_jump(m, dist, jo);
    ASSERT_TRUE(r.ms_stable) << predictor_name(pred);
    const Dense d = dense_variances(m, dist, 0.5);
    EXPECT_NEAR(r.variance_error, d.ve, 1e-8 * d.ve) << predictor_name(pred);
    EXPECT_NEAR(r.variance_drive, d.vu, 1e-8 * d.vu) << predictor_name(pred);
  }
}

}  // namespace
