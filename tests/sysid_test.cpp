// lib/sysid: exact simulation, ARX guess, NLopt fit, standard errors, CSV parsing, --write-config text.
// Synthetic data are made here by superposing exact step responses (a different computation from the
// library's segment-by-segment recurrence), from known K, a, theta, on irregular samples.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "../examples/tools/motor_log.hpp"
#include "test_support.hpp"
#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/system.hpp"
#include "wncs/sysid/data.hpp"
#include "wncs/sysid/fit.hpp"
#include "wncs/sysid/options.hpp"

using namespace wncs;
using namespace wncs::sysid;

namespace {

enum class Input { steps, pwm, prbs };

struct Synth {
  double K = 4.159, a = 3.888, theta = 0.0, offset = 0.0;
  Input input = Input::steps;
  double noise = 0.0;  ///< noise sd as a fraction of the noise-free output's standard deviation
  int n = 1000;
  double h = 0.02;
  double jitter = 0.3;  ///< fraction of h
  unsigned seed = 1;
};

/// y(t_i) = c + sum_j K (u_j - u_{j-1}) (1 - e^{-a (t_i - t_j - theta)})/a over breakpoints t_j + theta < t_i.
IoData synth(const Synth& s, std::vector<double>* clean = nullptr) {
  std::mt19937 rng(s.seed);
  std::uniform_real_distribution<double> U(-1, 1);
  IoData d;
  d.source = "synthetic";
  double t = 0;
  int bit = 0;
  double level = 0;
  for (int i = 0; i < s.n; ++i) {
    d.t.push_back(t);
    double u = 0;
    switch (s.input) {
      case Input::steps: {
        const int seg = static_cast<int>(t / 1.5);
        static const double lv[] = {0, 100, 180, 60, 255, 20, 140};
        u = lv[seg % 7];
        break;
      }
      case Input::pwm: u = std::fmod(t, 1.2) < 0.4 ? 200 : 50; break;
      case Input::prbs:
        if (i % 6 == 0) {
          bit = (rng() >> 7) & 1;
          level = bit ? 1.0 : -1.0;
        }
        u = level;
        break;
    }
    d.u.push_back(u);
    d.line.push_back(i + 2);
    t += s.h * (1 + s.jitter * U(rng));
  }
  std::vector<double> y(d.t.size(), s.offset);
  for (std::size_t j = 0; j < d.t.size(); ++j) {
    const double du = d.u[j] - (j ? d.u[j - 1] : 0.0);
    if (du == 0) continue;
    const double sj = d.t[j] + s.theta;
    for (std::size_t i = 0; i < d.t.size(); ++i)
      if (d.t[i] > sj) y[i] += s.K * du * (-std::expm1(-s.a * (d.t[i] - sj))) / s.a;
  }
  double mean = 0, var = 0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  for (double v : y) var += (v - mean) * (v - mean);
  const double sd = std::sqrt(var / static_cast<double>(y.size()));
  if (clean) *clean = y;
  std::normal_distribution<double> N(0, 1);
  for (double& v : y) v += s.noise * sd * N(rng);
  d.y = y;
  return d;
}

double rel(double x, double truth) { return std::abs(x - truth) / std::abs(truth); }

}  // namespace

TEST(Simulate, MatchesSuperposedStepResponsesWithFractionalDelay) {
  for (double theta : {0.0, 0.013, 0.02, 0.137}) {
    for (Input in : {Input::steps, Input::prbs}) {
      Synth s;
      s.theta = theta;
      s.offset = 1.5;
      s.input = in;
      s.n = 400;
      std::vector<double> clean;
      IoData d = synth(s, &clean);
      auto y = simulate({s.K, s.a, s.theta, s.offset}, d);
      double peak = 0;
      for (double v : clean) peak = std::max(peak, std::abs(v));
      for (std::size_t i = 0; i < y.size(); ++i)
        ASSERT_NEAR(y[i], clean[i], 1e-10 * peak) << "theta " << theta << " i " << i;
    }
  }
}

TEST(Simulate, SteadyInitialStateStaysPut) {
  IoData d;
  for (int i = 0; i < 50; ++i) {
    d.t.push_back(0.01 * i * i);
    d.u.push_back(7.0);
    d.y.push_back(0);
  }
  auto y = simulate({2.0, 0.5, 0.3, 1.0}, d, Initial::steady);
  for (double v : y) EXPECT_NEAR(v, 1.0 + 2.0 * 7.0 / 0.5, 1e-12);
}

