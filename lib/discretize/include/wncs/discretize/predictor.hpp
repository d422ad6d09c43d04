#pragma once
/// @file predictor.hpp
/// The adaptive digital Smith predictor of paper section 4.1 (eqs. (9)-(12)):
/// G_sp(z) = (1 - G_dm(z)) G_hat(z), with G_dm(z) the delay approximant e^{-s tau} ~ num(s tau)/den(s tau)
/// discretized by Tustin (eq. (10)) and G_hat(z) the discretized plant (eq. (2)). Every coefficient of
/// G_sp in negative powers of z is derived exactly as a rational function of tau (eq. (11)), for any
/// series and any proper plant; the difference equation (12) follows from the coefficients.
#include <string>
#include <vector>

#include "wncs/approx/series.hpp"
#include "wncs/core/poly.hpp"
#include "wncs/core/system.hpp"
#include "wncs/discretize/plant.hpp"

namespace wncs::discretize {

/// H(z) = sum_k num[k](tau) z^-k / sum_k den[k](tau) z^-k; num[k], den[k] polynomials in tau (ascending,
/// Poly), den[0] the common denominator (nonzero for tau >= 0 for the Table 2 series with Tustin).
/// Index k = coefficient of z^-k. The lowest nonzero tau-coefficient of den[0] is 1.
struct TauRationalFilter {
  std::vector<Poly> num, den;
  double T = 0.0;
  std::string series;
  std::string series_method = "tustin";  ///< how G_dm was discretized
  std::string plant_method = "euler";    ///< how G_hat was obtained ("euler", "zoh", ..., or "given")
};

/// Options of the derivation; the defaults reproduce the paper (Tustin for G_dm as in section 4.1.2,
/// forward Euler for the plant: the method that gives the paper's G(z) = 0.0831/(z - 0.92), eq. (2)).
struct PredictorOptions {
  Method series_method = Method::tustin;  ///< tustin, euler or backward_diff (zoh is not rational in tau)
  Method plant_method = Method::euler;    ///< any Method
};

/// The exact derivation with its parts kept as evidence.
struct ExactPredictor {
  std::string series;  ///< series name ("dfr", "pade(2,2)", ...)
  Rational T;          ///< sample time, exact decimal
  double T_value = 0.0;
  std::string series_method, plant_method;
  RPoly series_num, series_den;  ///< the approximant in x = s tau, exact
  QRational gdm;                 ///< G_dm(z), eq. (10); gdm.den.c[0] has lowest nonzero tau-coefficient 1
  QRational ghat;                ///< G_hat(z), eq. (2), tau-free; ghat.den.c[0] == 1
  QRational sp;                  ///< G_sp(z) = (1 - G_dm) G_hat, eq. (11); sp.den.c[0] normalised as gdm's
  /// Exact value of the numerator of G_sp at z = 1 as a polynomial in tau: zero for every unit-DC-gain
  /// series (the predictor's steady-state output is 0).
  RPoly num_at_dc;
};

/// The approximant with exact rational coefficients: pade(m,n) from its closed form (1/12 exactly),
/// Table 2 and user series from their decimals as printed (Table 2's Pade 0.0833 stays 0.0833).
RPoly exact_series_num(const approx::Approximant& a);
RPoly exact_series_den(const approx::Approximant& a);

/// Derive G_dm(z), G_hat(z) and G_sp(z) exactly. T > 0. Throws InputError for T <= 0, a series with a
/// zero denominator or den(0) == 0, or a non-causal result (den[0] identically zero).
ExactPredictor derive_predictor(const approx::Approximant& series, const Plant& plant, double T,
                                const PredictorOptions& opt = {});
/// The same with G_hat(z) given directly (e.g. the paper's rounded 0.0831/(z - 0.92)); plant_method "given".
ExactPredictor derive_predictor(const approx::Approximant& series, const QRational& ghat, double T,
                                const PredictorOptions& opt = {});

/// The exact derivation converted to double coefficients.
TauRationalFilter to_filter(const ExactPredictor& p);
/// G_dm(z) alone as a filter (eq. (10)).
TauRationalFilter gdm_filter(const ExactPredictor& p);

/// G_sp(z) = (1 - G_dm(z)) * G_hat(z) of eqs. (9)-(11): G_dm the series discretized by Tustin at T,
/// G_hat the plant discretized by forward Euler (which gives the paper's eq. (2)). Exact in tau, then
/// converted to double. T > 0.
TauRationalFilter predictor_filter(const approx::Approximant& series, const Plant& plant, double T);

/// Numeric coefficients at one delay: {num b0.., den 1, a1..} normalised so den[0] == 1.
/// The difference equation (12) is y[n] = sum_k num[k] x[n-k] - sum_{k>=1} den[k] y[n-k].
struct Coefficients {
  std::vector<double> num, den;
};

/// Evaluate at delay tau >= 0 (finite). Throws InputError for tau < 0 or when the common denominator
/// den[0](tau) vanishes (|den[0](tau)| <= 1e-12 times the sum of |terms|).
Coefficients evaluate(const TauRationalFilter& f, double tau);

}  // namespace wncs::discretize
