// The stage cost of PROBLEM.md section 2 at one node,
//   L(x, u; eta_r) = |eta - eta_r|^2_Q_pose + |nu|^2_Q_velocity + |f|^2_R_force + rho / (eps + P(alpha))
//             + w_b r_b^2 (1 - exp(-|p - p_d|^2 / (2 r_b^2)))   (the berth pull),
// where eta_r is the node's pose target (the dock pose eta_d, or a point of the route ahead of the
// vessel, docs/formulation.md "Route guidance") and p_d the berth's position.
// P = det(T W^-1 T^T) = sum over thruster triples S of det(T_S)^2 / w_S (Cauchy-Binet), with its
// value as a template (for autodiff tests) and its analytic gradient and Hessian.
// The target heading passed in is already unwrapped to the branch the vessel should turn to.
#pragma once

#include <Eigen/LU>
#include <algorithm>
#include <vector>

#include "dockmpc/problem.hpp"
#include "dockmpc/vessel.hpp"
#include "dockmpc/model/dynamics_derivatives.hpp"
#include "dockmpc/model/local_blocks.hpp"

namespace dockmpc::internal {

class StageCost {
 public:
  StageCost(const VesselModel& model, const CostWeights& resolved)
      : model_(&model), weights_(resolved), lost_(model.thruster_count(), false) {}

  const CostWeights& weights() const { return weights_; }
  // The berth the pull term pulls to (the pose term takes each node's own target).
  void set_berth(const Eigen::Vector2d& berth) { berth_ = berth; }
  const Eigen::Vector2d& berth() const { return berth_; }
  // A lost thruster leaves the singularity term: only triples of working thrusters count.
  void set_thruster_lost(int thruster, bool lost) { lost_[thruster] = lost; }

  template <class DerivedX, class DerivedU>
  typename DerivedX::Scalar value(const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedU>& u,
                                  const Eigen::Vector3d& target) const {
    using Scalar = typename DerivedX::Scalar;
    using std::exp;
    Scalar cost(0.0);
    for (int i = 0; i < 3; ++i) {
      const Scalar error = x(kNorth + i) - target(i);
      cost += weights_.pose(i) * error * error + weights_.velocity(i) * x(kSurge + i) * x(kSurge + i);
    }
    if (weights_.berth_weight > 0.0) {
      const double r2 = weights_.berth_radius * weights_.berth_radius;
      const Scalar north = x(kNorth) - berth_(0), east = x(kEast) - berth_(1);
      cost += weights_.berth_weight * r2 * (1.0 - exp(-(north * north + east * east) / (2.0 * r2)));
    }
    for (int i = 0; i < model_->thruster_count(); ++i) {
      const Scalar force = u(model_->force_control(i));
      cost += weights_.force(i) * force * force;
    }
    // Without a working triple the term is the constant rho / eps, added as a number: a scalar
    // built from no variable (an autodiff one without derivatives) must not meet the others.
    if (working_triples() == 0) return cost + weights_.singularity_weight / weights_.singularity_epsilon;
    return cost + weights_.singularity_weight /
                      (weights_.singularity_epsilon + model_->manoeuvrability(x, weights_.thruster_weights, &lost_));
  }

  // Thruster triples of the singularity term with no lost thruster.
  bool works(const Eigen::Vector3i& triple) const { return !(lost_[triple(0)] || lost_[triple(1)] || lost_[triple(2)]); }
  int working_triples() const {
    const auto& triples = model_->thruster_triples();
    return static_cast<int>(std::count_if(triples.begin(), triples.end(), [&](const Eigen::Vector3i& t) { return works(t); }));
  }

  // Adds weight * gradient of L to gx, gu.
  template <class DerivedX, class DerivedU>
  void add_gradient(const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedU>& u,
                    const Eigen::Vector3d& target, double weight, StateVector<double>& gx, ControlVector<double>& gu) const {
    for (int i = 0; i < 3; ++i) {
      gx(kNorth + i) += weight * 2.0 * weights_.pose(i) * (x(kNorth + i) - target(i));
      gx(kSurge + i) += weight * 2.0 * weights_.velocity(i) * x(kSurge + i);
    }
    if (weights_.berth_weight > 0.0) {
      const BerthPull b = berth_pull(x);
      gx(kNorth) += weight * weights_.berth_weight * b.well * b.error.x();
      gx(kEast) += weight * weights_.berth_weight * b.well * b.error.y();
    }
    for (int i = 0; i < model_->thruster_count(); ++i)
      gu(model_->force_control(i)) += weight * 2.0 * weights_.force(i) * u(model_->force_control(i));
    if (working_triples() == 0) return;
    const Singularity s = singularity(x);
    gx += (-weight * weights_.singularity_weight / (s.denominator * s.denominator)) * s.gradient;
  }

