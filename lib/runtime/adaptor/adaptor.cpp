// The host <-> runtime bridge (adaptor.hpp): a Design as wncs_ctrl_config and its tau table.
#include "wncs/runtime/adaptor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "wncs/core/error.hpp"
#include "wncs/discretize/plant.hpp"

namespace wncs::runtime {

std::uint32_t to_us(double s) { return static_cast<std::uint32_t>(std::llround(s * 1e6)); }

wncs_tau_table tau_table(const discretize::TauRationalFilter& f) {
  wncs_tau_table t{};
  if (f.num.empty() || f.den.empty() || f.num.size() > WNCS_RT_MAX_COEFFS || f.den.size() > WNCS_RT_MAX_COEFFS)
    throw InputError(
        fmt::format("predictor G_sp(z) of series '{}' has {} numerator and {} denominator coefficients; "
                    "the runtime holds 1..{} each",
                    f.series, f.num.size(), f.den.size(), WNCS_RT_MAX_COEFFS));
  std::size_t pw = 1;
  for (const auto& p : f.num) pw = std::max(pw, p.c.size());
  for (const auto& p : f.den) pw = std::max(pw, p.c.size());
  if (pw > WNCS_RT_MAX_TAU_POWERS)
    throw InputError(
        fmt::format("predictor G_sp(z) of series '{}' has coefficients of degree {} in tau; the runtime holds "
                    "degree <= {}",
                    f.series, pw - 1, WNCS_RT_MAX_TAU_POWERS - 1));
  t.n_num = static_cast<uint8_t>(f.num.size());
  t.n_den = static_cast<uint8_t>(f.den.size());
  t.n_pow = static_cast<uint8_t>(pw);
  for (std::size_t k = 0; k < f.num.size(); ++k)
    for (std::size_t j = 0; j < f.num[k].c.size(); ++j) t.num[k][j] = static_cast<float>(f.num[k].c[j]);
  for (std::size_t k = 0; k < f.den.size(); ++k)
    for (std::size_t j = 0; j < f.den[k].c.size(); ++j) t.den[k][j] = static_cast<float>(f.den[k].c[j]);
  return t;
}

ControllerSetup make_controller_config(const design::Design& d) {
  const System& sys = d.system;
  const design::PredictorDesign& p = d.predictor;
  ControllerSetup out;
  wncs_ctrl_config& c = out.config;
  c.kp = static_cast<float>(sys.pi.kp);
  c.ki = static_cast<float>(sys.pi.ki);
  c.i_thres = static_cast<float>(sys.pi.i_thres);
  c.drive_min = static_cast<float>(sys.pi.drive_min);
  c.drive_max = static_cast<float>(sys.pi.drive_max);
  c.setpoint = static_cast<float>(d.setpoint);
  c.tm_fixed_s = static_cast<float>(p.tm_fixed);
  c.tm_min_s = static_cast<float>(p.tm_min);
  c.tm_max_s = static_cast<float>(p.tm_max);
  c.est.T_us = to_us(sys.T);
  c.est.tm_initial_us = to_us(p.tm_initial);
  c.est.tm_cap_us = to_us(std::max(p.tm_max, 10.0));
  switch (p.kind) {
    case design::PredictorKind::none: c.predictor = WNCS_PRED_NONE; break;
    case design::PredictorKind::csp: c.predictor = WNCS_PRED_CSP; break;
    case design::PredictorKind::asp: c.predictor = WNCS_PRED_ASP; break;
    case design::PredictorKind::dsp: c.predictor = WNCS_PRED_DSP; break;
  }
  if (p.kind == design::PredictorKind::dsp) {
    // The digital Smith predictor: the plant model is the exact ZOH discretisation, a
    // tau-free table (n_pow = 1) the runtime evaluates once; the delay is a line of its outputs.
    c.fractional = p.fractional ? 1u : 0u;
    out.model = discretize::discretize_plant(sys.plant, sys.T, discretize::Method::zoh);
    const auto& m = *out.model;
    if (m.num.size() > WNCS_RT_MAX_COEFFS || m.den.size() > WNCS_RT_MAX_COEFFS)
      throw InputError(
          fmt::format("the plant's ZOH model has {} numerator and {} denominator coefficients; the runtime "
                      "holds 1..{} each",
                      m.num.size(), m.den.size(), WNCS_RT_MAX_COEFFS));
    for (double v : m.num)
      if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(FLT_MAX))
        throw InputError(fmt::format("the plant's ZOH model has a coefficient {:.6g} outside float range", v));
    for (double v : m.den)
      if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(FLT_MAX))
        throw InputError(fmt::format("the plant's ZOH model has a coefficient {:.6g} outside float range", v));
    c.table.n_num = static_cast<uint8_t>(m.num.size());
    c.table.n_den = static_cast<uint8_t>(m.den.size());
    c.table.n_pow = 1;
    for (std::size_t k = 0; k < m.num.size(); ++k) c.table.num[k][0] = static_cast<float>(m.num[k]);
    for (std::size_t k = 0; k < m.den.size(); ++k) c.table.den[k][0] = static_cast<float>(m.den[k]);
    const std::int32_t line = wncs_dsp_line_size(&c);
    if (line < 0 || line > WNCS_RT_DSP_LINE)
      throw InputError(fmt::format(
          "tm_max = {} s needs a delay line of {} samples at T = {} s; the runtime holds {} "
          "(WNCS_RT_DSP_LINE){}; lower tm_max ([sim] tm_max, --tm-max)",
          p.tm_max, std::ceil(p.tm_max / sys.T - 1e-9), sys.T, WNCS_RT_DSP_LINE, d.origin.at("sim.tm_max")));
  } else if (p.kind != design::PredictorKind::none) {
    out.filter = discretize::predictor_filter(p.series, sys.plant, sys.T);
    c.table = tau_table(*out.filter);
  }
  return out;
}

