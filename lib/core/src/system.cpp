#include "wncs/core/system.hpp"

#include <fmt/format.h>

#include "wncs/core/error.hpp"

namespace wncs {

namespace {
Poly read_poly(const Config& cfg, std::string_view key, const Poly& fallback) {
  auto v = cfg.numbers(key);
  if (!v) return fallback;
  if (v->empty()) cfg.fail(key, "must have at least one coefficient");
  Poly p = Poly::from_descending(*v);
  if (p.is_zero()) cfg.fail(key, "must not be the zero polynomial");
  return p;
}
}  // namespace

System system_from_config(const Config& cfg) {
  // Every top-level table a module reads; anything else is a typo worth reporting.
  cfg.require_known_tables({"plant", "sampling", "controller", "dde", "network", "approx", "predictor",
                            "sim", "sysid", "codegen", "estimator"});
  cfg.require_known_keys("plant", {"num", "den", "dead_time"});
  cfg.require_known_keys("sampling", {"T"});
  cfg.require_known_keys("controller", {"kp", "ki", "i_thres", "drive_min", "drive_max", "setpoint"});

  System s;
  s.source = cfg.source();
  s.plant.tf.num = read_poly(cfg, "plant.num", Poly{4.159});
  s.plant.tf.den = read_poly(cfg, "plant.den", Poly{3.888, 1.0});
  if (!s.plant.tf.strictly_proper())
    cfg.fail("plant.den", fmt::format("must have a higher degree than plant.num (a strictly proper plant), got "
                                      "degrees {} and {}",
                                      s.plant.tf.den.degree(), s.plant.tf.num.degree()));
  s.plant.dead_time = cfg.number("plant.dead_time", 0.0, Range::non_negative());
  s.T = cfg.number("sampling.T", 0.02, Range::positive());
  PiController& pi = s.pi;
  pi.kp = cfg.number("controller.kp", pi.kp, Range::any());
  pi.ki = cfg.number("controller.ki", pi.ki, Range::any());
  pi.i_thres = cfg.number("controller.i_thres", pi.i_thres, Range::positive());
  pi.drive_min = cfg.number("controller.drive_min", pi.drive_min, Range::any());
  pi.drive_max = cfg.number("controller.drive_max", pi.drive_max, Range::any());
  if (!(pi.drive_max > pi.drive_min))
    cfg.fail("controller.drive_max", fmt::format("must be > controller.drive_min ({}), got {}", pi.drive_min, pi.drive_max));
  pi.setpoint = cfg.number("controller.setpoint", pi.setpoint, Range::any());
  return s;
}

}  // namespace wncs
