// The KKT sensitivity dU(0)/dx0 against finite differences of re-solved NLPs, and the KKT
// matrix against its definition.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "dockmpc/scenario.hpp"
#include "dockmpc/solver.hpp"
#include "nlp_fixtures.hpp"

namespace dockmpc {
namespace {

// Tightly converged solves: the finite differences below divide solution changes by small steps.
SolverOptions tight(SolverOptions options) {
  options.tolerance = 1e-10;
  options.max_iterations = 3000;
  return options;
}

// A warm start at a solution: the primal-dual point itself, pushed off the bounds only a little.
void warm_start_near(DockingSolver& solver) {
  solver.set_ipopt_option("mu_init", 1e-9);
  solver.set_ipopt_option("warm_start_bound_push", 1e-9);
  solver.set_ipopt_option("warm_start_slack_bound_push", 1e-9);
  solver.set_ipopt_option("warm_start_mult_bound_push", 1e-9);
}

InitialGuess guess_from(const SolveResult& result) {
  return {result.primal, result.constraint_multipliers, result.lower_bound_multipliers, result.upper_bound_multipliers};
}

// The gain at `state` and its central-difference estimate from re-solved NLPs, both normalised
// to order one: rows divided by the control's limit, columns multiplied by the state's scale.
struct GainComparison {
  Eigen::MatrixXd kkt, finite_difference;
};

GainComparison compare_gains(const Scenario& scenario, const Eigen::VectorXd& state) {
  GainComparison comparison;
  DockingSolver solver(scenario.problem, tight(scenario.solver));
  const SolveResult nominal = solver.solve(state);
  EXPECT_EQ(nominal.status, "Solve_Succeeded");
  Sensitivity sensitivity;
  EXPECT_TRUE(solver.sensitivity(nominal, sensitivity));
  const int nx = solver.state_size(), nu = solver.control_size();
  EXPECT_EQ(sensitivity.gain.rows(), nu);
  EXPECT_EQ(sensitivity.gain.cols(), nx);

  const double state_scale[] = {100.0, 100.0, 1.0, 3.0, 3.0, 0.02, 1.0, 1.0};
  Eigen::VectorXd control_scale(nu);
  const auto& thrusters = scenario.problem.vessel.thrusters;
  control_scale << thrusters[0].max_force, thrusters[1].max_force, thrusters[2].max_force, thrusters[0].max_rate,
      thrusters[1].max_rate;
  warm_start_near(solver);
  Eigen::MatrixXd finite_difference(nu, nx);
  for (int j = 0; j < nx; ++j) {
    const double step = 1e-3 * state_scale[j];
    Eigen::VectorXd plus = state, minus = state;
    plus(j) += step;
    minus(j) -= step;
    const SolveResult up = solver.solve(plus, guess_from(nominal));
    const SolveResult down = solver.solve(minus, guess_from(nominal));
    EXPECT_EQ(up.status, "Solve_Succeeded") << "state " << j;
    EXPECT_EQ(down.status, "Solve_Succeeded") << "state " << j;
    // The trajectory's first row holds U(0).
    finite_difference.col(j) = (up.trajectory.controls.row(0) - down.trajectory.controls.row(0)).transpose() / (2 * step);
  }
  const Eigen::VectorXd columns = Eigen::Map<const Eigen::VectorXd>(state_scale, nx);
  comparison.kkt = control_scale.cwiseInverse().asDiagonal() * sensitivity.gain * columns.asDiagonal();
  comparison.finite_difference = control_scale.cwiseInverse().asDiagonal() * finite_difference * columns.asDiagonal();
  std::cout << "normalised KKT gain:\n" << comparison.kkt << "\nnormalised finite differences:\n"
            << comparison.finite_difference << "\n";
  return comparison;
}

// Rows: f1, f2, f3, omega1, omega2.
TEST(Sensitivity, GainMatchesResolvedFiniteDifferencesMidManoeuvre) {
  const Scenario scenario = testing::reference_scenario();
  // The reference docking's state after 60 s, where its first control is partly saturated.
  DockingSolver solver(scenario.problem, scenario.solver);
  const SolveResult run = solver.solve(scenario.initial_state);
  ASSERT_EQ(run.status, "Solve_Succeeded");
  const Eigen::VectorXd state = run.trajectory.states.row(6 * 4).transpose();
  ASSERT_NEAR(run.trajectory.time(6 * 4), 60.0, 1e-9);

  const GainComparison c = compare_gains(scenario, state);
  ASSERT_TRUE(c.kkt.allFinite());
  const double size = c.finite_difference.norm();
  const double difference = (c.kkt - c.finite_difference).norm();
  std::cout << "relative difference (Frobenius, normalised): " << difference / size << "\n";
  EXPECT_GT(size, 1e-2);  // the gain is not trivially zero here
  // Measured: 2.2e-4. A one-per-cent bound leaves room for other machines' rounding.
  EXPECT_LT(difference, 0.01 * size);
  EXPECT_LT((c.kkt - c.finite_difference).cwiseAbs().maxCoeff(), 0.01 * c.finite_difference.cwiseAbs().maxCoeff());
}

// From the reference start every first control is at a limit (no thrust from the azimuths,
// full tunnel thrust, full slew rates), so the exact gain is zero; the barrier gain must be too.
TEST(Sensitivity, GainVanishesWhereTheFirstControlIsSaturated) {
  const Scenario scenario = testing::reference_scenario();
  const GainComparison c = compare_gains(scenario, scenario.initial_state);
  EXPECT_LT(c.finite_difference.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(c.kkt.cwiseAbs().maxCoeff(), 1e-3);
}

}  // namespace
}  // namespace dockmpc
