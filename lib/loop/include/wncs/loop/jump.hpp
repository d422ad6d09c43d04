#pragma once
/// @file jump.hpp
/// The loop of closed_loop.hpp under a random round trip: a Markov jump-linear system
/// x(k+1) = A(sigma_k) x(k), sigma_k the mode of step k. The round trip d_k (whole samples, as
/// ceil(RTT / T)) is i.i.d. per step with the distribution of lib/sim's network model, or (the bursty
/// model) drawn given the state of a Markov channel (RoundTripDistribution::channel); for asp and dsp
/// the mode also carries the model delay, t_m = the round trip measured at the previous step (the
/// estimator's rule for one arrival per tick; the step uses the t_m of the last tick), so the mode
/// sigma_k = (d_k, d_{k-1}) is a Markov chain. Mean-square stability, expected step cost and stationary
/// variances come from the second-moment operator
///   L(X)_j = sum_i P_ij A_i X_i A_i^T   (X_i = E[x x^T 1{sigma = i}], Costa & Fragoso's MJLS form),
/// applied matrix-free (sparse A_i), never as the dense Kronecker sum; its spectral radius by Spectra's
/// Arnoldi, the linear solves by GMRES.
#include <optional>
#include <string>
#include <vector>

#include "wncs/loop/closed_loop.hpp"
#include "wncs/sim/network.hpp"

namespace wncs::loop {

/// The distribution of the round trip in whole samples: P(d) = P((d-1) T < t1 + t2 <= d T).
struct RoundTripDistribution {
  std::vector<int> d;
  std::vector<double> p;
  std::string method;  ///< how it was obtained (exact for uniform and constant, the trace's histogram, ...)
  /// The start-up wait: start[k] = P(D0 = k), D0 the plant tick from which the first drive is applied. Every
  /// sample (one per T from t = 0) makes the controller send a drive when it arrives, and the first drive to
  /// reach the plant counts: D0 = min_j (j + d_j), P(D0 > k) = prod_{i=0..k} P(d > i). Empty: no start-up
  /// wait (a hand-made distribution; analyze_jump then starts the loop at step 0).
  std::vector<double> start{};
  /// The start-up ramp's clock: ramp[c] [s] = the time from the controller's first step to its step c (the
  /// fluid approximation of the arrivals, jump.cpp fluid_ramp), which the estimator's vacant-sampling rule
  /// adds to t_m in ticks. Empty: c T.
  std::vector<double> ramp{};
  /// The bursty model's Gilbert-Elliott channels as one Markov chain (empty `P`: d i.i.d.). lib/sim draws each
  /// direction's state per message (one sample and one drive per step), so the step's channel state is the
  /// number of directions in a burst, s in {0, 1, 2} (the two directions are independent and alike: the
  /// count is a Markov chain of its own), P(s -> s') per step, and the round trip given the state,
  /// q(s, i) = P(d = d[i] | s); pi the chain's stationary law, p = sum_s pi_s q(s, .).
  struct Channel {
    Eigen::MatrixXd P;   ///< states x states, rows sum to 1
    Eigen::MatrixXd q;   ///< states x d.size(), rows sum to 1
    Eigen::VectorXd pi;  ///< stationary: pi^T P = pi^T
    /// The state before the first message (lib/sim's channels start good): message j has the state law
    /// init^T P^(j+1). The start-up (wait, ramp, and the entry into the chain) follows it; the chain then
    /// relaxes to pi by P itself.
    Eigen::VectorXd init{};
    std::vector<std::string> names{};
  };
  Channel channel{};
  bool markov() const { return channel.P.size() > 0; }
};
/// From lib/sim's network options, with the start-up wait of its d: constant and uniform exactly (each direction
/// uniform on half the RTT range: the sum's distribution in closed form), trace from its (forward, backward) pairs,
/// bursty as the Markov chain of its channels (`channel`; p the stationary mixture; the start-up from the channels'
/// good state, as lib/sim starts them). Throws InputError for loss or duplication (not
/// modelled) or a distribution wider than max_samples.
RoundTripDistribution round_trip_distribution(const sim::NetworkOptions& net, double T, int max_samples = 2000);

struct JumpMode {
  int d = 0;        ///< round trip of the step [samples]
  double tm = 0.0;  ///< model delay the predictor runs with [s]
  double pi = 0.0;  ///< stationary probability
};

struct JumpOptions {
  double rho = 0.0;                  ///< weight of the drive deviation in the cost
  std::optional<double> setpoint{};  ///< step size r (unset: the system's set-point; 0 is a step of 0)
  double noise = 0.0;                ///< standard deviation of a white measurement noise on y_d (0: no variance)
  double tol = 1e-10;                ///< relative tolerance of the eigen and linear solvers
  /// The firmware's start (docs/analysis.md): with a distribution that has `start`, the loop
  /// starts as lib/sim's (and the boards') does: the plant gets no drive for the first D0 ticks (e = r,
  /// u = 0), then the controller's steps run from rest with the estimator's start-up ramp, t_m =
  /// tm_initial + (t_c - t_0) at controller step c (Table 1's initial value, then the vacant-sampling
  /// rule of section 3.1, one T per tick since the first step, while no drive has been answered; t_c from
  /// RoundTripDistribution::ramp) until the first measured round trip R (R distributed
  /// as d), from which t_m follows the measured round trips. false: the stationary model from step 0
  /// (t_m = the last round trip already at the first step, no wait).
  bool startup = true;
  double tm_initial = 0.0;  ///< s, the estimator's t_m before the first measurement (Table 1: 0)
};

struct JumpResult {
  std::vector<JumpMode> modes;
  int states = 0;                 ///< n of each A_i
  double ms_spectral_radius = 0;  ///< spectral radius of L
  bool ms_stable = false;         ///< < 1
  double decay_rate = 0;          ///< -ln(ms_spectral_radius) / (2 T) [1/s]: the RMS envelope's rate
  /// J = E sum_k (e_k^2 + rho (u_k - u_ss)^2) T for the step r from rest (u_ss: the final drive); NaN
  /// when not mean-square stable.
  double cost = 0;
  double cost_error = 0, cost_drive = 0;          ///< its two parts, E sum e^2 T and E sum (u - u_ss)^2 T
  double variance_error = 0, variance_drive = 0;  ///< stationary, under the noise (0 without)
  int solver_iterations = 0;
  std::string method;
};

/// The jump-linear analysis. Throws InputError when the step's equilibrium depends on the mode (a
/// predictor with a nonzero DC gain) or a solver does not converge.
JumpResult analyze_jump(const LoopModel& m, const RoundTripDistribution& dist, const JumpOptions& opt = {});

/// The mean step response: E e(k) = E[r - y(k)] for the plant ticks k = 0..steps-1 from rest, with the
/// start of JumpOptions (the first moments evolve linearly over the same modes). Throws as analyze_jump.
std::vector<double> mean_step_error(const LoopModel& m, const RoundTripDistribution& dist, const JumpOptions& opt,
                                    int steps);

/// For tests: the dense second-moment matrix (sum over modes of the Kronecker form), dimension
/// modes * n^2. Only for small cases.
Eigen::MatrixXd dense_second_moment_operator(const LoopModel& m, const RoundTripDistribution& dist);

}  // namespace wncs::loop