TEST(Simulate, ContinuousInDeadTimeAcrossSampleTimes) {
  // The delayed input's breakpoints slide past sample times as theta grows: the output changes by O(dtheta).
  Synth s;
  s.input = Input::prbs;
  s.n = 300;
  IoData d = synth(s);
  const double eps = 1e-9;
  for (double theta = 0.0; theta < 0.1; theta += 0.00137) {
    auto y0 = simulate({s.K, s.a, theta, 0}, d);
    auto y1 = simulate({s.K, s.a, theta + eps, 0}, d);
    for (std::size_t i = 0; i < y0.size(); ++i) ASSERT_LE(std::abs(y1[i] - y0[i]), 10 * s.K * 2 * eps);
  }
}

TEST(Discretize, ZohRecurrenceReproducesTheSimulationOnAUniformGrid) {
  const double T = 0.02;
  for (double theta : {0.0, 0.02, 0.0263, 0.071}) {
    Synth s;
    s.theta = theta;
    s.jitter = 0;
    s.h = T;
    s.input = Input::prbs;
    s.n = 300;
    IoData d = synth(s);
    for (std::size_t i = 0; i < d.size(); ++i) d.t[i] = T * static_cast<double>(i);  // exactly uniform
    FirstOrder p{s.K, s.a, theta, 0};
    auto y = simulate(p, d);
    Discrete z = discretize(p, T);
    EXPECT_NEAR(z.d * T + z.l * T, theta, 1e-12);
    double x = 0;
    auto u = [&](long k) { return k < 0 ? 0.0 : d.u[static_cast<std::size_t>(k)]; };
    for (long k = 0; k + 1 < static_cast<long>(d.size()); ++k) {
      x = z.p_zoh * x + z.b1_zoh * u(k - z.d) + z.b2_zoh * u(k - z.d - 1);
      ASSERT_NEAR(x, y[static_cast<std::size_t>(k + 1)], 1e-9 * 600) << "theta " << theta;
    }
  }
}

TEST(Discretize, PaperFormIsForwardEuler) {
  FirstOrder p{4.159, 3.888, 0, 0};
  Discrete z = discretize(p, 0.02);
  EXPECT_DOUBLE_EQ(z.b_euler, 4.159 * 0.02);
  EXPECT_DOUBLE_EQ(z.p_euler, 1 - 3.888 * 0.02);
  EXPECT_DOUBLE_EQ(z.p_zoh, std::exp(-3.888 * 0.02));
  EXPECT_NEAR(z.b1_zoh, 4.159 / 3.888 * (1 - z.p_zoh), 1e-15);
  EXPECT_DOUBLE_EQ(z.b2_zoh, 0.0);
  EXPECT_THROW(discretize(p, 0.0), InputError);
}

TEST(Arx, ExactOnNoiseFreeUniformSamples) {
  Synth s;
  s.jitter = 0;
  s.offset = 3;
  s.theta = 0.04;  // two whole samples
  IoData d = synth(s);
  for (std::size_t i = 0; i < d.size(); ++i) d.t[i] = 0.02 * static_cast<double>(i);
  d.y = simulate({s.K, s.a, s.theta, s.offset}, d);
  ArxGuess g = arx_guess(d, {0, d.size()}, true, 10, Initial::rest);
  ASSERT_TRUE(g.valid);
  EXPECT_EQ(g.d, 2);
  EXPECT_NEAR(g.params.a, s.a, 1e-6 * s.a);
  EXPECT_NEAR(g.params.K, s.K, 1e-6 * s.K);
  EXPECT_NEAR(g.params.offset, s.offset, 1e-6);
}

struct RecoveryCase {
  double K, a, theta;
  Input input;
};
// Readable test names in ctest (K_4p159_a_3p888_theta_0_steps) instead of the parameter's bytes.
void PrintTo(const RecoveryCase& c, std::ostream* os) {
  *os << "K=" << c.K << " a=" << c.a << " theta=" << c.theta << " input=" << static_cast<int>(c.input);
}
std::string recovery_name(const ::testing::TestParamInfo<RecoveryCase>& info) {
  auto word = [](double v) {
    std::string s = std::to_string(v);
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    for (auto& ch : s)
      if (ch == '.') ch = 'p';
    return s;
  };
  const char* in[] = {"steps", "pwm", "prbs"};
  const auto& c = info.param;
  return "K_" + word(c.K) + "_a_" + word(c.a) + "_theta_" + word(c.theta) + "_" + in[static_cast<int>(c.input)];
}
class FitRecovery : public ::testing::TestWithParam<RecoveryCase> {};

