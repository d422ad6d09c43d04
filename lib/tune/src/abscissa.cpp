#include "wncs/tune/abscissa.hpp"

#include <fmt/format.h>

#include <cmath>

#include "wncs/core/error.hpp"
#include "wncs/tds/roots.hpp"

namespace wncs::tune {

AbscissaFigure spectral_abscissa(const tds::Dde& d) {
  tds::RootsOptions ro;
  ro.count = 1;  // a cut conjugate pair is completed
  tds::RootsResult r = tds::rightmost_roots(d, ro);
  AbscissaFigure f;
  if (!r.converged || r.roots.empty()) {
    // Near an abscissa minimum several roots coalesce (a multiple root is where it lies for a first-order
    // plant, tune_test), and successive orders need not agree to 1e-10: a fixed order, every root still
    // refined by Newton and kept only with its residual.
    ro.order = kAbscissaFallbackOrder;
    r = tds::rightmost_roots(d, ro);
    f.automatic_order = false;
  }
  if (r.roots.empty())
    throw InputError(fmt::format("spectral abscissa: no root passed the residual check ({})", r.message));
  const tds::Root& best = r.roots.front();  // sorted by real part, +imag first
  f.value = best.s.real();
  f.root = {best.s.real(), std::abs(best.s.imag())};
  f.residual = best.residual;
  f.multiplicity = best.multiplicity;
  f.order = r.order;
  return f;
}

AbscissaFigure loop_abscissa(const System& sys, double tau) {
  if (!(tau >= 0) || !std::isfinite(tau)) throw InputError(fmt::format("tau must be finite and >= 0, got {}", tau));
  // The PI of eq. (3) sums e once per sample: its continuous-time equivalent is Kp + (Ki / T) / s. (Eq. (15)
  // as printed takes the per-sample Ki as the coefficient of 1/s: 0.6188 = 4.159 x 0.1488; designing on that
  // DDE gives a Ki fifty times too large for the sampled loop.)
  return spectral_abscissa(tds::loop_dde(sys, tau + sys.plant.dead_time, PiModel::as_built));
}

}  // namespace wncs::tune
