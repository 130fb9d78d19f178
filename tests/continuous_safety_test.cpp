// Safe at every instant (docs/formulation.md, "Safe between the nodes"): the plan's S_b judged on
// its collocation polynomials sampled densely, not at the spatial nodes only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "dockmpc/closed_loop.hpp"
#include "dockmpc/scenario.hpp"
#include "dockmpc/solver.hpp"
#include "dockmpc/vessel.hpp"
#include "nlp_fixtures.hpp"

namespace dockmpc {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

struct Clearance {
  double nodes = std::numeric_limits<double>::infinity();  // over the plan's nodes
  double dense = std::numeric_limits<double>::infinity();  // over 50 points per interval
};

// How far S_b keeps inside the region [m], over the plan of a solve from the reference calm
// campaign's run 85 (its start moved by `offset` [m] north and east), planned as the controller
// plans (its back-off and slack penalty), with the motion margin, the path margin or neither.
enum class Margin { kNone, kMotion, kPath };
Clearance plan_clearance(Margin margin, SolverBackend backend = SolverBackend::kRiccati, const Eigen::Vector2d& offset = {0.0, 0.0}) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/reference_calm_run85.json");
  DockingProblem problem = s.problem;
  problem.transcription.spatial_backoff = s.controller.spatial_backoff;
  problem.transcription.spatial_slack_penalty = s.controller.spatial_slack_penalty;
  problem.transcription.motion_margin = margin == Margin::kMotion;
  problem.transcription.path_margin = margin == Margin::kPath;
  SolverOptions options = s.solver;
  options.backend = backend;
  DockingSolver solver(problem, options);
  Eigen::VectorXd start = s.initial_state;
  start.head<2>() += offset;
  const SolveResult plan = solver.solve(start);
  EXPECT_TRUE(plan.succeeded()) << plan.detail;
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
  const char* name = margin == Margin::kNone ? "none" : margin == Margin::kMotion ? "motion" : "path";
  std::printf("%s margin, %s, start moved %.1e m: S_b inside by %.3f m at the nodes, %.3f m densely sampled (back-off %.2f m), cost %.1f\n",
              name, to_string(backend), offset.norm(), c.nodes, c.dense, s.controller.spatial_backoff, plan.objective);
  return c;
}

// Run 85's first plan spins the vessel past the face. With the rows at the nodes only, its
// corners cut into the back-off between them (measured: 0.25 m kept at the nodes, -0.757 m in
// between); with the motion margin the back-off holds on the polynomial path at this start's
// optimum (measured: 0.793 m at the nodes, 0.524 m in between). That is not a guarantee: the
// motion margin bounds motion at the nodes' constant velocities, and another local optimum,
// which a start moved by nanometres reaches (3 of 12 such solves with the Riccati backend, 10 of
// 12 with Ipopt: `scripts/cold_solve_spread.py --scenarios run85_planned`), puts S_b 0.12 m
// outside between the nodes. PathMargin below is the guarantee.
TEST(MotionMargin, ThePlanKeepsItsBackOffBetweenTheNodes) {
  const double backoff = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/reference_calm_run85.json").controller.spatial_backoff;
  const Clearance without = plan_clearance(Margin::kNone);
  EXPECT_GE(without.nodes, backoff - 1e-6);
  EXPECT_LT(without.dense, backoff - 0.1);  // the defect the margin removes (measured: 0.147 m into it)
  const Clearance with = plan_clearance(Margin::kMotion);
  EXPECT_GE(with.dense, backoff);
  EXPECT_GT(with.nodes, with.dense);
}

