// The Riccati recursion of the structured interior-point solver against a dense solve of the
// same condensed KKT system, and its inertia test against the dense matrix's eigenvalues.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "ipm/riccati_kkt.hpp"
#include "nlp_fixtures.hpp"

namespace dockmpc {
namespace {

struct DenseSystem {
  Eigen::MatrixXd matrix;  // [H J_E'; J_E 0] over (variables, equality rows)
  std::vector<int> equality_rows;
};

// The condensed KKT matrix written out from its definition, independently of the stage map.
DenseSystem dense_system(const internal::ScaledNlp& nlp, const std::vector<double>& hessian,
                         const std::vector<double>& jacobian, const std::vector<double>& sigma_z,
                         const std::vector<double>& sigma_rows, double delta) {
  const int n = nlp.variable_count(), m = nlp.constraint_count();
  std::vector<double> zl(n), zu(n), gl(m), gu(m);
  nlp.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  DenseSystem system;
  std::vector<int> position(m, -1);
  for (int r = 0; r < m; ++r)
    if (gl[r] == gu[r]) {
      position[r] = n + static_cast<int>(system.equality_rows.size());
      system.equality_rows.push_back(r);
    }
  const int size = n + static_cast<int>(system.equality_rows.size());
  system.matrix = Eigen::MatrixXd::Zero(size, size);
  const internal::SparsityPattern& hp = nlp.hessian_pattern();
  for (int e = 0; e < hp.size(); ++e) {
    system.matrix(hp.rows[e], hp.cols[e]) += hessian[e];
    if (hp.rows[e] != hp.cols[e]) system.matrix(hp.cols[e], hp.rows[e]) += hessian[e];
  }
  for (int i = 0; i < n; ++i) system.matrix(i, i) += sigma_z[i] + delta;
  const internal::SparsityPattern& jp = nlp.jacobian_pattern();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
  for (int e = 0; e < jp.size(); ++e) J(jp.rows[e], jp.cols[e]) = jacobian[e];
  for (int r = 0; r < m; ++r) {
    if (position[r] >= 0) {
      system.matrix.row(position[r]).head(n) = J.row(r);
      system.matrix.col(position[r]).head(n) = J.row(r).transpose();
    } else {
      system.matrix.topLeftCorner(n, n) += sigma_rows[r] * J.row(r).transpose() * J.row(r);
    }
  }
  return system;
}

struct Point {
  std::vector<double> hessian, jacobian, sigma_z, sigma_rows;
};

// A random primal-dual point of the scaled NLP with random positive barrier terms.
Point random_point(internal::ScaledNlp& nlp, unsigned seed) {
  const Eigen::VectorXd physical = testing::random_point(nlp.nlp(), seed);
  std::vector<double> z(nlp.variable_count());
  nlp.to_scaled(physical.data(), z.data());
  nlp.set_point(z.data());
  const Eigen::VectorXd lambda = testing::random_multipliers(nlp.constraint_count(), seed + 1);
  Point p;
  p.hessian.resize(nlp.hessian_pattern().size());
  p.jacobian.resize(nlp.jacobian_pattern().size());
  nlp.hessian_values(1.0, lambda.data(), p.hessian.data());
  nlp.jacobian_values(p.jacobian.data());
  std::mt19937 random(seed + 2);
  std::uniform_real_distribution<double> log_uniform(-4.0, 2.0);
  std::vector<double> zl(nlp.variable_count()), zu(nlp.variable_count()), gl(nlp.constraint_count()),
      gu(nlp.constraint_count());
  nlp.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  p.sigma_z.assign(nlp.variable_count(), 0.0);
  for (int i = 0; i < nlp.variable_count(); ++i)
    if (std::isfinite(zl[i]) || std::isfinite(zu[i])) p.sigma_z[i] = std::pow(10.0, log_uniform(random));
  p.sigma_rows.assign(nlp.constraint_count(), 0.0);
  for (int r = 0; r < nlp.constraint_count(); ++r)
    if (gl[r] != gu[r]) p.sigma_rows[r] = std::pow(10.0, log_uniform(random));
  return p;
}

// Relative error of the Riccati step against the dense solve; delta is raised (as Ipopt's
// inertia correction does) until the recursion accepts the matrix, and the dense matrix's
// inertia is checked at the accepted and at the rejected regularisation.
void expect_matches_dense(const DockingProblem& problem, unsigned seed, bool* corrected = nullptr) {
  internal::ScaledNlp nlp(problem, Scaling{});
  internal::RiccatiKkt kkt(nlp);
  Point p = random_point(nlp, seed);
  double delta = 0.0, rejected = -1.0;
  while (kkt.factor(p.hessian.data(), p.jacobian.data(), p.sigma_z.data(), p.sigma_rows.data(), delta) !=
         internal::RiccatiKkt::Factorisation::kOk) {
    rejected = delta;
    delta = delta == 0.0 ? 1e-4 : 8.0 * delta;
    ASSERT_LT(delta, 1e10);
  }
  if (corrected) *corrected = rejected >= 0.0;
  const int n = nlp.variable_count(), m = nlp.constraint_count();
  DenseSystem dense = dense_system(nlp, p.hessian, p.jacobian, p.sigma_z, p.sigma_rows, delta);
  const int me = static_cast<int>(dense.equality_rows.size());
  // Inertia (n, m_E, 0) at the accepted delta; not at the rejected one.
  auto inertia = [&](const Eigen::MatrixXd& matrix) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(matrix, Eigen::EigenvaluesOnly);
    int positive = 0, negative = 0;
    for (int i = 0; i < matrix.rows(); ++i) (eigen.eigenvalues()(i) > 0 ? positive : negative)++;
    return std::pair{positive, negative};
  };
  EXPECT_EQ(inertia(dense.matrix), std::make_pair(n, me));
  if (rejected >= 0.0) {
    DenseSystem bad = dense_system(nlp, p.hessian, p.jacobian, p.sigma_z, p.sigma_rows, rejected);
    EXPECT_NE(inertia(bad.matrix), std::make_pair(n, me));
  }