void require_float_range(const ControllerSetup& s, std::string_view series) {
  if (!s.filter) return;
  auto check_range = [&](const std::vector<Poly>& ps, const char* which) {
    for (std::size_t k = 0; k < ps.size(); ++k)
      for (std::size_t j = 0; j < ps[k].c.size(); ++j)
        if (!std::isfinite(ps[k].c[j]) || std::fabs(ps[k].c[j]) > static_cast<double>(FLT_MAX))
          throw InputError(fmt::format(
              "series '{}': {} coefficient of z^-{} (tau^{}) is {:.6g}, outside float range (|x| <= {:.6g}); "
              "the boards compute in float",
              series, which, k, j, ps[k].c[j], static_cast<double>(FLT_MAX)));
  };
  check_range(s.filter->num, "numerator");
  check_range(s.filter->den, "denominator");
}

TableCheck check_float_table(const ControllerSetup& s, const design::PredictorDesign& p) {
  TableCheck ch;
  if (p.kind == design::PredictorKind::dsp && s.model) {
    ch.tm_lo = p.tm_min;
    ch.tm_hi = p.tm_max;
    ch.points = 1;
    float b[WNCS_RT_MAX_COEFFS], a[WNCS_RT_MAX_COEFFS];
    if (wncs_tau_table_eval(&s.config.table, 0.0f, b, a) != 0)
      throw InputError(
          "the plant's ZOH model overflows float range (or its den z^-0 vanishes); the boards compute in float");
    for (std::size_t k = 0; k < s.model->num.size(); ++k) {
      ch.max_abs_error = std::max(ch.max_abs_error, std::fabs(static_cast<double>(b[k]) - s.model->num[k]));
      ch.max_abs_coeff = std::max(ch.max_abs_coeff, std::fabs(s.model->num[k]));
    }
    for (std::size_t k = 0; k < s.model->den.size(); ++k) {
      ch.max_abs_error = std::max(ch.max_abs_error, std::fabs(static_cast<double>(a[k]) - s.model->den[k]));
      ch.max_abs_coeff = std::max(ch.max_abs_coeff, std::fabs(s.model->den[k]));
    }
    return ch;
  }
  if (p.kind == design::PredictorKind::none || !s.filter) return ch;
  const bool fixed = p.kind == design::PredictorKind::csp;
  ch.tm_lo = fixed ? p.tm_fixed : p.tm_min;
  ch.tm_hi = fixed ? p.tm_fixed : p.tm_max;
  ch.points = fixed ? 1 : 201;
  for (int i = 0; i < ch.points; ++i) {
    double tau = ch.points == 1 ? ch.tm_lo : ch.tm_lo + (ch.tm_hi - ch.tm_lo) * i / (ch.points - 1);
    float b[WNCS_RT_MAX_COEFFS], a[WNCS_RT_MAX_COEFFS];
    if (wncs_tau_table_eval(&s.config.table, static_cast<float>(tau), b, a) != 0)
      throw InputError(
          fmt::format("series '{}': the predictor's coefficients at t_m = {:.6g} s overflow float "
                      "range (or their normaliser vanishes); the boards compute in float",
                      p.series_name, tau));
    auto exact = discretize::evaluate(*s.filter, tau);
    for (std::size_t k = 0; k < exact.num.size(); ++k) {
      ch.max_abs_error = std::max(ch.max_abs_error, std::fabs(static_cast<double>(b[k]) - exact.num[k]));
      ch.max_abs_coeff = std::max(ch.max_abs_coeff, std::fabs(exact.num[k]));
    }
    for (std::size_t k = 0; k < exact.den.size(); ++k) {
      ch.max_abs_error = std::max(ch.max_abs_error, std::fabs(static_cast<double>(a[k]) - exact.den[k]));
      ch.max_abs_coeff = std::max(ch.max_abs_coeff, std::fabs(exact.den[k]));
    }
  }
  return ch;
}

}  // namespace wncs::runtime