// The path margin (Transcription::path_margin) bounds the plan's own polynomials, so the
// back-off holds on the whole planned path at whatever local optimum a solve ends: over run 85's
// start and starts moved by about a nanometre (the rounding of a reordered sum, which moves the
// solve to other optima: with the motion margin 3 of 12 and 10 of 12 such plans put S_b outside
// between the nodes), with either backend. Measured: at least 2.28 m inside on the dense samples
// over 32 such plans.
TEST(PathMargin, EveryPlanKeepsItsBackOffOnItsWholePath) {
  const double backoff = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/reference_calm_run85.json").controller.spatial_backoff;
  std::mt19937 random(1);
  std::normal_distribution<double> nanometres(0.0, 1e-9);
  for (const SolverBackend backend : {SolverBackend::kRiccati, SolverBackend::kIpopt}) {
    const int starts = backend == SolverBackend::kRiccati ? 8 : 3;
    for (int i = 0; i < starts; ++i) {
      const Eigen::Vector2d offset = i == 0 ? Eigen::Vector2d::Zero() : Eigen::Vector2d(nanometres(random), nanometres(random));
      const Clearance c = plan_clearance(Margin::kPath, backend, offset);
      EXPECT_GE(c.dense, backoff) << to_string(backend) << " start " << i;
      EXPECT_GE(c.nodes, c.dense) << to_string(backend) << " start " << i;
    }
  }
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

// The fault envelope (Transcription::braking_deceleration): the reference plan keeps, at every
// node, each face farther from S_b than the distance the vessel needs to stop its motion towards
// that face with what a single failure leaves (14.2 s to turn an azimuth round, then 0.15 m/s^2),
// the exact t_r w + w^2 / (2 a_b) for w > 0. Without it the plan runs at up to 6.9 m/s towards
// a face with 358 m less room than that. Measured: the least room 0.004 m with the envelope
// (the rounding at rest), -358 m without.
double least_braking_room(const SolveResult& plan, const DockingProblem& problem, double reaction, double deceleration) {
  const ConvexRegion region = ConvexRegion::from_vertices(problem.region, "region");
  const std::vector<Eigen::Vector2d> boundary = VesselModel(problem.vessel).safety_boundary();
  double least = std::numeric_limits<double>::infinity();
  for (int i = 1; i < plan.trajectory.states.rows(); ++i) {
    const Eigen::VectorXd x = plan.trajectory.states.row(i).transpose();
    const double c = std::cos(x(kHeading)), s = std::sin(x(kHeading));
    const Eigen::Vector2d velocity(c * x(kSurge) - s * x(kSway), s * x(kSurge) + c * x(kSway));
    for (int f = 0; f < region.face_count(); ++f) {
      const Eigen::Vector2d normal = region.normals().row(f).transpose();
      double distance = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector2d& p : placed(boundary, x.head<3>())) distance = std::min(distance, region.offsets()(f) - normal.dot(p));
      const double towards = std::max(0.0, normal.dot(velocity));
      least = std::min(least, distance - (reaction * towards + towards * towards / (2.0 * deceleration)));
    }
  }
  return least;
}

TEST(BrakingEnvelope, ThePlanCanStopTowardsEveryFaceWithWhatAFaultLeaves) {
  Scenario s = testing::reference_scenario();
  const double reaction = 14.2, deceleration = 0.15;
  DockingSolver without(s.problem, s.solver);
  const SolveResult free_plan = without.solve(s.initial_state);
  ASSERT_TRUE(free_plan.succeeded()) << free_plan.detail;
  s.problem.transcription.braking_deceleration = deceleration;
  s.problem.transcription.braking_reaction_time = reaction;
  DockingSolver with(s.problem, s.solver);
  const SolveResult plan = with.solve(s.initial_state);
  ASSERT_TRUE(plan.succeeded()) << plan.detail;
  const double room = least_braking_room(plan, s.problem, reaction, deceleration);
  const double free_room = least_braking_room(free_plan, s.problem, reaction, deceleration);
  std::printf("least room to stop: %.3f m with the envelope, %.3f m without; cost %.0f vs %.0f\n", room, free_room,
              plan.objective, free_plan.objective);
  EXPECT_GE(room, 0.0);
  EXPECT_LT(free_room, -3.0);
}