  // Adds weight * Hessian of L to hxx (full symmetric block) and huu; L has no x-u cross terms,
  // and its Hessian does not depend on the node's target.
  template <class DerivedX>
  void add_hessian(const Eigen::MatrixBase<DerivedX>& x, double weight, StateMatrix& hxx, ControlMatrix& huu) const {
    for (int i = 0; i < 3; ++i) {
      hxx(kNorth + i, kNorth + i) += weight * 2.0 * weights_.pose(i);
      hxx(kSurge + i, kSurge + i) += weight * 2.0 * weights_.velocity(i);
    }
    if (weights_.berth_weight > 0.0) {
      const BerthPull b = berth_pull(x);
      const double r2 = weights_.berth_radius * weights_.berth_radius;
      const Eigen::Matrix2d block =
          weight * weights_.berth_weight * b.well * (Eigen::Matrix2d::Identity() - b.error * b.error.transpose() / r2);
      hxx.block<2, 2>(kNorth, kNorth) += block;
    }
    for (int i = 0; i < model_->thruster_count(); ++i)
      huu(model_->force_control(i), model_->force_control(i)) += weight * 2.0 * weights_.force(i);
    if (working_triples() == 0) return;
    const Singularity s = singularity(x);
    const double rho = weights_.singularity_weight, d = s.denominator;
    hxx += weight * (2.0 * rho / (d * d * d)) * s.gradient * s.gradient.transpose() -
           weight * (rho / (d * d)) * s.hessian;
  }

  // The position error p - p_d and exp(-|p - p_d|^2 / (2 r_b^2)) of the berth pull.
  struct BerthPull {
    Eigen::Vector2d error;
    double well;
  };
  template <class DerivedX>
  BerthPull berth_pull(const Eigen::MatrixBase<DerivedX>& x) const {
    const Eigen::Vector2d error(x(kNorth) - berth_(0), x(kEast) - berth_(1));
    const double radius = weights_.berth_radius;
    return {error, std::exp(-error.squaredNorm() / (2.0 * radius * radius))};
  }

  // eps + P with P's gradient and Hessian.
  struct Singularity {
    double denominator;
    StateVector<double> gradient;
    StateMatrix hessian;
  };
  template <class DerivedX>
  Singularity singularity(const Eigen::MatrixBase<DerivedX>& x) const {
    Singularity s{0.0, StateVector<double>::Zero(model_->state_size()),
                  StateMatrix::Zero(model_->state_size(), model_->state_size())};
    double p = 0.0;
    manoeuvrability_derivatives(x, p, s.gradient, s.hessian);
    s.denominator = weights_.singularity_epsilon + p;
    return s;
  }

  // P and its gradient and Hessian with respect to the state (nonzero in the angle block only).
  // A triple's determinant is trilinear in its columns; each column depends on one angle, and
  // d2T_i/dalpha_i^2 = -T_i, so every derivative is again a determinant of (differentiated) columns.
  template <class DerivedX>
  void manoeuvrability_derivatives(const Eigen::MatrixBase<DerivedX>& x, double& p, StateVector<double>& dp,
                                   StateMatrix& ddp) const {
    const auto& thrusters = model_->parameters().thrusters;
    for (const Eigen::Vector3i& triple : model_->thruster_triples()) {
      if (!works(triple)) continue;
      Eigen::Matrix3d columns, slopes;
      int states[3];
      double weight_product = 1.0;
      for (int c = 0; c < 3; ++c) {
        const int i = triple(c);
        const double angle = model_->thruster_angle(x, i);
        columns.col(c) = model_->thrust_column(i, angle);
        slopes.col(c) = thrust_column_slope(thrusters[i], angle);
        states[c] = model_->angle_state(i);
        weight_product *= weights_.thruster_weights(i);
      }
      const double det = columns.determinant();
      double first[3];
      for (int c = 0; c < 3; ++c) {
        Eigen::Matrix3d replaced = columns;
        replaced.col(c) = slopes.col(c);
        first[c] = states[c] >= 0 ? replaced.determinant() : 0.0;
      }
      p += det * det / weight_product;
      for (int a = 0; a < 3; ++a) {
        if (states[a] < 0) continue;
        dp(states[a]) += 2.0 * det * first[a] / weight_product;
        for (int b = 0; b < 3; ++b) {
          if (states[b] < 0) continue;
          double second;
          if (a == b) {
            second = -det;
          } else {
            Eigen::Matrix3d replaced = columns;
            replaced.col(a) = slopes.col(a);
            replaced.col(b) = slopes.col(b);
            second = replaced.determinant();
          }
          ddp(states[a], states[b]) += 2.0 * (first[a] * first[b] + det * second) / weight_product;
        }
      }
    }
  }

 private:
  const VesselModel* model_;
  CostWeights weights_;
  std::vector<bool> lost_;
  Eigen::Vector2d berth_ = Eigen::Vector2d::Zero();
};

}  // namespace dockmpc::internal
