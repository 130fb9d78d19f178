// The KKT sensitivity dU(0)/dx0 against finite differences of re-solved NLPs, and the KKT
// matrix against its definition.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>

#include "dockmpc/scenario.hpp"
#include "dockmpc/solver.hpp"
#include "nlp/scaled_nlp.hpp"
#include "regions/geometry.hpp"
#include "nlp_fixtures.hpp"
#include "sensitivity/kkt_sensitivity.hpp"

namespace dockmpc {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

// Ipopt's solves with the UMFPACK sensitivity, tightly converged: the finite differences below
// divide solution changes by small steps (and warm_start_near sets Ipopt's options).
SolverOptions tight(SolverOptions options) {
  options.backend = SolverBackend::kIpopt;
  options.tolerance = 1e-10;
  options.max_iterations = 3000;
  return options;
}

SolverOptions with_ipopt(SolverOptions options) {
  options.backend = SolverBackend::kIpopt;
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

// The sensitivity at `state` and its central-difference estimate from re-solved NLPs, both
// normalised to order one (rows divided by the variable's scale or the control's limit, columns
// multiplied by the state's scale): the gain dU(0)/dx0, and the whole d(primal)/dx0.
struct GainComparison {
  Eigen::MatrixXd kkt, finite_difference;
  Eigen::MatrixXd primal_kkt, primal_finite_difference;
};

// `setup` (if set) changes the solver before the first solve (e.g. per-node regions).
GainComparison compare_gains(const Scenario& scenario, const Eigen::VectorXd& state,
                             const std::function<void(DockingSolver&)>& setup = {}) {
  GainComparison comparison;
  DockingSolver solver(scenario.problem, tight(scenario.solver));
  if (setup) setup(solver);
  const SolveResult nominal = solver.solve(state);
  EXPECT_EQ(nominal.status, SolveStatus::kSolved);
  Sensitivity sensitivity;
  EXPECT_TRUE(solver.sensitivity(nominal, sensitivity));
  const int nx = solver.state_size(), nu = solver.control_size(), n = solver.size().variables;
  EXPECT_EQ(sensitivity.gain.rows(), nu);
  EXPECT_EQ(sensitivity.gain.cols(), nx);
  EXPECT_EQ(sensitivity.primal_derivative.rows(), n);

  const double state_scale[] = {100.0, 100.0, 1.0, 3.0, 3.0, 0.02, 1.0, 1.0};
  Eigen::VectorXd control_scale(nu);
  const auto& thrusters = scenario.problem.vessel.thrusters;
  control_scale << thrusters[0].max_force, thrusters[1].max_force, thrusters[2].max_force, thrusters[0].max_rate,
      thrusters[1].max_rate;
  warm_start_near(solver);
  Eigen::MatrixXd finite_difference(nu, nx), primal_difference(n, nx);
  for (int j = 0; j < nx; ++j) {
    const double step = 1e-4 * state_scale[j];  // 1 cm, 0.1 mrad, 0.3 mm/s, 2e-6 rad/s, 0.1 mrad
    Eigen::VectorXd plus = state, minus = state;
    plus(j) += step;
    minus(j) -= step;
    const SolveResult up = solver.solve(plus, guess_from(nominal));
    const SolveResult down = solver.solve(minus, guess_from(nominal));
    EXPECT_EQ(up.status, SolveStatus::kSolved) << "state " << j;
    EXPECT_EQ(down.status, SolveStatus::kSolved) << "state " << j;
    // The trajectory's first row holds U(0).
    finite_difference.col(j) = (up.trajectory.controls.row(0) - down.trajectory.controls.row(0)).transpose() / (2 * step);
    primal_difference.col(j) = (up.primal - down.primal) / (2 * step);
  }
  const Eigen::VectorXd columns = Eigen::Map<const Eigen::VectorXd>(state_scale, nx);
  comparison.kkt = control_scale.cwiseInverse().asDiagonal() * sensitivity.gain * columns.asDiagonal();
  comparison.finite_difference = control_scale.cwiseInverse().asDiagonal() * finite_difference * columns.asDiagonal();
  const internal::ScaledNlp scaled(scenario.problem, scenario.solver.scaling);
  const Eigen::Map<const Eigen::VectorXd> rows(scaled.variable_scale().data(), n);
  comparison.primal_kkt = rows.cwiseInverse().asDiagonal() * sensitivity.primal_derivative * columns.asDiagonal();
  comparison.primal_finite_difference = rows.cwiseInverse().asDiagonal() * primal_difference * columns.asDiagonal();
  std::cout << "normalised KKT gain:\n" << comparison.kkt << "\nnormalised finite differences:\n"
            << comparison.finite_difference << "\n";
  return comparison;
}

// The reference docking's state after 60 s (its interval-6 start), where the first control of a
// plan from there is partly saturated: node 24 of Ipopt's plan from the reference start, recorded
// at 44e54ff for the three variants the tests use. Stored, not solved for: where a cold solve ends
// follows rounding (docs/benchmarks.md, "the rounding probe": built with -mavx2 -mfma, three of
// these tests failed from another plan's state), and what the tests check is the sensitivity at a
// state, not where one plan passes.
Eigen::VectorXd state_after_60s(const Scenario& scenario) {
  const Transcription& transcription = scenario.problem.transcription;
  Eigen::VectorXd state(8);
  if (transcription.braking_deceleration > 0.0) {  // the fault envelope of 0.15 m/s^2, with the motion margin
    state << 95.001181981378252, -13.659663334499191, 1.3553669290960477, 0.42168086108689251, 4.5807736757287483,
        0.050108579592222799, 0.2451250108990822, -1.235669081003564;
  } else if (transcription.motion_margin) {
    state << 11.364957821182765, -12.651718923502573, 0.92584807392265844, -0.65125093208745799, 2.2688569723035621,
        0.058114674486428264, -0.92580156238891409, -0.2537163356389221;
  } else {
    state << 11.470960047309369, -12.817686722865169, 0.91651123766108056, -0.60193201137024144, 2.264076180451839,
        0.054849555794338353, -0.65645627619011759, -0.48125393046127724;
  }
  return state;
}

// The gain of the Riccati backend's sensitivity against UMFPACK's at Ipopt's tight solution from
// `state`, relative to UMFPACK's.
double riccati_against_umfpack(const Scenario& scenario, const Eigen::VectorXd& state,
                               const std::function<void(DockingSolver&)>& setup, const char* what) {
  DockingSolver ipopt(scenario.problem, tight(scenario.solver));
  SolverOptions riccati_options = scenario.solver;
  riccati_options.backend = SolverBackend::kRiccati;
  riccati_options.tolerance = 1e-10;
  DockingSolver riccati(scenario.problem, riccati_options);
  if (setup) setup(ipopt), setup(riccati);
  const SolveResult a = ipopt.solve(state);
  EXPECT_EQ(a.status, SolveStatus::kSolved);
  Sensitivity umfpack, recursion;
  EXPECT_TRUE(ipopt.sensitivity(a, umfpack));
  EXPECT_TRUE(riccati.sensitivity(a, recursion));
  const double difference = (umfpack.gain - recursion.gain).norm() / umfpack.gain.norm();
  std::cout << what << ": Riccati vs UMFPACK gain " << difference << "\n";
  return difference;
}

// The reference scenario without the motion margin (Transcription::motion_margin): the tests of
// per-node regions, per-node targets and the correction were recorded at its optima. With the
// margin the plans move, and at the per-node targets' waypoint a spatial row becomes just active
// (measured: gain vs re-solves 1.4e-3 at every step from 1e-5 to 1e-3 of the scales, i.e. a kink at
// the nominal point, not truncation; 2.3e-4 with the waypoint at 140 m, 3.5e-7 at 160 m). The
// margin's own sensitivity: MidManoeuvre, RiccatiGainEqualsUmfpackGain and SoftSpeedLimits below.
Scenario reference_without_motion_margin() {
  Scenario scenario = testing::reference_scenario();
  scenario.problem.transcription.motion_margin = false;
  return scenario;
}

// Rows: f1, f2, f3, omega1, omega2.
TEST(Sensitivity, GainMatchesResolvedFiniteDifferencesMidManoeuvre) {
  const Scenario scenario = testing::reference_scenario();
  const GainComparison c = compare_gains(scenario, state_after_60s(scenario));
  ASSERT_TRUE(c.kkt.allFinite());
  const double size = c.finite_difference.norm();
  const double difference = (c.kkt - c.finite_difference).norm();
  std::cout << "gain: relative difference (Frobenius, normalised): " << difference / size << "\n";
  const double entry_difference = (c.kkt - c.finite_difference).cwiseAbs().maxCoeff() / c.finite_difference.cwiseAbs().maxCoeff();
  std::cout << "gain: largest entry's difference, of the largest entry: " << entry_difference << "\n";
  EXPECT_GT(size, 1e-2);  // the gain is not trivially zero here
  // Measured: 7.0e-6 (2.2e-4 with steps of 1e-3 of the scales, whose truncation error dominates
  // then); entrywise 1.2e-5 of the largest entry.
  EXPECT_LT(difference, 1e-4 * size);
  EXPECT_LT(entry_difference, 1e-4);

  // The whole plan's derivative, every state node and control. Measured: 2.2e-4 (1.1e-2 with
  // steps of 1e-3 of the scales: the plan depends on x0 less linearly than U(0) does).
  const double primal_size = c.primal_finite_difference.norm();
  const double primal_difference = (c.primal_kkt - c.primal_finite_difference).norm();
  std::cout << "d(primal)/dx0: relative difference (Frobenius, normalised): " << primal_difference / primal_size << "\n";
  EXPECT_LT(primal_difference, 2e-3 * primal_size);
}

// From the reference start every first control is at a limit (no thrust from the azimuths,
// full tunnel thrust, full slew rates), so the exact gain is zero; the barrier gain must be too.
TEST(Sensitivity, GainVanishesWhereTheFirstControlIsSaturated) {
  const Scenario scenario = testing::reference_scenario();
  const GainComparison c = compare_gains(scenario, scenario.initial_state);
  std::cout << "saturated: largest gain entry " << c.kkt.cwiseAbs().maxCoeff() << ", by re-solves "
            << c.finite_difference.cwiseAbs().maxCoeff() << "\n";
  // Measured: the re-solves' first control does not move at all (0), the barrier gain's largest
  // entry 1.1e-7 (the barrier's mu/s on the active bounds).
  EXPECT_LT(c.finite_difference.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(c.kkt.cwiseAbs().maxCoeff(), 1e-6);
}

// What the gain is for: the change of the optimal first control over deviations of the size a
// sample's prediction misses by. Re-solved exactly, the new U(0) is compared with the bare plan's
// U(0) (what a fallback without the correction sends) and with U(0) + K dx clipped to the limits
// (the advanced step's command): the correction must remove most of the change.
TEST(Sensitivity, CorrectionPredictsMostOfTheResolvedChangeForOneSampleDeviations) {
  const Scenario scenario = reference_without_motion_margin();
  const Eigen::VectorXd state = state_after_60s(scenario);
  DockingSolver solver(scenario.problem, with_ipopt(scenario.solver));
  const SolveResult nominal = solver.solve(state);
  ASSERT_EQ(nominal.status, SolveStatus::kSolved);
  Sensitivity sensitivity;
  ASSERT_TRUE(solver.sensitivity(nominal, sensitivity));

  const auto& thrusters = scenario.problem.vessel.thrusters;
  Eigen::VectorXd lower(5), upper(5), scale(5);
  lower << thrusters[0].min_force, thrusters[1].min_force, thrusters[2].min_force, -thrusters[0].max_rate,
      -thrusters[1].max_rate;
  upper << thrusters[0].max_force, thrusters[1].max_force, thrusters[2].max_force, thrusters[0].max_rate,
      thrusters[1].max_rate;
  scale = upper;
  // Per component: 0.5 m, 0.5 m, 0.5 deg, 5 cm/s, 5 cm/s, 0.05 deg/s, 1 deg, 1 deg.
  Eigen::VectorXd size(8);
  size << 0.5, 0.5, 0.5 * kDegree, 0.05, 0.05, 0.05 * kDegree, kDegree, kDegree;
  const Eigen::VectorXd u0 = nominal.trajectory.controls.row(0).transpose();
  warm_start_near(solver);
  // Which bounds hold at a first control: L(ower), U(pper) or free, per component.
  auto active_bounds = [&](const Eigen::VectorXd& v) {
    std::string bounds;
    for (int i = 0; i < 5; ++i)
      bounds += v(i) - lower(i) < 1e-4 * scale(i) ? 'L' : upper(i) - v(i) < 1e-4 * scale(i) ? 'U' : '.';
    return bounds;
  };
  double bare_total = 0.0, corrected_total = 0.0, same_set_bare = 0.0, same_set_corrected = 0.0;
  int same_active_set = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const Eigen::VectorXd deviation = size.cwiseProduct(testing::random_multipliers(8, seed));
    const SolveResult moved = solver.solve(state + deviation, guess_from(nominal));
    ASSERT_EQ(moved.status, SolveStatus::kSolved);
    const Eigen::VectorXd exact = moved.trajectory.controls.row(0).transpose();
    const Eigen::VectorXd corrected = (u0 + sensitivity.gain * deviation).cwiseMax(lower).cwiseMin(upper);
    const double bare = (exact - u0).cwiseQuotient(scale).norm();
    const double with_gain = (exact - corrected).cwiseQuotient(scale).norm();
    const bool same = active_bounds(exact) == active_bounds(u0);
    std::cout << "deviation " << seed << ": change of U(0) " << bare << ", left after the correction " << with_gain
              << " (normalised), active bounds " << active_bounds(u0) << " -> " << active_bounds(exact) << "\n";
    bare_total += bare;
    corrected_total += with_gain;
    if (same) {
      ++same_active_set;
      same_set_bare += bare;
      same_set_corrected += with_gain;
    }
  }
  std::cout << "left after the correction, all four: " << corrected_total / bare_total << " of the change\n";
  EXPECT_GT(bare_total, 1e-3);  // the deviations do move the optimum
  // A first-order prediction holds while U(0)'s active set stays; where a bound comes or goes the
  // re-solved control leaves the tangent. Measured: deviations 2 and 3 keep the set and are
  // corrected to 1 % and 2 % of their change; 1 and 4 change it (38 % and 152 % left). (Before the
  // disturbance's (nu, psi) entries joined the Jacobian's pattern, Ipopt's plan after 60 s lay
  // elsewhere: three deviations to under 5 %, one to 78 %, all four to 0.14.)
  EXPECT_GE(same_active_set, 2) << "too few deviations keep the active set to test the prediction";
  EXPECT_LT(same_set_corrected, 0.05 * same_set_bare);
}

// The assembled matrix against its definition, built here densely from the NLP's own
// derivative routines and the barrier terms written out, and d(primal)/dx0 against a dense solve
// of the eight right-hand sides (UMFPACK's LU against Eigen's dense LU).
TEST(KktSensitivity, MatrixAndPrimalDerivativeMatchTheirDefinitionAtARandomPoint) {
  const DockingProblem problem =
      testing::small_reference_problem(SpatialPlacement::kCollocationPointsAndIntervalEnds, 1e5);
  internal::ScaledNlp nlp(problem, Scaling{});
  const internal::NlpLayout& layout = nlp.nlp().layout();
  const int n = nlp.variable_count(), m = nlp.constraint_count();
  Eigen::VectorXd z(n);
  nlp.to_scaled(testing::random_point(nlp.nlp(), 3).data(), z.data());
  // Positive multipliers, as Ipopt's are on g <= g_upper rows at a solution (their sign is
  // irrelevant on the equality rows).
  const Eigen::VectorXd lambda = testing::random_multipliers(m, 4).cwiseAbs();
  const Eigen::VectorXd z_lower = testing::random_multipliers(n, 5).cwiseAbs();
  const Eigen::VectorXd z_upper = testing::random_multipliers(n, 6).cwiseAbs();
  constexpr double relax = 1e-8;
  internal::KktSensitivity kkt(nlp);
  Eigen::MatrixXd primal_derivative = Eigen::MatrixXd::Zero(n, layout.state_size());
  ASSERT_TRUE(kkt.compute(z.data(), lambda.data(), z_lower.data(), z_upper.data(), relax, primal_derivative));

  std::vector<double> xl(n), xu(n), gl(m), gu(m), g(m);
  nlp.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  nlp.set_point(z.data());
  nlp.constraints(g.data());
  std::vector<double> hessian(nlp.hessian_pattern().size()), jacobian(nlp.jacobian_pattern().size());
  ASSERT_TRUE(nlp.hessian_values(1.0, lambda.data(), hessian.data()));
  ASSERT_TRUE(nlp.jacobian_values(jacobian.data()));
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(n + m, n + m);
  for (int e = 0; e < nlp.hessian_pattern().size(); ++e) {
    const int r = nlp.hessian_pattern().rows[e], c = nlp.hessian_pattern().cols[e];
    expected(r, c) += hessian[e];
    if (r != c) expected(c, r) += hessian[e];
  }
  for (int e = 0; e < nlp.jacobian_pattern().size(); ++e) {
    expected(n + nlp.jacobian_pattern().rows[e], nlp.jacobian_pattern().cols[e]) += jacobian[e];
    expected(nlp.jacobian_pattern().cols[e], n + nlp.jacobian_pattern().rows[e]) += jacobian[e];
  }
  int bounded = 0, inequalities = 0;
  for (int i = 0; i < n; ++i) {
    if (std::isfinite(xl[i])) expected(i, i) += z_lower(i) / (std::max(z(i) - xl[i], 0.0) + relax * std::max(1.0, std::abs(xl[i])));
    if (std::isfinite(xu[i])) expected(i, i) += z_upper(i) / (std::max(xu[i] - z(i), 0.0) + relax * std::max(1.0, std::abs(xu[i])));
    bounded += std::isfinite(xl[i]) || std::isfinite(xu[i]);
  }
  for (int i = 0; i < m; ++i) {
    if (gl[i] == gu[i]) continue;
    ++inequalities;
    ASSERT_FALSE(std::isfinite(gl[i]));  // the docking NLP's inequalities are all g <= g_upper
    const double sigma = std::max(lambda(i), 0.0) / (std::max(gu[i] - g[i], 0.0) + relax * std::max(1.0, std::abs(gu[i])));
    expected(n + i, n + i) -= 1.0 / std::max(sigma, 1e-20);
  }
  EXPECT_GT(bounded, 0);
  EXPECT_EQ(inequalities, layout.intervals() * layout.spatial_nodes_per_interval() * 25);
  const Eigen::MatrixXd assembled = Eigen::MatrixXd(kkt.matrix());
  EXPECT_EQ((assembled - assembled.transpose()).cwiseAbs().maxCoeff(), 0.0);
  // Entry by entry, relative: D reaches 1e20 on rows whose multiplier is not positive.
  const Eigen::MatrixXd tolerance = 1e-12 * expected.cwiseAbs().cwiseMax(1.0);
  EXPECT_TRUE(((assembled - expected).cwiseAbs().array() <= tolerance.array()).all());

  Eigen::MatrixXd right_hand_sides = Eigen::MatrixXd::Zero(n + m, layout.state_size());
  for (int j = 0; j < layout.state_size(); ++j)
    right_hand_sides(n + layout.initial_condition() + j, j) = 1.0 / nlp.variable_scale()[layout.initial_state() + j];
  const Eigen::MatrixXd derivative = expected.fullPivLu().solve(right_hand_sides);
  ASSERT_LE((expected * derivative - right_hand_sides).norm(), 1e-10);
  const Eigen::Map<const Eigen::VectorXd> scale(nlp.variable_scale().data(), n);
  const Eigen::MatrixXd expected_derivative = scale.asDiagonal() * derivative.topRows(n);
  EXPECT_LE((primal_derivative - expected_derivative).norm(), 1e-8 * std::max(1.0, expected_derivative.norm()));
}

// The Riccati backend's gain and plan derivative, from its own recursion over the same barrier
// KKT matrix, equal UMFPACK's at the same primal-dual point: Ipopt's solution of the reference
// docking from its state after 60 s, and the Riccati backend's own solution from there.
TEST(Sensitivity, RiccatiGainEqualsUmfpackGain) {
  const Scenario scenario = testing::reference_scenario();
  const Eigen::VectorXd state = state_after_60s(scenario);
  DockingSolver ipopt(scenario.problem, tight(scenario.solver));
  SolverOptions riccati_options = scenario.solver;
  riccati_options.backend = SolverBackend::kRiccati;
  riccati_options.tolerance = 1e-10;
  DockingSolver riccati(scenario.problem, riccati_options);
  const SolveResult from_ipopt = ipopt.solve(state);
  const SolveResult from_riccati = riccati.solve(state);
  ASSERT_EQ(from_ipopt.status, SolveStatus::kSolved);
  ASSERT_EQ(from_riccati.status, SolveStatus::kSolved);
  ASSERT_EQ(from_riccati.backend, SolverBackend::kRiccati);
  const internal::ScaledNlp scaled(scenario.problem, scenario.solver.scaling);
  const int n = ipopt.size().variables, nx = ipopt.state_size();
  const Eigen::Map<const Eigen::VectorXd> rows(scaled.variable_scale().data(), n);
  const Eigen::VectorXd columns = rows.segment(0, nx);  // X(0,0)'s scales
  for (const SolveResult* solution : {&from_ipopt, &from_riccati}) {
    Sensitivity umfpack, recursion;
    ASSERT_TRUE(ipopt.sensitivity(*solution, umfpack));
    ASSERT_TRUE(riccati.sensitivity(*solution, recursion));
    // Normalised as in compare_gains: rows by the variables' scales, columns by the states'.
    const Eigen::MatrixXd a = rows.cwiseInverse().asDiagonal() * umfpack.primal_derivative * columns.asDiagonal();
    const Eigen::MatrixXd b = rows.cwiseInverse().asDiagonal() * recursion.primal_derivative * columns.asDiagonal();
    const Eigen::MatrixXd gain_a = a.middleRows(scaled.nlp().layout().control(0), ipopt.control_size());
    const Eigen::MatrixXd gain_b = b.middleRows(scaled.nlp().layout().control(0), ipopt.control_size());
    EXPECT_GT(gain_a.norm(), 1e-2);
    // Measured: gains 6.0e-12 and 8.3e-12 apart, the plans' derivatives 6.7e-8 and 1.0e-8.
    EXPECT_LT((gain_a - gain_b).norm(), 1e-10 * gain_a.norm()) << "gain, from " << to_string(solution->backend);
    EXPECT_LT((a - b).norm(), 1e-6 * a.norm()) << "d(primal)/dx0, from " << to_string(solution->backend);
    std::cout << "from " << to_string(solution->backend) << ": gain difference " << (gain_a - gain_b).norm() / gain_a.norm()
              << ", plan derivative difference " << (a - b).norm() / a.norm() << "\n";
  }
}

// A corridor's NLP: from 80 s to 150 s the nodes keep S_b in a region of their own, the given
// region cut by a half-plane 2 m inside where the one-region plan passes at 100 s (so these rows
// bind), in an NLP with room for 7 faces per node. The gain against re-solves, both backends'
// solutions from the one-region plan, and the Riccati recursion's gain against UMFPACK's.
struct CorridorLikeCase {
  Scenario scenario;
  Eigen::VectorXd state;
  SolveResult one_region;
  ConvexRegion cut;
};

CorridorLikeCase corridor_like_case() {
  CorridorLikeCase c{reference_without_motion_margin(), {}, {}, {}};
  c.state = state_after_60s(c.scenario);
  DockingSolver solver(c.scenario.problem, tight(c.scenario.solver));
  c.one_region = solver.solve(c.state);
  EXPECT_EQ(c.one_region.status, SolveStatus::kSolved);
  Eigen::VectorXd at(solver.state_size());
  solver.state_at(c.one_region, 100.0, at);
  const ConvexRegion given = ConvexRegion::from_vertices(c.scenario.problem.region);
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& v : given.vertices()) centre += v / given.vertices().size();
  const Eigen::Vector2d normal = (at.head<2>() - centre).normalized();
  c.cut = ConvexRegion::from_vertices(internal::clip(given.vertices(), {normal, normal.dot(at.head<2>()) - 2.0}));
  c.scenario.problem.region_faces = 7;
  return c;
}

void assign_cut_region(DockingSolver& solver, const ConvexRegion& cut) {
  for (int node = 0; node < solver.spatial_node_count(); ++node) {
    const double t = solver.spatial_node_time(node);
    if (t > 80.0 && t <= 150.0) ASSERT_TRUE(solver.set_node_region(node, cut));
  }
}

TEST(Sensitivity, PerNodeRegionsGainMatchesFiniteDifferencesAndBackendsAgree) {
  const CorridorLikeCase c = corridor_like_case();
  ASSERT_GT(c.cut.face_count(), 0);
  auto setup = [&](DockingSolver& solver) { assign_cut_region(solver, c.cut); };
  const GainComparison gains = compare_gains(c.scenario, c.state, setup);
  const double size = gains.finite_difference.norm();
  std::cout << "per-node regions: gain vs re-solves " << (gains.kkt - gains.finite_difference).norm() / size
            << ", plan derivative " << (gains.primal_kkt - gains.primal_finite_difference).norm() / gains.primal_finite_difference.norm() << "\n";
  EXPECT_GT(size, 1e-2);
  // Measured: 4.3e-6 and 6.4e-5.
  EXPECT_LT((gains.kkt - gains.finite_difference).norm(), 5e-5 * size);
  EXPECT_LT((gains.primal_kkt - gains.primal_finite_difference).norm(), 1e-3 * gains.primal_finite_difference.norm());

  DockingSolver ipopt(c.scenario.problem, tight(c.scenario.solver));
  SolverOptions riccati_options = c.scenario.solver;
  riccati_options.backend = SolverBackend::kRiccati;
  riccati_options.tolerance = 1e-10;
  riccati_options.riccati.hand_over_to_ipopt = false;
  DockingSolver riccati(c.scenario.problem, riccati_options);
  setup(ipopt);
  setup(riccati);
  InitialGuess from_one_region;
  from_one_region.primal = c.one_region.primal;
  const SolveResult a = ipopt.solve(c.state, from_one_region), b = riccati.solve(c.state, from_one_region);
  ASSERT_EQ(a.status, SolveStatus::kSolved);
  ASSERT_EQ(b.status, SolveStatus::kSolved);
  ASSERT_EQ(b.backend, SolverBackend::kRiccati);
  // The cut binds: the plan costs more than with the given region everywhere.
  EXPECT_GT(a.objective, c.one_region.objective * (1.0 + 1e-4));
  // Measured: 1.6e-4 apart in cost, 0.28 m and 4 mrad in path: the plan held off the berth by the
  // cut has a flat valley along the cut face, which the two solvers leave at nearby points.
  EXPECT_NEAR(a.objective, b.objective, 1e-3 * std::abs(a.objective));
  // The same path: every state node's pose. (Not every variable: an azimuth's angle while it
  // gives no thrust is free up to the singularity term, and the two backends leave it apart.)
  double worst_position = 0.0, worst_heading = 0.0;
  for (int node = 0; node < a.trajectory.states.rows(); ++node) {
    worst_position = std::max(worst_position, (a.trajectory.states.row(node).head<2>() - b.trajectory.states.row(node).head<2>()).norm());
    worst_heading = std::max(worst_heading, std::abs(a.trajectory.states(node, 2) - b.trajectory.states(node, 2)));
  }
  EXPECT_LT(worst_position, 1.0);
  EXPECT_LT(worst_heading, 0.02);
  Sensitivity umfpack, recursion;
  ASSERT_TRUE(ipopt.sensitivity(a, umfpack));
  ASSERT_TRUE(riccati.sensitivity(a, recursion));
  EXPECT_LT((umfpack.gain - recursion.gain).norm(), 2e-11 * umfpack.gain.norm());  // measured 1.6e-12
  std::cout << "per-node regions: Riccati vs UMFPACK gain " << (umfpack.gain - recursion.gain).norm() / umfpack.gain.norm() << "\n";
  std::cout << "per-node regions: objective " << a.objective << " (one region: " << c.one_region.objective
            << "), backends " << std::abs(a.objective - b.objective) / std::abs(a.objective) << " apart, paths "
            << worst_position << " m and " << worst_heading << " rad\n";
}

// Route guidance: every cost node its own target, along a made-up way in (the start, a waypoint
// 150 m off the straight line, the berth) at 1 m/s, the heading along it. The gain against
// re-solves, and the Riccati recursion's gain against UMFPACK's, at the solution.
TEST(Sensitivity, PerNodeTargetsGainMatchesFiniteDifferencesAndBackendsAgree) {
  const Scenario scenario = reference_without_motion_margin();
  const Eigen::VectorXd state = state_after_60s(scenario);
  const Eigen::Vector2d start = state.head<2>(), berth = scenario.problem.dock_pose.head<2>();
  const Eigen::Vector2d waypoint = 0.5 * (start + berth) + 150.0 * Eigen::Vector2d(1.0, 1.0).normalized();
  auto setup = [&](DockingSolver& solver) {
    for (int node = 0; node < solver.cost_node_count(); ++node) {
      const double walked = 1.0 * solver.cost_node_time(node);
      const double first = (waypoint - start).norm(), second = (berth - waypoint).norm();
      const Eigen::Vector2d from = walked < first ? start : waypoint, to = walked < first ? waypoint : berth;
      const double along = std::min(walked < first ? walked : walked - first, walked < first ? first : second);
      const Eigen::Vector2d p = from + along * (to - from).normalized();
      const Eigen::Vector2d d = to - from;
      ASSERT_TRUE(solver.set_node_target(node, {p.x(), p.y(), std::atan2(d.y(), d.x())}));
    }
  };
  const GainComparison gains = compare_gains(scenario, state, setup);
  const double size = gains.finite_difference.norm();
  EXPECT_GT(size, 1e-2);
  // Measured: 2.4e-6 (gain) and 4.5e-5 (whole plan) relative to re-solves; 10x that asserted.
  EXPECT_LT((gains.kkt - gains.finite_difference).norm(), 2.5e-5 * size);
  EXPECT_LT((gains.primal_kkt - gains.primal_finite_difference).norm(), 4.5e-4 * gains.primal_finite_difference.norm());
  std::cout << "per-node targets: gain vs re-solves " << (gains.kkt - gains.finite_difference).norm() / size
            << ", plan derivative vs re-solves "
            << (gains.primal_kkt - gains.primal_finite_difference).norm() / gains.primal_finite_difference.norm() << "\n";

  // Measured 2.8e-13.
  EXPECT_LT(riccati_against_umfpack(scenario, state, setup, "per-node targets"), 3e-12);
}

// Soft speed limits on the reference docking (1.5 m/s ahead and astern, 0.5 m/s sideways, 2 deg/s,
// below what its plan from 60 s on would use), with a penalty of 1e8 and the motion margin: the speed rows and their slacks in the KKT system of both backends.
TEST(Sensitivity, SoftSpeedLimitsGainMatchesFiniteDifferencesAndBackendsAgree) {
  Scenario scenario = testing::reference_scenario();
  const Eigen::VectorXd state = state_after_60s(scenario);
  scenario.problem.velocity_limit = Eigen::Vector3d(1.5, 0.5, 2.0 * kDegree);
  scenario.problem.transcription.speed_slack_penalty = 1e8;  // exact (tests/speed_limit_test.cpp)
  const GainComparison gains = compare_gains(scenario, state);
  const double size = gains.finite_difference.norm();
  EXPECT_GT(size, 1e-2);
  const double gain_error = (gains.kkt - gains.finite_difference).norm() / size;
  const double plan_error = (gains.primal_kkt - gains.primal_finite_difference).norm() / gains.primal_finite_difference.norm();
  std::cout << "soft speed limits: gain vs re-solves " << gain_error << ", plan derivative vs re-solves " << plan_error << "\n";
  // Measured: 7.3e-6, 3.6e-6 and 4.2e-9 (the penalty's 1e8 conditions the KKT matrix less well
  // than the hard problem's 1e-13); 10x that asserted.
  EXPECT_LT(gain_error, 7.3e-5);
  EXPECT_LT(plan_error, 3.6e-5);
  EXPECT_LT(riccati_against_umfpack(scenario, state, {}, "soft speed limits"), 4.2e-8);
  // The rows bind: the start runs beyond a limit (its excess held by the first nodes' slacks),
  // and from 30 s on the plan keeps every limit (measured: 4.54 and 0.48 of a limit).
  DockingSolver solver(scenario.problem, tight(scenario.solver));
  const SolveResult plan = solver.solve(state);
  double start = 0.0, later = 0.0;
  for (int n = 0; n < plan.trajectory.states.rows(); ++n)
    for (int i = 0; i < 3; ++i) {
      const double ratio = std::abs(plan.trajectory.states(n, kSurge + i)) / scenario.problem.velocity_limit(i);
      (plan.trajectory.time(n) >= 30.0 ? later : start) = std::max(plan.trajectory.time(n) >= 30.0 ? later : start, ratio);
    }
  std::cout << "soft speed limits: " << start << " of a limit before 30 s, " << later << " after\n";
  EXPECT_GT(start, 1.5);
  EXPECT_LT(later, 1.0 + 1e-6);
}

// The fault envelope's braking distance in every spatial row (Transcription::braking_deceleration),
// from the reference approach 60 s in (where the envelope binds: the vessel is fast towards the
// quay): the Riccati recursion's gain against UMFPACK's on the same KKT matrix (measured 1.4e-14).
// Against re-solves the gain does not hold, because there is no derivative to hold to: the plan's
// first control has a kink at that state. One-sided differences in the north position differ by
// 3.1 times the gain's size, the same for steps of 1 cm and 10 cm (an active set that changes
// exactly there); which row changes is not yet identified (docs/benchmarks.md).
TEST(Sensitivity, BrakingEnvelopeGainRiccatiAgreesWithUmfpackAtAKinkedSolution) {
  Scenario scenario = testing::reference_scenario();
  scenario.problem.transcription.braking_deceleration = 0.15;
  scenario.problem.transcription.braking_reaction_time = 14.2;
  const Eigen::VectorXd state = state_after_60s(scenario);
  EXPECT_LT(riccati_against_umfpack(scenario, state, {}, "braking envelope"), 1.4e-13);

  DockingSolver solver(scenario.problem, tight(scenario.solver));
  const SolveResult nominal = solver.solve(state);
  ASSERT_EQ(nominal.status, SolveStatus::kSolved);
  Sensitivity sensitivity;
  ASSERT_TRUE(solver.sensitivity(nominal, sensitivity));
  warm_start_near(solver);
  const Eigen::VectorXd first = nominal.trajectory.controls.row(0).transpose();
  for (const double step : {0.01, 0.1}) {
    Eigen::VectorXd plus = state, minus = state;
    plus(kNorth) += step;
    minus(kNorth) -= step;
    const SolveResult up = solver.solve(plus, guess_from(nominal)), down = solver.solve(minus, guess_from(nominal));
    ASSERT_TRUE(up.succeeded() && down.succeeded());
    const Eigen::VectorXd ahead = (up.trajectory.controls.row(0).transpose() - first) / step;
    const Eigen::VectorXd behind = (first - down.trajectory.controls.row(0).transpose()) / step;
    const double kink = (ahead - behind).norm() / sensitivity.gain.col(kNorth).norm();
    std::cout << "braking envelope: one-sided differences " << kink << " gains apart (step " << step << " m)\n";
    EXPECT_GT(kink, 1.0);  // measured: 3.06 and 3.07
    // The kink is azimuth 2's thrust leaving its lower bound (0 N): on it at this state and a
    // step north (0.069 and 0.017 N, the barrier's distance), off it a step south (2438 N at
    // 1 cm; 244 N at 1 mm, so the switch is within 1 mm of this state). The barrier's tangent
    // at a weakly active bound lies between the two branches' slopes, as it must: no gain can
    // equal both one-sided derivatives.
    constexpr int kAzimuth2Force = 1;
    EXPECT_LT(nominal.trajectory.controls(0, kAzimuth2Force), 1.0);
    EXPECT_LT(up.trajectory.controls(0, kAzimuth2Force), 1.0);
    EXPECT_GT(down.trajectory.controls(0, kAzimuth2Force), 1000.0 * step / 0.01);
    const double gain = sensitivity.gain(kAzimuth2Force, kNorth);
    EXPECT_LT(gain, ahead(kAzimuth2Force));   // measured: -73566 N/m against -5.2
    EXPECT_GT(gain, behind(kAzimuth2Force));  // and -243755 (1 cm)
  }
}

}  // namespace
}  // namespace dockmpc
