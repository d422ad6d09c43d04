// The shift-invert path: Spectra's shift-invert Arnoldi for the eigenvalues of the collocation matrix nearest
// sigma (Spectra's OpType concept), each solve through the structure of the collocated generator: one LU of an
// n x n matrix per shift (it replaced UMFPACK's sparse LU of the whole n (N + 1) matrix).
// GCC 12 reports a false -Wuse-after-free inside Eigen's Memory.h when inlining Spectra's Hessenberg code
// (a known GCC 12 false positive); it must be silenced before Eigen is first included in this file.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic ignored "-Wuse-after-free"
#endif
#include <fmt/format.h>

#include <Spectra/GenEigsRealShiftSolver.h>
#include <Spectra/GenEigsSolver.h>
#include <Spectra/MatOp/DenseGenMatProd.h>
#include <stdexcept>

#include "spectral.hpp"
#include "wncs/core/error.hpp"

namespace wncs::tds::detail {

namespace {

/// y = (A_N - sigma I)^{-1} x for the collocation matrix A_N, from its structure (the structure infinite Arnoldi
/// and TDS-STABIL exploit): block rows 1..N are (D (x) I), so with D^ = D[1:N, 1:N], d0 = D[1:N, 0],
/// W = (D^ - sigma I)^{-1} and w = W d0, the blocks 1..N of the solution are X = Y W^T - x0 w^T, and block 0
/// solves the n x n system (A0 - sigma I + sum_k c_k A_k) x0 = y0 - sum_k A_k (Y v_k), c_k = l_0k - l_k^T w,
/// v_k = W^T l_k (l_k: the Lagrange weights at -tau_k). c_k -> e^{-sigma tau_k} as N grows: the n x n matrix is
/// the collocated characteristic matrix -Delta_N(sigma). One LU of it per shift, then O(n^2 + n N^2) per solve
/// (instead of a sparse LU of the whole n (N + 1) matrix, which fills in).
class StructuredShiftSolve {
 public:
  using Scalar = double;
  StructuredShiftSolve(const Dde& d, int N) : d_(d), N_(N), n_(d.dim()), g_(cheb_grid(N, d.max_delay())) {
    for (double t : d.delays) {
      const Eigen::VectorXd l = lagrange_at(g_, -t);
      l0_.push_back(l[0]);
      l_.push_back(l.tail(N));
    }
  }
  Eigen::Index rows() const { return static_cast<Eigen::Index>(n_) * (N_ + 1); }
  Eigen::Index cols() const { return rows(); }

  void set_shift(double sigma) {
    Eigen::MatrixXd Dh = g_.D.bottomRightCorner(N_, N_);
    Dh.diagonal().array() -= sigma;
    Eigen::PartialPivLU<Eigen::MatrixXd> dlu(Dh);
    W_ = dlu.inverse();
    if (!W_.allFinite()) throw std::runtime_error("the shift is an eigenvalue of the differentiation block");
    const Eigen::VectorXd w = W_ * g_.D.col(0).tail(N_);
    wt_ = w.transpose();
    Eigen::MatrixXd K = d_.A0;
    K.diagonal().array() -= sigma;
    v_.clear();
    for (std::size_t k = 0; k < d_.A.size(); ++k) {
      const double c = l0_[k] - l_[k].dot(w);
      K += c * d_.A[k];
      v_.push_back(W_.transpose() * l_[k]);
    }
    lu_.compute(K);
    // A singular block-0 matrix means sigma is (numerically) an eigenvalue: let the caller nudge the shift.
    const double piv = lu_.matrixLU().diagonal().cwiseAbs().minCoeff();
    if (!(piv > 1e-14 * std::max(1.0, K.cwiseAbs().maxCoeff())))
      throw std::runtime_error("the shift is an eigenvalue of the collocation matrix");
    Wt_ = W_.transpose();
  }

  void perform_op(const double* x_in, double* y_out) const {
    const Eigen::Map<const Eigen::MatrixXd> Y(x_in, n_, N_ + 1);
    Eigen::Map<Eigen::MatrixXd> X(y_out, n_, N_ + 1);
    const auto Yt = Y.rightCols(N_);
    Eigen::VectorXd rhs = Y.col(0);
    for (std::size_t k = 0; k < d_.A.size(); ++k) rhs.noalias() -= d_.A[k] * (Yt * v_[k]);
    X.col(0) = lu_.solve(rhs);
    X.rightCols(N_).noalias() = Yt * Wt_;
    X.rightCols(N_).noalias() -= X.col(0) * wt_;
  }

 private:
  const Dde& d_;
  int N_, n_;
  ChebGrid g_;
  std::vector<double> l0_;
  std::vector<Eigen::VectorXd> l_, v_;
  Eigen::MatrixXd W_, Wt_;
  Eigen::RowVectorXd wt_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

}  // namespace

std::vector<EigenPair> sparse_eigenpairs(const Dde& d, int N, int nev, double sigma) {
  const int size = d.dim() * (N + 1);
  nev = std::min(nev, size - 3);
  if (nev < 1) throw InputError(fmt::format("the sparse path needs n (N + 1) >= 4, got {}", size));
  const int ncv = std::min(size, std::max(3 * nev + 1, nev + 40));
  StructuredShiftSolve op(d, N);
  // Try the requested shift, then nudge it if it happens to be an eigenvalue.
  for (double shift : {sigma, sigma + 1e-3 * (1.0 + std::abs(sigma)), sigma - 0.0137 * (1.0 + std::abs(sigma))}) {
    try {
      Spectra::GenEigsRealShiftSolver<StructuredShiftSolve> eigs(op, nev, ncv, shift);
      eigs.init();
      eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-10);
      if (eigs.info() != Spectra::CompInfo::Successful) continue;
      const Eigen::VectorXcd ev = eigs.eigenvalues();
      // Block 0 of a Ritz vector is the collocated function at theta = 0: the DDE's eigenvector v, Delta(s) v = 0.
      const Eigen::MatrixXcd vec = eigs.eigenvectors();
      std::vector<EigenPair> out;
      out.reserve(static_cast<std::size_t>(ev.size()));
      for (Eigen::Index i = 0; i < ev.size(); ++i) out.push_back({ev[i], vec.col(i).head(d.dim())});
      return out;
    } catch (const std::runtime_error&) {
      continue;
    }
  }
  return {};
}

double spectral_radius(const Eigen::MatrixXd& A) {
  const auto n = A.rows();
  if (n == 0) return 0.0;
  if (n > 64) {
    // Arnoldi for the few eigenvalues of largest magnitude: O(n^2) per step instead of the O(10 n^3) of a full
    // Hessenberg QR (about 3 s at n = 1000). If it does not converge, the 1-norm bounds rho from above.
    try {
      Spectra::DenseGenMatProd<double> op(A);
      const int nev = 3;
      Spectra::GenEigsSolver<Spectra::DenseGenMatProd<double>> eigs(op, nev,
                                                                    static_cast<int>(std::min<Eigen::Index>(n, 30)));
      eigs.init();
      eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-8);
      if (eigs.info() == Spectra::CompInfo::Successful) return eigs.eigenvalues().cwiseAbs().maxCoeff();
    } catch (const std::exception&) {
    }
    return A.cwiseAbs().colwise().sum().maxCoeff();
  }
  return A.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace wncs::tds::detail
