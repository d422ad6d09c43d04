#pragma once
/// @file dde.hpp
/// Linear retarded delay-differential equations x'(t) = A0 x(t) + sum_k A_k x(t - tau_k) and their
/// characteristic matrix Delta(s) = s I - A0 - sum_k A_k e^{-s tau_k} (paper section 5, eqs. (15)-(16)).
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "wncs/core/config.hpp"
#include "wncs/core/pi_model.hpp"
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

/// The closed loop without predictor (paper eq. 14) as a DDE in companion form. With Gc(s) = Kp + ki_c/s,
/// ki_c = continuous_ki(sys, model), the characteristic quasi-polynomial is
///   s den(s) + (Kp s + ki_c) num(s) e^{-s tau} = 0.
/// PiModel::as_built (the default) is the controller the boards run, ki_c = Ki/T (eq. (3) sums Ki e(i) once per
/// period); PiModel::dde16_as_printed reads Ki per second as the paper's eq. (15) does: for the paper's system
/// s^2 + 3.888 s + (7.0287 s + 0.6188) e^{-s tau}, i.e. DDE (16) as printed.
/// The state is x = (y, y', ..., y^(m-1)), m = deg den + 1. Throws InputError when deg((Kp s + Ki) num)
/// >= m (the DDE would be neutral) or when the loop has no dynamics. `tau` >= 0 is the loop delay
/// (network round trip plus the plant's dead time).
Dde loop_dde(const System& sys, double tau, PiModel model = PiModel::as_built);

/// What a command analyses: either the loop of [plant]/[controller] or the [dde] table of the file.
struct DdeSpec {
  Dde dde;                            ///< with its delays set (loop: tau = default_tau + dead_time)
  bool from_loop = true;              ///< true: built from the plant and PI gains
  bool is_paper = false;              ///< true: the built-in paper system (prints the paper's 0.369 s beside ours)
  PiModel model = PiModel::as_built;  ///< how the loop reads Ki (loop only)
  double kp = 0.0;                    ///< the loop's proportional gain (loop only)
  double ki_c = 0.0;                  ///< the loop's integral gain per second, continuous_ki(sys, model) (loop only)
  double dead_time = 0.0;             ///< the plant's dead time, added to the network delay (loop only)
  std::string source;                 ///< for messages

  /// The DDE at network delay `tau` (loop: delay tau + dead_time; [dde]: its single delay := tau).
  /// Throws InputError for tau < 0 or NaN, or for a [dde] with several delays.
  Dde at(double tau) const;
  bool single_delay() const { return dde.delays.size() == 1; }
};

/// Read the [dde] table (keys A0, A, delays; sizes, finiteness and delays >= 0 checked, errors name the key
/// and line) when present, otherwise build the loop DDE from [plant] and [controller] at `default_tau`, the PI
/// read as `model` says.
DdeSpec dde_from_config(const Config& cfg, double default_tau = 0.2, PiModel model = PiModel::as_built);

/// True for the paper's motor and PI (eq. (1), section 7): the commands print the paper's figures beside theirs.
bool is_paper_system(const System& s);

}  // namespace wncs::tds
