// The sparse path: the collocation matrix in compressed columns, (A_N - sigma I) factored once by UMFPACK,
// and Spectra's shift-invert Arnoldi for the eigenvalues nearest sigma (Spectra's OpType concept).
// GCC 12 reports a false -Wuse-after-free inside Eigen's Memory.h when inlining Spectra's Hessenberg code
// (a known GCC 12 false positive); it must be silenced before Eigen is first included in this file.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic ignored "-Wuse-after-free"
#endif
#include <fmt/format.h>
#include <umfpack.h>

#include <Spectra/GenEigsRealShiftSolver.h>
#include <stdexcept>

#include "spectral.hpp"
#include "wncs/core/error.hpp"

namespace wncs::tds::detail {

namespace {

/// y = (A - sigma I)^{-1} x with UMFPACK's sparse LU (the OpType of Spectra::GenEigsRealShiftSolver).
class UmfpackShiftSolve {
 public:
  using Scalar = double;
  explicit UmfpackShiftSolve(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& A) : A_(A) {}
  UmfpackShiftSolve(const UmfpackShiftSolve&) = delete;
  UmfpackShiftSolve& operator=(const UmfpackShiftSolve&) = delete;
  ~UmfpackShiftSolve() { release(); }

  Eigen::Index rows() const { return A_.rows(); }
  Eigen::Index cols() const { return A_.cols(); }

  void set_shift(double sigma) {
    release();
    Eigen::SparseMatrix<double, Eigen::ColMajor, int> I(A_.rows(), A_.cols());
    I.setIdentity();
    S_ = A_ - sigma * I;
    S_.makeCompressed();
    void* symbolic = nullptr;
    int st = umfpack_di_symbolic(static_cast<int>(S_.rows()), static_cast<int>(S_.cols()), S_.outerIndexPtr(),
                                 S_.innerIndexPtr(), S_.valuePtr(), &symbolic, nullptr, nullptr);
    if (st != UMFPACK_OK) throw std::runtime_error(fmt::format("UMFPACK symbolic factorisation failed ({})", st));
    st = umfpack_di_numeric(S_.outerIndexPtr(), S_.innerIndexPtr(), S_.valuePtr(), symbolic, &numeric_, nullptr, nullptr);
    umfpack_di_free_symbolic(&symbolic);
    if (st != UMFPACK_OK) {
      numeric_ = nullptr;
      throw std::runtime_error(fmt::format("UMFPACK numeric factorisation failed ({}): the shift is an eigenvalue", st));
    }
  }

  void perform_op(const double* x_in, double* y_out) const {
    umfpack_di_solve(UMFPACK_A, S_.outerIndexPtr(), S_.innerIndexPtr(), S_.valuePtr(), y_out, x_in, numeric_, nullptr,
                     nullptr);
  }

 private:
  void release() {
    if (numeric_) umfpack_di_free_numeric(&numeric_);
    numeric_ = nullptr;
  }
  const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& A_;
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> S_;
  void* numeric_ = nullptr;
};

}  // namespace

std::vector<cplx> sparse_eigenvalues(const Dde& d, int N, int nev, double sigma) {
  const int size = d.dim() * (N + 1);
  const auto trip = collocation_triplets(d, N);
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> A(size, size);
  A.setFromTriplets(trip.begin(), trip.end());
  A.makeCompressed();
  nev = std::min(nev, size - 3);
  if (nev < 1) throw InputError(fmt::format("the sparse path needs n (N + 1) >= 4, got {}", size));
  const int ncv = std::min(size, std::max(2 * nev + 1, nev + 20));
  UmfpackShiftSolve op(A);
  // Try the requested shift, then nudge it if it happens to be an eigenvalue.
  for (double shift : {sigma, sigma + 1e-3 * (1.0 + std::abs(sigma)), sigma - 0.0137 * (1.0 + std::abs(sigma))}) {
    try {
      Spectra::GenEigsRealShiftSolver<UmfpackShiftSolve> eigs(op, nev, ncv, shift);
      eigs.init();
      eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-12);
      if (eigs.info() != Spectra::CompInfo::Successful) continue;
      const Eigen::VectorXcd ev = eigs.eigenvalues();
      return {ev.begin(), ev.end()};
    } catch (const std::runtime_error&) {
      continue;
    }
  }
  return {};
}

}  // namespace wncs::tds::detail
