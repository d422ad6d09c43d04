// wncs.tds: rightmost roots, sweeps, critical delays and crossings (lib/tds), as `wncs analyze roots` and
// `wncs analyze tcrit` compute them: the loop's DDE of a system (eq. 14; DDE (16) for the paper's), the
// [dde] table of its file, or a Dde given as matrices.
#include <fmt/format.h>

#include <cmath>

#include "common.hpp"
#include "wncs/loop/margin.hpp"
#include "wncs/tds/crossing.hpp"
#include "wncs/tds/dde.hpp"
#include "wncs/tds/options.hpp"
#include "wncs/tds/roots.hpp"

namespace wncs::python {
namespace {

/// |Re s| <= kAxisTol (u + |s|) is on the imaginary axis: analyze roots' tolerance.
constexpr double kAxisTol = 1e-9;
/// The paper's Galerkin estimate of t_crit for DDE (16), read from Fig. 9 (section 5); analyze tcrit prints it.
constexpr double kPaperTcrit = 0.369;
/// analyze tcrit lists at most this many crossings.
constexpr int kMaxCrossingsListed = 1000;

Eigen::MatrixXd matrix(const py::handle& o, const char* what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(o);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() > 2) throw py::type_error(std::string(what) + " must be a number or a 2-D array");
  if (a.ndim() == 0) return Eigen::MatrixXd::Constant(1, 1, *a.data());
  const py::ssize_t rows = a.ndim() == 2 ? a.shape(0) : 1, cols = a.ndim() == 2 ? a.shape(1) : a.shape(0);
  Eigen::MatrixXd m(rows, cols);
  for (py::ssize_t i = 0; i < rows; ++i)
    for (py::ssize_t j = 0; j < cols; ++j) m(i, j) = a.data()[i * cols + j];
  return m;
}

/// What an analysis is of: a System (its file's [dde], else the loop), a path, or a Dde.
tds::DdeSpec spec_of(const py::object& o, PiModel model) {
  if (py::isinstance<tds::Dde>(o)) {
    tds::DdeSpec s;
    s.dde = o.cast<tds::Dde>();
    s.from_loop = false;
    s.source = "wncs.tds.Dde";
    return s;
  }
  const PySystem s = as_system(o);
  return tds::dde_from_config(s.cfg, 0.2, model);
}

template <class Opts>
const OptionRow<Opts>& row_of(std::span<const OptionRow<Opts>> rows, const std::string& keyword) {
  for (const auto& r : rows)
    if (keyword_of(r.flag, r.key) == keyword) return r;
  throw std::logic_error("no option row " + keyword);
}

/// One delay's roots as analyze roots reports them.
struct RootsAt {
  double tau = 0.0;
  tds::RootsResult r;
  tds::Stability st;
  int count = 0;
  int found = 0;
  std::string note;
};

RootsAt roots_at(const tds::Dde& d, double tau, const tds::RootsOptions& opt) {
  RootsAt o{tau, tds::rightmost_roots(d, opt), {}, opt.count, 0, {}};
  const tds::RootsResult& r = o.r;
  if (!r.converged || r.roots.empty())
    throw std::runtime_error(fmt::format("analyze roots at tau = {:.10g} s: {}", tau,
                                         r.message.empty() ? "no root passed Newton refinement" : r.message));
  o.st = tds::classify(r.roots, kAxisTol, tds::root_unit(d));
  for (const auto& x : r.roots) o.found += x.multiplicity;
  if (r.exhausted)
    o.note = fmt::format(
        "the system has only {} root{} (with multiplicity) right of Re s = {:.6g}: every other "
        "eigenvalue of the order-{} discretisation failed Newton refinement",
        o.found, o.found == 1 ? "" : "s", r.roots.back().s.real(), r.order);
  return o;
}

/// analyze tcrit's results: the critical delay and crossings, and the sampled loop as the boards run it.
struct Tcrit {
  tds::CriticalResult r;
  double max_tau = 0.0;
  bool is_paper = false;
  std::optional<loop::SampledLoopMargin> sampled;
  std::string sampled_note;
};

const std::vector<std::string> kRootsSkip{"sweep", "threads", "quiet", "plot"};
const std::vector<std::string> kSweepSkip{"tau", "sweep", "quiet", "plot"};
const std::vector<std::string> kTcritSkip{"require_tcrit"};

}  // namespace

