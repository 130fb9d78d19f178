// Shifting a plan for the next receding-horizon solve: the time grid, and the claim that a shift
// on a fixed grid keeps the shifted plan a (nearly) feasible point of the new NLP while a shift
// that re-samples a uniform grid does not.
#include <gtest/gtest.h>

#include <cmath>

#include "dockmpc/solver.hpp"
#include "nlp/scaled_nlp.hpp"
#include "nlp/time_grid.hpp"
#include "nlp_fixtures.hpp"
#include "warm_start.hpp"

namespace dockmpc {
namespace {

TEST(TimeGrid, LocatesTimesInAShortenedFirstInterval) {
  const internal::TimeGrid grid{30, 4.0, 10.0};
  double tau = -1.0;
  EXPECT_EQ(grid.locate(0.0, &tau), 0);
  EXPECT_DOUBLE_EQ(tau, 0.0);
  EXPECT_EQ(grid.locate(3.0, &tau), 0);
  EXPECT_DOUBLE_EQ(tau, 0.75);
  EXPECT_EQ(grid.locate(4.0, &tau), 1);
  EXPECT_DOUBLE_EQ(tau, 0.0);
  EXPECT_EQ(grid.locate(19.0, &tau), 2);
  EXPECT_DOUBLE_EQ(tau, 0.5);
  EXPECT_DOUBLE_EQ(grid.end(), 294.0);
  EXPECT_EQ(grid.locate(1e3, &tau), 29);
  EXPECT_DOUBLE_EQ(tau, 1.0);
}

TEST(TimeGrid, FixedGridShiftShortensThenDropsTheFirstInterval) {
  internal::TimeGrid grid{30, 10.0, 10.0};
  for (int sample = 1; sample <= 9; ++sample) {
    grid = internal::fixed_grid_shift(grid, 1.0, 1.0);
    EXPECT_DOUBLE_EQ(grid.first, 10.0 - sample);
  }
  grid = internal::fixed_grid_shift(grid, 1.0, 1.0);  // 1 s left: the next interval takes over
  EXPECT_DOUBLE_EQ(grid.first, 10.0);
  grid = internal::fixed_grid_shift(grid, 2.5, 2.5);
  EXPECT_DOUBLE_EQ(grid.first, 7.5);
  // A sample longer than an interval drops several: 7.5 - 25 + 5 x 10, in [25, 35).
  grid = internal::fixed_grid_shift(grid, 25.0, 25.0);
  EXPECT_DOUBLE_EQ(grid.first, 32.5);
  EXPECT_DOUBLE_EQ(grid.end(), 32.5 + 29 * 10.0);
}

// The largest violation of a constraint row's bounds at `primal` (physical units) in the scaled
// NLP's units: over the equality rows only, or over every row.
double constraint_residual(internal::ScaledNlp& nlp, const Eigen::VectorXd& state, double first_interval_s,
                           const Eigen::VectorXd& primal, bool equalities_only) {
  nlp.nlp().set_initial_state(state);
  nlp.nlp().set_first_interval(first_interval_s > 0.0 ? first_interval_s : nlp.nlp().interval_length());
  std::vector<double> z(nlp.variable_count()), g(nlp.constraint_count()), zl(nlp.variable_count()),
      zu(nlp.variable_count()), gl(nlp.constraint_count()), gu(nlp.constraint_count());
  nlp.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  nlp.to_scaled(primal.data(), z.data());
  nlp.set_point(z.data());
  nlp.constraints(g.data());
  double worst = 0.0;
  for (int r = 0; r < nlp.constraint_count(); ++r) {
    if (gl[r] == gu[r]) worst = std::max(worst, std::abs(g[r] - gl[r]));
    else if (!equalities_only) worst = std::max({worst, gl[r] - g[r], g[r] - gu[r]});
  }
  return worst;
}

// The largest scaled equality residual (dynamics rows) of a guess in the NLP it is meant for.
double dynamics_residual(internal::ScaledNlp& nlp, const Eigen::VectorXd& state, const InitialGuess& guess) {
  return constraint_residual(nlp, state, guess.first_interval_s, guess.primal, true);
}

TEST(WarmStart, FixedGridShiftStaysOnTheGridAndUniformShiftDoesNot) {
  const Scenario s = testing::reference_scenario();
  DockingSolver solver(s.problem, s.solver);
  internal::ScaledNlp nlp(s.problem, s.solver.scaling);
  SolveResult plan = solver.solve(s.initial_state);
  ASSERT_TRUE(plan.succeeded());
  // Ten one-second samples along the plan, the last of which drops the first interval.
  for (int sample = 1; sample <= 10; ++sample) {
    Eigen::VectorXd state(solver.state_size());
    solver.state_at(plan, 1.0, state);
    const InitialGuess fixed = solver.shifted_guess(plan, 1.0, state, true, true);
    const InitialGuess uniform = solver.shifted_guess(plan, 1.0, state, true, false);
    EXPECT_DOUBLE_EQ(fixed.first_interval_s, sample < 10 ? 10.0 - sample : 10.0);
    const double on_grid = dynamics_residual(nlp, state, fixed);
    const double off_grid = dynamics_residual(nlp, state, uniform);
    if (sample < 10) {
      // Only the re-sampled first interval is off the plan's polynomials: the collocation
      // polynomial on part of its own interval, measured 9e-5..5e-3.
      EXPECT_LT(on_grid, 1e-2) << "sample " << sample;
      EXPECT_GT(off_grid, 10.0 * on_grid) << "sample " << sample;
      if (sample == 1) EXPECT_GT(off_grid, 0.1);
    } else {
      // Dropping the 1 s first interval: both shifts land on the uniform grid and agree (the
      // residual, 1.3e-2, is the appended last interval holding the final state).
      EXPECT_DOUBLE_EQ(on_grid, off_grid);
    }
    std::printf("sample %d: first interval %.1f s, dynamics residual on the fixed grid %.1e, re-sampled %.1e\n", sample,
                fixed.first_interval_s, on_grid, off_grid);
    plan = solver.solve(state, fixed);
    ASSERT_TRUE(plan.succeeded()) << "sample " << sample;
    EXPECT_DOUBLE_EQ(plan.first_interval_s, fixed.first_interval_s);
  }
}

// SolveResult::constraint_violation, what real-time iterations judge an iterate by, is the
// largest violation of any row's bounds at the returned point, for either backend: of a
// one-step iterate from a shifted plan and of a converged solve.
class ConstraintViolation : public ::testing::TestWithParam<SolverBackend> {};

TEST_P(ConstraintViolation, IsTheLargestRowViolationOfTheReturnedPoint) {
  Scenario s = testing::reference_scenario();
  s.solver.backend = GetParam();
  DockingSolver solver(s.problem, s.solver);
  internal::ScaledNlp nlp(s.problem, s.solver.scaling);
  const SolveResult plan = solver.solve(s.initial_state);
  ASSERT_TRUE(plan.succeeded());
  // Measured: 4e-13 (Riccati), 1.8e-7 (Ipopt, whose tolerance is on its own gradient scaling).
  EXPECT_LE(plan.constraint_violation, 2e-6);
  EXPECT_NEAR(plan.constraint_violation,
              constraint_residual(nlp, s.initial_state, plan.first_interval_s, plan.primal, false), 1e-12);
  // Ten seconds on, a shifted plan from a state pushed 5 m and 0.2 m/s off it: one Newton step.
  Eigen::VectorXd state(solver.state_size());
  solver.state_at(plan, 10.0, state);
  state(0) += 5.0;
  state(3) += 0.2;
  InitialGuess guess = solver.shifted_guess(plan, 10.0, state, true, true);
  guess.barrier = 1e-6;
  solver.set_limits(1, 30.0);
  const SolveResult iterate = solver.solve(state, guess);
  ASSERT_EQ(iterate.status, SolveStatus::kMaximumIterations);
  const double recomputed = constraint_residual(nlp, state, iterate.first_interval_s, iterate.primal, false);
  std::printf("%s: converged %.2e, one-step iterate %.3e (recomputed %.3e), the shifted guess %.3e\n",
              to_string(GetParam()), plan.constraint_violation, iterate.constraint_violation, recomputed,
              constraint_residual(nlp, state, guess.first_interval_s, guess.primal, false));
  EXPECT_GT(iterate.constraint_violation, 0.01);  // measured: 0.29 (Riccati), 0.38 (Ipopt)
  EXPECT_NEAR(iterate.constraint_violation, recomputed, 1e-12 * std::max(1.0, recomputed));
}

INSTANTIATE_TEST_SUITE_P(Backends, ConstraintViolation, ::testing::Values(SolverBackend::kRiccati, SolverBackend::kIpopt),
                         [](const auto& info) { return std::string(to_string(info.param)); });

}  // namespace
}  // namespace dockmpc
