#pragma once
/// @file emit.hpp
/// Renderings of an exact predictor derivation (ExactPredictor, predictor.hpp) as text for people,
/// LaTeX in the paper's notation (t_m for tau, eqs. (10)-(12)), and C99 source for the embedded controller.
/// These build strings; they never print.
#include <string>

#include "wncs/discretize/predictor.hpp"

namespace wncs::discretize {

/// Plain text: the series, G_dm(z) of eq. (10) with each coefficient an exact polynomial in tau,
/// G_hat(z), the coefficients of G_sp(z) of eq. (11) as exact rational functions of tau over the
/// common denominator, the value of the numerator at z = 1, and the difference equation (12).
std::string emit_text(const ExactPredictor& p);

/// LaTeX (an align environment): G_dm(z), G_sp(z), each coefficient as \frac{..}{..} in t_m, eq. (12).
std::string emit_latex(const ExactPredictor& p);

/// Options of the C emitter.
struct COptions {
  std::string prefix = "wncs_sp";  ///< C identifier prefix: <prefix>_coefficients, <prefix>_gdm_coefficients
};

/// C99 source (no includes needed) with two functions,
///   int <prefix>_coefficients(double tau, double num[], double den[])      G_sp(z), eq. (11)
///   int <prefix>_gdm_coefficients(double tau, double num[], double den[])  G_dm(z), eq. (10)
/// and <PREFIX>_NUM_LEN / <PREFIX>_DEN_LEN / <PREFIX>_GDM_LEN macros. Each evaluates the common
/// denominator once (Horner), then every coefficient divided by it, so den[0] == 1; it returns 0, or -1
/// (arrays untouched) for tau < 0, NaN, or a vanishing denominator. Throws InputError for a prefix that
/// is not a C identifier.
std::string emit_c(const ExactPredictor& p, const COptions& opt = {});

}  // namespace wncs::discretize
