// The reference case of PROBLEM.md section 7 solved by Ipopt, with its solution checked by code
// independent of the NLP: hull vertices against half-planes built here from the region's raw
// vertices, bounds against the thruster table, the final node against the dock pose.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "dockmpc/scenario.hpp"
#include "dockmpc/solver.hpp"
#include "nlp_fixtures.hpp"

namespace dockmpc {
namespace {

constexpr double kPi = std::numbers::pi;

// Largest signed distance of p beyond an edge of a convex polygon given in either orientation.
double outside_distance(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  double area = 0.0;
  const int n = static_cast<int>(polygon.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d &a = polygon[i], &b = polygon[(i + 1) % n];
    area += a.x() * b.y() - a.y() * b.x();
  }
  double worst = -1e300;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d &a = polygon[i], &b = polygon[(i + 1) % n];
    Eigen::Vector2d normal(b.y() - a.y(), a.x() - b.x());  // outward for counter-clockwise
    if (area < 0) normal = -normal;
    worst = std::max(worst, normal.normalized().dot(p - a));
  }
  return worst;
}

TEST(ReferenceSolve, SucceedsFromTrivialGuessAndSatisfiesEverythingIndependently) {
  const Scenario scenario = testing::reference_scenario();
  DockingSolver solver(scenario.problem, scenario.solver);
  const SolveResult result = solver.solve(scenario.initial_state);
  ASSERT_EQ(result.status, SolveStatus::kSolved) << result.detail;
  EXPECT_EQ(result.detail, "Solve_Succeeded");
  EXPECT_GT(result.iterations, 0);
  EXPECT_GT(result.objective, 0.0);
  EXPECT_TRUE(std::isfinite(result.objective));

  const Trajectory& t = result.trajectory;
  ASSERT_EQ(t.time.size(), 30 * 4 + 1);
  EXPECT_NEAR(t.time(t.time.size() - 1), 300.0, 1e-9);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(t.states(0, i), scenario.initial_state(i), 1e-8);

  const VesselParameters& vessel = scenario.problem.vessel;
  double worst = -1e300;
  for (int row = 1; row < t.time.size(); ++row) {
    const double psi = t.states(row, 2);
    const Eigen::Matrix2d rotation{{std::cos(psi), -std::sin(psi)}, {std::sin(psi), std::cos(psi)}};
    for (const Eigen::Vector2d& vertex : vessel.hull) {
      const Eigen::Vector2d p = rotation * (1.1 * vertex) + t.states.row(row).head<2>().transpose();
      worst = std::max(worst, outside_distance(scenario.problem.region, p));
    }
  }
  EXPECT_LE(worst, 1e-6) << "a hull vertex leaves the region by " << worst << " m";

  const double weight = 6000e3 * 9.8;
  for (int row = 0; row < t.time.size(); ++row) {
    const double tolerance = 1e-6;
    EXPECT_GE(t.controls(row, 0), -tolerance * weight);
    EXPECT_LE(t.controls(row, 0), weight / 30.0 * (1 + tolerance));
    EXPECT_GE(t.controls(row, 1), -tolerance * weight);
    EXPECT_LE(t.controls(row, 1), weight / 30.0 * (1 + tolerance));
    EXPECT_LE(std::abs(t.controls(row, 2)), weight / 60.0 * (1 + tolerance));
    for (int a = 0; a < 2; ++a) {
      EXPECT_LE(std::abs(t.controls(row, 3 + a)), 2 * kPi / 30.0 + 1e-8);
      EXPECT_LE(std::abs(t.states(row, 6 + a)), 170.0 * kPi / 180.0 + 1e-8);
    }
  }
  const Eigen::RowVectorXd final_state = t.states.bottomRows(1);
  EXPECT_LT(std::hypot(final_state(0), final_state(1)), 1.0);
  EXPECT_LT(std::abs(final_state(2) - kPi / 2) * 180.0 / kPi, 1.0);
}

// Runs Ipopt's derivative checker from a point with thrust and motion (so that every term is
// exercised) and returns what it wrote.
std::string ipopt_derivative_check(const DockingProblem& problem, const SolverOptions& base, const Eigen::VectorXd& x0,
                                   const std::string& level) {
  const std::string log =
      (std::filesystem::temp_directory_path() / ("dockmpc_derivative_test_" + level + ".txt")).string();
  std::filesystem::remove(log);
  SolverOptions options = base;
  options.backend = SolverBackend::kIpopt;
  options.max_iterations = 0;
  options.ipopt_string_options["derivative_test"] = level;
  options.ipopt_string_options["output_file"] = log;
  options.ipopt_integer_options["file_print_level"] = 5;
  options.ipopt_numeric_options["point_perturbation_radius"] = 0.5;
  DockingSolver solver(problem, options);
  Eigen::VectorXd guess = solver.trivial_guess(x0);
  for (int i = 0; i < guess.size(); ++i) guess(i) += (i % 7 == 0 ? 0.3 : 0.1) * (1 + (i % 5));
  InitialGuess start;
  start.primal = guess;
  solver.solve(x0, start);
  std::ifstream file(log);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

// Ipopt 3.11's first-order checker perturbs every variable and compares whole rows: O(n m), 26 s
// at N = 30 (the longest test of the suite). It runs at N = 10 intervals of the same length,
// which has every kind of row and block; the full-size Jacobian is compared with finite
// differences and autodiff in nlp_derivatives_test.
TEST(ReferenceSolve, IpoptDerivativeCheckerFindsNoFirstOrderError) {
  const Scenario scenario = testing::reference_scenario();
  DockingProblem problem = scenario.problem;
  problem.transcription.intervals = 10;
  problem.transcription.horizon = 100.0;
  const std::string log = ipopt_derivative_check(problem, scenario.solver, scenario.initial_state, "first-order");
  EXPECT_NE(log.find("Starting derivative checker for first derivatives"), std::string::npos);
  EXPECT_NE(log.find("No errors detected by derivative checker."), std::string::npos) << log.substr(0, 4000);
}

// Ipopt 3.11's second-order checker tests every constraint's Hessian separately, O(n m nnz):
// about 2 minutes at N = 12 and hours at N = 30. It runs on the reference case's vessel,
// region, weights and degree with N = 4 intervals of the same length; the full-size Hessian is
// compared with finite differences in nlp_derivatives_test.
TEST(ReferenceSolve, IpoptDerivativeCheckerFindsNoSecondOrderError) {
  const Scenario scenario = testing::reference_scenario();
  DockingProblem problem = scenario.problem;
  problem.transcription.intervals = 4;
  problem.transcription.horizon = 40.0;
  const std::string log = ipopt_derivative_check(problem, scenario.solver, scenario.initial_state, "second-order");
  EXPECT_NE(log.find("Starting derivative checker for second derivatives"), std::string::npos);
  EXPECT_NE(log.find("No errors detected by derivative checker."), std::string::npos) << log.substr(0, 4000);
}

TEST(ReferenceSolve, RejectsBadInitialStateWithStatus) {
  const Scenario scenario = testing::reference_scenario();
  DockingSolver solver(scenario.problem, scenario.solver);
  Eigen::VectorXd bad = scenario.initial_state;
  bad(3) = std::nan("");
  for (const Eigen::VectorXd& state : {bad, Eigen::VectorXd(Eigen::VectorXd::Zero(3))}) {
    const SolveResult result = solver.solve(state);
    EXPECT_EQ(result.status, SolveStatus::kInvalidInput);
    EXPECT_EQ(result.detail, "Invalid_Initial_State");
  }
}

// The start in Ipopt's terms (InitialGuess::barrier): with no iteration allowed, the barrier
// Ipopt ends at is the one it started from (in the monotone update: the adaptive one picks its
// own at the start, and mu_init is Ipopt's for the monotone mode only). A cold start keeps the user's mu_init, a warm one
// starts at its barrier for that solve only, and set_ipopt_option changes the cold start's.
TEST(IpoptBackend, StartsWhereTheGuessSaysAndColdWhereTheUserSays) {
  Scenario scenario = testing::reference_scenario();
  scenario.solver.backend = SolverBackend::kIpopt;
  scenario.solver.ipopt_numeric_options["mu_init"] = 0.05;
  scenario.solver.ipopt_string_options["mu_strategy"] = "monotone";
  DockingSolver solver(scenario.problem, scenario.solver);
  solver.set_limits(0, 60.0);
  InitialGuess cold;
  cold.primal = solver.trivial_guess(scenario.initial_state);
  EXPECT_EQ(solver.solve(scenario.initial_state, cold).barrier, 0.05);
  InitialGuess warm = cold;
  warm.barrier = 1e-4;
  const SolveResult from_warm = solver.solve(scenario.initial_state, warm);
  EXPECT_EQ(from_warm.status, SolveStatus::kMaximumIterations) << from_warm.detail;
  EXPECT_EQ(from_warm.barrier, 1e-4);
  EXPECT_EQ(solver.solve(scenario.initial_state, cold).barrier, 0.05);
  solver.set_ipopt_option("mu_init", 0.02);
  EXPECT_EQ(solver.solve(scenario.initial_state, cold).barrier, 0.02);
  EXPECT_EQ(solver.solve(scenario.initial_state, warm).barrier, 1e-4);
}

// Ipopt is built only where it can run: a Riccati solver with no hand-over never reads the Ipopt
// options (an unknown one is no error there, and set_ipopt_option says there is no Ipopt), while
// the hand-over target and the Ipopt backend refuse an option Ipopt refuses, by its JSON path.
TEST(IpoptBackend, IsBuiltOnlyWhereItRunsAndRefusesAnUnknownOptionByName) {
  Scenario scenario = testing::reference_scenario();
  scenario.solver.ipopt_string_options["no_such_option"] = "yes";
  scenario.solver.riccati.hand_over_to_ipopt = false;
  DockingSolver alone(scenario.problem, scenario.solver);
  EXPECT_FALSE(alone.set_ipopt_option("mu_init", 0.02));
  EXPECT_EQ(alone.backend(), SolverBackend::kRiccati);
  for (const SolverBackend backend : {SolverBackend::kRiccati, SolverBackend::kIpopt}) {
    SolverOptions options = scenario.solver;
    options.backend = backend;
    options.riccati.hand_over_to_ipopt = true;
    try {
      DockingSolver refused(scenario.problem, options);
      ADD_FAILURE() << "no error for an unknown Ipopt option, backend " << to_string(backend);
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("solver.ipopt.no_such_option"), std::string::npos) << error.what();
      EXPECT_NE(std::string(error.what()).find("\"yes\""), std::string::npos) << error.what();
    }
  }
  SolverOptions options = scenario.solver;
  options.ipopt_string_options.clear();
  options.riccati.hand_over_to_ipopt = true;
  DockingSolver with_ipopt(scenario.problem, options);
  EXPECT_TRUE(with_ipopt.set_ipopt_option("mu_init", 0.02));
  EXPECT_FALSE(with_ipopt.set_ipopt_option("mu_init", -1.0));  // Ipopt's range is mu_init > 0
  EXPECT_FALSE(with_ipopt.set_ipopt_option("no_such_option", 1));
}

// The solution by name: X(k, j) and U(k) where the documented variable order puts them
// (docs/formulation.md: [X(k,0) .. X(k,d), U(k)] per interval, then X(N,0)), the trajectory's
// rows the same values, and an index outside the grid or a vector of another size refused.
TEST(SolutionView, ReadsStatesAndControlsByNameAndRefusesAnIndexOutside) {
  const Scenario scenario = testing::reference_scenario();
  DockingSolver solver(scenario.problem, scenario.solver);
  const SolveResult result = solver.solve(scenario.initial_state);
  ASSERT_TRUE(result.succeeded()) << result.detail;
  const SolutionView view = solver.view(result.primal);
  const int intervals = scenario.problem.transcription.intervals, degree = scenario.problem.transcription.degree;
  ASSERT_EQ(view.intervals(), intervals);
  ASSERT_EQ(view.degree(), degree);
  const int nx = solver.state_size(), nu = solver.control_size(), stride = (degree + 1) * nx + nu;
  int row = 0;
  for (int k = 0; k < intervals; ++k) {
    for (int j = 0; j <= degree; ++j, ++row) {
      EXPECT_EQ(view.state(k, j), result.primal.segment(k * stride + j * nx, nx)) << k << ", " << j;
      EXPECT_EQ(view.state(k, j), result.trajectory.states.row(row).transpose()) << k << ", " << j;
    }
    EXPECT_EQ(view.control(k), result.primal.segment(k * stride + (degree + 1) * nx, nu)) << k;
  }
  EXPECT_EQ(view.final_state(), result.primal.segment(intervals * stride, nx));
  EXPECT_EQ(view.final_state(), result.trajectory.states.bottomRows(1).transpose());
  EXPECT_THROW(view.state(intervals, 1), std::out_of_range);
  EXPECT_THROW(view.state(0, degree + 1), std::out_of_range);
  EXPECT_THROW(view.state(-1, 0), std::out_of_range);
  EXPECT_THROW(view.control(intervals), std::out_of_range);
  EXPECT_THROW(view.control(-1), std::out_of_range);
  try {
    view.state(0, degree + 1);
  } catch (const std::out_of_range& error) {
    EXPECT_NE(std::string(error.what()).find("state(0, " + std::to_string(degree + 1) + ")"), std::string::npos) << error.what();
  }
  EXPECT_THROW(solver.view(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

}  // namespace
}  // namespace dockmpc
