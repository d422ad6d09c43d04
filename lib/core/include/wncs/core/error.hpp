#pragma once
/// @file error.hpp
/// The two error channels of wncs:
///  - bad input throws InputError, whose message names the input and the constraint it broke;
///  - numerical outcomes (not converged, ill-conditioned) are a status inside a result, never an exception.
#include <stdexcept>
#include <string>

namespace wncs {

/// Named process exit codes (the table in README.md and docs/ci.md).
enum class ExitCode : int {
  ok = 0,                  ///< success
  error = 1,               ///< bad input or a computation that could not be done
  usage = 2,               ///< bad command line
  requirement_not_met = 3  ///< a design requirement (--require-*, --check) failed
};

/// Bad input: a value out of range, a malformed file, an unknown name. The message is one line,
/// complete, and names the offending input ("tau must be >= 0, got -0.1 (in [network] of sys.toml:12)").
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A command-line usage error (unknown option, missing argument). Exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace wncs