// With a back-off, the stop after a failure may use it (BrakingEnvelope::room): every row then
// holds a . p - b + m + smooth max(B - backoff, 0) <= -backoff, so the plan keeps the exact
// stopping distance from every face (S_b stops inside its region) and, apart, the back-off at
// every node. Before, it kept the stopping distance beyond the back-off, and at a berth by a
// quay's face the last metre became an exponential approach with a time constant near t_r
// (docs/benchmarks.md, session 28: Trondheim in current, 0.49 m from the berth when docked).
// Measured: the least room to stop 0.0045 m (the back-off is used; the old rows kept at least
// 1.5 m), the least clearance at the nodes 24.48 m (the reference's region does not bind it).
TEST(BrakingEnvelope, TheBackOffIsRoomToStopIn) {
  Scenario s = testing::reference_scenario();
  const double reaction = 14.2, deceleration = 0.15, backoff = 1.5;
  s.problem.transcription.braking_deceleration = deceleration;
  s.problem.transcription.braking_reaction_time = reaction;
  s.problem.transcription.spatial_backoff = backoff;
  DockingSolver solver(s.problem, s.solver);
  const SolveResult plan = solver.solve(s.initial_state);
  ASSERT_TRUE(plan.succeeded()) << plan.detail;
  const ConvexRegion region = ConvexRegion::from_vertices(s.problem.region, "region");
  const std::vector<Eigen::Vector2d> boundary = VesselModel(s.problem.vessel).safety_boundary();
  double clearance = std::numeric_limits<double>::infinity();
  for (int n = 1; n < plan.trajectory.states.rows(); ++n)
    for (const Eigen::Vector2d& p : placed(boundary, plan.trajectory.states.row(n).head<3>().transpose()))
      clearance = std::min(clearance, -region.margin(p));
  const double room = least_braking_room(plan, s.problem, reaction, deceleration);
  std::printf("least room to stop %.4f m, least clearance at the nodes %.4f m (back-off %.1f m)\n", room, clearance, backoff);
  EXPECT_GE(room, -1e-6);
  EXPECT_GE(clearance, backoff - 1e-6);
  EXPECT_LT(room, 0.5 * backoff);  // the stop uses the back-off: the old rows kept room >= backoff
}

// The envelope guards against the first failure only. Reference fault run 29 with the envelope
// (session 18's thousand): running astern at 3.3 m/s when azimuth 2 was lost at 56 s, the NLP
// kept the braking distance for a further failure; every closed-loop solve then failed and the
// safe stop let the vessel coast out of its region. From the state at 57 s with the reference
// problem's hard rows, both backends reported Infeasible_Problem_Detected. Once a thruster has failed the plan is what stops the vessel, with what is left: the
// NLP is then the one without the envelope (same optimum).
TEST(BrakingEnvelope, AfterAFaultTheEnvelopeStandsAside) {
  Scenario s = testing::reference_scenario();
  Eigen::VectorXd state(8);
  state << 72.11292978, -18.27473052, 18.32630801520762 * kDegree, -3.155746486, 1.153144585, 0.05720179986,
      123.09784200001366 * kDegree, -30.388014146555033 * kDegree;
  DockingSolver without(s.problem, s.solver);
  ASSERT_TRUE(without.set_thruster_status(1, ThrusterStatus::kLost));
  const SolveResult free_plan = without.solve(state);
  ASSERT_TRUE(free_plan.succeeded()) << free_plan.detail;
  s.problem.transcription.braking_deceleration = 0.15;
  s.problem.transcription.braking_reaction_time = 14.2;
  DockingSolver with(s.problem, s.solver);
  ASSERT_TRUE(with.set_thruster_status(1, ThrusterStatus::kLost));
  const SolveResult plan = with.solve(state);
  ASSERT_TRUE(plan.succeeded()) << plan.detail;  // before: Infeasible_Problem_Detected
  EXPECT_NEAR(plan.objective, free_plan.objective, 1e-6 * free_plan.objective);
  EXPECT_LT((plan.trajectory.states - free_plan.trajectory.states).cwiseAbs().maxCoeff(), 1e-4);
  // Before the fault the envelope acts: the same state's plan differs.
  DockingSolver intact(s.problem, s.solver);
  const SolveResult intact_plan = intact.solve(state);
  DockingSolver intact_without(testing::reference_scenario().problem, s.solver);
  const SolveResult intact_free = intact_without.solve(state);
  std::printf("intact: with the envelope %s %.6g, without %s %.6g; after the fault %.6g and %.6g\n", intact_plan.detail.c_str(),
              intact_plan.objective, intact_free.detail.c_str(), intact_free.objective, plan.objective, free_plan.objective);
  EXPECT_GT(std::abs(intact_plan.objective - intact_free.objective), 1e-3 * intact_free.objective)
      << intact_plan.detail << " " << intact_free.detail;
}

