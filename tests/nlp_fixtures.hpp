// Problems and points shared by the NLP tests.
#pragma once

#include <Eigen/Core>
#include <random>

#include "dockmpc/controller.hpp"
#include "dockmpc/problem.hpp"
#include "dockmpc/scenario.hpp"
#include "nlp/docking_nlp.hpp"
#include "nlp/sparse_sinks.hpp"

namespace dockmpc::testing {

inline Scenario reference_scenario() { return load_scenario(DOCKMPC_SOURCE_DIR "/data/reference.json"); }

// A CPU budget so generous that the runs depend on the iterations, not on the machine's load
// (nor on a sanitizer's slowdown).
inline ControllerOptions generous_budget(ControllerOptions options) {
  options.max_solve_time = 30.0;
  options.cold_solve_time = 60.0;
  return options;
}

inline DockingProblem small_reference_problem(SpatialPlacement placement, double slack_penalty = 0.0) {
  DockingProblem problem = reference_scenario().problem;
  problem.transcription.spatial_slack_penalty = slack_penalty;
  problem.transcription.intervals = 3;
  problem.transcription.degree = 2;
  problem.transcription.horizon = 30.0;
  problem.transcription.spatial = placement;
  return problem;
}

// A random primal point with states and controls in their physical ranges; `heading` and
// `angle` (if not NaN) pin every node's heading / azimuth angles to an edge case.
inline Eigen::VectorXd random_point(const internal::DockingNlp& nlp, unsigned seed, double heading = NAN,
                                    double angle = NAN) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const internal::NlpLayout& layout = nlp.layout();
  const VesselModel& model = nlp.model();
  Eigen::VectorXd z(layout.variable_count());
  for (int k = 0; k <= layout.intervals(); ++k) {
    for (int j = 0; j <= (k == layout.intervals() ? 0 : layout.degree()); ++j) {
      Eigen::VectorXd x(layout.state_size());
      x << 200 + 200 * uniform(random), -100 + 100 * uniform(random), 3.0 * uniform(random), 3 * uniform(random),
          uniform(random), 0.05 * uniform(random), 2.9 * uniform(random), 2.9 * uniform(random);
      if (!std::isnan(heading)) x(kHeading) = heading;
      if (!std::isnan(angle)) x.tail(model.azimuth_count()).setConstant(angle);
      z.segment(layout.state(k, j), layout.state_size()) = x;
    }
    if (k < layout.intervals()) {
      Eigen::VectorXd u(layout.control_size());
      const auto& t = model.parameters().thrusters;
      u << t[0].max_force * (0.5 + 0.5 * uniform(random)), t[1].max_force * (0.5 + 0.5 * uniform(random)),
          t[2].max_force * uniform(random), 0.2 * uniform(random), 0.2 * uniform(random);
      z.segment(layout.control(k), layout.control_size()) = u;
    }
  }
  if (layout.soft_spatial())
    for (int k = 0; k < layout.intervals(); ++k)
      for (int s = 0; s < layout.spatial_nodes_per_interval(); ++s) z(layout.slack(k, s)) = 2.0 + uniform(random);
  for (int k = 0; k < layout.intervals(); ++k)
    for (int s = 0; s < layout.speed_nodes_per_interval(); ++s)
      for (int c = 0; c < layout.speed_count(); ++c) z(layout.speed_slack(k, s, c)) = 0.5 + 0.4 * uniform(random);
  return z;
}

inline Eigen::VectorXd random_multipliers(int count, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::VectorXd lambda(count);
  for (int i = 0; i < count; ++i) lambda(i) = uniform(random);
  return lambda;
}

// Dense matrix from a fill routine: the pattern pass, then the value pass in the same order.
template <class Fill>
Eigen::MatrixXd dense_from_fill(int rows, int cols, Fill&& fill, internal::SparsityPattern* pattern_out = nullptr) {
  internal::SparsityPattern pattern;
  internal::PatternSink pattern_sink{&pattern};
  fill(pattern_sink);
  std::vector<double> values(pattern.size());
  const std::vector<double> ones(std::max(rows, cols), 1.0);
  internal::ScaledValueSink value_sink{values.data(), ones.data(), ones.data(), &pattern};
  fill(value_sink);
  EXPECT_EQ(value_sink.count, pattern.size());
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(rows, cols);
  for (int i = 0; i < pattern.size(); ++i) dense(pattern.rows[i], pattern.cols[i]) += values[i];
  if (pattern_out) *pattern_out = pattern;
  return dense;
}

}  // namespace dockmpc::testing
