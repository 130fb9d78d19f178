#include "warm_start.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dockmpc/vessel.hpp"

namespace dockmpc::internal {

void sample_state(const NlpLayout& layout, const CollocationScheme& scheme, const TimeGrid& grid,
                  const Eigen::Ref<const Eigen::VectorXd>& primal, double t, double* out) {
  const int nx = layout.state_size();
  if (t >= grid.end() - 1e-9) {
    for (int i = 0; i < nx; ++i) out[i] = primal(layout.final_state() + i);
    return;
  }
  double tau = 0.0;
  const int k = grid.locate(std::max(t, 0.0), &tau);
  for (int i = 0; i < nx; ++i) out[i] = 0.0;
  for (int r = 0; r <= layout.degree(); ++r) {
    const double weight = scheme.basis(r, tau);
    for (int i = 0; i < nx; ++i) out[i] += weight * primal(layout.state(k, r) + i);
  }
}

namespace {

// The previous interval holding the middle of new interval k, delta later.
int source_interval(const TimeGrid& from, const TimeGrid& to, int k, double delta) {
  return from.locate(to.start(k) + 0.5 * to.length(k) + delta);
}

}  // namespace

void shift_primal(const NlpLayout& layout, const CollocationScheme& scheme, const TimeGrid& from, const TimeGrid& to,
                  const Eigen::VectorXd& previous, double delta, double heading, Eigen::VectorXd& shifted) {
  shifted = previous;
  const int d = layout.degree();
  auto sample = [&](double t, double* out) { sample_state(layout, scheme, from, previous, t, out); };
  for (int k = 0; k < layout.intervals(); ++k) {
    for (int j = 0; j <= d; ++j)
      sample(to.start(k) + scheme.point(j) * to.length(k) + delta, shifted.data() + layout.state(k, j));
    const int source = source_interval(from, to, k, delta);
    shifted.segment(layout.control(k), layout.control_size()) = previous.segment(layout.control(source), layout.control_size());
  }
  sample(to.end() + delta, shifted.data() + layout.final_state());
  const double turns = std::round((heading - shifted(layout.initial_state() + kHeading)) / (2.0 * std::numbers::pi));
  if (turns != 0.0) {
    for (int k = 0; k < layout.intervals(); ++k)
      for (int j = 0; j <= d; ++j) shifted(layout.state(k, j) + kHeading) += 2.0 * std::numbers::pi * turns;
    shifted(layout.final_state() + kHeading) += 2.0 * std::numbers::pi * turns;
  }
}

void shift_duals(const NlpLayout& layout, const TimeGrid& from, const TimeGrid& to, double delta,
                 const Eigen::VectorXd& constraints, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                 Eigen::VectorXd& shifted_constraints, Eigen::VectorXd& shifted_lower, Eigen::VectorXd& shifted_upper) {
  shifted_constraints = constraints;
  shifted_lower = lower;
  shifted_upper = upper;
  const int nx = layout.state_size(), d = layout.degree();
  for (int k = 0; k < layout.intervals(); ++k) {
    const int source = source_interval(from, to, k, delta);
    if (source == k) continue;
    shifted_constraints.segment(layout.interval_constraints(k), layout.constraints_per_interval()) =
        constraints.segment(layout.interval_constraints(source), layout.constraints_per_interval());
    auto copy = [&](int to_index, int from_index, int count) {
      shifted_lower.segment(to_index, count) = lower.segment(from_index, count);
      shifted_upper.segment(to_index, count) = upper.segment(from_index, count);
    };
    // X(0,0) has no bounds; the other nodes and the control move with their interval.
    for (int j = (k == 0 ? 1 : 0); j <= d; ++j) copy(layout.state(k, j), layout.state(source, j), nx);
    copy(layout.control(k), layout.control(source), layout.control_size());
    if (layout.soft_spatial())
      for (int s = 0; s < layout.spatial_nodes_per_interval(); ++s) copy(layout.slack(k, s), layout.slack(source, s), 1);
    for (int s = 0; s < layout.speed_nodes_per_interval(); ++s)
      for (int c = 0; c < layout.speed_count(); ++c) copy(layout.speed_slack(k, s, c), layout.speed_slack(source, s, c), 1);
  }
}

TimeGrid fixed_grid_shift(const TimeGrid& from, double delta, double shortest) {
  TimeGrid to = from;
  to.first = from.first - delta;
  while (to.first < shortest - 1e-9 * from.rest) to.first += from.rest;
  return to;
}

}  // namespace dockmpc::internal
