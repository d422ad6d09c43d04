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
/// nev eigenvalues of the collocation matrix nearest the real shift sigma: UMFPACK LU + Spectra Arnoldi.
std::vector<cplx> sparse_eigenvalues(const Dde& d, int N, int nev, double sigma);

}  // namespace wncs::tds::detail

namespace wncs::tds {
Path choose_path(const Dde& d, int N, const RootsOptions& opt);
}
