#pragma once
/// @file crossing.hpp
/// Critical delay (delay margin) and stability crossings (paper section 5: t_crit of DDE (16)).
///
/// One delay: the exact crossing conditions. A root s = i omega (omega > 0) exists at delay tau iff
/// det(i omega I - A0 - A1 z) = 0 with z = e^{-i theta} on the unit circle and omega tau = theta + 2 pi k,
/// i.e. i omega is an eigenvalue of A0 + A1 e^{-i theta}. The theta circle is scanned for eigenvalues changing
/// sides of the imaginary axis, each change is bisected to machine precision, and every delay
/// tau_k = (theta + 2 pi k) / omega up to the bound is listed with the direction sign Re ds/dtau (from the left
/// and right null vectors of Delta). For the quasi-polynomial P(s) + Q(s) e^{-s tau} these are the classical
/// conditions |P(i omega)| = |Q(i omega)|, omega tau = arg(-P(i omega)/Q(i omega)) mod 2 pi.
/// Several delays: the delays are scaled together, tau_k = alpha tau_k^0; the rightmost real part is swept
/// over alpha and every sign change is bisected.
#include <optional>
#include <string>
#include <vector>

#include "wncs/tds/dde.hpp"
#include "wncs/tds/roots.hpp"

namespace wncs::tds {

struct CriticalOptions {
  double max_tau = 2.0;      ///< > 0: crossings are listed for delays in [0, max_tau] (several delays: of the largest)
  double offset = 0.0;       ///< >= 0 delay always present (the plant's dead time): DDE delay = tau + offset
  int theta_grid = 2048;     ///< >= 64 points on the unit circle (one delay)
  int sweep_grid = 200;      ///< >= 8 points on the alpha ray (several delays)
  int max_crossings = 1000;  ///< >= 1: at most this many crossings are listed (the smallest delays first)
  RootsOptions roots;        ///< for the stability check at the smallest delay and the several-delay sweep
};

struct Crossing {
  double tau = 0.0;           ///< delay at which a root is on the imaginary axis (tau >= 0, without offset)
  double omega = 0.0;         ///< its frequency (> 0; the conjugate -omega crosses too) [rad/s]
  bool destabilizing = true;  ///< Re ds/dtau > 0: the pair moves into the right half plane as tau grows
  double re_dsdtau = 0.0;     ///< the crossing speed Re ds/dtau
  double residual = 0.0;      ///< root residual of i omega at tau (root_residual)
};

struct CriticalResult {
  std::optional<double> tau_crit;   ///< smallest delay at which stability is lost; nullopt: none up to max_tau
  double omega = 0.0;               ///< crossing frequency at tau_crit
  bool stable_at_zero = false;      ///< all roots in the open left half plane at tau = 0
  double rightmost_at_zero = 0.0;   ///< real part of the rightmost root at tau = 0
  std::vector<Crossing> crossings;  ///< sorted by tau
  std::vector<double> omegas;       ///< the distinct crossing frequencies (one delay)
  std::string method;               ///< "exact crossing conditions" or "sweep + bisection"
  bool truncated = false;           ///< more crossings lie below max_tau than max_crossings: the list is cut
};

/// Critical delay and crossings of `d` (one or more delays; validated; throws InputError for bad options).
CriticalResult critical_delay(const Dde& d, const CriticalOptions& opt = {});

/// The DDE's own time scale [s]: 1/|lambda| of the slowest non-zero eigenvalue of A0 + sum_k A_k (the system at
/// zero delay), at least T_floor; 1 s when every eigenvalue is zero.
double time_scale(const Dde& d, double floor = 0.0);

/// The search window `analyze tcrit` uses without --max-tau, from the system instead of a fixed number.
struct AutoWindow {
  double time_scale = 0.0;         ///< time_scale(d, offset) [s]
  double max_tau = 0.0;            ///< the window searched [s]
  bool to_first_crossing = false;  ///< widened beyond kAutoWindowScales time scales to reach the first crossing
  bool capped = false;             ///< kMaxAutoTau cut the widening: a first crossing may lie beyond max_tau
};
/// The first window: this many time scales.
inline constexpr double kAutoWindowScales = 10.0;
/// The bound on the widened window [s] (the --max-tau range's upper end).
inline constexpr double kMaxAutoTau = 1e6;

/// critical_delay over a window from the system: first kAutoWindowScales time scales; with one delay, when no
/// crossing lies there but crossing frequencies exist, widened to 2 pi / omega_min, which holds the first crossing
/// of every frequency (tau_k = (theta + 2 pi k)/omega - offset, theta in [0, 2 pi)), at most kMaxAutoTau. One
/// delay without a crossing frequency is stable for every delay (res.omegas empty). `opt.max_tau` is ignored.
CriticalResult critical_delay_auto(const Dde& d, CriticalOptions opt, AutoWindow& w);

}  // namespace wncs::tds
