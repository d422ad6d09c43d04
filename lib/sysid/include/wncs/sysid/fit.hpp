#pragma once
/// @file fit.hpp
/// First-order identification (paper section 2: the DC motor's G(s) = 4.159/(s + 3.888), eq. (1)).
/// Models (a method family is data: an enum plus a table of names):
///   first-order        y(t) = x(t) + c,  x' = -a x + K u(t)
///   first-order-delay  y(t) = x(t) + c,  x' = -a x + K u(t - theta),  theta >= 0 continuous
/// c is an optional output offset. The model is simulated exactly on the data's held input: the
/// delayed input is piecewise constant with breakpoints t_i + theta, and each piece is integrated in
/// closed form, x(t+h) = e^{-a h} x(t) + K (1 - e^{-a h})/a v. The output error sum |y - yhat|^2 is
/// minimised with NLopt (LD_LBFGS with exact sensitivities, or LN_BOBYQA) from an ARX least-squares
/// initial guess, with restarts. The objective is continuous in theta.
#include <array>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "wncs/core/status.hpp"
#include "wncs/sysid/data.hpp"

namespace wncs::sysid {

enum class Model { first_order, first_order_delay };
/// "first-order", "first-order-delay".
std::string_view model_name(Model m);
/// Parse a model name; throws InputError listing the choices.
Model parse_model(std::string_view name);

enum class Algorithm { lbfgs, bobyqa };
std::string_view algorithm_name(Algorithm a);      ///< "LD_LBFGS", "LN_BOBYQA"
Algorithm parse_algorithm(std::string_view name);  ///< "lbfgs" | "bobyqa" (or the NLopt names)

/// State of the plant at the first sample.
enum class Initial {
  rest,   ///< x(t_0) = 0 and u = 0 before t_0 (a log that starts with the motor at rest)
  steady  ///< x(t_0) = K u_0 / a and u = u_0 before t_0 (a log that starts in steady state)
};
std::string_view initial_name(Initial i);
Initial parse_initial(std::string_view name);

/// Parameters of K e^{-theta s}/(s + a) plus an output offset c.
struct FirstOrder {
  double K = 1.0;       ///< gain [output/(input s)]
  double a = 1.0;       ///< pole at s = -a, a > 0 [1/s]; time constant 1/a
  double theta = 0.0;   ///< dead time [s], >= 0
  double offset = 0.0;  ///< output offset c
};

/// Model output at every sample t_0..t_{n-1} (exact, see file comment).
std::vector<double> simulate(const FirstOrder& p, const IoData& d, Initial init = Initial::rest);

/// Options of fit(); the same names serve the CLI. Defaults are the written-down ones.
struct FitOptions {
  Model model = Model::first_order;
  bool offset = true;  ///< estimate the output offset c (else c = 0)
  Initial initial = Initial::rest;
  Algorithm algorithm = Algorithm::lbfgs;
  int restarts = 3;           ///< extra local searches from perturbed starts (>= 0); they stop early
                              ///< once one lands on the best minimum found so far (confirmed)
  int max_evaluations = 400;  ///< per local search
  double xtol_rel = 1e-10;    ///< NLopt relative parameter tolerance
  double ftol_rel = 1e-14;    ///< NLopt relative objective tolerance
  Window estimate;            ///< samples whose error is minimised (default: all)
  Window validate;            ///< samples for the validation fit % (default: none)
  bool has_validate = false;
  std::function<void(int evaluations)> progress;  ///< after each objective evaluation (may be empty)
};

/// Fit quality on a set of samples.
struct Quality {
  std::size_t n = 0;
  double fit_percent = 0;  ///< (1 - NRMSE) * 100, NRMSE = ||y - yhat|| / ||y - mean(y)||
  double r2 = 0;           ///< 1 - SSE/SST = 1 - NRMSE^2
  double rmse = 0;         ///< sqrt(SSE / n)
  double sse = 0;
};
Quality quality(const std::vector<double>& y, const std::vector<double>& yhat, IndexRange r);

/// Discrete model at sampling period T (paper eq. (2)).
struct Discrete {
  double T = 0;
  /// ZOH (exact for a held input): x[k+1] = p x[k] + b1 u[k-d] + b2 u[k-d-1], p = e^{-aT},
  /// theta = d T + l T (0 <= l < 1), b1 = K/a (1 - e^{-a(1-l)T}), b2 = K/a (e^{-a(1-l)T} - e^{-aT});
  /// G(z) = (b1 z + b2) / (z^{d+1} (z - p)); for theta = 0: b1/(z - p).
  double p_zoh = 0, b1_zoh = 0, b2_zoh = 0;
  int d = 0;     ///< whole samples of dead time
  double l = 0;  ///< fractional sample of dead time
  /// The paper's form b/(z - p) of eq. (2) as its numbers come out: forward Euler, p = 1 - a T, b = K T
  /// (4.159/(s+3.888) at T = 0.02 gives 0.0832/(z - 0.922); ZOH gives 0.0800/(z - 0.925)).
  double p_euler = 0, b_euler = 0;
};
/// T > 0. The ZOH part is lib/discretize's `discretize_plant(.., Method::zoh)` (the one plant
/// discretisation of the project) read back as b1, b2, p, d, l. Throws InputError for T <= 0 and for a
/// dead time beyond 1000 T (lib/discretize's bound).
Discrete discretize(const FirstOrder& p, double T);

/// How a fit ended, numerically (data that cannot identify the model are thrown as InputError before).
enum class FitStatus {
  converged,
  output_not_finite,    ///< the parameters or the model output are not finite
  pole_at_slow_bound,   ///< 1/a ran to the search bound (1000 x the record): no settling visible, an integrator
  pole_too_fast,        ///< 1/a under a fifth of the sampling step: the data do not resolve the dynamics
  dead_time_at_bound,   ///< theta ran to the search bound (half the record)
  no_finite_objective,  ///< no search found a finite objective value
};
/// "converged", "output-not-finite", "pole-at-slow-bound", "pole-too-fast", "dead-time-at-bound",
/// "no-finite-objective".
std::string_view fit_status_name(FitStatus s);

/// The search box of the fit (evidence for a pole or dead time at its edge).
struct SearchBounds {
  double a_min = 0, a_max = 0;  ///< 1e-3 / record length, 100 / median step [1/s]
  double theta_max = 0;         ///< half the record [s]
  double step = 0;              ///< the median sampling step h [s]
};

/// The result of fit(), with its evidence.
struct FitResult {
  Model model = Model::first_order;
  FirstOrder params;
  /// Standard errors sqrt(diag((J^T J)^{-1} s^2)), s^2 = SSE/(n - n_params), J = d yhat / d params at
  /// the optimum; NaN for a parameter that is not estimated or when J^T J is singular.
  FirstOrder std_errors;
  int n_params = 0;
  Quality estimation;
  Quality validation;  ///< n == 0 when no validation window was given
  IndexRange estimate_range, validate_range;
  FirstOrder initial_guess;                        ///< the ARX least-squares guess
  int arx_delay = 0;                               ///< the ARX's whole-sample delay (first-order-delay)
  Termination termination = Termination::failure;  ///< how NLopt's best local search ended
  int evaluations = 0;                             ///< objective evaluations over all local searches
  int local_searches = 0;
  FitStatus status = FitStatus::converged;
  SearchBounds bounds;
  std::vector<double> yhat;  ///< model output on every sample (for plots)
  bool converged() const { return status == FitStatus::converged; }
};

/// Why a fit did not converge, one sentence with the figures ("the fit diverged: ..."); empty when it did.
std::string describe(const FitResult& r);

/// Identify K, a (theta, c) from data. Throws InputError for data that cannot identify the model:
/// fewer samples in the estimation window than n_params + 1, a constant input, a window without samples.
/// Numerical failure (non-finite cost, a pole at the search bound) is reported in the result's status,
/// never thrown.
FitResult fit(const IoData& d, const FitOptions& opt = {});

/// The ARX initial guess alone: y[k+1] = alpha y[k] + beta u[k-d] + gamma by linear least squares on
/// the estimation samples (with the median step h), K = a beta/(1 - alpha), a = -ln(alpha)/h,
/// c = gamma/(1 - alpha), theta = d h; d in [0, max_delay] minimising the residual.
struct ArxGuess {
  FirstOrder params;
  int d = 0;
  double residual = 0;  ///< sum of squared ARX equation errors
  bool valid = false;   ///< false when 0 < alpha < 1 failed (the guess is then a fallback)
};
ArxGuess arx_guess(const IoData& d, IndexRange r, bool offset, int max_delay, Initial init);

/// A complete system file: `toml_text` (an input system file) with its [plant] table replaced by
/// num = [K], den = [1, a], dead_time = theta; every other line is kept. The numbers are written so
/// that they read back exactly (shortest round-trip form).
std::string replace_plant_section(std::string_view toml_text, const FirstOrder& p, std::string_view comment);

}  // namespace wncs::sysid

namespace wncs {
class Config;
}
namespace wncs::sysid {
/// FitOptions from the [sysid] table of a system file (keys: model, offset, initial, algorithm, restarts,
/// max_evaluations; docs/sysid.md "System file keys"); absent keys keep the defaults. Throws InputError
/// for an unknown key or a bad value, naming the file and line.
FitOptions fit_options_from_config(const Config& cfg);
}  // namespace wncs::sysid
