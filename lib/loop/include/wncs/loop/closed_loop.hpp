#pragma once
/// @file closed_loop.hpp
/// The loop of Fig. 6 as a linear discrete-time system in the plant's sample clock, one controller step
/// per sample (one feedback arrival per T): the ZOH plant G(z) at T, the position-form PI of eq. (3)
/// (u = Kp e2 + Ki I, I += e2, the integral of past errors only), a round trip of d whole samples between
/// a drive and the feedback that answers it (y_d(k) = y(k - d)), and the Smith predictor stepped exactly
/// as lib/runtime's controller.c steps it (e2 = r - y_d - y_sp, the filter fed with the drive and its
/// output used by the next step; a b0 term of the filter therefore acts one step late, as in the runtime).
/// The clamps of Algorithm 1 (drive 0..255, |I| <= I_thres) are not modelled: this is the loop's
/// small-signal model around a set-point, the one whose stability decides whether oscillations grow.
///
/// State (in this order): plant realisation xp, a buffer w_j = y(k - j) of past plant outputs
/// (j = 1..buffer), the integral sum I, then the predictor:
///  - csp/asp: the runtime's direct form, past drives u(k-1).. and past predictor outputs y_sp(k)..,
///    so switching coefficients (asp under random delay) keep the runtime's history exactly;
///  - dsp: G_sp(z) = G_hat(z)(1 - z^-d_m) (COMMON definition): the model's state xm with output m(k), a
///    delay line r_j = m(k - j) (j = 1..L+1, L = ceil(tm_max / T)), y_sp(k) = m(k) - m(k - d_m),
///    d_m = round(t_m / T) clamped to [0, L] (or linear interpolation with `fractional`).
#include <Eigen/Dense>
#include <complex>
#include <string>
#include <string_view>
#include <vector>

#include "wncs/core/config.hpp"
#include "wncs/core/system.hpp"
#include "wncs/design/design.hpp"
#include "wncs/discretize/plant.hpp"
#include "wncs/discretize/predictor.hpp"

namespace wncs::loop {

/// The predictor kinds are the design's (lib/design): one enum and one name table for every module.
using Predictor = design::PredictorKind;
using design::predictor_from_name;
using design::predictor_name;

struct LoopOptions {
  Predictor predictor = Predictor::none;
  std::string series = "dfr";  ///< csp/asp: the delay approximant of G_sp (approx::series_by_name)
  double tm_fixed = 0.06;      ///< s, csp's fixed t_m (>= 0)
  double tm_min = 0.0;         ///< s, asp/dsp clamp of the estimate, as the runtime's tm_min_s
  double tm_max = 1.0;         ///< s, asp/dsp clamp; dsp's line length L = ceil(tm_max / T)
  bool fractional = false;     ///< dsp: linear interpolation between m(k - n) and m(k - n - 1)
  discretize::Method dsp_model = discretize::Method::zoh;  ///< dsp: how G_hat is discretised
  const Config* config = nullptr;                          ///< for user series; may be null
};

/// A discrete transfer function in q = z^-1: num[k], den[k] coefficients of q^k, den[0] = 1.
struct QTf {
  std::vector<double> num, den;
};

/// Closed-loop matrices: x(k+1) = A x(k) + B r, with the tracking error e(k) = r - y(k) = Ce x + r and the
/// drive u(k) = Cu x + Du r (r: the set-point, constant; a measurement noise v on y_d enters as -r does
/// in the state update, through B, but not in e).
struct ClosedLoop {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd Ce, Cu;
  double Du = 0.0;
  /// The state y_d reads (the buffer entry w_d, or the plant output for d = 0). The round trip enters
  /// the loop only there: e2 = r - y_d - y_sp, so A = F - B e_yd^T with F independent of d (B is also
  /// the state's sensitivity to e2). lib/loop's jump-linear operator uses this structure.
  long yd_state = 0;
  /// States that start at rest and stay there whatever the loop does: the tau filter's output states
  /// when its numerator vanishes at this t_m (the DFR filter at t_m = 0: G_sp = (1 - G_dm) G_hat = 0, the
  /// runtime's recursion y(k+1) = -sum a_j y(k+1-j) has no input and starts from reset_filter's zeros).
  /// Their rows read only themselves, so their poles (DFR at t_m = 0: a double z = -1 and 0.922) are the
  /// realisation's but never the loop's at a constant t_m; the constant-delay analysis leaves them out.
  /// They do move under a changing t_m (the jump-linear model keeps them).
  std::vector<long> at_rest{};
};

/// The loop's blocks, built once: the ZOH plant, the predictor's tau filter (csp/asp) or model (dsp).
class LoopModel {
 public:
  /// Throws InputError for a plant dead time that is not a multiple of T, an unknown series, or options
  /// out of range.
  LoopModel(const System& sys, const LoopOptions& opt);

  const System& system() const { return sys_; }
  const LoopOptions& options() const { return opt_; }
  double T() const { return sys_.T; }
  /// The ZOH plant G(z) at T (in q, den[0] = 1, num[0] = 0).
  const QTf& plant() const { return plant_; }
  /// dsp's line length L = ceil(tm_max / T) (0 for other predictors).
  int line_length() const { return line_; }
  /// The t_m the runtime uses for an estimate `tm` (clamped to [tm_min, tm_max] for asp/dsp; csp: tm_fixed).
  double effective_tm(double tm) const;
  /// G_sp(z) as the runtime steps it at model delay tm [s] (after effective_tm): y_sp(k+1) from u(k)..,
  /// i.e. num[0] = 0 and a b0 of the table folded into q^1. Empty for none.
  QTf predictor_filter(double tm) const;
  /// Number of states for a buffer of `buffer` past outputs.
  int states(int buffer) const;
  /// Number of plant states (the first of the state vector; the buffer of past outputs follows them).
  int plant_states() const;
  /// The closed loop for a round trip of d samples (0 <= d <= buffer) and model delay tm [s] (asp, dsp;
  /// csp uses tm_fixed, none ignores it). buffer < 0: buffer = d.
  ClosedLoop closed_loop(int d, double tm, int buffer = -1) const;

 private:
  System sys_;
  LoopOptions opt_;
  QTf plant_;
  QTf model_;                             // dsp: G_hat
  discretize::TauRationalFilter filter_;  // csp/asp
  int line_ = 0;
  int nb_ = 0, na_ = 0;  // csp/asp filter sizes
};

/// Largest modulus of the eigenvalues of A (0 for an empty matrix).
double spectral_radius(const Eigen::MatrixXd& A);
/// A without the at_rest states' rows and columns: the loop as it moves from the runtime's start.
Eigen::MatrixXd moving_part(const ClosedLoop& cl);
/// The eigenvalues of A, sorted by decreasing modulus.
std::vector<std::complex<double>> poles(const Eigen::MatrixXd& A);

}  // namespace wncs::loop
