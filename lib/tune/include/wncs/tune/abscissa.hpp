#pragma once
/// @file abscissa.hpp
/// The spectral abscissa of the loop's delay equation (paper section 5): the real part of the rightmost
/// root of DDE (15)-(16), s den(s) + (Kp s + Ki) num(s) e^{-s tau} = 0, from lib/tds's rightmost roots
/// (Chebyshev collocation, Newton refinement, the residual carried). TDS-CONTROL and HIFOO design
/// fixed-order controllers by minimising it; lib/tune does so over (Kp, Ki) (Objective::abscissa).
#include <complex>

#include "wncs/core/system.hpp"
#include "wncs/tds/dde.hpp"

namespace wncs::tune {

struct AbscissaFigure {
  double value = 0;             ///< Re of the rightmost root [1/s]
  std::complex<double> root;    ///< the rightmost root (the one with Im >= 0 of a pair)
  double residual = 0;          ///< its normwise backward error (tds::Root::residual)
  int multiplicity = 1;         ///< as counted by lib/tds (argument principle)
  int order = 0;                ///< the collocation order that gave it
  bool automatic_order = true;  ///< false: the automatic order did not settle (roots coalescing, as
                                ///< they do at an abscissa minimum) and the fixed order kFallbackOrder gave it
};

/// The collocation order used when the automatic search does not settle.
inline constexpr int kAbscissaFallbackOrder = 48;

/// The spectral abscissa of `d`. Throws InputError when no root passes lib/tds's residual check.
AbscissaFigure spectral_abscissa(const tds::Dde& d);

/// The spectral abscissa of DDE (15)-(16) of `sys` at the network delay `tau` (plus the plant's dead time, as
/// `analyze roots --tau`), with the PI in continuous time as eq. (3) implements it: Kp + (Ki / T) / s, the
/// per-sample integral gain over the sampling period. (Eq. (15) and `analyze roots` put the per-sample Ki
/// itself over s; for the paper's gains that is 0.1488 / s instead of 7.44 / s.)
AbscissaFigure loop_abscissa(const System& sys, double tau);

}  // namespace wncs::tune