TEST_P(FitRecovery, WithinOnePercentAtOnePercentNoise) {
  const auto c = GetParam();
  Synth s;
  s.K = c.K;
  s.a = c.a;
  s.theta = c.theta;
  s.offset = 2.0;
  s.input = c.input;
  s.noise = 0.01;
  s.n = 2000;
  s.h = std::min(0.02, 0.05 / c.a);
  s.seed = 7;
  IoData d = synth(s);
  FitOptions o;
  o.model = c.theta > 0 ? Model::first_order_delay : Model::first_order;
  FitResult r = fit(d, o);
  ASSERT_TRUE(r.converged()) << describe(r);
  EXPECT_LT(rel(r.params.K, c.K), 0.01) << r.params.K;
  EXPECT_LT(rel(r.params.a, c.a), 0.01) << r.params.a;
  if (c.theta > 0) {
    EXPECT_LT(rel(r.params.theta, c.theta), 0.01) << r.params.theta;
  }
  EXPECT_GT(r.estimation.fit_percent, 95.0);
  EXPECT_NEAR(r.estimation.r2, 1 - std::pow(1 - r.estimation.fit_percent / 100, 2), 1e-12);
  EXPECT_TRUE(reached(r.termination)) << termination_name(r.termination);
}

INSTANTIATE_TEST_SUITE_P(
    KnownModels, FitRecovery,
    ::testing::Values(RecoveryCase{4.159, 3.888, 0.0, Input::steps}, RecoveryCase{4.159, 3.888, 0.0, Input::pwm},
                      RecoveryCase{4.159, 3.888, 0.0, Input::prbs}, RecoveryCase{0.5, 0.8, 0.0, Input::prbs},
                      RecoveryCase{4.159, 3.888, 0.15, Input::steps}, RecoveryCase{4.159, 3.888, 0.137, Input::pwm},
                      RecoveryCase{4.159, 3.888, 0.1, Input::prbs}, RecoveryCase{20.0, 12.0, 0.033, Input::prbs},
                      RecoveryCase{0.5, 0.8, 0.71, Input::steps}),
    recovery_name);

TEST(Fit, NoiseFreeDataRecoveredToHighAccuracyEvenFromBobyqa) {
  for (Algorithm alg : {Algorithm::lbfgs, Algorithm::bobyqa}) {
    Synth s;
    s.theta = 0.057;
    s.input = Input::pwm;
    s.offset = -1;
    s.n = 800;
    IoData d = synth(s);
    FitOptions o;
    o.model = Model::first_order_delay;
    o.algorithm = alg;
    FitResult r = fit(d, o);
    ASSERT_TRUE(r.converged());
    EXPECT_LT(rel(r.params.K, s.K), 1e-5) << algorithm_name(alg);
    EXPECT_LT(rel(r.params.a, s.a), 1e-5);
    EXPECT_LT(std::abs(r.params.theta - s.theta), 1e-6);
    EXPECT_GT(r.estimation.fit_percent, 99.99);
  }
}

TEST(Fit, FivePercentNoiseStillWithinFivePercent) {
  Synth s;
  s.noise = 0.05;
  s.theta = 0.1;
  s.input = Input::prbs;
  s.n = 3000;
  s.seed = 3;
  IoData d = synth(s);
  FitOptions o;
  o.model = Model::first_order_delay;
  FitResult r = fit(d, o);
  ASSERT_TRUE(r.converged());
  EXPECT_LT(rel(r.params.K, s.K), 0.05);
  EXPECT_LT(rel(r.params.a, s.a), 0.05);
  EXPECT_LT(rel(r.params.theta, s.theta), 0.05);
}

