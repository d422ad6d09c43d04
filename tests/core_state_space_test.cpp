// lib/core state_space: the exact conversion of [plant] A, B, C, D to num/den, and its system-file form.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <complex>

#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/state_space.hpp"
#include "wncs/core/system.hpp"

using namespace wncs;

TEST(StateSpace, TwoStatesByHand) {
  // A = [[-0.3, 0.1], [0.2, -0.7]], B = [0, 1], C = [1, 0] (scipy's TestC2dLti.test_c2d_ss system):
  // det(sI - A) = s^2 + s + 0.19, C adj(sI - A) B = adj[0][1] = 0.1. Exact: 0.21 - 0.02 is 0.19 exactly.
  auto tf = ss_to_tf({{{-0.3, 0.1}, {0.2, -0.7}}, {0, 1}, {1, 0}, 0.0});
  EXPECT_EQ(tf.den, (Poly{0.19, 1.0, 1.0}));
  EXPECT_EQ(tf.num, (Poly{0.1}));
}

TEST(StateSpace, ThreeStatesAgreeWithTheResolvent) {
  // python-control's discrete_test MIMO A with B, C its first columns/rows, D = -2:
  // G(s) = C (sI - A)^-1 B + D at complex points, against an LU solve.
  std::vector<std::vector<double>> A{{-3., 4., 2.}, {-1., -3., 0.}, {2., 5., 3.}};
  std::vector<double> B{1., -3., -2.}, C{4., 2., -3.};
  auto tf = ss_to_tf({A, B, C, -2.0});
  EXPECT_EQ(tf.den.degree(), 3);
  EXPECT_EQ(tf.num.degree(), 3);
  Eigen::Matrix3cd M;
  for (std::complex<double> s : {std::complex<double>(0.3, 1.0), {0.0, 5.0}, {-1.0, 0.2}}) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        M(i, j) = (i == j ? s : 0.0) - A[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    Eigen::Vector3cd x = M.lu().solve(Eigen::Vector3cd(B[0], B[1], B[2]));
    const std::complex<double> ref = C[0] * x(0) + C[1] * x(1) + C[2] * x(2) - 2.0;
    EXPECT_LE(std::abs(tf(s) - ref), 1e-13 * std::abs(ref)) << s;
  }
}

TEST(StateSpace, SizesAreChecked) {
  EXPECT_THROW(ss_to_tf({{{1, 0}, {0}}, {1, 1}, {1, 1}, 0}), InputError);
  EXPECT_THROW(ss_to_tf({{{1}}, {1, 1}, {1}, 0}), InputError);
  EXPECT_THROW(ss_to_tf({{{1}}, {1}, {std::nan("")}, 0}), InputError);
}

TEST(StateSpace, SystemFileForm) {
  auto cfg = Config::from_string("[plant]\nA = [[-3.888]]\nB = [[1]]\nC = [4.159]\n", "ss.toml");
  auto sys = system_from_config(cfg);
  EXPECT_EQ(sys.plant.tf.num, (Poly{4.159}));
  EXPECT_EQ(sys.plant.tf.den, (Poly{3.888, 1.0}));
  // D != 0: biproper, only where the caller allows it.
  auto bip = Config::from_string("[plant]\nA = [[-5]]\nB = [1]\nC = [-3]\nD = 1\n", "bip.toml");
  EXPECT_THROW(system_from_config(bip), InputError);
  auto s2 = system_from_config(bip, true);
  EXPECT_EQ(s2.plant.tf.num, (Poly{2.0, 1.0}));  // (s + 2)/(s + 5)
  auto both = Config::from_string("[plant]\nnum = [1]\nden = [1, 1]\nA = [[-1]]\nB = [1]\nC = [1]\n", "both.toml");
  EXPECT_THROW(system_from_config(both), InputError);
  auto noc = Config::from_string("[plant]\nA = [[-1]]\nB = [1]\n", "noc.toml");
  EXPECT_THROW(system_from_config(noc), InputError);
  auto badb = Config::from_string("[plant]\nA = [[-1, 0], [0, -2]]\nB = [1]\nC = [1, 1]\n", "badb.toml");
  try {
    system_from_config(badb);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plant.B"), std::string::npos) << e.what();
  }
  auto zero = Config::from_string("[plant]\nA = [[-1]]\nB = [1]\nC = [0]\n", "zero.toml");
  EXPECT_THROW(system_from_config(zero), InputError);
}
