// The docking NLP as Ipopt sees it: variables z = x / s_x, constraints S_g g(x), objective
// sigma J(x). Derivatives follow by the chain rule with diagonal scalings:
//   grad = sigma s_x . grad J,  jacobian = S_g J_g S_x,  hessian = S_x H(sigma_ipopt sigma, S_g lambda) S_x.
// The sparsity patterns are recorded once at construction; evaluations allocate nothing.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dockmpc/scaling.hpp"
#include "nlp/docking_nlp.hpp"
#include "nlp/sparse_sinks.hpp"

namespace dockmpc::internal {

class ScaledNlp {
 public:
  ScaledNlp(const DockingProblem& problem, const Scaling& scaling) : nlp_(problem) {
    const NlpLayout& layout = nlp_.layout();
    const VesselModel& model = nlp_.model();
    const int nx = layout.state_size();
    StateVector<double> state_scale(nx);
    state_scale.head<6>() << scaling.position, scaling.position, scaling.heading, scaling.speed, scaling.speed,
        scaling.yaw_rate;
    for (int a = 0; a < model.azimuth_count(); ++a) state_scale(kFirstAngle + a) = scaling.angle;
    ControlVector<double> control_scale(layout.control_size());
    for (int i = 0; i < model.thruster_count(); ++i) {
      const Thruster& t = model.parameters().thrusters[i];
      control_scale(model.force_control(i)) = std::max(std::abs(t.min_force), std::abs(t.max_force));
    }
    for (int a = 0; a < model.azimuth_count(); ++a)
      control_scale(model.rate_control(a)) = model.parameters().thrusters[model.azimuth_thruster(a)].max_rate;

    variable_scale_.assign(layout.variable_count(), 1.0);
    for (int k = 0; k <= layout.intervals(); ++k) {
      for (int j = 0; j <= (k == layout.intervals() ? 0 : layout.degree()); ++j)
        for (int i = 0; i < nx; ++i) variable_scale_[layout.state(k, j) + i] = state_scale(i);
      if (k < layout.intervals())
        for (int i = 0; i < layout.control_size(); ++i) variable_scale_[layout.control(k) + i] = control_scale(i);
    }
    if (layout.soft_spatial())
      for (int k = 0; k < layout.intervals(); ++k)
        for (int s = 0; s < layout.spatial_nodes_per_interval(); ++s) variable_scale_[layout.slack(k, s)] = scaling.position;
    // A speed's slack in the units of its speed.
    for (int k = 0; k < layout.intervals(); ++k)
      for (int s = 0; s < layout.speed_nodes_per_interval(); ++s)
        for (int c = 0; c < layout.speed_count(); ++c)
          variable_scale_[layout.speed_slack(k, s, c)] = state_scale(layout.speed_state(c));
    // Equality rows carry the units of the state they constrain; spatial rows are metres.
    constraint_scale_.assign(layout.constraint_count(), 1.0 / scaling.position);
    for (int i = 0; i < nx; ++i) constraint_scale_[layout.initial_condition() + i] = 1.0 / state_scale(i);
    for (int k = 0; k < layout.intervals(); ++k) {
      for (int i = 0; i < nx; ++i) {
        for (int j = 1; j <= layout.degree(); ++j) constraint_scale_[layout.collocation(k, j) + i] = 1.0 / state_scale(i);
        constraint_scale_[layout.continuity(k) + i] = 1.0 / state_scale(i);
      }
      for (int s = 0; s < layout.speed_nodes_per_interval(); ++s)
        for (int c = 0; c < layout.speed_count(); ++c)
          for (int side = 0; side < 2; ++side)
            constraint_scale_[layout.speed_row(k, s, c, side)] = 1.0 / state_scale(layout.speed_state(c));
    }
    const CostWeights& w = nlp_.cost().weights();
    objective_scale_ = scaling.objective > 0.0
                           ? scaling.objective
                           : 1.0 / (problem.transcription.horizon * std::max(w.pose(0) + w.pose(1), 1e-12) *
                                    scaling.position * scaling.position);

    physical_.assign(layout.variable_count(), 0.0);
    gradient_.assign(layout.variable_count(), 0.0);
    multipliers_.assign(layout.constraint_count(), 0.0);
    PatternSink jacobian_sink{&jacobian_pattern_};
    nlp_.jacobian(physical_.data(), jacobian_sink);
    PatternSink hessian_sink{&hessian_pattern_};
    nlp_.hessian(physical_.data(), 1.0, multipliers_.data(), hessian_sink);
  }