TEST(Fit, DeadTimeModelNotWorseThanPlainOnDelayFreeData) {
  for (Input in : {Input::steps, Input::pwm, Input::prbs}) {
    for (unsigned seed : {1u, 2u, 3u}) {
      Synth s;
      s.input = in;
      s.noise = 0.02;
      s.seed = seed;
      s.n = 600;
      IoData d = synth(s);
      FitOptions o;
      FitResult plain = fit(d, o);
      o.model = Model::first_order_delay;
      FitResult dead = fit(d, o);
      ASSERT_TRUE(plain.converged() && dead.converged());
      EXPECT_LE(dead.estimation.sse, plain.estimation.sse * (1 + 1e-9));
      EXPECT_GE(dead.estimation.fit_percent, plain.estimation.fit_percent - 1e-7);
      EXPECT_GE(dead.params.theta, 0.0);
    }
  }
}

TEST(Fit, StandardErrorsMatchAFiniteDifferenceJacobian) {
  Synth s;
  s.theta = 0.071;
  s.offset = 1;
  s.input = Input::pwm;
  s.noise = 0.01;
  s.n = 700;
  IoData d = synth(s);
  FitOptions o;
  o.model = Model::first_order_delay;
  FitResult r = fit(d, o);
  ASSERT_TRUE(r.converged());
  // Independent Jacobian: central differences of simulate() in K, a, theta, c.
  const FirstOrder p = r.params;
  Eigen::MatrixXd J(d.size(), 4);
  const double steps[4] = {1e-6 * p.K, 1e-6 * p.a, 1e-7, 1e-6};
  for (int k = 0; k < 4; ++k) {
    FirstOrder lo = p, hi = p;
    double* fl[4] = {&lo.K, &lo.a, &lo.theta, &lo.offset};
    double* fh[4] = {&hi.K, &hi.a, &hi.theta, &hi.offset};
    *fl[k] -= steps[k];
    *fh[k] += steps[k];
    auto yl = simulate(lo, d), yh = simulate(hi, d);
    for (std::size_t i = 0; i < d.size(); ++i) J(static_cast<long>(i), k) = (yh[i] - yl[i]) / (2 * steps[k]);
  }
  const double s2 = r.estimation.sse / static_cast<double>(d.size() - 4);
  Eigen::MatrixXd cov = (J.transpose() * J).inverse() * s2;
  EXPECT_NEAR(r.std_errors.K, std::sqrt(cov(0, 0)), 1e-3 * std::sqrt(cov(0, 0)));
  EXPECT_NEAR(r.std_errors.a, std::sqrt(cov(1, 1)), 1e-3 * std::sqrt(cov(1, 1)));
  EXPECT_NEAR(r.std_errors.theta, std::sqrt(cov(2, 2)), 2e-2 * std::sqrt(cov(2, 2)));
  EXPECT_NEAR(r.std_errors.offset, std::sqrt(cov(3, 3)), 1e-3 * std::sqrt(cov(3, 3)));
}

TEST(Fit, StandardErrorsCoverTheTruthAt95PercentOverSeeds) {
  // 40 independent noise realisations; each 95 % interval (1.96 se) should hold the truth ~38 times.
  // Binomial(40, 0.95): P(count < 33) < 0.2 %.
  const int reps = 40;
  int cover_K = 0, cover_a = 0, cover_theta = 0;
  for (int rep = 0; rep < reps; ++rep) {
    Synth s;
    s.theta = 0.05;
    s.input = Input::prbs;
    s.noise = 0.03;
    s.n = 400;
    s.seed = 100 + static_cast<unsigned>(rep);
    IoData d = synth(s);
    FitOptions o;
    o.model = Model::first_order_delay;
    o.restarts = 1;
    FitResult r = fit(d, o);
    ASSERT_TRUE(r.converged());
    cover_K += std::abs(r.params.K - s.K) <= 1.96 * r.std_errors.K;
    cover_a += std::abs(r.params.a - s.a) <= 1.96 * r.std_errors.a;
    cover_theta += std::abs(r.params.theta - s.theta) <= 1.96 * r.std_errors.theta;
  }
  EXPECT_GE(cover_K, 33);
  EXPECT_GE(cover_a, 33);
  EXPECT_GE(cover_theta, 33);
  EXPECT_LE(cover_K, reps);
}

TEST(Fit, ValidationWindowIsSimulatedFromTheRecordStart) {
  Synth s;
  s.noise = 0.0;
  s.input = Input::steps;
  IoData d = synth(s);
  FitOptions o;
  o.estimate = {0, 10};
  o.validate = {10, 1e9};
  o.has_validate = true;
  FitResult r = fit(d, o);
  ASSERT_TRUE(r.converged());
  EXPECT_GT(r.validation.n, 0u);
  EXPECT_EQ(r.estimation.n + r.validation.n, d.size());
  EXPECT_GT(r.validation.fit_percent, 99.99);
}

