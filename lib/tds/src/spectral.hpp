#pragma once
// Internal: the Chebyshev collocation grid and the two eigenvalue paths.
#include <Eigen/Sparse>
#include <vector>

#include "wncs/tds/roots.hpp"

namespace wncs::tds::detail {

struct ChebGrid {
  std::vector<double> x;  ///< Chebyshev points cos(pi j / N), j = 0..N (x_0 = 1 <-> theta = 0)
  Eigen::MatrixXd D;      ///< differentiation matrix in theta
  double tau = 1.0;
};
ChebGrid cheb_grid(int N, double tau);
/// Values of the N + 1 Lagrange basis polynomials at theta in [-tau, 0] (barycentric formula).
Eigen::VectorXd lagrange_at(const ChebGrid& g, double theta);
/// Nonzeros of the collocation matrix of order N (size n (N + 1)).
std::vector<Eigen::Triplet<double>> collocation_triplets(const Dde& d, int N);
/// An eigenvalue of the collocation matrix with block 0 of its eigenvector (the DDE eigenvector it approximates).
struct EigenPair {
  cplx value;
  Eigen::VectorXcd x0;  ///< n entries
};
/// nev eigenpairs of the collocation matrix nearest the real shift sigma: Spectra's shift-invert Arnoldi with
/// each solve through the generator's structure (one n x n LU per shift); empty when Arnoldi fails.
std::vector<EigenPair> sparse_eigenpairs(const Dde& d, int N, int nev, double sigma);
/// max |eigenvalue| of A: dense for n <= 64, Arnoldi above (the 1-norm, an upper bound, if Arnoldi fails).
double spectral_radius(const Eigen::MatrixXd& A);

}  // namespace wncs::tds::detail

namespace wncs::tds {
Path choose_path(const Dde& d, int N, const RootsOptions& opt);
}
