#pragma once
/// @file fit.hpp
/// Delay approximants that minimise the exact ISE of ise.hpp (`wncs approx fit`).
/// The ISE scales exactly with the delay (ISE(tau) = tau ISE(1), time scaling t -> t / tau), so every
/// fit is done once at tau = 1 and the optimum holds for every delay.
#include <string>
#include <vector>

#include "wncs/approx/series.hpp"
#include "wncs/core/status.hpp"

namespace wncs::approx {

/// Options of a fit. Defaults: all-pass second order, NLopt Nelder-Mead from the Pade start,
/// restarted from its own optimum until the ISE stops improving.
struct FitOptions {
  int m = 2;                    ///< numerator degree, 0 <= m <= n (ignored for all_pass: m = n)
  int n = 2;                    ///< denominator degree, 1 <= n <= 6
  bool all_pass = true;         ///< (1 - a1 x + a2 x^2 - ...)/(1 + a1 x + a2 x^2 + ...): m = n, n parameters
  double xtol_rel = 1e-10;      ///< NLopt relative tolerance on the parameters, > 0
  int max_evaluations = 20000;  ///< per NLopt run, >= 100
};

/// A fitted approximant with its evidence.
struct FitResult {
  Approximant approximant;     ///< name "ise2" (all-pass, n = 2), "ise(m,n)" or "ise_allpass(n)"
  double ise = 0.0;            ///< exact infinite-horizon ISE at tau = 1 (multiply by tau)
  double start_ise = 0.0;      ///< the Pade(m,n) start's ISE at tau = 1
  std::vector<double> params;  ///< the free coefficients (den's a1..an; for general forms num's p1..pm first)
  Termination status = Termination::failure;  ///< how NLopt's last run ended (termination_name: "XTOL_REACHED", ...)
  int evaluations = 0;                        ///< ISE evaluations, all runs
  int restarts = 0;                           ///< Nelder-Mead restarts from the previous optimum
  double gradient_norm = 0.0;                 ///< central-difference |grad ISE| at the optimum (evidence of a minimum)
};

/// Fit the approximant. Throws InputError for orders out of range.
FitResult fit(const FitOptions& opt = {});

/// The name a fit gets in series_by_name: "ise2" for all-pass n = 2, "ise_allpass(n)", "ise(m,n)".
std::string fit_name(const FitOptions& opt);

/// The fitted approximant for a name "ise2", "ise_allpass(n)" or "ise(m,n)", computed on first use
/// and cached (thread-safe, deterministic); nullopt when the name is not of that form.
std::optional<Approximant> fitted_by_name(std::string_view name);

}  // namespace wncs::approx
