#pragma once
/// @file dde.hpp
/// Linear retarded delay-differential equations x'(t) = A0 x(t) + sum_k A_k x(t - tau_k) and their
/// characteristic matrix Delta(s) = s I - A0 - sum_k A_k e^{-s tau_k} (paper section 5, eqs. (15)-(16)).
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"

namespace wncs::tds {

using cplx = std::complex<double>;

/// x'(t) = A0 x(t) + sum_k A[k] x(t - delays[k]); A0 and every A[k] are n x n, delays[k] >= 0.
struct Dde {
  Eigen::MatrixXd A0;
  std::vector<Eigen::MatrixXd> A;
  std::vector<double> delays;

  int dim() const { return static_cast<int>(A0.rows()); }
  double max_delay() const;
  /// The same DDE with every delay replaced by `tau` (for a single-delay system, --tau / --sweep).
  Dde with_delay(double tau) const;
};

/// Throw InputError unless the DDE is well formed: n >= 1, square equal-size finite matrices,
/// one matrix per delay, delays finite and >= 0. `what` names the source in the message.
void validate(const Dde& d, const std::string& what = "dde");

/// Largest [dde] a system file may give (bounded work). rightmost_roots takes 3.4 s of CPU at n = 1000
/// with 3 delays (docs/benchmarks.md); a 1000 x 1000 matrix in TOML is close to the 4 MB file limit anyway.
inline constexpr int kMaxDdeStates = 1000;
inline constexpr int kMaxDdeDelays = 100;
/// critical_delay's scan solves an n x n eigenproblem per point (n = 120: 47 s): it refuses larger DDEs.
inline constexpr int kMaxCrossingStates = 50;

/// Delta(s) = s I - A0 - sum_k A_k e^{-s tau_k}.
Eigen::MatrixXcd characteristic_matrix(const Dde& d, cplx s);
/// dDelta/ds = I + sum_k tau_k A_k e^{-s tau_k}.
Eigen::MatrixXcd characteristic_matrix_ds(const Dde& d, cplx s);

/// The closed loop without predictor (paper eq. 14) as a DDE in companion form. With Gc(s) = Kp + Ki/s
/// (eq. 15) the characteristic quasi-polynomial is
///   s den(s) + (Kp s + Ki) num(s) e^{-s tau} = 0,
/// for the paper's system s^2 + 3.888 s + (7.0287 s + 0.6188) e^{-s tau} (eq. 15), i.e. DDE (16).
/// The state is x = (y, y', ..., y^(m-1)), m = deg den + 1. Throws InputError when deg((Kp s + Ki) num)
/// >= m (the DDE would be neutral) or when the loop has no dynamics. `tau` >= 0 is the loop delay
/// (network round trip plus the plant's dead time).
Dde loop_dde(const System& sys, double tau);

/// What a command analyses: either the loop of [plant]/[controller] or the [dde] table of the file.
struct DdeSpec {
  Dde dde;                 ///< with its delays set (loop: tau = default_tau + dead_time)
  bool from_loop = true;   ///< true: built from the plant and PI gains
  bool is_paper = false;   ///< true: the built-in paper system (prints the paper's 0.369 s beside ours)
  double dead_time = 0.0;  ///< the plant's dead time, added to the network delay (loop only)
  std::string source;      ///< for messages

  /// The DDE at network delay `tau` (loop: delay tau + dead_time; [dde]: its single delay := tau).
  /// Throws InputError for tau < 0 or NaN, or for a [dde] with several delays.
  Dde at(double tau) const;
  bool single_delay() const { return dde.delays.size() == 1; }
};

/// Read the [dde] table (keys A0, A, delays; sizes, finiteness and delays >= 0 checked, errors name the key
/// and line) when present, otherwise build the loop DDE from [plant] and [controller] at `default_tau`.
DdeSpec dde_from_config(const Config& cfg, double default_tau = 0.2);

}  // namespace wncs::tds
