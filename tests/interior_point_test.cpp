// The Riccati backend against Ipopt on the same NLP: the same KKT point, the same objective from
// the trivial guess over horizons, degrees, harbours and hard/soft spatial constraints, and a
// clean hand-over from a bad guess.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "dockmpc/scenario.hpp"
#include "dockmpc/solver.hpp"
#include "ipm/interior_point_parts.hpp"
#include "nlp_fixtures.hpp"

namespace dockmpc {
namespace {

SolverOptions with_backend(SolverOptions options, SolverBackend backend) {
  options.backend = backend;
  return options;
}

InitialGuess guess_from(const SolveResult& result) {
  return {result.primal, result.constraint_multipliers, result.lower_bound_multipliers, result.upper_bound_multipliers};
}

// Started at Ipopt's primal-dual solution (Ipopt's own last iterate: honor_original_bounds off,
// so that the point is not projected back onto the bounds) with Ipopt's final barrier
// parameter, the Riccati backend stays there.
TEST(InteriorPoint, StaysAtIpoptsKktPoint) {
  const Scenario s = testing::reference_scenario();
  SolverOptions ipopt_options = with_backend(s.solver, SolverBackend::kIpopt);
  ipopt_options.ipopt_string_options["honor_original_bounds"] = "no";
  DockingSolver ipopt(s.problem, ipopt_options);
  const SolveResult reference = ipopt.solve(s.initial_state);
  ASSERT_EQ(reference.status, SolveStatus::kSolved);
  ASSERT_GT(reference.barrier, 0.0);
  DockingSolver riccati(s.problem, with_backend(s.solver, SolverBackend::kRiccati));
  InitialGuess start = guess_from(reference);
  start.barrier = reference.barrier;
  const SolveResult stayed = riccati.solve(s.initial_state, start);
  ASSERT_EQ(stayed.status, SolveStatus::kSolved);
  EXPECT_FALSE(stayed.handed_over);
  EXPECT_LE(stayed.iterations, 2);
  EXPECT_NEAR(stayed.objective, reference.objective, 1e-9 * std::abs(reference.objective));
  std::printf("from Ipopt's solution (mu %.2e): %d iterations, objective %.12e vs %.12e\n", reference.barrier,
              stayed.iterations, stayed.objective, reference.objective);
}

// The inertia correction's search starts where a guess says (InitialGuess::hessian_perturbation,
// real-time iterations carry it from step to step). Afresh, the first iteration of the cold
// reference solve that needs a regularisation takes one on Ipopt's first ladder (1e-4 times a
// power of 100); continuing a regularisation 8 times that, the same iteration's search first
// tries a third of it, and takes it. The Ipopt backend reports none.
TEST(InteriorPoint, TheRegularisationSearchStartsWhereTheGuessSays) {
  const Scenario s = testing::reference_scenario();
  DockingSolver riccati(s.problem, with_backend(s.solver, SolverBackend::kRiccati));
  InitialGuess fresh;
  fresh.primal = riccati.trivial_guess(s.initial_state);
  SolveResult first;
  int limit = 0;
  while (!(first.hessian_perturbation > 0.0) && limit < 50) {
    riccati.set_limits(++limit, 60.0);
    first = riccati.solve(s.initial_state, fresh);
  }
  ASSERT_EQ(first.status, SolveStatus::kMaximumIterations);
  ASSERT_GT(first.hessian_perturbation, 0.0);
  const double rungs = std::log(first.hessian_perturbation / 1e-4) / std::log(100.0);
  EXPECT_NEAR(rungs, std::round(rungs), 1e-9) << first.hessian_perturbation;
  // The iterations before `limit` needed none, so they are the same; the last one differs.
  InitialGuess continued = fresh;
  continued.hessian_perturbation = 8.0 * first.hessian_perturbation;
  const SolveResult again = riccati.solve(s.initial_state, continued);
  ASSERT_EQ(again.status, SolveStatus::kMaximumIterations);
  EXPECT_DOUBLE_EQ(again.hessian_perturbation, continued.hessian_perturbation / 3.0);
  std::printf("iteration %d afresh: delta_w %.3e; continuing %.3e: %.3e\n", limit, first.hessian_perturbation,
              continued.hessian_perturbation, again.hessian_perturbation);

  DockingSolver ipopt(s.problem, with_backend(s.solver, SolverBackend::kIpopt));
  ipopt.set_limits(limit, 60.0);
  EXPECT_EQ(ipopt.solve(s.initial_state, continued).hessian_perturbation, 0.0);
}

struct Case {
  const char* name;
  const char* scenario;
  int intervals = 0;  // 0: the scenario's
  int degree = 0;
  double slack_penalty = -1.0;  // < 0: the scenario's
  bool motion_margin = true;
};

class SameOptimum : public ::testing::TestWithParam<Case> {};

// From the trivial guess both backends reach the same objective (1e-4 relative). The problem is
// non-convex; where they reach different local optima, each solution is checked as a KKT point
// by the other solver: warm-started there with a tiny barrier, it converges at once to the
// same objective.
TEST_P(SameOptimum, FromTheTrivialGuess) {
  const Case c = GetParam();
  Scenario s = load_scenario(std::string(DOCKMPC_SOURCE_DIR "/data/") + c.scenario + ".json");
  if (c.intervals > 0) s.problem.transcription.intervals = c.intervals;
  if (c.degree > 0) s.problem.transcription.degree = c.degree;
  if (c.slack_penalty >= 0.0) s.problem.transcription.spatial_slack_penalty = c.slack_penalty;
  s.problem.transcription.motion_margin = c.motion_margin;
  s.solver.max_iterations = 3000;
  DockingSolver ipopt(s.problem, with_backend(s.solver, SolverBackend::kIpopt));
  DockingSolver riccati(s.problem, with_backend(s.solver, SolverBackend::kRiccati));
  const SolveResult a = ipopt.solve(s.initial_state);
  const SolveResult b = riccati.solve(s.initial_state);
  ASSERT_TRUE(a.succeeded()) << a.detail;
  ASSERT_TRUE(b.succeeded()) << b.detail;
  EXPECT_FALSE(b.handed_over);
  // What kept Lundevagen from the hand-over: at this build's rounding its line search fails after
  // 208 iterations and a damped step carries it on. Where the compiler fuses multiplies and adds
  // (-mavx2 -mfma, DOCKMPC_ARCH_FLAGS) the line search never fails there (measured: 439
  // iterations, no damped step), so the mechanism is asserted only without FMA.
#if !defined(__FMA__)
  if (std::string(c.name) == "lundevagen") EXPECT_GE(b.damped_steps, 1);
#endif
  const double difference = std::abs(a.objective - b.objective) / std::abs(a.objective);
  std::printf("%s: ipopt %.8e (%d it, %.3f s), riccati %.8e (%d it, %.3f s), relative difference %.1e\n", c.name,
              a.objective, a.iterations, a.solve_time_s, b.objective, b.iterations, b.solve_time_s, difference);
  if (difference <= 1e-4) return;
  std::printf("%s: different local optima; each checked by the other solver\n", c.name);
  auto check_with = [&](DockingSolver& solver, const SolveResult& point) {
    InitialGuess start = guess_from(point);
    start.barrier = 1e-9;
    solver.set_ipopt_option("mu_init", 1e-9);
    solver.set_ipopt_option("warm_start_bound_push", 1e-9);
    solver.set_ipopt_option("warm_start_slack_bound_push", 1e-9);
    solver.set_ipopt_option("warm_start_mult_bound_push", 1e-9);
    const SolveResult again = solver.solve(s.initial_state, start);
    EXPECT_TRUE(again.succeeded()) << again.detail;
    EXPECT_LE(again.iterations, 15);
    EXPECT_NEAR(again.objective, point.objective, 1e-6 * std::abs(point.objective));
  };
  check_with(ipopt, b);
  check_with(riccati, a);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SameOptimum,
    ::testing::Values(Case{"reference_N10", "reference", 10}, Case{"reference_N30", "reference", 30},
                      Case{"reference_N60", "reference", 60}, Case{"reference_N120", "reference", 120},
                      Case{"reference_d1", "reference", 0, 1}, Case{"reference_d2", "reference", 0, 2},
                      Case{"reference_d5", "reference", 0, 5}, Case{"reference_soft", "reference", 0, 0, 1e5},
                      Case{"trondheim", "trondheim"},
                      // With the motion margin the Riccati backend's line search fails on Lundevagen
                      // after 208 iterations; before the damped steps (InteriorPointSolver::recover)
                      // it handed over to Ipopt there (603 iterations in all), now it converges alone.
                      Case{"lundevagen", "lundevagen"},
                      Case{"lundevagen_no_margin", "lundevagen", 0, 0, -1.0, false}),
    [](const auto& info) { return std::string(info.param.name); });

// A guess far from anything sensible (tens of metres of noise on every position, 1 m/s and 1 rad on the rest): the Riccati backend either
// converges or hands over to Ipopt, and the result says which.
// From a guess scrambled by up to 50 in the poses, the Riccati backend gives up and hands the
// same guess to Ipopt, which solves it (measured: handed over, 1091 iterations in all). The
// hand-over is the path this test exists for, so it asserts that it ran.
// The quality function's fraction to the boundary skips the division where a bound cannot block;
// it must still return the plain loop's value bit for bit, also where quotients tie or differ by
// an ulp, at zero distances and zero or positive steps, since the cold solve follows rounding.
TEST(InteriorPoint, PackedFractionToBoundaryIsThePlainLoopBitForBit) {
  auto plain = [](const std::vector<double>& d, const std::vector<double>& da, const std::vector<double>& dc,
                  double mu, double tau) {
    double alpha = 1.0;
    for (std::size_t b = 0; b < d.size(); ++b) {
      const double step = da[b] + mu * dc[b];
      if (step < 0.0) alpha = std::min(alpha, -tau * d[b] / step);
    }
    return alpha;
  };
  std::mt19937_64 random(30);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto log_uniform = [&](double lo, double hi) { return std::exp(std::log(lo) + unit(random) * std::log(hi / lo)); };
  int blocked = 0, differing_plain_steps = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int count = 1 + static_cast<int>(unit(random) * 400);
    std::vector<double> d(count), da(count), dc(count);
    for (int b = 0; b < count; ++b) {
      const double kind = unit(random);
      d[b] = kind < 0.05 ? 0.0 : log_uniform(1e-12, 1e4);
      da[b] = (unit(random) < 0.5 ? -1.0 : 1.0) * log_uniform(1e-12, 1e6);
      dc[b] = kind < 0.1 ? 0.0 : (unit(random) < 0.5 ? -1.0 : 1.0) * log_uniform(1e-12, 1e6);
      if (kind > 0.9 && b > 0) {  // a copy of an earlier bound, or one ulp from its quotient
        const int earlier = static_cast<int>(unit(random) * b);
        d[b] = d[earlier];
        da[b] = da[earlier];
        dc[b] = dc[earlier];
        if (kind > 0.95) d[b] = std::nextafter(d[b], unit(random) < 0.5 ? 0.0 : 1e300);
      }
    }
    const double mu = unit(random) < 0.2 ? 0.0 : log_uniform(1e-12, 1e2);
    const double tau = unit(random) < 0.5 ? 0.99 : 1.0 - log_uniform(1e-12, 1e-2);
    const double expected = plain(d, da, dc, mu, tau);
    const double packed =
        internal::interior_point_parts::packed_fraction_to_boundary(d.data(), da.data(), dc.data(), mu, tau, count);
    EXPECT_EQ(std::memcmp(&expected, &packed, sizeof(double)), 0)
        << "trial " << trial << ": plain " << expected << ", packed " << packed;
    if (expected < 1.0) ++blocked;
    if (expected != plain(d, da, dc, mu, std::nextafter(tau, 0.0))) ++differing_plain_steps;
  }
  // The cases are not all trivial: most trials are blocked by some bound, and the last bit of
  // tau changes the plain loop's result in some of them.
  EXPECT_GT(blocked, 1000);
  EXPECT_GT(differing_plain_steps, 100);
}

TEST(InteriorPoint, BadGuessIsHandedOverToIpoptAndSolved) {
  const Scenario s = testing::reference_scenario();
  SolverOptions options = with_backend(s.solver, SolverBackend::kRiccati);
  // Room for Ipopt after a hand-over: from this guess it needed 565 iterations, and (with the
  // disturbance's structural zeros in the Jacobian, a different MUMPS ordering) more than 500.
  options.max_iterations = 3000;
  DockingSolver solver(s.problem, options);
  InitialGuess bad;
  bad.primal = solver.trivial_guess(s.initial_state);
  for (int i = 0; i < bad.primal.size(); ++i) bad.primal(i) += (i % 8 < 2 ? 50.0 : 1.0) * std::sin(7.0 * i);
  const SolveResult result = solver.solve(s.initial_state, bad);
  EXPECT_TRUE(result.succeeded()) << result.detail;
  EXPECT_TRUE(result.handed_over);
  EXPECT_EQ(result.backend, SolverBackend::kIpopt);
  EXPECT_LT(result.iterations, 3000);
  std::printf("bad guess: %s after %d iterations, %s\n", result.detail.c_str(), result.iterations,
              result.handed_over ? "handed over to Ipopt" : "by the Riccati backend");
}

}  // namespace
}  // namespace dockmpc
