#pragma once
/// @file state_space.hpp
/// SISO state-space models x' = A x + B u, y = C x + D u, and their exact conversion to a transfer
/// function (the `[plant] A, B, C, D` form of the system file, docs/system-file.md).
#include <vector>

#include "wncs/core/transfer_function.hpp"

namespace wncs {

/// A SISO state-space model: A is n x n (rows), B has n entries (a column), C has n entries (a row).
struct StateSpace {
  std::vector<std::vector<double>> A;
  std::vector<double> B, C;
  double D = 0.0;
};

/// G(s) = C (sI - A)^{-1} B + D = (C adj(sI - A) B + D det(sI - A)) / det(sI - A), computed exactly:
/// every entry is taken as the shortest decimal that round-trips to it (0.1 = 1/10) and the
/// Faddeev-LeVerrier recursion runs in rational arithmetic; only the final coefficients are rounded
/// to double. The denominator is monic of degree n; common factors (uncontrollable or unobservable
/// modes) are not cancelled. n = 0 gives G = D. Throws InputError for inconsistent sizes or
/// non-finite entries.
TransferFunction ss_to_tf(const StateSpace& ss);

}  // namespace wncs