  DockingNlp& nlp() { return nlp_; }
  const DockingNlp& nlp() const { return nlp_; }
  int variable_count() const { return nlp_.layout().variable_count(); }
  int constraint_count() const { return nlp_.layout().constraint_count(); }
  const SparsityPattern& jacobian_pattern() const { return jacobian_pattern_; }
  const SparsityPattern& hessian_pattern() const { return hessian_pattern_; }
  const std::vector<double>& variable_scale() const { return variable_scale_; }
  const std::vector<double>& constraint_scale() const { return constraint_scale_; }
  double objective_scale() const { return objective_scale_; }

  // Cache: the physical point of the last scaled point seen.
  void set_point(const double* z) {
    for (std::size_t i = 0; i < physical_.size(); ++i) physical_[i] = z[i] * variable_scale_[i];
  }
  const double* physical_point() const { return physical_.data(); }

  void to_scaled(const double* x, double* z) const {
    for (std::size_t i = 0; i < physical_.size(); ++i) z[i] = x[i] / variable_scale_[i];
  }
  void to_physical(const double* z, double* x) const {
    for (std::size_t i = 0; i < physical_.size(); ++i) x[i] = z[i] * variable_scale_[i];
  }

  void bounds(double* z_lower, double* z_upper, double* g_lower, double* g_upper) const {
    nlp_.variable_bounds(z_lower, z_upper);
    for (int i = 0; i < variable_count(); ++i) {
      z_lower[i] /= variable_scale_[i];
      z_upper[i] /= variable_scale_[i];
    }
    constraint_bounds(g_lower, g_upper);
  }
  void constraint_bounds(double* g_lower, double* g_upper) const {
    nlp_.constraint_bounds(g_lower, g_upper);
    for (int i = 0; i < constraint_count(); ++i) {
      g_lower[i] *= constraint_scale_[i];
      g_upper[i] *= constraint_scale_[i];
    }
  }

  // The following evaluate at the point last given to set_point.
  double objective() const { return objective_scale_ * nlp_.objective(physical_.data()); }
  void gradient(double* out) {
    nlp_.objective_gradient(physical_.data(), gradient_.data());
    for (int i = 0; i < variable_count(); ++i) out[i] = objective_scale_ * variable_scale_[i] * gradient_[i];
  }
  void constraints(double* out) const {
    nlp_.constraints(physical_.data(), out);
    for (int i = 0; i < constraint_count(); ++i) out[i] *= constraint_scale_[i];
  }
  // Returns false if the fill wrote a different number of entries than the pattern holds.
  bool jacobian_values(double* values) const {
    ScaledValueSink sink{values, constraint_scale_.data(), variable_scale_.data(), &jacobian_pattern_};
    nlp_.jacobian(physical_.data(), sink);
    return sink.count == jacobian_pattern_.size();
  }
  bool hessian_values(double objective_factor, const double* lambda, double* values) {
    for (int i = 0; i < constraint_count(); ++i) multipliers_[i] = lambda[i] * constraint_scale_[i];
    ScaledValueSink sink{values, variable_scale_.data(), variable_scale_.data(), &hessian_pattern_};
    nlp_.hessian(physical_.data(), objective_factor * objective_scale_, multipliers_.data(), sink);
    return sink.count == hessian_pattern_.size();
  }

 private:
  DockingNlp nlp_;
  std::vector<double> variable_scale_, constraint_scale_;
  double objective_scale_ = 1.0;
  std::vector<double> physical_, gradient_, multipliers_;
  SparsityPattern jacobian_pattern_, hessian_pattern_;
};

}  // namespace dockmpc::internal
