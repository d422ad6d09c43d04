#pragma once
/// @file switched.hpp
/// The loop of closed_loop.hpp under every round-trip sequence a bounded link can produce: a switched linear
/// system x(k+1) = A(sigma_k) x(k) over the round trips d in [dmin, dmax] samples, with the worst case over
/// all admissible switching sequences (the joint spectral radius, JSR) instead of an average over a
/// distribution (jump.hpp).
///
/// The modes are the one-step-per-tick loop's: the drive applied at tick k was computed from y(k - d_k), the
/// controller stepping once per tick (ClosedLoop, A(d) = F - B e_yd^T). For asp and dsp the step's model delay
/// is the round trip of the previous step, t_m = d_{k-1} T (the estimator's rule of jump.hpp), so a step is an
/// edge (d_{k-1} -> d_k) of a graph whose nodes are the previous round trip. Two switching models:
///  - newest-wins: the applied drive's age moves by d_{k+1} <= d_k + 1 (a held drive ages one period per
///    period; a newer one may arrive at any tick and replaces it): the edges b -> a with a <= b + 1;
///  - arbitrary: every edge b -> a (the conservative bound).
/// The answer is a lower bound from a periodic pattern (the spectral radius of its product, to the power
/// 1/length, exhaustive over the cycles up to a length) and an upper bound from a quadratic Lyapunov function,
/// mode-dependent (one P per node: gamma^2 P_b - A_ba^T P_a A_ba >= 0 on every edge; Daafouz, Riedinger and Iung
/// 2002, graph form of Philippe, Essick, Dullerud and Jungers 2016) or common (one P), found by an SDP (CSDP)
/// and re-checked in long double before it is reported: only the checked gamma is an upper bound.
#include <optional>
#include <string>
#include <vector>

#include "wncs/loop/closed_loop.hpp"

namespace wncs::loop {

enum class Switching { newest_wins, arbitrary };
const char* switching_name(Switching s);
/// "newest-wins" or "arbitrary"; throws InputError otherwise.
Switching switching_from_name(const std::string& s);

/// The switched system on a graph: nodes are the previous round trip, an edge (from -> to) steps the loop with
/// matrix A[mat] (round trip `to`'s, t_m from `from` for asp/dsp).
struct SwitchedSystem {
  std::vector<int> ages;  ///< the node's round trip [samples], dmin..dmax
  struct Edge {
    int from, to, mat;
  };
  std::vector<Edge> edges;
  std::vector<Eigen::MatrixXd> A;  ///< reduced (see `states`)
  int states = 0;                  ///< n of each A after the reduction
  int full_states = 0;             ///< the loop's realisation (LoopModel::states(dmax))
  /// What the reduction left out: states that no other state reads and that read no one's input beyond a
  /// shift (an unread tail: the dsp delay line beyond the longest tap, a block with a common nilpotent
  /// structure, JSR 0), and the states at rest in every mode (ClosedLoop::at_rest, the invariant subspace the
  /// loop moves in). The JSR is the reduced system's.
  int unread_tail = 0, at_rest = 0;
};

/// Throws InputError for dmin < 0, dmax < dmin, or dmax > 2000 samples.
SwitchedSystem switched_system(const LoopModel& m, int dmin, int dmax, Switching sw);

/// A periodic pattern: the round trips d_1..d_p applied in turn (cyclically, d_0 = d_p for the t_m of the first).
struct Pattern {
  std::vector<int> d;
  double radius = 0;  ///< spectral radius of the product over one period
  double rate = 0;    ///< radius^(1/p): a lower bound on the JSR
};
/// The product over one period of `p` (A of the last step on the left) in the reduced coordinates.
Eigen::MatrixXd pattern_product(const SwitchedSystem& s, const std::vector<int>& d);

/// A verified quadratic Lyapunov certificate.
struct Certificate {
  std::vector<Eigen::MatrixXd> P;  ///< one per node (mode-dependent) or one (common)
  bool mode_dependent = false;
  double gamma = 0;    ///< verified: gamma^2 P_from - A^T P_to A >= margin I on every edge, P >= margin I
  double min_eig = 0;  ///< smallest eigenvalue over the verified LMIs (long double), relative to their norm
};
/// The long-double re-check: the smallest gamma' >= gamma_try such that every LMI gamma'^2 P_from - A^T P_to A
/// and every P has all eigenvalues >= rel_margin times its norm; nullopt when a P is not positive definite.
std::optional<Certificate> verify_certificate(const SwitchedSystem& s, const std::vector<Eigen::MatrixXd>& P,
                                              bool mode_dependent, double rel_margin = 1e-9);

struct SwitchedOptions {
  int dmin = 0, dmax = 0;
  Switching switching = Switching::newest_wins;
  /// Work bounds: the reduced state (refused above), the SDP's size (CSDP's Schur complement: variables^2 x
  /// the sum of the LMI blocks' squared sizes, per interior-point iteration; above it no SDP is run and the
  /// upper bound is the norm bound), the patterns searched (products formed).
  int max_states = 200;
  double max_sdp_work = 2e10;
  long max_products = 400000;
  int max_pattern_length = 12;
  bool structured_patterns = true;  ///< also the longer two-level and ramp patterns beyond the exhaustive length
  int bisection_steps = 6;
};

enum class Verdict { certified, not_stable, undecided };
const char* verdict_name(Verdict v);

struct SwitchedResult {
  Verdict verdict = Verdict::undecided;
  double jsr_lower = 0;             ///< rate of the worst pattern found
  double jsr_upper = 0;             ///< verified (a certificate's gamma, or the largest induced 2-norm)
  Pattern worst;                    ///< the pattern of jsr_lower
  std::optional<Certificate> cert;  ///< the Lyapunov function of jsr_upper (none: the norm bound)
  int states = 0, full_states = 0, nodes = 0, edges = 0, unread_tail = 0, at_rest = 0;
  int pattern_length = 0;  ///< every cycle up to this length was searched
  long products = 0;
  std::string method;          ///< what was solved, in words
  std::string undecided_hint;  ///< what would decide it (undecided only)
};

/// The worst case over the switching sequences. Throws InputError above the work bounds.
SwitchedResult analyze_switched(const LoopModel& m, const SwitchedOptions& opt);

/// The largest dmax with a certificate and the smallest with a counterexample, from dmin up to `limit`.
struct RangeSearch {
  std::optional<int> certified_max, unstable_min;
  std::vector<std::pair<int, SwitchedResult>> steps;  ///< dmax and its answer, in the order tried
  bool limited = false;                               ///< stopped at `limit` (or the work bound) first
  std::string stop_reason;
};
RangeSearch search_range(const LoopModel& m, SwitchedOptions opt, int limit);

}  // namespace wncs::loop
