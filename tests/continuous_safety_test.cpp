// Safe at every instant (docs/formulation.md, "Safe between the nodes"): the plan's S_b judged on
// its collocation polynomials sampled densely, not at the spatial nodes only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>

#include "dockmpc/closed_loop.hpp"
#include "dockmpc/scenario.hpp"
#include "dockmpc/solver.hpp"
#include "dockmpc/vessel.hpp"
#include "nlp_fixtures.hpp"

namespace dockmpc {
namespace {

struct Clearance {
  double nodes = std::numeric_limits<double>::infinity();  // over the plan's nodes
  double dense = std::numeric_limits<double>::infinity();  // over 50 points per interval
};

// How far S_b keeps inside the region [m], over the plan of a solve from the reference calm
// campaign's run 85, planned as the controller plans (its back-off and slack penalty).
Clearance plan_clearance(bool motion_margin) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/reference_calm_run85.json");
  DockingProblem problem = s.problem;
  problem.transcription.spatial_backoff = s.controller.spatial_backoff;
  problem.transcription.spatial_slack_penalty = s.controller.spatial_slack_penalty;
  problem.transcription.motion_margin = motion_margin;
  DockingSolver solver(problem, s.solver);
  const SolveResult plan = solver.solve(s.initial_state);
  EXPECT_TRUE(plan.succeeded()) << plan.status;
  const ConvexRegion region = ConvexRegion::from_vertices(problem.region, "region");
  const std::vector<Eigen::Vector2d> boundary = VesselModel(problem.vessel).safety_boundary();
  auto inside = [&](const Eigen::VectorXd& x) {
    double least = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& p : placed(boundary, x.head<3>())) least = std::min(least, -region.margin(p));
    return least;
  };
  Clearance c;
  for (int n = 0; n < plan.trajectory.states.rows(); ++n) c.nodes = std::min(c.nodes, inside(plan.trajectory.states.row(n).transpose()));
  const int samples = 50 * problem.transcription.intervals;
  Eigen::VectorXd x(solver.state_size());
  for (int i = 0; i <= samples; ++i) {
    solver.state_at(plan, problem.transcription.horizon * i / samples, x);
    c.dense = std::min(c.dense, inside(x));
  }
  std::printf("motion margin %s: S_b inside by %.3f m at the nodes, %.3f m densely sampled (back-off %.2f m)\n",
              motion_margin ? "on" : "off", c.nodes, c.dense, s.controller.spatial_backoff);
  return c;
}

// Run 85's first plan spins the vessel past the face. With the rows at the nodes only, its
// corners cut into the back-off between them (measured: 0.25 m kept at the nodes, 0.103 m in
// between); with the motion margin the back-off holds everywhere on the polynomial path
// (measured: 0.788 m at the nodes, 0.539 m in between).
TEST(MotionMargin, ThePlanKeepsItsBackOffBetweenTheNodes) {
  const double backoff = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/reference_calm_run85.json").controller.spatial_backoff;
  const Clearance without = plan_clearance(false);
  EXPECT_GE(without.nodes, backoff - 1e-6);
  EXPECT_LT(without.dense, backoff - 0.1);  // the defect the margin removes (measured: 0.147 m into it)
  const Clearance with = plan_clearance(true);
  EXPECT_GE(with.dense, backoff);
  EXPECT_GT(with.nodes, with.dense);
}

// The whole closed loop of run 85 with the controller's defaults: S_b stays inside at every plant
// sub-step (measured: 0.371 m at the closest). Before, with the rows at the nodes only and the
// spatial penalty of 1e5, -0.661 m (-0.108 m with the margin alone, -0.416 m with the penalty
// of 1e7 alone: both are needed).
TEST(MotionMargin, ReferenceRun85KeepsSbInsideAtEveryPlantSubStep) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/reference_calm_run85.json");
  ASSERT_TRUE(s.problem.transcription.motion_margin);
  const ClosedLoopRun run = run_closed_loop(s.problem, s.solver, testing::generous_budget(s.controller), s.simulation, s.initial_state);
  std::printf("run 85: docked %d in %.1f s, S_b %.3f m inside at the closest\n", run.summary.docked, run.summary.time_to_dock_s,
              run.summary.min_boundary_distance_m);
  EXPECT_TRUE(run.summary.success);
  EXPECT_GE(run.summary.min_boundary_distance_m, 0.0);
}

}  // namespace
}  // namespace dockmpc
