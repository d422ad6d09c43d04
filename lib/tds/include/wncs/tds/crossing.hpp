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

}  // namespace wncs::tds