// With the envelope the reference NLP has (at least) two local optima, 0.9 % apart in cost: the
// backends, each from the trivial guess, end in different ones. Each is a KKT point of the other
// backend: started from one backend's solution and multipliers, the other stays there (measured:
// 6.8e-8 and 6.8e-7 relative in cost, Ipopt's path 0.057 m from the Riccati one's).
TEST(BrakingEnvelope, EachBackendsOptimumIsAKktPointOfTheOther) {
  Scenario s = testing::reference_scenario();
  s.problem.transcription.braking_deceleration = 0.15;
  s.problem.transcription.braking_reaction_time = 14.2;
  SolverOptions riccati_options = s.solver, ipopt_options = s.solver;
  riccati_options.backend = SolverBackend::kRiccati;
  ipopt_options.backend = SolverBackend::kIpopt;
  DockingSolver riccati(s.problem, riccati_options), ipopt(s.problem, ipopt_options);
  const SolveResult from_riccati = riccati.solve(s.initial_state), from_ipopt = ipopt.solve(s.initial_state);
  ASSERT_TRUE(from_riccati.succeeded() && from_ipopt.succeeded()) << from_riccati.detail << " " << from_ipopt.detail;
  auto warm = [](const SolveResult& r) {
    InitialGuess guess;
    guess.primal = r.primal;
    guess.constraint_multipliers = r.constraint_multipliers;
    guess.lower_bound_multipliers = r.lower_bound_multipliers;
    guess.upper_bound_multipliers = r.upper_bound_multipliers;
    guess.barrier = 1e-6;
    return guess;
  };
  const SolveResult ipopt_there = ipopt.solve(s.initial_state, warm(from_riccati));
  const SolveResult riccati_there = riccati.solve(s.initial_state, warm(from_ipopt));
  ASSERT_TRUE(ipopt_there.succeeded() && riccati_there.succeeded());
  const double a = std::abs(ipopt_there.objective - from_riccati.objective) / from_riccati.objective;
  const double b = std::abs(riccati_there.objective - from_ipopt.objective) / from_ipopt.objective;
  std::printf("Riccati %.2f, Ipopt %.2f; Ipopt from Riccati's %.2e, Riccati from Ipopt's %.2e relative\n",
              from_riccati.objective, from_ipopt.objective, a, b);
  EXPECT_LT(a, 1e-6);
  EXPECT_LT(b, 1e-5);
  const double moved = (ipopt_there.trajectory.states.leftCols<2>() - from_riccati.trajectory.states.leftCols<2>())
                           .rowwise().norm().maxCoeff();
  const double apart = (from_ipopt.trajectory.states.leftCols<2>() - from_riccati.trajectory.states.leftCols<2>())
                           .rowwise().norm().maxCoeff();
  std::printf("paths: Ipopt from Riccati's moved %.4f m; the two optima %.2f m apart\n", moved, apart);
  EXPECT_LT(moved, 0.5);  // measured: 0.057 m, against 9.2 m between the two optima
}

}  // namespace
}  // namespace dockmpc
