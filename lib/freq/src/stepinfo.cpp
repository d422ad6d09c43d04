#include "wncs/freq/stepinfo.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "wncs/core/error.hpp"

namespace wncs::freq {

StepInfo step_info(const std::vector<double>& t, const std::vector<double>& y, const StepInfoOptions& opt) {
  if (t.size() != y.size()) throw InputError(fmt::format("step info: {} times but {} values", t.size(), y.size()));
  if (t.size() < 2) throw InputError("step info needs at least 2 samples");
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(y[k]))
      throw InputError(fmt::format("step info: sample {} is not finite (t = {}, y = {})", k, t[k], y[k]));
    if (k > 0 && !(t[k] > t[k - 1])) throw InputError(fmt::format("step info: times must increase (sample {})", k));
  }
  if (!(opt.settling_band > 0 && opt.settling_band < 1))
    throw InputError(fmt::format("--settling-band must be in (0, 1), got {}", opt.settling_band));
  if (!(opt.rise_low >= 0 && opt.rise_low < opt.rise_high && opt.rise_high <= 1))
    throw InputError(
        fmt::format("rise-time limits must satisfy 0 <= low < high <= 1, got {} and {}", opt.rise_low, opt.rise_high));
  const double yf = opt.y_final ? *opt.y_final : y.back();
  const double span = yf - opt.y_init;
  if (!std::isfinite(yf) || span == 0.0)
    throw InputError(fmt::format("step info: the final value {} equals the initial value: no step", yf));
  const std::size_t n = y.size();
  std::vector<double> z(n);
  for (std::size_t k = 0; k < n; ++k) z[k] = (y[k] - opt.y_init) / span;

  // First time z reaches `level` (interpolated between the samples that bracket it).
  auto first_reach = [&](double level) -> std::optional<double> {
    for (std::size_t k = 0; k < n; ++k)
      if (z[k] >= level) {
        if (!opt.interpolate || k == 0) return t[k];
        return t[k - 1] + (t[k] - t[k - 1]) * (level - z[k - 1]) / (z[k] - z[k - 1]);
      }
    return std::nullopt;
  };
  StepInfo s;
  s.steady_state_value = yf;
  if (opt.target) s.steady_state_error = *opt.target - yf;
  const auto lo = first_reach(opt.rise_low), hi = first_reach(opt.rise_high);
  if (lo && hi) s.rise_time = *hi - *lo;

  // Settling: the last sample outside the band; the crossing back into it after that sample.
  const double band = opt.settling_band;
  std::optional<std::size_t> last_out;
  for (std::size_t k = n; k-- > 0;)
    if (std::abs(z[k] - 1) > band) {
      last_out = k;
      break;
    }
  if (!last_out) {
    s.settling_time = 0.0;
  } else if (*last_out + 1 < n) {
    const std::size_t k = *last_out;
    double ts = t[k + 1];
    if (opt.interpolate) {
      const double e0 = std::abs(z[k] - 1), e1 = std::abs(z[k + 1] - 1);
      ts = t[k] + (t[k + 1] - t[k]) * (e0 - band) / (e0 - e1);
    }
    s.settling_time = ts - t[0];
  }
  if (hi) {
    double mn = 0, mx = 0;
    bool any = false;
    for (std::size_t k = 0; k < n; ++k)
      if (t[k] >= *hi) {
        mn = any ? std::min(mn, y[k]) : y[k];
        mx = any ? std::max(mx, y[k]) : y[k];
        any = true;
      }
    if (any) {
      s.settling_min = mn;
      s.settling_max = mx;
    }
  }
  const double zmax = *std::max_element(z.begin(), z.end()), zmin = *std::min_element(z.begin(), z.end());
  s.overshoot = 100 * std::max(0.0, zmax - 1);
  s.undershoot = 100 * std::max(0.0, -zmin);
  std::size_t ip = 0;
  for (std::size_t k = 1; k < n; ++k)
    if (std::abs(y[k]) > std::abs(y[ip])) ip = k;
  s.peak = std::abs(y[ip]);
  s.peak_time = t[ip] - t[0];
  return s;
}

}  // namespace wncs::freq
