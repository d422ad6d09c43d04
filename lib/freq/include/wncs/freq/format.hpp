#pragma once
/// @file format.hpp
/// Transfer functions as text: "4.159/(s + 3.888)", "4.159 e^(-0.1 s)/(s + 3.888)" (the dead-time factor only
/// when it is not zero), "0.0800282 / (z - 0.925186), T = 0.02 s" (a discrete one always with its sample time).
#include <string>
#include <vector>

#include "wncs/core/transfer_function.hpp"

namespace wncs::freq {

/// A polynomial in `var` from ascending coefficients, 6 significant digits: "s^2 + 0.3 s + 2".
std::string poly_string(const std::vector<double>& ascending, const std::string& var);

/// G(s) e^{-dead_time s}; the exponential is omitted when dead_time == 0.
std::string continuous_tf_string(const TransferFunction& g, double dead_time = 0.0);

/// H(z) = sum num[k] z^-k / sum den[k] z^-k written in positive powers of z, followed by ", T = <T> s".
std::string discrete_tf_string(const std::vector<double>& num, const std::vector<double>& den, double T);

}  // namespace wncs::freq
