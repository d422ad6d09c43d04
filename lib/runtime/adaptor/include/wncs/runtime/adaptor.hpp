#pragma once
/// @file adaptor.hpp
/// The host <-> runtime bridge: a Design (lib/design) as the C runtime's configuration. The one place
/// that derives the runtime's wncs_ctrl_config (gains, limits, estimator settings, predictor kind) and
/// its tau table of G_sp(z) = (1 - G_dm(z)) G_hat(z) (eqs. (9)-(12), discretize::predictor_filter), used
/// alike by the simulator (lib/sim), the firmware generator (lib/codegen) and the firmware harness
/// (lib/firmware). C++ (host only); the runtime itself stays portable C99 (controller.h).
///
/// A new predictor kind: one case in make_controller_config's switch (adaptor.cpp).
#include <cstdint>
#include <optional>
#include <string_view>

#include "wncs/design/design.hpp"
#include "wncs/discretize/predictor.hpp"
#include "wncs/runtime/controller.h"

namespace wncs::runtime {

/// Seconds to the runtime's microsecond stamps (rounded to nearest).
std::uint32_t to_us(double s);

/// Convert a TauRationalFilter to the runtime's float table; throws InputError if it does not fit the
/// runtime's fixed maximum sizes (WNCS_RT_MAX_COEFFS coefficients x WNCS_RT_MAX_TAU_POWERS tau powers).
wncs_tau_table tau_table(const discretize::TauRationalFilter& f);

/// The runtime's configuration for a design, and the exact filter its table was made from.
struct ControllerSetup {
  wncs_ctrl_config config{};
  std::optional<discretize::TauRationalFilter> filter;  ///< G_sp(z) in tau; empty for predictor none and dsp
  std::optional<discretize::DiscreteTf> model;          ///< dsp: the plant's ZOH model G_zoh(z) (double)
};

/// Derive the configuration once. Throws InputError if the filter does not fit the runtime's table, or
/// (dsp) the model does not, or the delay line ceil(tm_max / T) exceeds the host's WNCS_RT_DSP_LINE.
ControllerSetup make_controller_config(const design::Design& d);

/// Throw InputError if a coefficient of the exact filter is outside float range (the boards compute in
/// float: it would become inf); `series` names it in the message.
void require_float_range(const ControllerSetup& s, std::string_view series);

/// Evidence that the float table reproduces the exact predictor: the runtime's own wncs_tau_table_eval
/// (float) against discretize::evaluate (double) on a grid of t_m.
struct TableCheck {
  double tm_lo = 0, tm_hi = 0;  ///< s, the grid spans the ASP clamp [tm_min, tm_max] (CSP: tm_fixed)
  int points = 0;
  double max_abs_error = 0;  ///< max |float - double| over all normalised coefficients
  double max_abs_coeff = 0;  ///< largest |coefficient| seen (float range evidence)
};
/// The check over the predictor's t_m range (zero points for predictor none; dsp: one point, the float
/// model's normalised coefficients against the double ZOH model). Throws InputError if the float
/// evaluation overflows or its normaliser vanishes at a grid point.
TableCheck check_float_table(const ControllerSetup& s, const design::PredictorDesign& p);

}  // namespace wncs::runtime
