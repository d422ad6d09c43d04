#pragma once
/// @file roots.hpp
/// Rightmost characteristic roots of a retarded DDE (paper section 5, Fig. 9).
///
/// Method: Chebyshev collocation of the infinitesimal generator on [-tau_max, 0] (Breda, Maset, Vermiglio;
/// the same family as the paper's Legendre-tau Galerkin refs [11, 30]) gives a matrix of size n (N + 1) whose
/// rightmost eigenvalues approximate the rightmost roots; each candidate is refined by Newton on
/// det Delta(s) = 0, s <- s - 1 / tr(Delta(s)^{-1} Delta'(s)) (large systems on the sparse path: from the
/// Arnoldi eigenpair, O(n^2) per step), and kept only with a small residual.
/// With order = 0 the order N is raised until the requested roots agree between two successive orders.
#include <functional>
#include <string>
#include <vector>

#include "wncs/tds/dde.hpp"

namespace wncs::tds {

/// Which eigenvalue solver discretises the generator.
enum class Path {
  automatic,  ///< dense when n (N + 1) <= RootsOptions::sparse_threshold, sparse otherwise
  dense,      ///< Eigen::EigenSolver on the full matrix: O((nN)^3)
  sparse      ///< Spectra shift-invert Arnoldi, each solve through one n x n LU (the generator's structure);
              ///< systems above 16 states refine from the eigenpairs (docs/analysis.md)
};
const char* path_name(Path p);

/// Options of rightmost_roots; the same names serve the CLI (--count, --order).
struct RootsOptions {
  int count = 4;                ///< K >= 1 rightmost roots wanted (a cut conjugate pair is completed: K or K+1)
  int order = 0;                ///< N >= 2 fixed collocation order; 0 = automatic (raise until the roots agree)
  int min_order = 6;            ///< first order of the automatic search
  int max_order = 160;          ///< the automatic search stops here (converged = false), raised for long delays
                                ///< (automatic_max_order)
  double tol = 1e-12;           ///< Newton step tolerance, relative to root_unit + |s|
  double keep_residual = 1e-9;  ///< a refined candidate is kept only with residual <= this
  double agree_tol = 1e-10;     ///< successive orders agree when every root moves less than agree_tol (u + |s|)
  Path path = Path::automatic;
  int sparse_threshold = 600;  ///< n (N + 1) above which the automatic path is sparse
  double sparse_shift = 0.0;   ///< real shift sigma of shift-invert (roots nearest sigma are found first)
  int sparse_nev = 0;          ///< eigenvalues asked from Arnoldi; 0 = max(3 K + 6, 16)
};

/// One refined root with its evidence.
struct Root {
  cplx s;                     ///< the root
  double residual = 0.0;      ///< sigma_min(Delta(s)) / (|s| + ||A0|| + sum ||A_k|| |e^{-s tau_k}|): normwise backward
                              ///< error (on the sparse path above 16 states: ||Delta(s) v|| / (scale ||v||) for the
                              ///< computed eigenvector v, an upper bound of it)
  int newton_iterations = 0;  ///< Newton steps, or inverse-iteration steps on the eigenpair path (0: none needed)
  int multiplicity = 1;       ///< roots of det Delta counted inside a small circle (argument principle), >= 1
};

/// Three verdicts on a list of rightmost roots.
enum class Verdict {
  stable,    ///< every root has Re s < -tol (u + |s|)
  marginal,  ///< simple roots with |Re s| <= tol (u + |s|), none right of them
  unstable   ///< a root with Re s > tol (u + |s|), or a multiple root on the axis
};
const char* verdict_name(Verdict v);
struct Stability {
  Verdict verdict = Verdict::unstable;
  double tolerance = 0.0;  ///< the tol used: |Re s| <= tol (u + |s|) is "on the axis"
  double unit = 1.0;       ///< u = root_unit: 1 [1/s], or 1 / tau_max for delays beyond 1 s
  double rightmost = 0.0;  ///< real part of the rightmost root
  std::string reason;
};
/// Classify `roots` (sorted, rightmost first).
Stability classify(const std::vector<Root>& roots, double tol = 1e-9, double unit = 1.0);

/// The absolute part u of every relative root tolerance tol (u + |s|): 1, or 1 / tau_max when tau_max > 1 s
/// (roots scale like 1 / tau: at tau = 1e14 a step of 1e-12 is not "converged").
double root_unit(const Dde& d);

/// Keep the rightmost roots up to `count` counted with multiplicity (a cut conjugate pair is completed).
std::vector<Root> cut_roots(std::vector<Root> all, int count);

struct RootsResult {
  std::vector<Root> roots;  ///< sorted by real part descending, conjugates both listed (+imag first)
  int order = 0;            ///< the collocation order N that produced them
  bool converged = false;   ///< automatic order: two successive orders agreed; fixed order: all K roots kept
  Path path = Path::dense;  ///< the path actually used
  bool exhausted = false;   ///< converged with fewer than K roots: the system has no more (the discretisation's
                            ///< other eigenvalues all failed Newton over three orders, or an ODE with n < K)
  std::string message;      ///< why not converged, empty otherwise
};

/// The rightmost roots of `d` (validated first; throws InputError for a malformed DDE or bad options).
RootsResult rightmost_roots(const Dde& d, const RootsOptions& opt = {});

/// Eigenvalues of the order-N collocation matrix (all of them, dense path), for tests and the spectrum plot.
std::vector<cplx> collocation_eigenvalues(const Dde& d, int order);

/// The collocation matrix of order N (size n (N + 1)); exposed for tests and benchmarks.
Eigen::MatrixXd collocation_matrix(const Dde& d, int order);

/// Newton on det Delta(s) = 0 from `s0`. converged = false when it did not settle within `max_iter`.
struct NewtonResult {
  Root root;
  bool converged = false;
};
NewtonResult newton_refine(const Dde& d, cplx s0, double tol = 1e-12, int max_iter = 40);

/// Normwise backward error of s as a root (see Root::residual), computed on e^{-L} Delta(s) with
/// L = max(0, max_k -Re(s) tau_k) so that nothing overflows; +inf (never a pass) when L > 700 (the undelayed
/// part would underflow) or s is not finite.
double root_residual(const Dde& d, cplx s);

/// Number of roots of det Delta inside |s - c| < rho (argument principle on `points` points); -1 when it cannot
/// be computed reliably (a root on or near the circle, an exponent beyond the bound).
int count_roots_in_circle(const Dde& d, cplx c, double rho, int points = 64);

/// tau_max (rho(A0) + sum_k ||A_k||): how stiff the DDE is on the scale of its largest delay.
double delay_stiffness(const Dde& d);
/// rightmost_roots refuses (converged = false, with the reason) a DDE stiffer than this.
inline constexpr double kMaxDelayStiffness = 1e6;

/// The largest collocation order the automatic search tries: grows with tau_max (rho(A0) + sum ||A_k||).
int automatic_max_order(const Dde& d, const RootsOptions& opt);

/// A sweep over a grid of delays (Fig. 9) for a single-delay DDE.
struct SweepOptions {
  RootsOptions roots;  ///< count, tolerances; order 0 = the larger order the two grid ends need, kept
                       ///< for every delay (a delay where it yields fewer than K roots searches again)
  int threads = 2;     ///< >= 1 worker threads; chunks of `recheck` delays are dealt out round robin
  int recheck = 8;     ///< >= 1: the spectral method runs at the first delay of every chunk of this many;
                       ///< in between, Newton continues each root from the previous delay
  std::function<void(std::size_t done, std::size_t total)> progress;  ///< called from worker 0 (may be empty)
};
struct SweepPoint {
  double tau = 0.0;
  std::vector<Root> roots;  ///< sorted by real part descending, like RootsResult::roots
  std::vector<int> branch;  ///< branch[j] = identity of roots[j], continued from the previous delay by matching
                            ///< (upper half plane; a conjugate pair shares its number)
  bool converged = true;
};
struct SweepResult {
  std::vector<SweepPoint> points;
  int order = 0;          ///< collocation order used at every delay
  int branches = 0;       ///< number of distinct branch identities
  bool converged = true;  ///< every point kept K roots
};

/// Rightmost roots at every delay of `taus` (each >= 0): `d` must have one delay, which is replaced.
SweepResult sweep_roots(const Dde& d, const std::vector<double>& taus, const SweepOptions& opt = {});

}  // namespace wncs::tds