void bind_tds(py::module_& top) {
  py::module_ m = top.def_submodule("tds", "Time-delay systems: rightmost roots, sweeps, critical delays (lib/tds).");

  py::class_<tds::Dde>(m, "Dde",
                       "x'(t) = A0 x(t) + sum_k A[k] x(t - delays[k]) (a [dde] table of a system file). Scalars "
                       "are 1 x 1 matrices: Dde(a, [b], [tau]) is x' = a x + b x(t - tau).")
      .def(py::init([](const py::object& A0, const py::object& A, const py::object& delays) {
             tds::Dde d;
             d.A0 = matrix(A0, "A0");
             if (py::isinstance<py::str>(A) || !py::isinstance<py::sequence>(A))
               throw py::type_error("A must be a list of matrices, one per delay");
             for (const auto& a : A) d.A.push_back(matrix(a, "A[k]"));
             d.delays = vector_of(delays, "delays");
             tds::validate(d, "wncs.tds.Dde");
             return d;
           }),
           py::arg("A0"), py::arg("A"), py::arg("delays"))
      .def_property_readonly("A0", [](const tds::Dde& d) { return d.A0; })
      .def_property_readonly("A", [](const tds::Dde& d) { return d.A; })
      .def_property_readonly("delays", [](const tds::Dde& d) { return array(d.delays); })
      .def("__repr__", [](const tds::Dde& d) {
        return fmt::format("Dde(n={}, delays={})", d.dim(), std::string(py::repr(array(d.delays).attr("tolist")())));
      });

  Record<tds::Root>(m, "Root", "A characteristic root with its evidence.")
      .field("s", [](const tds::Root& r) { return r.s; })
      .field(
          "re", [](const tds::Root& r) { return r.s.real(); }, "[1/s]")
      .field(
          "im", [](const tds::Root& r) { return r.s.imag(); }, "[rad/s]")
      .field("multiplicity", [](const tds::Root& r) { return r.multiplicity; })
      .field(
          "residual", [](const tds::Root& r) { return r.residual; }, "normwise backward error")
      .field("newton_iterations", [](const tds::Root& r) { return r.newton_iterations; })
      .done();

  Record<RootsAt>(m, "Roots", "The rightmost roots at one delay, with the verdict (analyze roots).")
      .field(
          "tau", [](const RootsAt& o) { return o.tau; }, "the delay [s] (a loop: the network delay)")
      .field(
          "roots", [](const RootsAt& o) { return o.r.roots; }, "rightmost first, conjugates both listed")
      .field(
          "verdict", [](const RootsAt& o) { return std::string(tds::verdict_name(o.st.verdict)); },
          "stable, marginal or unstable")
      .field(
          "rightmost", [](const RootsAt& o) { return o.st.rightmost; }, "real part of the rightmost root")
      .field("reason", [](const RootsAt& o) { return o.st.reason; })
      .field(
          "order", [](const RootsAt& o) { return o.r.order; }, "collocation order N")
      .field("path", [](const RootsAt& o) { return std::string(tds::path_name(o.r.path)); })
      .field("converged", [](const RootsAt& o) { return o.r.converged; })
      .field("count", [](const RootsAt& o) { return o.count; })
      .field(
          "found", [](const RootsAt& o) { return o.found; }, "roots found, with multiplicity")
      .field("exhausted", [](const RootsAt& o) { return o.r.exhausted; })
      .field("note", [](const RootsAt& o) { return o.note; })
      .field("axis_tolerance", [](const RootsAt& o) { return o.st.tolerance; })
      .field("axis_tolerance_unit", [](const RootsAt& o) { return o.st.unit; })
      .done();

  Record<tds::SweepPoint>(m, "SweepPoint", "The rightmost roots at one delay of a sweep.")
      .field("tau", [](const tds::SweepPoint& p) { return p.tau; })
      .field("roots", [](const tds::SweepPoint& p) { return p.roots; })
      .field(
          "branch", [](const tds::SweepPoint& p) { return p.branch; },
          "branch[j]: the identity of roots[j], continued from the previous delay")
      .field("converged", [](const tds::SweepPoint& p) { return p.converged; })
      .done();

  Record<tds::SweepResult>(m, "Sweep", "Rightmost roots over a grid of delays (Fig. 9).")
      .field("taus",
             [](const tds::SweepResult& r) {
               std::vector<double> t;
               for (const auto& p : r.points) t.push_back(p.tau);
               return array(t);
             })
      .field("points", [](const tds::SweepResult& r) { return r.points; })
      .field("order", [](const tds::SweepResult& r) { return r.order; })
      .field("branches", [](const tds::SweepResult& r) { return r.branches; })
      .field(
          "converged", [](const tds::SweepResult& r) { return r.converged; }, "every delay kept count roots")
      .done();

  Record<tds::Crossing>(m, "Crossing", "A delay at which a root pair crosses the imaginary axis.")
      .field(
          "tau", [](const tds::Crossing& c) { return c.tau; }, "[s]")
      .field(
          "omega", [](const tds::Crossing& c) { return c.omega; }, "[rad/s]")
      .field("direction",
             [](const tds::Crossing& c) { return std::string(c.destabilizing ? "destabilizing" : "stabilizing"); })
      .field(
          "re_dsdtau", [](const tds::Crossing& c) { return c.re_dsdtau; }, "Re ds/dtau [1/s^2]")
      .field("residual", [](const tds::Crossing& c) { return c.residual; })
      .done();

  Record<loop::SampledLoopMargin>(m, "SampledLoopMargin",
                                  "The loop as the boards run it: ZOH G(z), the PI of eq. (3), whole-sample delays.")
      .field("max_stable_delay_samples", [](const loop::SampledLoopMargin& s) { return s.max_stable_delay_samples; })
      .field(
          "tau_crit", [](const loop::SampledLoopMargin& s) { return s.tau_crit; }, "[s]")
      .field("limited", [](const loop::SampledLoopMargin& s) { return s.limited; })
      .done();

  Record<Tcrit>(m, "CriticalDelay", "The critical delay and every crossing up to max_tau (analyze tcrit).")
      .field(
          "tau_crit", [](const Tcrit& t) { return t.r.tau_crit; },
          "smallest delay [s] at which stability is lost; None: none up to max_tau")
      .field(
          "omega", [](const Tcrit& t) { return t.r.tau_crit ? std::optional<double>(t.r.omega) : std::nullopt; },
          "crossing frequency at tau_crit [rad/s]")
      .field("stable_at_zero", [](const Tcrit& t) { return t.r.stable_at_zero; })
      .field("rightmost_at_zero", [](const Tcrit& t) { return t.r.rightmost_at_zero; })
      .field("crossings", [](const Tcrit& t) { return t.r.crossings; })
      .field("omegas", [](const Tcrit& t) { return array(t.r.omegas); })
      .field("max_tau", [](const Tcrit& t) { return t.max_tau; })
      .field("crossings_truncated", [](const Tcrit& t) { return t.r.truncated; })
      .field("method", [](const Tcrit& t) { return t.r.method; })
      .field(
          "paper_tau_crit",
          [](const Tcrit& t) { return t.is_paper ? std::optional<double>(kPaperTcrit) : std::nullopt; },
          "the paper's Galerkin estimate (the built-in paper system only)")
      .field("sampled_loop", [](const Tcrit& t) { return t.sampled; })
      .field("sampled_note", [](const Tcrit& t) { return t.sampled_note; })
      .done();

  const std::string roots_doc =
      "rightmost_roots(system, **options) -> Roots\n\n"
      "The rightmost characteristic roots (as `wncs analyze roots`): of the loop without predictor of a System "
      "(eq. 14, the DDE built from the plant and the PI gains; DDE (16) for the paper's), of its file's [dde], or "
      "of a Dde. Chebyshev collocation refined by Newton, each root with its residual and multiplicity; the verdict "
      "stable, marginal or unstable. tau: the (network) delay; default the file's delay (0.2 s for the loop). "
      "Raises RuntimeError when fewer verified roots than asked are found and the system has more.\n\n" +
      kwargs_doc(tds::roots_option_table(), tds::RootsSettings{}, kRootsSkip);
  m.def(
      "rightmost_roots",
      [](const py::object& system, const py::kwargs& kw) {
        tds::RootsSettings s;
        apply_kwargs(tds::roots_option_table(), s, kw, kRootsSkip, "rightmost_roots");
        const tds::DdeSpec spec = spec_of(system, s.model);
        return nogil([&] {
          if (s.tau) return roots_at(spec.at(*s.tau), *s.tau, s.roots);
          const double tau = spec.from_loop ? spec.dde.max_delay() - spec.dead_time : spec.dde.max_delay();
          return roots_at(spec.dde, tau, s.roots);
        });
      },
      py::arg("system"), roots_doc.c_str());

  const std::string sweep_doc =
      "sweep(system, taus, **options) -> Sweep\n\n"
      "The rightmost roots at every delay of taus (a sequence, each >= 0 s; a loop: network delays, the plant's "
      "dead time added), each root's branch continued from one delay to the next (`wncs analyze roots --sweep`, "
      "Fig. 9).\n\n" +
      kwargs_doc(tds::roots_option_table(), tds::RootsSettings{}, kSweepSkip);
  m.def(
      "sweep",
      [](const py::object& system, const py::object& taus, const py::kwargs& kw) {
        tds::RootsSettings s;
        apply_kwargs(tds::roots_option_table(), s, kw, kSweepSkip, "sweep");
        const auto& row = row_of(tds::roots_option_table(), "sweep");
        const std::vector<double> grid = option_value(row.type, row.range, taus, "taus").list;
        const tds::DdeSpec spec = spec_of(system, s.model);
        return nogil([&] {
          tds::SweepOptions opt;
          opt.roots = s.roots;
          opt.threads = s.threads;
          const double offset = spec.from_loop ? spec.dead_time : 0.0;
          std::vector<double> loop_taus = grid;
          for (double& t : loop_taus) t += offset;
          tds::SweepResult r = tds::sweep_roots(spec.at(0.0), loop_taus, opt);
          for (std::size_t i = 0; i < r.points.size(); ++i) r.points[i].tau = grid[i];
          return r;
        });
      },
      py::arg("system"), py::arg("taus"), sweep_doc.c_str());

  const std::string tcrit_doc =
      "critical_delay(system, **options) -> CriticalDelay\n\n"
      "The critical delay (delay margin) of the loop without predictor and every stability crossing up to max_tau "
      "(`wncs analyze tcrit`): exact crossing conditions for one delay, sweep + bisection for several; for a "
      "loop, also the sampled loop as the boards run it.\n\n" +
      kwargs_doc(tds::tcrit_option_table(), tds::TcritSettings{}, kTcritSkip);
  auto tcrit = [](const py::object& system, const py::kwargs& kw) {
    tds::TcritSettings s;
    apply_kwargs(tds::tcrit_option_table(), s, kw, kTcritSkip, "critical_delay");
    const tds::DdeSpec spec = spec_of(system, s.model);
    std::optional<System> sys;
    if (spec.from_loop) sys = system_from_config(as_system(system).cfg);
    return nogil([&] {
      Tcrit t;
      tds::CriticalOptions opt;
      opt.max_crossings = kMaxCrossingsListed;
      opt.offset = spec.from_loop ? spec.dead_time : 0.0;
      if (s.max_tau) {  // as analyze tcrit: the window given, else one from the system's own time scale
        opt.max_tau = *s.max_tau;
        t.r = tds::critical_delay(spec.dde, opt);
      } else {
        tds::AutoWindow w;
        t.r = tds::critical_delay_auto(spec.dde, opt, w);
        opt.max_tau = w.max_tau;
      }
      t.max_tau = opt.max_tau;
      t.is_paper = spec.is_paper;
      if (sys) {
        const double d = sys->plant.dead_time / sys->T;
        if (std::abs(d - std::round(d)) < 1e-9)
          t.sampled = loop::sampled_loop_margin(*sys);
        else
          t.sampled_note = "not computed: plant.dead_time is not a whole number of samples";
      }
      return t;
    });
  };
  m.def("critical_delay", tcrit, py::arg("system"), tcrit_doc.c_str());
  m.def(
      "crossings", [tcrit](const py::object& system, const py::kwargs& kw) { return tcrit(system, kw).r.crossings; },
      py::arg("system"),
      ("crossings(system, **options) -> list[Crossing]\n\nEvery stability crossing up to max_tau (by delay): "
       "critical_delay(...).crossings.\n\n" +
       kwargs_doc(tds::tcrit_option_table(), tds::TcritSettings{}, kTcritSkip))
          .c_str());
}

}  // namespace wncs::python