  std::mt19937 random(seed + 3);
  std::normal_distribution<double> normal;
  std::vector<double> bz(n), bc(m, 0.0), dz(n), dl(m);
  Eigen::VectorXd rhs(n + me);
  for (int i = 0; i < n; ++i) rhs(i) = bz[i] = normal(random);
  for (int e = 0; e < me; ++e) rhs(n + e) = bc[dense.equality_rows[e]] = normal(random);
  kkt.solve(bz.data(), bc.data(), dz.data(), dl.data());
  const Eigen::VectorXd reference = dense.matrix.partialPivLu().solve(rhs);
  Eigen::VectorXd riccati(n + me);
  for (int i = 0; i < n; ++i) riccati(i) = dz[i];
  for (int e = 0; e < me; ++e) riccati(n + e) = dl[dense.equality_rows[e]];
  EXPECT_LT((riccati - reference).norm() / reference.norm(), 1e-9) << "seed " << seed << ", delta " << delta;
}

TEST(RiccatiKkt, StepEqualsDenseSolveOnSmallProblems) {
  for (SpatialPlacement placement : {SpatialPlacement::kCollocationPointsAndIntervalEnds, SpatialPlacement::kIntervalEnds})
    for (double penalty : {0.0, 1e5})
      for (unsigned seed : {1u, 2u, 3u}) expect_matches_dense(testing::small_reference_problem(placement, penalty), seed);
}

TEST(RiccatiKkt, StepEqualsDenseSolveOnTheReferenceCaseWithInertiaCorrection) {
  DockingProblem problem = testing::reference_scenario().problem;
  int corrected = 0;
  for (unsigned seed : {11u, 12u}) {
    bool c = false;
    expect_matches_dense(problem, seed, &c);
    corrected += c;
  }
  problem.transcription.spatial_slack_penalty = 1e5;
  problem.transcription.degree = 2;
  bool c = false;
  expect_matches_dense(problem, 13u, &c);
  corrected += c;
  EXPECT_GT(corrected, 0) << "no random point needed an inertia correction";
}

// factor() keeps every stage's elimination (E_y, A, B) while the equality rows' values stay the
// same (a retry with another regularisation) and computes it again when they change: one object
// factored at one point and then at another gives, bit for bit, the step of an object that saw
// only the second point; and a stale elimination would not (checked: the two points' steps differ).
TEST(RiccatiKkt, ANewJacobianIsEliminatedAgain) {
  const DockingProblem problem = testing::small_reference_problem(SpatialPlacement::kCollocationPointsAndIntervalEnds, 1e5);
  internal::ScaledNlp nlp(problem, Scaling{});
  const int n = nlp.variable_count(), m = nlp.constraint_count();
  std::vector<double> bz(n), bc(m, 0.0);
  std::mt19937 random(5);
  std::normal_distribution<double> normal;
  for (double& b : bz) b = normal(random);
  auto step = [&](internal::RiccatiKkt& kkt, const Point& p) {
    double delta = 0.0;
    while (kkt.factor(p.hessian.data(), p.jacobian.data(), p.sigma_z.data(), p.sigma_rows.data(), delta) !=
           internal::RiccatiKkt::Factorisation::kOk)
      delta = delta == 0.0 ? 1e-4 : 8.0 * delta;
    std::vector<double> dz(n), dl(m);
    kkt.solve(bz.data(), bc.data(), dz.data(), dl.data());
    return dz;
  };
  const Point first = random_point(nlp, 31), second = random_point(nlp, 32);
  internal::RiccatiKkt both(nlp), only_second(nlp);
  const std::vector<double> at_first = step(both, first);
  const std::vector<double> after_first = step(both, second);
  const std::vector<double> fresh = step(only_second, second);
  EXPECT_EQ(after_first, fresh);
  EXPECT_NE(at_first, fresh);
}

}  // namespace
}  // namespace dockmpc