TEST(Fit, UnidentifiableAndTooSmallDataAreInputErrors) {
  Synth s;
  s.n = 200;
  IoData d = synth(s);
  IoData flat = d;
  std::fill(flat.u.begin(), flat.u.end(), 0.0);
  try {
    fit(flat);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unidentifiable"), std::string::npos) << e.what();
  }
  IoData steady = d;
  std::fill(steady.u.begin(), steady.u.end(), 5.0);
  FitOptions st;
  st.initial = Initial::steady;
  EXPECT_THROW(fit(steady, st), InputError);
  FitOptions few;
  few.model = Model::first_order_delay;
  few.estimate = {0, 0.05};  // 3 samples for 4 parameters
  try {
    fit(d, few);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("too few samples"), std::string::npos) << e.what();
  }
}

TEST(Fit, DivergingFitsAreReportedNotReturnedAsAnswers) {
  Synth s;
  s.n = 300;
  IoData d = synth(s);
  // An integrator, y = integral of u: the pole runs to a = 0.
  IoData integ = d;
  integ.y[0] = 0;
  for (std::size_t i = 1; i < d.size(); ++i) integ.y[i] = integ.y[i - 1] + d.u[i - 1] * (d.t[i] - d.t[i - 1]);
  FitResult r1 = fit(integ);
  EXPECT_EQ(r1.status, FitStatus::pole_at_slow_bound) << fit_status_name(r1.status);
  EXPECT_NE(describe(r1).find("diverged"), std::string::npos);
  // A static gain on the held input, y(t_i) = 2 u(t_i^-) = 2 u_{i-1}: the pole runs to infinity.
  IoData stat = d;
  stat.y[0] = 0;
  for (std::size_t i = 1; i < d.size(); ++i) stat.y[i] = 2 * d.u[i - 1];
  FitResult r2 = fit(stat);
  EXPECT_EQ(r2.status, FitStatus::pole_too_fast)
      << fit_status_name(r2.status) << " " << r2.params.K << " " << r2.params.a;
  EXPECT_NE(describe(r2).find("diverged"), std::string::npos);
}

