#pragma once
/// @file stepper.hpp
/// The plant as the world sees it: G(s) e^{-theta s} (System's Plant, strictly proper) driven by an
/// input held constant between the ticks kT (the plant node applies a new drive only at its ticks),
/// stepped exactly from tick to tick: the matrix exponential of the controllable canonical form over T,
/// and, when the dead time theta is not a whole number of periods, over its fractional part and the
/// rest of the period (the input changes inside the period). The world model of lib/sim's event loop.
#include <memory>

#include "wncs/core/system.hpp"

namespace wncs::discretize {

class PlantStepper {
 public:
  /// Throws nothing for a strictly proper plant with T > 0 (the caller validates).
  PlantStepper(const Plant& plant, double T);
  PlantStepper(const PlantStepper& other);
  PlantStepper& operator=(const PlantStepper& other);
  PlantStepper(PlantStepper&&) noexcept;
  PlantStepper& operator=(PlantStepper&&) noexcept;
  ~PlantStepper();

  /// y(kT) at the current tick.
  double output() const;
  /// Apply u from this tick on (held until the next) and advance to the next tick.
  void step(double u);
  /// Back to rest (state and input history zero).
  void reset();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wncs::discretize
