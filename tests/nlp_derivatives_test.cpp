// The whole NLP's gradient, constraint Jacobian and Lagrangian Hessian against autodiff of the
// same templated objective and constraints and against central finite differences, plus the
// sparsity patterns and the variable/constraint layout.
#include <gtest/gtest.h>

#include <numbers>
#include <set>
#include <string>

#include "derivative_check.hpp"
#include "nlp/docking_nlp.hpp"
#include "nlp/scaled_nlp.hpp"
#include "nlp_fixtures.hpp"

namespace dockmpc {
namespace {

using namespace dockmpc::testing;
using internal::DockingNlp;
using internal::kAbsentFaceOffset;
using internal::NlpLayout;
using internal::Node;
using internal::SparsityPattern;

constexpr double kPi = std::numbers::pi;

struct Derivatives {
  Eigen::VectorXd gradient;
  Eigen::MatrixXd jacobian, hessian;  // hessian: full symmetric, rebuilt from the lower triangle
  SparsityPattern jacobian_pattern, hessian_pattern;
};

Derivatives analytic(const DockingNlp& nlp, const Eigen::VectorXd& z, double sigma, const Eigen::VectorXd& lambda) {
  const int n = nlp.layout().variable_count(), m = nlp.layout().constraint_count();
  Derivatives d;
  d.gradient.resize(n);
  nlp.objective_gradient(z.data(), d.gradient.data());
  d.jacobian = dense_from_fill(m, n, [&](auto& sink) { nlp.jacobian(z.data(), sink); }, &d.jacobian_pattern);
  const Eigen::MatrixXd lower =
      dense_from_fill(n, n, [&](auto& sink) { nlp.hessian(z.data(), sigma, lambda.data(), sink); }, &d.hessian_pattern);
  d.hessian = lower + lower.transpose();
  d.hessian.diagonal() = lower.diagonal();
  return d;
}

// Autodiff of the templated objective and constraints themselves.
Eigen::MatrixXd autodiff_gradient(const DockingNlp& nlp, const Eigen::VectorXd& z) {
  return autodiff_jacobian([&](const ADVector& w) { return ADVector::Constant(1, nlp.objective(w.data())); }, z);
}
Eigen::MatrixXd autodiff_constraint_jacobian(const DockingNlp& nlp, const Eigen::VectorXd& z) {
  return autodiff_jacobian(
      [&](const ADVector& w) {
        ADVector g(nlp.layout().constraint_count());
        nlp.constraints(w.data(), g.data());
        return g;
      },
      z);
}

Eigen::VectorXd constraint_values(const DockingNlp& nlp, const Eigen::VectorXd& z) {
  Eigen::VectorXd g(nlp.layout().constraint_count());
  nlp.constraints(z.data(), g.data());
  return g;
}

// sigma grad J + J_g^T lambda from the analytic first derivatives (sparse, so that finite
// differences over the full reference NLP stay cheap).
Eigen::VectorXd lagrangian_gradient(const DockingNlp& nlp, const Eigen::VectorXd& z, double sigma,
                                    const Eigen::VectorXd& lambda) {
  Eigen::VectorXd gradient(nlp.layout().variable_count());
  nlp.objective_gradient(z.data(), gradient.data());
  gradient *= sigma;
  auto accumulate = [&](int row, int col, double value) { gradient(col) += value * lambda(row); };
  nlp.jacobian(z.data(), accumulate);
  return gradient;
}

void expect_pattern_covers(const SparsityPattern& pattern, const Eigen::MatrixXd& reference, bool lower_only,
                           const std::string& what) {
  std::set<std::pair<int, int>> declared;
  for (int i = 0; i < pattern.size(); ++i) {
    EXPECT_TRUE(declared.emplace(pattern.rows[i], pattern.cols[i]).second)
        << what << ": duplicate entry (" << pattern.rows[i] << ", " << pattern.cols[i] << ")";
    if (lower_only) EXPECT_GE(pattern.rows[i], pattern.cols[i]) << what << ": entry above the diagonal";
  }
  int outside = 0;
  for (int r = 0; r < reference.rows(); ++r)
    for (int c = 0; c < (lower_only ? r + 1 : reference.cols()); ++c)
      if (reference(r, c) != 0.0 && !declared.count({r, c}))
        if (++outside <= 5) ADD_FAILURE() << what << ": nonzero (" << r << ", " << c << ") = " << reference(r, c) << " outside the pattern";
  EXPECT_EQ(outside, 0) << what;
}

struct Case {
  const char* name;
  SpatialPlacement placement;
  double heading, angle;
  double slack_penalty = 0.0;
  double berth_weight = 0.0, berth_radius = 1.0;
  Eigen::Vector3d disturbance = Eigen::Vector3d::Zero();
  int lost_thruster = -1;  // reported lost: out of the singularity term, force bounds [0, 0]
  bool per_node_regions = false;  // every spatial node its own region, of 3 to 7 faces, room for 7
  bool per_node_targets = false;  // every cost node its own pose target (a route's), see node_target
  bool motion_margin = true;      // Transcription::motion_margin
  double first_interval = NAN;    // [s] the grid's first interval (a fixed-grid warm start's); NAN: T / N
  double speed_penalty = -1.0;    // >= 0: speed limits (3 m/s, 0.5 astern, 1 m/s sway, 3 deg/s), soft when > 0
  bool braking = false;           // the fault envelope (Transcription::braking_deceleration 0.15, 14.2 s)
  bool path_margin = false;       // Transcription::path_margin (replaces the motion margin)
  int degree = 0;                 // > 0: the collocation degree (else the small problem's)
  double backoff = 0.0;           // Transcription::spatial_backoff [m] (the envelope's room)
};

// Cost node n's target: a point of a made-up route, its heading beyond +-pi for the later nodes.
Eigen::Vector3d node_target(int n) { return {150.0 + 20.0 * n, -60.0 + 7.0 * n * n, -2.5 + 0.9 * n}; }

// Node n's region: a regular polygon of 3 + n % 5 faces around a centre and at an angle of its own.
ConvexRegion node_region(int n) {
  std::vector<Eigen::Vector2d> vertices;
  const int faces = 3 + n % 5;
  for (int i = 0; i < faces; ++i) {
    const double angle = 0.3 * n + 2.0 * kPi * i / faces;
    vertices.emplace_back(100.0 + 10.0 * n + 500.0 * std::cos(angle), -50.0 + 500.0 * std::sin(angle));
  }
  return ConvexRegion::from_vertices(vertices);
}

class SmallNlpDerivatives : public ::testing::TestWithParam<Case> {};

TEST_P(SmallNlpDerivatives, MatchAutodiffFiniteDifferencesAndPattern) {
  const Case c = GetParam();
  DockingProblem problem = small_reference_problem(c.placement, c.slack_penalty);
  problem.weights.berth_weight = c.berth_weight;
  problem.weights.berth_radius = c.berth_radius;
  if (c.per_node_regions) problem.region_faces = 7;
  problem.transcription.motion_margin = c.motion_margin;
  problem.transcription.path_margin = c.path_margin;
  if (c.degree > 0) problem.transcription.degree = c.degree;
  problem.transcription.spatial_backoff = c.backoff;
  if (c.braking) {
    problem.transcription.braking_deceleration = 0.15;
    problem.transcription.braking_reaction_time = 14.2;
  }
  if (c.speed_penalty >= 0.0) {
    problem.velocity_limit = Eigen::Vector3d(3.0, 1.0, 3.0 * kPi / 180.0);
    problem.astern_limit = 0.5;
    problem.transcription.speed_slack_penalty = c.speed_penalty;
  }
  DockingNlp nlp(problem);
  if (c.speed_penalty > 0.0) ASSERT_EQ(nlp.layout().speed_count(), 3);
  if (!std::isnan(c.first_interval)) nlp.set_first_interval(c.first_interval);
  if (c.per_node_regions) {
    ASSERT_FALSE(nlp.set_node_region(0, ConvexRegion::from_vertices({{0, 0}, {1, 0}, {2, 1}, {2, 2}, {1, 3}, {0, 3}, {-1, 2}, {-1, 1}})))
        << "a region of 8 faces where there is room for 7";
    for (int node = 0; node < nlp.spatial_node_count(); ++node) ASSERT_TRUE(nlp.set_node_region(node, node_region(node)));
  }
  if (c.per_node_targets)
    for (int node = 0; node < nlp.cost_node_count(); ++node) ASSERT_TRUE(nlp.set_node_target(node, node_target(node)));
  nlp.set_disturbance(c.disturbance);
  if (c.lost_thruster >= 0) nlp.set_thruster_status(c.lost_thruster, ThrusterStatus::kLost);
  const int n = nlp.layout().variable_count(), m = nlp.layout().constraint_count();
  for (unsigned seed : {1u, 2u}) {
    const Eigen::VectorXd z = random_point(nlp, seed, c.heading, c.angle);
    const Eigen::VectorXd lambda = random_multipliers(m, seed + 10);
    const double sigma = 0.7;
    const Derivatives d = analytic(nlp, z, sigma, lambda);

    // Autodiff of the same templated objective, constraints and Lagrangian.
    const Eigen::MatrixXd ad_gradient = autodiff_gradient(nlp, z);
    expect_matrix_near(d.gradient.transpose(), ad_gradient, 1e-12, 1e-12, std::string(c.name) + " gradient vs autodiff");
    if (c.lost_thruster >= 0) {
      // Only the singularity term depends on the azimuth angles; without a working triple it is constant.
      for (int k = 0; k < nlp.layout().intervals(); ++k)
        for (int j = 0; j <= nlp.layout().degree(); ++j)
          for (int a = 0; a < nlp.model().azimuth_count(); ++a)
            EXPECT_EQ(d.gradient(nlp.layout().state(k, j) + kFirstAngle + a), 0.0) << "interval " << k << " node " << j;
    }
    const Eigen::MatrixXd ad_jacobian = autodiff_constraint_jacobian(nlp, z);
    expect_matrix_near(d.jacobian, ad_jacobian, 1e-12, 1e-12, std::string(c.name) + " Jacobian vs autodiff");
    const Eigen::MatrixXd ad_hessian = autodiff_hessian(
        [&](const AD2Vector& w) {
          AD2Vector g(m);
          nlp.constraints(w.data(), g.data());
          AD2 lagrangian = sigma * nlp.objective(w.data());
          for (int i = 0; i < m; ++i) lagrangian += lambda(i) * g(i);
          return lagrangian;
        },
        z);
    expect_matrix_near(d.hessian, ad_hessian, 1e-10, 1e-10, std::string(c.name) + " Hessian vs autodiff");

    // Central finite differences.
    const Eigen::MatrixXd fd_gradient = finite_difference_jacobian(
        [&](const Eigen::VectorXd& w) { return Eigen::VectorXd::Constant(1, nlp.objective(w.data())); }, z);
    expect_matrix_near(d.gradient.transpose(), fd_gradient, 1e-4, 1e-6, std::string(c.name) + " gradient vs FD");
    const Eigen::MatrixXd fd_jacobian =
        finite_difference_jacobian([&](const Eigen::VectorXd& w) { return constraint_values(nlp, w); }, z);
    expect_matrix_near(d.jacobian, fd_jacobian, 1e-6, 1e-6, std::string(c.name) + " Jacobian vs FD");
    const Eigen::MatrixXd fd_hessian = finite_difference_jacobian(
        [&](const Eigen::VectorXd& w) { return lagrangian_gradient(nlp, w, sigma, lambda); }, z);
    expect_matrix_near(d.hessian, fd_hessian, 1e-6, 1e-5, std::string(c.name) + " Hessian vs FD");

    // Every nonzero that autodiff or finite differences find lies in the declared pattern.
    expect_pattern_covers(d.jacobian_pattern, ad_jacobian, false, "Jacobian pattern (autodiff)");
    expect_pattern_covers(d.jacobian_pattern, fd_jacobian, false, "Jacobian pattern (FD)");
    expect_pattern_covers(d.hessian_pattern, ad_hessian, true, "Hessian pattern (autodiff)");
    expect_pattern_covers(d.hessian_pattern, fd_hessian, true, "Hessian pattern (FD)");
    ASSERT_EQ(d.jacobian.rows(), m);
    ASSERT_EQ(d.hessian.rows(), n);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Points, SmallNlpDerivatives,
    ::testing::Values(Case{"random", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN},
                      Case{"interval_ends", SpatialPlacement::kIntervalEnds, NAN, NAN},
                      Case{"heading_pi", SpatialPlacement::kCollocationPointsAndIntervalEnds, kPi, NAN},
                      Case{"heading_minus_pi", SpatialPlacement::kCollocationPointsAndIntervalEnds, -kPi, NAN},
                      Case{"angles_at_limit", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN,
                           170.0 * kPi / 180.0 - 1e-6},
                      Case{"near_singular_thrusters", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, kPi / 2},
                      Case{"soft_spatial", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 1e4},
                      Case{"soft_spatial_interval_ends", SpatialPlacement::kIntervalEnds, NAN, NAN, 1e4},
                      // The random points lie 0-450 m from the berth: a radius of 150 m puts them in
                      // the pull's quadratic, bending and linear parts alike.
                      Case{"berth_pull", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 0.0, 1.0, 150.0},
                      // A force bias of the size of a 0.3 m/s current's, on the soft problem.
                      Case{"disturbance", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 1e4, 0.0, 1.0,
                           Eigen::Vector3d(6e4, -8e4, 2.5e6)},
                      // Azimuth 2 lost: its triple leaves the singularity term (then constant rho / eps).
                      Case{"lost_thruster", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 0.0, 0.0, 1.0,
                           Eigen::Vector3d::Zero(), 1},
                      // A corridor's NLP: per-node regions with absent faces, hard and soft.
                      Case{"per_node_regions", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 0.0, 0.0, 1.0,
                           Eigen::Vector3d::Zero(), -1, true},
                      Case{"per_node_regions_soft", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 1e4, 0.0,
                           1.0, Eigen::Vector3d::Zero(), -1, true},
                      // Route guidance: every cost node its own target, with the berth pull (to the berth) on.
                      Case{"per_node_targets", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 1e4, 1.0,
                           150.0, Eigen::Vector3d::Zero(), -1, true, true},
                      // The rows at the nodes only (no motion margin), and the motion margin on a
                      // grid whose first interval a fixed-grid warm start has shortened.
                      Case{"no_motion_margin", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 1e4, 0.0, 1.0,
                           Eigen::Vector3d::Zero(), -1, false, false, false},
                      Case{"motion_margin_short_first_interval", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN,
                           NAN, 1e4, 0.0, 1.0, Eigen::Vector3d::Zero(), -1, true, false, true, 0.37},
                      Case{"motion_margin_interval_ends_short_first", SpatialPlacement::kIntervalEnds, NAN, NAN, 0.0, 0.0,
                           1.0, Eigen::Vector3d::Zero(), -1, false, false, true, 0.37},
                      // Speed limits, as hard bounds and as soft rows with their slacks (a small
                      // penalty: 1e6 x the slacks would swamp the objective's central differences).
                      Case{"hard_speed_limits", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 1e4, 0.0, 1.0,
                           Eigen::Vector3d::Zero(), -1, false, false, true, NAN, 0.0},
                      Case{"soft_speed_limits", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 1e4, 0.0, 1.0,
                           Eigen::Vector3d::Zero(), -1, false, false, true, 0.37, 50.0},
                      Case{"soft_speed_limits_interval_ends", SpatialPlacement::kIntervalEnds, NAN, NAN, 0.0, 0.0, 1.0,
                           Eigen::Vector3d::Zero(), -1, true, false, true, NAN, 50.0},
                      // The fault envelope's braking distance: with the motion margin, soft rows and
                      // per-node regions with absent faces; and alone, hard, at the interval ends.
                      Case{"braking_envelope", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 1e4, 0.0, 1.0,
                           Eigen::Vector3d::Zero(), -1, true, false, true, 0.37, -1.0, true},
                      Case{"braking_envelope_alone_interval_ends", SpatialPlacement::kIntervalEnds, NAN, NAN, 0.0, 0.0, 1.0,
                           Eigen::Vector3d::Zero(), -1, false, false, false, NAN, -1.0, true},
                      // After a fault the envelope stands aside: its pattern stays, its terms are zero.
                      Case{"braking_envelope_after_a_fault", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN,
                           1e4, 0.0, 1.0, Eigen::Vector3d::Zero(), 1, true, false, true, 0.37, -1.0, true},
                      // The path margin (every pose of an interval in its collocation points' rows,
                      // one pose block per interval): hard; with soft rows, per-node regions with
                      // absent faces, the envelope and a short first interval; at degrees 2 and 5 (at
                      // degree 1 autodiff agrees too, but the 5 s one-sided gaps' curvature makes the
                      // central differences' truncation 1e-4 of the entries).
                      Case{"path_margin", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 0.0, 0.0, 1.0,
                           Eigen::Vector3d::Zero(), -1, false, false, true, NAN, -1.0, false, true},
                      Case{"path_margin_soft_regions_envelope", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN,
                           1e4, 0.0, 1.0, Eigen::Vector3d::Zero(), -1, true, false, true, 0.37, -1.0, true, true},
                      // The envelope with room: a back-off of 10 m, within the random points' braking
                      // distances (0.14 m at rest to tens of metres), so both sides of its smooth max.
                      Case{"braking_envelope_with_room", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN,
                           1e4, 0.0, 1.0, Eigen::Vector3d::Zero(), -1, true, false, true, 0.37, -1.0, true, true, 0,
                           10.0},
                      Case{"path_margin_degree_2", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 1e4, 0.0,
                           1.0, Eigen::Vector3d::Zero(), -1, false, false, true, NAN, -1.0, false, true, 2},
                      Case{"path_margin_degree_5", SpatialPlacement::kCollocationPointsAndIntervalEnds, NAN, NAN, 0.0, 0.0,
                           1.0, Eigen::Vector3d::Zero(), -1, false, false, true, NAN, -1.0, false, true, 5}),
    [](const auto& info) { return std::string(info.param.name); });

// The pose term of each cost node is drawn to that node's own target: the objective's gradient
// in a node's pose is 2 h B_j Q_pose (eta - eta_r) plus the other terms' (which do not depend on
// the target), so moving one node's target changes that node's gradient alone, by exactly
// -2 h B_j Q_pose times the move. set_dock_pose gives every node the dock pose again.
TEST(PerNodeTargets, EachNodeIsDrawnToItsOwnTarget) {
  DockingProblem problem = small_reference_problem(SpatialPlacement::kCollocationPointsAndIntervalEnds);
  DockingNlp nlp(problem);
  const NlpLayout& layout = nlp.layout();
  ASSERT_EQ(nlp.cost_node_count(), layout.intervals() * layout.degree());
  EXPECT_FALSE(nlp.set_node_target(-1, Eigen::Vector3d::Zero()));
  EXPECT_FALSE(nlp.set_node_target(nlp.cost_node_count(), Eigen::Vector3d::Zero()));
  EXPECT_FALSE(nlp.set_node_target(0, Eigen::Vector3d(0.0, NAN, 0.0)));
  const Eigen::VectorXd z = random_point(nlp, 3);
  Eigen::VectorXd before(layout.variable_count()), after(layout.variable_count());
  nlp.objective_gradient(z.data(), before.data());
  const Eigen::Vector3d move(3.0, -4.0, 0.5);
  const int moved = 4;
  const Node at = layout.cost_node_at(moved);
  ASSERT_TRUE(nlp.set_node_target(moved, nlp.node_target(at.interval, at.point) + move));
  nlp.set_initial_state(nlp.initial_state());  // keeps the nodes' own targets
  nlp.objective_gradient(z.data(), after.data());
  const double weight = nlp.grid().length(at.interval) * nlp.scheme().quadrature(at.point);
  for (int i = 0; i < layout.variable_count(); ++i) {
    const int offset = i - layout.state(at.interval, at.point);
    const double expected = offset >= 0 && offset < 3 ? -2.0 * weight * problem.weights.pose(offset) * move(offset) : 0.0;
    EXPECT_NEAR(after(i) - before(i), expected, 1e-9 * std::max(1.0, std::abs(expected))) << "variable " << i;
  }
  EXPECT_NEAR(nlp.cost_node_time(moved, nlp.grid()),
              nlp.grid().start(at.interval) + nlp.scheme().point(at.point) * nlp.grid().length(at.interval), 1e-12);
  nlp.set_dock_pose(problem.dock_pose);
  for (int node = 0; node < nlp.cost_node_count(); ++node) {
    const Node n = layout.cost_node_at(node);
    EXPECT_EQ(nlp.node_target(n.interval, n.point), problem.dock_pose) << "node " << node;
  }
}

// Each node's rows are its own region's faces, S_b vertex by vertex, then absent faces that hold
// anywhere; the node times follow the grid.
TEST(PerNodeRegions, RowsAreEachNodesOwnFaces) {
  DockingProblem problem = small_reference_problem(SpatialPlacement::kCollocationPointsAndIntervalEnds);
  problem.region_faces = 7;
  problem.transcription.motion_margin = false;  // the faces alone (MotionMargin below adds the rest)
  DockingNlp nlp(problem);
  for (int node = 0; node < nlp.spatial_node_count(); ++node) ASSERT_TRUE(nlp.set_node_region(node, node_region(node)));
  const Eigen::VectorXd z = random_point(nlp, 3);
  Eigen::VectorXd g(nlp.layout().constraint_count());
  nlp.constraints(z.data(), g.data());
  const NlpLayout& layout = nlp.layout();
  const auto& boundary = nlp.model().safety_boundary();
  double previous_time = 0.0;
  for (int k = 0; k < layout.intervals(); ++k) {
    for (int s = 0; s < layout.spatial_nodes_per_interval(); ++s) {
      const int node = k * layout.spatial_nodes_per_interval() + s;
      const double time = nlp.spatial_node_time(node, nlp.grid());
      EXPECT_GT(time, previous_time);
      previous_time = time;
      const ConvexRegion region = node_region(node);
      const double* x = z.data() + layout.state(layout.spatial_node(k, s));
      for (int v = 0; v < static_cast<int>(boundary.size()); ++v) {
        const double c = std::cos(x[kHeading]), sn = std::sin(x[kHeading]);
        const Eigen::Vector2d p(x[kNorth] + c * boundary[v].x() - sn * boundary[v].y(),
                                x[kEast] + sn * boundary[v].x() + c * boundary[v].y());
        for (int f = 0; f < nlp.face_capacity(); ++f) {
          const double expected = f < region.face_count() ? region.normals().row(f).dot(p) - region.offsets()(f)
                                                          : -kAbsentFaceOffset;
          EXPECT_NEAR(g(layout.spatial(k, s, v, f)), expected, 1e-9) << "node " << node << " face " << f;
        }
      }
    }
  }
  EXPECT_NEAR(previous_time, problem.transcription.horizon, 1e-12);  // the last node is the horizon's end
  // Back to one region everywhere: every node's rows as the problem's.
  ASSERT_TRUE(nlp.set_region(nlp.region()));
  Eigen::VectorXd again(g.size());
  nlp.constraints(z.data(), again.data());
  DockingProblem single = problem;
  single.region_faces = 0;
  DockingNlp reference(single);
  Eigen::VectorXd expected(reference.layout().constraint_count());
  reference.constraints(z.data(), expected.data());
  for (int k = 0; k < layout.intervals(); ++k)
    for (int s = 0; s < layout.spatial_nodes_per_interval(); ++s)
      for (int v = 0; v < static_cast<int>(boundary.size()); ++v)
        for (int f = 0; f < reference.face_capacity(); ++f)
          EXPECT_EQ(again(layout.spatial(k, s, v, f)), expected(reference.layout().spatial(k, s, v, f)));
}

// Each spatial row with the motion margin is the row without it plus h^2 / 8 sqrt(|w|^2 r^2 + eps^2)
// (w the vertex's body-frame velocity, h the wider gap to the neighbouring spatial nodes, from
// t = 0 for the first), the same in every face's row of a vertex, and never below the sagitta of
// the circular arc the vertex sweeps at the node's velocities over either gap.
TEST(MotionMargin, RowsCarryTheSagittaOfTheNodesOwnMotion) {
  for (SpatialPlacement placement : {SpatialPlacement::kCollocationPointsAndIntervalEnds, SpatialPlacement::kIntervalEnds}) {
    DockingProblem problem = small_reference_problem(placement);
    DockingNlp with(problem);
    problem.transcription.motion_margin = false;
    DockingNlp without(problem);
    with.set_first_interval(0.37 * with.interval_length());
    without.set_first_interval(0.37 * with.interval_length());
    const Eigen::VectorXd z = random_point(with, 4);
    const int m = with.layout().constraint_count();
    Eigen::VectorXd g_with(m), g_without(m);
    with.constraints(z.data(), g_with.data());
    without.constraints(z.data(), g_without.data());
    const NlpLayout& layout = with.layout();
    const auto& boundary = with.model().safety_boundary();
    const int per_interval = layout.spatial_nodes_per_interval(), nodes = with.spatial_node_count();
    for (int node = 0; node < nodes; ++node) {
      const int k = node / per_interval, s = node % per_interval;
      const double time = with.spatial_node_time(node, with.grid());
      const double before = time - (node == 0 ? 0.0 : with.spatial_node_time(node - 1, with.grid()));
      const double after = node + 1 < nodes ? with.spatial_node_time(node + 1, with.grid()) - time : 0.0;
      const double h = std::max(before, after);
      const double* x = z.data() + layout.state(layout.spatial_node(k, s));
      const double r = x[kYawRate];
      for (int v = 0; v < static_cast<int>(boundary.size()); ++v) {
        const Eigen::Vector2d w(x[kSurge] - r * boundary[v].y(), x[kSway] + r * boundary[v].x());
        const double expected = h * h / 8.0 * std::sqrt(w.squaredNorm() * r * r + 0.02 * 0.02);
        const double sagitta = w.norm() / std::abs(r) * (1.0 - std::cos(r * h / 2.0));
        for (int f = 0; f < with.face_capacity(); ++f) {
          const int row = layout.spatial(k, s, v, f);
          EXPECT_NEAR(g_with(row) - g_without(row), expected, 1e-10 * (1.0 + expected)) << "node " << node;
          EXPECT_GE(g_with(row) - g_without(row), sagitta) << "node " << node;
        }
      }
    }
  }
}

TEST(PerNodeRegions, CapacityBelowTheRegionsFacesIsRefused) {
  DockingProblem problem = small_reference_problem(SpatialPlacement::kCollocationPointsAndIntervalEnds);
  problem.region_faces = 4;  // the reference region has 5
  EXPECT_THROW(DockingNlp nlp(problem), std::invalid_argument);
}

// A failed thruster changes the bounds: a lost one's forces [0, 0], a stuck azimuth's rates
// [0, 0], in every interval; the other bounds as before; and back when it works again.
TEST(ThrusterFailure, BoundsFollowTheStatus) {
  DockingNlp nlp(small_reference_problem(SpatialPlacement::kIntervalEnds));
  const int n = nlp.layout().variable_count();
  Eigen::VectorXd lower0(n), upper0(n), lower(n), upper(n);
  nlp.variable_bounds(lower0.data(), upper0.data());
  nlp.set_thruster_status(2, ThrusterStatus::kLost);   // the tunnel
  nlp.set_thruster_status(0, ThrusterStatus::kStuck);  // azimuth 1
  nlp.variable_bounds(lower.data(), upper.data());
  const VesselModel& model = nlp.model();
  std::vector<bool> changed(n, false);
  for (int k = 0; k < nlp.layout().intervals(); ++k) {
    const int u = nlp.layout().control(k);
    for (int i : {u + model.force_control(2), u + model.rate_control(0)}) {
      EXPECT_EQ(lower(i), 0.0);
      EXPECT_EQ(upper(i), 0.0);
      EXPECT_LT(lower0(i), 0.0);
      changed[i] = true;
    }
    EXPECT_EQ(upper(u + model.force_control(0)), upper0(u + model.force_control(0))) << "a stuck azimuth still pushes";
  }
  for (int i = 0; i < n; ++i)
    if (!changed[i]) EXPECT_TRUE(lower(i) == lower0(i) && upper(i) == upper0(i)) << "variable " << i;
  nlp.set_thruster_status(2, ThrusterStatus::kWorking);
  nlp.set_thruster_status(0, ThrusterStatus::kWorking);
  nlp.variable_bounds(lower.data(), upper.data());
  EXPECT_EQ(lower, lower0);
  EXPECT_EQ(upper, upper0);
}

// The full reference transcription (N = 30, d = 3): gradient and Jacobian against autodiff, and
// the Hessian against finite differences of the analytic Lagrangian gradient.
TEST(ReferenceNlpDerivatives, MatchAutodiffAndFiniteDifferences) {
  const DockingNlp nlp(reference_scenario().problem);
  const int n = nlp.layout().variable_count(), m = nlp.layout().constraint_count();
  ASSERT_EQ(n, 1118);
  ASSERT_EQ(m, 8 + 30 * (3 * 8 + 8 + 4 * 25));
  const Eigen::VectorXd z = random_point(nlp, 7);
  const Eigen::VectorXd lambda = random_multipliers(m, 8);
  const Derivatives d = analytic(nlp, z, 1.3, lambda);
  const Eigen::MatrixXd ad_gradient = autodiff_gradient(nlp, z);
  expect_matrix_near(d.gradient.transpose(), ad_gradient, 1e-12, 1e-12, "gradient vs autodiff");
  const Eigen::MatrixXd ad_jacobian = autodiff_constraint_jacobian(nlp, z);
  expect_matrix_near(d.jacobian, ad_jacobian, 1e-12, 1e-12, "Jacobian vs autodiff");
  expect_pattern_covers(d.jacobian_pattern, ad_jacobian, false, "Jacobian pattern");
  const Eigen::MatrixXd fd_hessian = finite_difference_jacobian(
      [&](const Eigen::VectorXd& w) { return lagrangian_gradient(nlp, w, 1.3, lambda); }, z);
  expect_matrix_near(d.hessian, fd_hessian, 1e-5, 1e-5, "Hessian vs FD");
  expect_pattern_covers(d.hessian_pattern, fd_hessian, true, "Hessian pattern");
}

// What Ipopt sees: derivatives of the scaled NLP are the chain rule of the physical ones.
TEST(ScaledNlp, DerivativesAreThoseOfTheScaledFunctions) {
  const DockingProblem problem = small_reference_problem(SpatialPlacement::kCollocationPointsAndIntervalEnds);
  internal::ScaledNlp scaled(problem, Scaling{});
  const int n = scaled.variable_count(), m = scaled.constraint_count();
  Eigen::VectorXd x = random_point(scaled.nlp(), 3);
  Eigen::VectorXd z(n);
  scaled.to_scaled(x.data(), z.data());
  const Eigen::VectorXd lambda = random_multipliers(m, 4);
  auto objective = [&](const Eigen::VectorXd& w) {
    scaled.set_point(w.data());
    return Eigen::VectorXd::Constant(1, scaled.objective());
  };
  auto constraints = [&](const Eigen::VectorXd& w) {
    scaled.set_point(w.data());
    Eigen::VectorXd g(m);
    scaled.constraints(g.data());
    return g;
  };
  auto lagrangian_gradient = [&](const Eigen::VectorXd& w) {
    scaled.set_point(w.data());
    Eigen::VectorXd gradient(n);
    scaled.gradient(gradient.data());
    std::vector<double> values(scaled.jacobian_pattern().size());
    EXPECT_TRUE(scaled.jacobian_values(values.data()));
    Eigen::VectorXd result = 0.5 * gradient;
    for (int i = 0; i < scaled.jacobian_pattern().size(); ++i)
      result(scaled.jacobian_pattern().cols[i]) += values[i] * lambda(scaled.jacobian_pattern().rows[i]);
    return result;
  };
  const Eigen::MatrixXd fd_gradient = finite_difference_jacobian(objective, z);
  const Eigen::MatrixXd fd_jacobian = finite_difference_jacobian(constraints, z);
  const Eigen::MatrixXd fd_hessian = finite_difference_jacobian(lagrangian_gradient, z);

  scaled.set_point(z.data());
  Eigen::VectorXd gradient(n);
  scaled.gradient(gradient.data());
  expect_matrix_near(gradient.transpose(), fd_gradient, 1e-6, 1e-6, "scaled gradient");
  std::vector<double> jacobian_values(scaled.jacobian_pattern().size());
  ASSERT_TRUE(scaled.jacobian_values(jacobian_values.data()));
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(m, n);
  for (int i = 0; i < scaled.jacobian_pattern().size(); ++i)
    jacobian(scaled.jacobian_pattern().rows[i], scaled.jacobian_pattern().cols[i]) = jacobian_values[i];
  expect_matrix_near(jacobian, fd_jacobian, 1e-6, 1e-6, "scaled Jacobian");
  std::vector<double> hessian_values(scaled.hessian_pattern().size());
  ASSERT_TRUE(scaled.hessian_values(0.5, lambda.data(), hessian_values.data()));
  Eigen::MatrixXd hessian = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < scaled.hessian_pattern().size(); ++i) {
    hessian(scaled.hessian_pattern().rows[i], scaled.hessian_pattern().cols[i]) = hessian_values[i];
    hessian(scaled.hessian_pattern().cols[i], scaled.hessian_pattern().rows[i]) = hessian_values[i];
  }
  expect_matrix_near(hessian, fd_hessian, 1e-6, 1e-5, "scaled Hessian");
}

// Layout: the named blocks tile the variables and the constraints exactly once.
TEST(NlpLayout, BlocksCoverVariablesAndConstraintsWithoutOverlap) {
  for (const auto& [placement, penalty] : {std::pair{SpatialPlacement::kCollocationPointsAndIntervalEnds, 0.0},
                                           std::pair{SpatialPlacement::kIntervalEnds, 0.0},
                                           std::pair{SpatialPlacement::kCollocationPointsAndIntervalEnds, 1e4},
                                           std::pair{SpatialPlacement::kIntervalEnds, 1e4}}) {
    const DockingNlp nlp(small_reference_problem(placement, penalty));
    const internal::NlpLayout& layout = nlp.layout();
    std::vector<int> variable_use(layout.variable_count(), 0), constraint_use(layout.constraint_count(), 0);
    auto mark = [](std::vector<int>& use, int first, int count) {
      for (int i = first; i < first + count; ++i) {
        ASSERT_GE(i, 0);
        ASSERT_LT(i, static_cast<int>(use.size()));
        ++use[i];
      }
    };
    const int nx = layout.state_size();
    for (int k = 0; k < layout.intervals(); ++k) {
      for (int j = 0; j <= layout.degree(); ++j) mark(variable_use, layout.state(k, j), nx);
      mark(variable_use, layout.control(k), layout.control_size());
      // The interval's rows form one block, which the warm start shifts as a whole.
      const int first = layout.interval_constraints(k), last = first + layout.constraints_per_interval();
      EXPECT_EQ(layout.collocation(k, 1), first);
      EXPECT_LT(layout.spatial(k, layout.spatial_nodes_per_interval() - 1, nlp.model().safety_boundary().size() - 1,
                               nlp.face_capacity() - 1),
                last);
      if (k + 1 < layout.intervals()) EXPECT_EQ(layout.interval_constraints(k + 1), last);
      for (int j = 1; j <= layout.degree(); ++j) mark(constraint_use, layout.collocation(k, j), nx);
      mark(constraint_use, layout.continuity(k), nx);
      const int vertices = static_cast<int>(nlp.model().safety_boundary().size());
      for (int s = 0; s < layout.spatial_nodes_per_interval(); ++s)
        for (int v = 0; v < vertices; ++v)
          for (int f = 0; f < nlp.face_capacity(); ++f) mark(constraint_use, layout.spatial(k, s, v, f), 1);
    }
    mark(variable_use, layout.final_state(), nx);
    if (layout.soft_spatial())
      for (int k = 0; k < layout.intervals(); ++k)
        for (int s = 0; s < layout.spatial_nodes_per_interval(); ++s) mark(variable_use, layout.slack(k, s), 1);
    mark(constraint_use, layout.initial_condition(), nx);
    for (int use : variable_use) EXPECT_EQ(use, 1);
    for (int use : constraint_use) EXPECT_EQ(use, 1);
  }
}

// Traces name a variable by its block (print_level 2's largest step): every variable gets the
// name of the helper that indexes it, and no two share one.
TEST(NlpLayout, DescribesEveryVariableByItsBlock) {
  const internal::NlpLayout layout(3, 2, 8, 5, 4, 5, SpatialPlacement::kCollocationPointsAndIntervalEnds, true, {3, 4});
  auto name = [](const std::string& block, std::vector<int> arguments, int element) {
    std::string out = block + "(";
    for (std::size_t a = 0; a < arguments.size(); ++a) out += std::to_string(arguments[a]) + (a + 1 < arguments.size() ? "," : ")");
    return element < 0 ? out : out + "[" + std::to_string(element) + "]";
  };
  std::vector<std::string> expected(layout.variable_count());
  for (int k = 0; k < layout.intervals(); ++k) {
    for (int j = 0; j <= layout.degree(); ++j)
      for (int i = 0; i < layout.state_size(); ++i) expected[layout.state(k, j) + i] = name("X", {k, j}, i);
    for (int i = 0; i < layout.control_size(); ++i) expected[layout.control(k) + i] = name("U", {k}, i);
    for (int s = 0; s < layout.spatial_nodes_per_interval(); ++s) expected[layout.slack(k, s)] = name("slack", {k, s}, -1);
    for (int s = 0; s < layout.speed_nodes_per_interval(); ++s)
      for (int c = 0; c < layout.speed_count(); ++c) expected[layout.speed_slack(k, s, c)] = name("speed_slack", {k, s, c}, -1);
  }
  for (int i = 0; i < layout.state_size(); ++i) expected[layout.final_state() + i] = name("X", {layout.intervals(), 0}, i);
  std::set<std::string> distinct;
  for (int index = 0; index < layout.variable_count(); ++index) {
    EXPECT_EQ(layout.describe_variable(index), expected[index]) << "variable " << index;
    distinct.insert(layout.describe_variable(index));
  }
  EXPECT_EQ(static_cast<int>(distinct.size()), layout.variable_count());
  EXPECT_EQ(layout.describe_variable(layout.state(1, 0) + 6), "X(1,0)[6]");  // the azimuth angle alpha_1
}

}  // namespace
}  // namespace dockmpc