namespace {
std::string csv_error(const std::string& text) {
  std::istringstream in(text);
  try {
    read_csv(in, "log.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Csv, ReadsCommentsBlankLinesExtraColumnsAndCrlf) {
  std::istringstream in(
      "# a log\n\ntime, pwm ,speed,extra\r\n0,0,0.5,x\n# mid comment\n0.02,100,0.7,y # note\n0.05,+1e2,2,z\n");
  IoData d = read_csv(in, "log.csv", {"time", "pwm", "speed"});
  ASSERT_EQ(d.size(), 3u);
  EXPECT_DOUBLE_EQ(d.t[2], 0.05);
  EXPECT_DOUBLE_EQ(d.u[2], 100);
  EXPECT_DOUBLE_EQ(d.y[1], 0.7);
  EXPECT_EQ(d.line[1], 6);
}

TEST(Csv, ErrorsNameTheLineAndTheCause) {
  EXPECT_NE(csv_error("t,u\n0,1\n").find("log.csv:1: no output column 'y'"), std::string::npos);
  EXPECT_NE(csv_error("t,u,y\n0,1,2\n0.1,1\n").find("log.csv:3:"), std::string::npos);
  EXPECT_NE(csv_error("t,u,y\n0,1,2\n0.1,1,nan\n").find("log.csv:3: column 'y' must be finite"), std::string::npos);
  EXPECT_NE(csv_error("t,u,y\n0,1,2\n0.1,abc,2\n").find("log.csv:3: column 'u' must be a number, got 'abc'"),
            std::string::npos);
  EXPECT_NE(csv_error("t,u,y\n0,1,2\n0.1,1,2\n0.1,1,2\n").find("log.csv:4: time must be strictly increasing"),
            std::string::npos);
  EXPECT_NE(csv_error("t,u,y\n0,1,2\n0.1,1,2\n0.1,1,2\n").find("duplicate"), std::string::npos);
  EXPECT_NE(csv_error("t,u,y\n0,1,2\n0.2,1,2\n0.1,1,2\n")
                .find("log.csv:4: time must be strictly increasing, got 0.1 after 0.2"),
            std::string::npos);
  EXPECT_NE(csv_error("t,u,y\n0,1,2\n").find("too few samples"), std::string::npos);
  EXPECT_NE(csv_error("# only a comment\n").find("no header"), std::string::npos);
  EXPECT_THROW(read_csv_file("/nonexistent/log.csv"), InputError);
}

TEST(Example, CommittedMotorLogIsExactlyWhatItsGeneratorWrites) {
  std::ifstream in(std::string(WNCS_SOURCE_DIR) + "/examples/motor-step.csv", std::ios::binary);
  ASSERT_TRUE(in);
  std::string file((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(file, wncs_examples::motor_log_csv());
}

TEST(Example, CommittedDelayLogIsExactlyWhatItsGeneratorWrites) {
  std::ifstream in(std::string(WNCS_SOURCE_DIR) + "/examples/motor-delay.csv", std::ios::binary);
  ASSERT_TRUE(in);
  std::string file((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(file, wncs_examples::motor_delay_log_csv());
}

TEST(Example, DelayLogFitFindsTheDeadTimeAndBeatsThePlainModel) {
  IoData d = read_csv_file(std::string(WNCS_SOURCE_DIR) + "/examples/motor-delay.csv");
  FitOptions o;
  o.model = Model::first_order_delay;
  FitResult r = fit(d, o);
  ASSERT_TRUE(r.converged());
  EXPECT_LE(std::abs(r.params.theta - 0.0537), 4 * r.std_errors.theta);
  EXPECT_LE(std::abs(r.params.K - 4.159), 4 * r.std_errors.K);
  EXPECT_LE(std::abs(r.params.a - 3.888), 4 * r.std_errors.a);
  FitResult plain = fit(d);
  EXPECT_GT(r.estimation.fit_percent, plain.estimation.fit_percent + 10);
}

TEST(Example, MotorLogFitCoversTheGeneratingModel) {
  const wncs_examples::MotorLogSpec spec;
  IoData d = read_csv_file(std::string(WNCS_SOURCE_DIR) + "/examples/motor-step.csv");
  FitResult r = fit(d);
  ASSERT_TRUE(r.converged());
  EXPECT_LE(std::abs(r.params.K - spec.K), 4 * r.std_errors.K);
  EXPECT_LE(std::abs(r.params.a - spec.a), 4 * r.std_errors.a);
  EXPECT_NEAR(r.estimation.rmse, spec.noise_sd, 0.15 * spec.noise_sd);  // residuals are the noise
}

TEST(WriteConfig, ReadsBackExactlyAndKeepsTheOtherSections) {
  const FirstOrder p{4.162530917, 3.8905812, 0.0123456789012345, -0.08};
  const std::string text = replace_plant_section(Config::builtin_default_text(), p, "identified\nfrom a test");
  const Config back = Config::from_string(text, "written");
  const System s = system_from_config(back);
  const System orig = system_from_config(Config::builtin_default());
  EXPECT_EQ(s.plant.tf.num, (Poly{p.K}));
  EXPECT_EQ(s.plant.tf.den, (Poly{p.a, 1.0}));
  EXPECT_EQ(s.plant.dead_time, p.theta);
  EXPECT_EQ(s.T, orig.T);
  EXPECT_EQ(s.pi.kp, orig.pi.kp);
  EXPECT_EQ(s.pi.ki, orig.pi.ki);
  EXPECT_EQ(s.pi.setpoint, orig.pi.setpoint);
  EXPECT_NE(text.find("# identified\n# from a test\n"), std::string::npos);
}

TEST(WriteConfig, AddsAMissingPlantTableAndSkipsMatrixRows) {
  const std::string in = "[sampling]\nT = 0.01\n\n[dde]\nA0 = [\n  [1, 2],\n  [3, 4],\n]\n";
  const FirstOrder p{2, 4, 0, 0};
  const std::string text = replace_plant_section(in, p, "");
  const Config back = Config::from_string(text, "written");
  EXPECT_EQ(system_from_config(back).plant.tf.num, (Poly{2.0}));
  EXPECT_EQ(system_from_config(back).T, 0.01);
  EXPECT_EQ(back.matrix("dde.A0")->size(), 2u);            // the other table's matrix rows are kept whole
  EXPECT_NE(text.find("num = [2.0]"), std::string::npos);  // a TOML float, not an integer
}

TEST(Options, SysidTableSetsDefaultsAndRejectsTypos) {
  auto cfg = Config::from_string("[sysid]\nmodel = \"first-order-delay\"\noffset = false\nrestarts = 1\n", "s.toml");
  FitOptions o = fit_options_from_config(cfg);
  EXPECT_EQ(o.model, Model::first_order_delay);
  EXPECT_FALSE(o.offset);
  EXPECT_EQ(o.restarts, 1);
  EXPECT_THROW(fit_options_from_config(Config::from_string("[sysid]\nmodle = \"x\"\n", "s.toml")), InputError);
  try {
    fit_options_from_config(Config::from_string("[sysid]\nmodel = \"second\"\n", "s.toml"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.toml:2"), std::string::npos) << e.what();
  }
}

// The option table is the one place a setting's range lives: the [sysid] reader and
// the flag check (check_option_value) accept exactly the table's bounds, and every row's key is a known key;
// docs/sysid.md's key table is the table's rows.
TEST(Options, OneTableDrivesTheReaderTheFlagCheckAndTheDocs) {
  const auto table = fit_option_table();
  ASSERT_FALSE(table.empty());
  int checked = 0;
  for (const auto& s : table) {
    if (s.type != wncs::OptionType::integer) continue;
    const auto lo = static_cast<long long>(s.range.lo), hi = static_cast<long long>(s.range.hi);
    const std::string key = std::string(s.key).substr(6);  // "sysid.restarts" -> "restarts"
    auto file = [&](long long v) {
      return fit_options_from_config(Config::from_string(fmt::format("[sysid]\n{} = {}\n", key, v), "t.toml"));
    };
    auto member = [&](const FitOptions& o) { return key == "restarts" ? o.restarts : o.max_evaluations; };
    EXPECT_EQ(member(file(lo)), lo) << s.key;
    EXPECT_EQ(member(file(hi)), hi) << s.key;
    EXPECT_THROW(file(lo - 1), InputError) << s.key;
    EXPECT_THROW(file(hi + 1), InputError) << s.key;
    for (const long long v : {lo, hi})
      EXPECT_NO_THROW(wncs::check_option_value(s.type, s.range, static_cast<double>(v), s.key));
    for (const long long v : {lo - 1, hi + 1})
      EXPECT_THROW(wncs::check_option_value(s.type, s.range, static_cast<double>(v), s.key), InputError);
    ++checked;
  }
  EXPECT_EQ(checked, 2);
  // restarts: [0, 50] in both (the CLI's --restarts 51 and [sysid] restarts = 51 are refused alike).
  const auto r =
      std::find_if(table.begin(), table.end(), [](const auto& s) { return std::string(s.key) == "sysid.restarts"; });
  ASSERT_NE(r, table.end());
  EXPECT_EQ(r->range.lo, 0);
  EXPECT_EQ(r->range.hi, 50);
  EXPECT_EQ(wncs::option_flag_name(r->flag), "restarts");
  // A choice row parses its names through the library's parser: a flag's message is the parser's.
  FitOptions o;
  wncs::OptionValue v;
  v.text = "first-order-delay";
  table[0].set(o, v, "--model");
  EXPECT_EQ(o.model, Model::first_order_delay);
  v.text = "second";
  EXPECT_THROW(table[0].set(o, v, "--model"), InputError);
  // The docs' key table.
  const std::string expected = wncs::key_table_markdown(table, "sysid", FitOptions{});
  EXPECT_EQ(wncs::test::doc_key_block(std::string(WNCS_SOURCE_DIR) + "/docs/sysid.md", "sysid"), expected)
      << "docs/sysid.md's <!-- keys:sysid --> block should be:\n"
      << expected;
}

TEST(Fit, ProgrammaticDataIsValidatedToo) {
  IoData d;
  d.t = {0, 0.1, 0.1, 0.3, 0.4, 0.5};
  d.u = {0, 1, 1, 1, 1, 1};
  d.y = {0, 1, 2, 3, 4, 5};
  try {
    fit(d);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("data: time must be strictly increasing (sample 3)"), std::string::npos)
        << e.what();
  }
  d.t[2] = 0.2;
  d.y.pop_back();
  EXPECT_THROW(fit(d), InputError);
  d.y = {1, 1, 1, 1, 1, 1};
  try {
    fit(d);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the output is constant"), std::string::npos) << e.what();
  }
}
