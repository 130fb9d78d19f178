// Soft speed limits (Transcription::speed_slack_penalty): a measured speed beyond a limit never
// makes the plan infeasible, in either backend.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dockmpc/scenario.hpp"
#include "dockmpc/solver.hpp"
#include "nlp/docking_nlp.hpp"

namespace dockmpc {
namespace {

struct Planned {
  SolveResult result;
  double excess_after_15_s = 0.0;  // the largest speed beyond its limit in the plan from 15 s on
};

// Trondheim from a start at 110 % of every speed limit (astern, sway, yaw rate), on a grid whose
// first interval a fixed-grid warm start has cut to 0.3 s (so the limits bind 0.3 s ahead).
Planned plan_from_beyond_the_limits(double speed_penalty, SolverBackend backend) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/data/trondheim.json");
  DockingProblem problem = s.problem;
  problem.transcription.spatial_slack_penalty = s.controller.spatial_slack_penalty;
  problem.transcription.spatial_backoff = s.controller.spatial_backoff;
  problem.transcription.speed_slack_penalty = speed_penalty;
  SolverOptions options = s.solver;
  options.backend = backend;
  DockingSolver solver(problem, options);
  Eigen::VectorXd x0 = s.initial_state;
  x0(kSurge) = -1.1 * problem.astern_limit;
  x0(kSway) = 1.1 * problem.velocity_limit(1);
  x0(kYawRate) = 1.1 * problem.velocity_limit(2);
  InitialGuess guess;
  guess.primal = solver.trivial_guess(x0);
  guess.first_interval_s = 0.3;
  Planned planned{solver.solve(x0, guess)};
  const Eigen::MatrixXd& states = planned.result.trajectory.states;
  for (int n = 0; n < states.rows(); ++n) {
    if (planned.result.trajectory.time(n) < 15.0) continue;
    for (int i = 0; i < 3; ++i) {
      const double upper = problem.velocity_limit(i);
      const double lower = i == 0 ? -std::min(upper, problem.astern_limit) : -upper;
      planned.excess_after_15_s = std::max({planned.excess_after_15_s, states(n, kSurge + i) - upper, lower - states(n, kSurge + i)});
    }
  }
  std::printf("speed penalty %g, %s: %s in %d iterations, objective %.6e, excess after 15 s %.2e\n", speed_penalty,
              backend == SolverBackend::kRiccati ? "riccati" : "ipopt", planned.result.detail.c_str(), planned.result.iterations,
              planned.result.objective, planned.excess_after_15_s);
  return planned;
}

// Hard limits: beyond the first interval the measured excess is admitted as it decays at
// internal::kSpeedExcessDecay (0.01 m/s^2, 0.01 deg/s^2), so the plan exists and keeps every limit
// once the excess has decayed (here by 15 s: 0.1 m/s of sway, 0.05 astern, 0.15 deg/s of yaw
// rate). Before that admission: "Infeasible_Problem_Detected" after 63 iterations. Measured: 342
// iterations, 1.4e-8 beyond a limit from 15 s on.
TEST(HardSpeedLimits, AStartBeyondEveryLimitPlansWithTheExcessDecaying) {
  const Planned hard = plan_from_beyond_the_limits(0.0, SolverBackend::kRiccati);
  ASSERT_TRUE(hard.result.succeeded()) << hard.result.detail;
  EXPECT_LE(hard.excess_after_15_s, 1e-6);
  // No node beyond what the decaying admission allows.
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/data/trondheim.json");
  const Eigen::MatrixXd& states = hard.result.trajectory.states;
  for (int n = 1; n < states.rows(); ++n) {
    const double t = hard.result.trajectory.time(n);
    if (t <= 0.3) continue;  // the first interval admits the measured values as they are
    for (int i = 0; i < 3; ++i) {
      const double upper = s.problem.velocity_limit(i);
      const double lower = i == 0 ? -std::min(upper, s.problem.astern_limit) : -upper;
      const double measured = states(0, kSurge + i), decay = internal::kSpeedExcessDecay[i] * t;
      EXPECT_LE(states(n, kSurge + i), std::max(upper, measured - decay) + 1e-6) << "node " << n << " speed " << i;
      EXPECT_GE(states(n, kSurge + i), std::min(lower, measured + decay) - 1e-6) << "node " << n << " speed " << i;
    }
  }
}

// Soft, with a penalty of 1e8: solved, and from 15 s on the plan keeps every limit (measured: 177
// and 201 iterations, no excess; with a penalty of 1e6 the plan ran 0.048 m/s beyond a limit
// there: not exact).
TEST(SoftSpeedLimits, AStartBeyondEveryLimitStillPlans) {
  const double kPenalty = 1e8;  // exact here (1e6 is not: see above)
  const Planned riccati = plan_from_beyond_the_limits(kPenalty, SolverBackend::kRiccati);
  ASSERT_TRUE(riccati.result.succeeded()) << riccati.result.detail;
  EXPECT_LE(riccati.excess_after_15_s, 1e-6);
  const Planned ipopt = plan_from_beyond_the_limits(kPenalty, SolverBackend::kIpopt);
  ASSERT_TRUE(ipopt.result.succeeded()) << ipopt.result.detail;
  EXPECT_LE(ipopt.excess_after_15_s, 1e-6);
  // Measured 2.3e-5 apart with the spatial penalty of 1e5, 2.0e-4 with 1e7 (nearby local optima);
  // the bound is the order of the spatial slacks' share in the cost.
  EXPECT_NEAR(riccati.result.objective, ipopt.result.objective, 1e-3 * std::abs(ipopt.result.objective));
}

}  // namespace
}  // namespace dockmpc
