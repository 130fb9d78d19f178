// The docking NLP of PROBLEM.md sections 2-3 in physical units: direct collocation on Gauss-
// Legendre points, with its objective and constraints (templates on the scalar, so that tests
// can differentiate them automatically) and their analytic derivatives.
//
// Sparse matrices are written by fill routines that call sink(row, col, value) in one fixed
// order, every structurally possible entry every time (structural zeros included): a pattern
// sink records (row, col) once, a value sink writes values in the same order. Each (row, col)
// appears once. The Hessian of the Lagrangian is the lower triangle (row >= col) of
//   objective_factor * grad^2 J + sum_i multiplier_i grad^2 g_i.
// Nothing here allocates after construction.
//
// Each spatial node has its own convex region (a corridor hands the plan from one region to the
// next along the horizon): face_capacity() rows per S_b vertex, whatever the region; a region
// with fewer faces fills the rest with rows that hold everywhere (0 . p - kAbsentFaceOffset),
// so the sparsity never depends on which region a node is in.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "dockmpc/model/collocation.hpp"
#include "dockmpc/problem.hpp"
#include "dockmpc/region.hpp"
#include "dockmpc/vessel.hpp"
#include "dockmpc/model/dynamics_derivatives.hpp"
#include "nlp/layout.hpp"
#include "nlp/spatial.hpp"
#include "nlp/stage_cost.hpp"
#include "nlp/time_grid.hpp"

namespace dockmpc::internal {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();
// [m] b of a face a node's region does not have: 0 . p - b <= 0 holds everywhere, with a slack far
// from zero (so its barrier term is flat) yet of the order of a harbour (so scaling keeps it tame).
inline constexpr double kAbsentFaceOffset = 1000.0;
// [m/s^2, m/s^2, rad/s^2] how fast an admitted excess over a speed limit (u, v, r) must decay
// (DockingNlp::variable_bounds): 0.01 m/s^2 and 0.01 deg/s^2, a small part of what the thrusters
// give (Northern Clipper: one azimuth 0.29 m/s^2 in surge, the tunnel 0.17 m/s^2 in sway), about
// what its damping alone sheds at Trondheim's limits (0.034 m/s^2 at 3 m/s ahead, 0.022 m/s^2 at
// 1 m/s of sway), so that a plan exists; fast enough that a 0.5 m/s excess is gone within a minute.
inline constexpr double kSpeedExcessDecay[3] = {0.01, 0.01, 0.01 * 3.14159265358979323846 / 180.0};

// The heading target on the branch (psi_d + 2 pi k) nearest `heading`, so the vessel turns the short way.
inline double unwrap_near(double target, double heading) {
  return target + 2.0 * std::numbers::pi * std::round((heading - target) / (2.0 * std::numbers::pi));
}

class DockingNlp {
 public:
  static constexpr int kMaxFaces = 64;  // rows per spatial node and S_b vertex, at most
  explicit DockingNlp(const DockingProblem& problem)
      : model_(problem.vessel),
        region_(ConvexRegion::from_vertices(problem.region, "region")),
        face_capacity_(checked_face_capacity(problem.region_faces, region_)),
        scheme_((validate(problem.transcription), problem.transcription.degree)),
        path_scheme_(scheme_),
        transcription_(problem.transcription),
        envelope_{problem.transcription.braking_reaction_time, problem.transcription.braking_deceleration,
                  problem.transcription.spatial_backoff},
        cost_(model_, resolved_weights(problem.weights, problem.vessel)),
        dynamics_structure_(model_),
        layout_(problem.transcription.intervals, problem.transcription.degree, model_.state_size(),
                model_.control_size(), static_cast<int>(model_.safety_boundary().size()),
                face_capacity_, problem.transcription.spatial, problem.transcription.spatial_slack_penalty > 0.0,
                soft_speed_states(problem)),
        dock_pose_(problem.dock_pose),
        velocity_limit_(problem.velocity_limit),
        astern_limit_(problem.astern_limit),
        initial_state_(StateVector<double>::Zero(model_.state_size())),
        thruster_status_(model_.thruster_count(), ThrusterStatus::kWorking),
        grid_{problem.transcription.intervals, interval_length(), interval_length()} {
    build_hessian_structure();
    node_targets_.setZero(layout_.cost_node_count(), 3);
    set_initial_state(initial_state_);
    node_normals_.setZero(spatial_node_count() * face_capacity_, 2);
    node_offsets_.setZero(spatial_node_count() * face_capacity_);
    set_region(region_);
  }
  // The stage cost keeps a pointer to model_.
  DockingNlp(const DockingNlp&) = delete;
  DockingNlp& operator=(const DockingNlp&) = delete;

  const VesselModel& model() const { return model_; }
  // The problem's region (every node's until set_node_region changes one).
  const ConvexRegion& region() const { return region_; }
  // Rows per spatial node and S_b vertex: the problem's region_faces, or its region's face count.
  int face_capacity() const { return face_capacity_; }
  // Spatial nodes in time order (NlpLayout::spatial_node_number).
  int spatial_node_count() const { return layout_.spatial_node_count(); }
  // [s] from the start of the horizon, on `grid` (this NLP's with some first interval).
  double spatial_node_time(int node, const TimeGrid& grid) const {
    const auto [k, s] = layout_.spatial_slot(node);
    const Node at = layout_.spatial_node(k, s);
    return at.point == 0 ? grid.start(at.interval) : grid.start(k) + scheme_.point(at.point) * grid.length(k);
  }
  // The region node n must keep S_b in. False, changing nothing, when it has more faces than
  // face_capacity(). Nothing is allocated; the sparsity is unchanged.
  bool set_node_region(int node, const ConvexRegion& region) {
    if (node < 0 || node >= spatial_node_count() || region.face_count() > face_capacity_) return false;
    for (int f = 0; f < face_capacity_; ++f) {
      const int row = node * face_capacity_ + f;
      const bool present = f < region.face_count();
      node_normals_.row(row) = present ? Eigen::RowVector2d(region.normals().row(f)) : Eigen::RowVector2d::Zero();
      node_offsets_(row) = present ? region.offsets()(f) : kAbsentFaceOffset;
    }
    return true;
  }
  // Every node's region (false, changing nothing, when it has too many faces).
  bool set_region(const ConvexRegion& region) {
    if (region.face_count() > face_capacity_) return false;
    for (int n = 0; n < spatial_node_count(); ++n) set_node_region(n, region);
    return true;
  }
  const CollocationScheme& scheme() const { return scheme_; }
  const NlpLayout& layout() const { return layout_; }
  const StageCost& cost() const { return cost_; }
  // The uniform interval T / N; the grid may shorten the first one (set_first_interval).
  double interval_length() const { return transcription_.horizon / transcription_.intervals; }
  const TimeGrid& grid() const { return grid_; }
  // The first interval's length [s], in (0, T/N + T/N]; T/N restores the uniform grid.
  void set_first_interval(double length) { grid_.first = length; }
  const StateVector<double>& initial_state() const { return initial_state_; }
  // The disturbance b the plan is made under (VesselModel::state_derivative): a parameter of the
  // NLP, like the initial state; the sparsity does not depend on it.
  void set_disturbance(const Eigen::Vector3d& bias) { disturbance_ = bias; }
  const Eigen::Vector3d& disturbance() const { return disturbance_; }
  // A failed thruster, as its drive reports it: a lost one's force bounds become [0, 0] and it
  // leaves the singularity term; a stuck azimuth's rate bounds become [0, 0] (its angle stays
  // where the initial state has it). Bounds and cost change in place; the sparsity does not.
  void set_thruster_status(int thruster, ThrusterStatus status) {
    thruster_status_[thruster] = status;
    cost_.set_thruster_lost(thruster, status == ThrusterStatus::kLost);
  }
  ThrusterStatus thruster_status(int thruster) const { return thruster_status_[thruster]; }
  // The fault envelope guards against the first failure: once a thruster has failed, the plans
  // use what is left and stop with it (the single-failure criterion has been spent), and the
  // envelope's distance for a further failure can make the NLP infeasible (docs/formulation.md).
  // Its rows' pattern stays; their braking terms are zero.
  bool envelope_acting() const {
    return envelope_.enabled() && std::all_of(thruster_status_.begin(), thruster_status_.end(),
                                               [](ThrusterStatus t) { return t == ThrusterStatus::kWorking; });
  }
  // The pose the cost drives towards (the problem's dock pose unless changed, e.g. to hold);
  // every cost node's target again (forgets targets set node by node).
  void set_dock_pose(const Eigen::Vector3d& pose) {
    dock_pose_ = pose;
    own_targets_ = false;
    set_initial_state(initial_state_);
  }
  const Eigen::Vector3d& dock_pose() const { return dock_pose_; }

  // Cost node n (layout's cost_node(k, j)): the collocation point X(k,j), at this time [s] on `grid`.
  int cost_node_count() const { return layout_.cost_node_count(); }
  double cost_node_time(int node, const TimeGrid& grid) const {
    const Node at = layout_.cost_node_at(node);
    return grid.start(at.interval) + scheme_.point(at.point) * grid.length(at.interval);
  }
  // Node n's own pose target [x, y, psi] (a route's point ahead of the vessel), taken as given
  // (no unwrapping) until set_dock_pose or use_dock_pose_targets. False, changing nothing, for a
  // node out of range or a non-finite pose. The sparsity is unchanged; nothing is allocated.
  bool set_node_target(int node, const Eigen::Vector3d& pose) {
    if (node < 0 || node >= layout_.cost_node_count() || !pose.allFinite()) return false;
    node_targets_.row(node) = pose.transpose();
    own_targets_ = true;
    return true;
  }
  // Back to the dock pose as every node's target (unwrapped near the heading, as set_initial_state says).
  void use_dock_pose_targets() { set_dock_pose(dock_pose_); }
  Eigen::Vector3d node_target(int interval, int point) const {
    return node_targets_.row(layout_.cost_node(interval, point)).transpose();
  }

  // The measured state the horizon starts from, and the dock heading taken on the branch
  // psi_d + 2 pi k nearest `branch_heading` (by default x0's: the short way round) as every
  // cost node's target, unless the nodes have their own (set_node_target).
  void set_initial_state(const StateVector<double>& x0, double branch_heading = kInfinity) {
    initial_state_ = x0;
    cost_.set_berth(dock_pose_.head<2>());
    if (own_targets_) return;
    Eigen::Vector3d target = dock_pose_;
    target(2) = unwrap_near(dock_pose_(2), std::isfinite(branch_heading) ? branch_heading : x0(kHeading));
    node_targets_.rowwise() = target.transpose();
  }

  // Variable bounds: thrust and rate limits on the controls, speed and angle limits on every
  // state node except X(0,0) (fixed by the initial condition), widened on the first interval's
  // nodes to admit X(0,0)'s values; everything else is free. They depend on the initial state:
  // read them after set_initial_state().
  void variable_bounds(double* lower, double* upper) const {
    std::fill(lower, lower + layout_.variable_count(), -kInfinity);
    std::fill(upper, upper + layout_.variable_count(), kInfinity);
    const auto& thrusters = model_.parameters().thrusters;
    auto bound_angles = [&](int first) {
      if (!layout_.soft_speed())
        for (int i = kSurge; i <= kYawRate; ++i) {
          lower[first + i] = speed_lower(i);
          upper[first + i] = speed_upper(i);
        }
      for (int i = 0; i < model_.thruster_count(); ++i) {
        if (model_.angle_state(i) < 0) continue;
        lower[first + model_.angle_state(i)] = thrusters[i].min_angle;
        upper[first + model_.angle_state(i)] = thrusters[i].max_angle;
      }
    };
    // The first interval's nodes admit the initial state's own values: a measured state a little
    // beyond a speed or angle limit (noise, thrust lag, current) would otherwise make the NLP
    // infeasible at once (the campaigns found it: Trondheim in current, astern at 0.52 m/s
    // against 0.5, failed solves of 100 iterations in a row). From the second interval on the
    // limits hold as given.
    auto admit_initial_state = [&](int first) {
      for (int i = kSurge; i < layout_.state_size(); ++i) {
        if (!std::isfinite(lower[first + i]) && !std::isfinite(upper[first + i])) continue;
        lower[first + i] = std::min(lower[first + i], initial_state_(i));
        upper[first + i] = std::max(upper[first + i], initial_state_(i));
      }
    };
    // Beyond the first interval a measured speed beyond its limit stays admitted as it decays at
    // kSpeedExcessDecay: without it the second interval's nodes bind at once, and a vessel 0.1 m/s
    // over a limit with 1 s left of a fixed-grid first interval has no plan (Trondheim in current,
    // run 244 of the thousand: v at -1.08 m/s against 1.0, every solve failed for 29 s and the safe
    // stop left S_b 17 m beyond its region). Within the limits nothing changes.
    auto admit_decaying_excess = [&](int first, double time) {
      if (layout_.soft_speed()) return;
      for (int i = kSurge; i <= kYawRate; ++i) {
        const double decay = kSpeedExcessDecay[i - kSurge] * time;
        if (std::isfinite(upper[first + i])) upper[first + i] = std::max(upper[first + i], initial_state_(i) - decay);
        if (std::isfinite(lower[first + i])) lower[first + i] = std::min(lower[first + i], initial_state_(i) + decay);
      }
    };
    for (int k = 0; k < layout_.intervals(); ++k) {
      for (int j = (k == 0 ? 1 : 0); j <= layout_.degree(); ++j) {
        bound_angles(layout_.state(k, j));
        if (k == 0) admit_initial_state(layout_.state(k, j));
        else admit_decaying_excess(layout_.state(k, j), grid_.start(k) + scheme_.point(j) * grid_.length(k));
      }
      const int u = layout_.control(k);
      for (int i = 0; i < model_.thruster_count(); ++i) {
        const bool lost = thruster_status_[i] == ThrusterStatus::kLost;
        lower[u + model_.force_control(i)] = lost ? 0.0 : thrusters[i].min_force;
        upper[u + model_.force_control(i)] = lost ? 0.0 : thrusters[i].max_force;
      }
      for (int a = 0; a < model_.azimuth_count(); ++a) {
        const int i = model_.azimuth_thruster(a);
        const double rate = thruster_status_[i] == ThrusterStatus::kWorking ? thrusters[i].max_rate : 0.0;
        lower[u + model_.rate_control(a)] = -rate;
        upper[u + model_.rate_control(a)] = rate;
      }
    }
    bound_angles(layout_.final_state());
    admit_decaying_excess(layout_.final_state(), grid_.end());
    if (layout_.soft_spatial())
      for (int k = 0; k < layout_.intervals(); ++k)
        for (int s = 0; s < layout_.spatial_nodes_per_interval(); ++s) lower[layout_.slack(k, s)] = 0.0;
    for_each_speed_slack([&](int, int, int, int slack) { lower[slack] = 0.0; });
  }

  // Sets every slack to the largest violation of its node's rows at z (zero when inside).
  void initialise_slacks(double* z) const {
    for_each_speed_node([&](int k, int s, const Node node) {
      for (int c = 0; c < layout_.speed_count(); ++c) {
        const int i = layout_.speed_state(c);
        const double x = z[layout_.state(node) + i];
        z[layout_.speed_slack(k, s, c)] = std::max({0.0, x - speed_upper(i), speed_lower(i) - x});
      }
    });
    if (!layout_.soft_spatial()) return;
    for (int k = 0; k < layout_.intervals(); ++k) {
      IntervalPath<double> path;
      if (transcription_.path_margin) interval_path(z, k, path);
      for (int s = 0; s < layout_.spatial_nodes_per_interval(); ++s) {
        double worst = 0.0;
        for_each_row_value(k, s, z, path, [&](int, int, double row) { worst = std::max(worst, row); });
        z[layout_.slack(k, s)] = worst;
      }
    }
  }

  // The largest spatial slack of z [m]: how far the plan lets S_b out of its regions (beyond the
  // back-off and the motion margin); 0 with hard spatial constraints.
  double largest_spatial_slack(const double* z) const {
    double largest = 0.0;
    if (!layout_.soft_spatial()) return largest;
    for (int k = 0; k < layout_.intervals(); ++k)
      for (int s = 0; s < layout_.spatial_nodes_per_interval(); ++s) largest = std::max(largest, z[layout_.slack(k, s)]);
    return largest;
  }

  // Equalities are [0, 0]; spatial rows are (-inf, -spatial_backoff].
  void constraint_bounds(double* lower, double* upper) const {
    std::fill(lower, lower + layout_.constraint_count(), 0.0);
    std::fill(upper, upper + layout_.constraint_count(), 0.0);
    for_each_spatial_row([&](int row, Node, int, int) {
      lower[row] = -kInfinity;
      upper[row] = -transcription_.spatial_backoff;
    });
    for_each_speed_node([&](int k, int s, const Node) {
      for (int c = 0; c < layout_.speed_count(); ++c) {
        const int i = layout_.speed_state(c);
        lower[layout_.speed_row(k, s, c, 0)] = -kInfinity;
        upper[layout_.speed_row(k, s, c, 0)] = speed_upper(i);
        lower[layout_.speed_row(k, s, c, 1)] = speed_lower(i);
        upper[layout_.speed_row(k, s, c, 1)] = kInfinity;
      }
    });
  }

  // J = sum_k sum_j h B_j L(X(k,j), U(k)): the cost in physical units by the collocation quadrature.
  template <class Scalar>
  Scalar objective(const Scalar* z) const {
    Scalar total(0.0);
    for (int k = 0; k < layout_.intervals(); ++k)
      for (int j = 1; j <= layout_.degree(); ++j)
        total += grid_.length(k) * scheme_.quadrature(j) * cost_.value(state_of(z, k, j), control_of(z, k), node_target(k, j));
    if (layout_.soft_spatial())
      for (int k = 0; k < layout_.intervals(); ++k)
        for (int s = 0; s < layout_.spatial_nodes_per_interval(); ++s)
          total += transcription_.spatial_slack_penalty * z[layout_.slack(k, s)];
    for_each_speed_slack([&](int, int, int, int slack) { total += transcription_.speed_slack_penalty * z[slack]; });
    return total;
  }

  template <class Scalar>
  void constraints(const Scalar* z, Scalar* g) const {
    const int nx = layout_.state_size();
    for (int i = 0; i < nx; ++i) g[layout_.initial_condition() + i] = z[layout_.initial_state() + i] - initial_state_(i);
    for (int k = 0; k < layout_.intervals(); ++k) {
      const double h = grid_.length(k);
      for (int j = 1; j <= layout_.degree(); ++j) {
        const StateVector<Scalar> f = model_.state_derivative(state_of(z, k, j), control_of(z, k), disturbance_);
        for (int i = 0; i < nx; ++i) {
          Scalar defect = h * f(i);
          for (int r = 0; r <= layout_.degree(); ++r) defect -= scheme_.derivative(r, j) * z[layout_.state(k, r) + i];
          g[layout_.collocation(k, j) + i] = defect;
        }
      }
      for (int i = 0; i < nx; ++i) {
        Scalar gap = z[layout_.state(k + 1, 0) + i];
        for (int r = 0; r <= layout_.degree(); ++r) gap -= scheme_.continuity(r) * z[layout_.state(k, r) + i];
        g[layout_.continuity(k) + i] = gap;
      }
    }
    for (int k = 0; k < layout_.intervals(); ++k) {
      IntervalPath<Scalar> path;
      if (transcription_.path_margin) interval_path(z, k, path);
      for (int s = 0; s < layout_.spatial_nodes_per_interval(); ++s) {
        for_each_row_value(k, s, z, path, [&](int v, int f, Scalar margin) {
          if (layout_.soft_spatial()) margin -= z[layout_.slack(k, s)];
          g[layout_.spatial(k, s, v, f)] = margin;
        });
      }
    }
    for_each_speed_node([&](int k, int s, const Node node) {
      for (int c = 0; c < layout_.speed_count(); ++c) {
        const Scalar& x = z[layout_.state(node) + layout_.speed_state(c)];
        const Scalar& e = z[layout_.speed_slack(k, s, c)];
        g[layout_.speed_row(k, s, c, 0)] = x - e;
        g[layout_.speed_row(k, s, c, 1)] = x + e;
      }
    });
  }

  void objective_gradient(const double* z, double* gradient) const {
    std::fill(gradient, gradient + layout_.variable_count(), 0.0);
    StateVector<double> gx(layout_.state_size());
    ControlVector<double> gu(layout_.control_size());
    for (int k = 0; k < layout_.intervals(); ++k) {
      const double h = grid_.length(k);
      gu.setZero();
      const auto u = control_of(z, k);
      for (int j = 1; j <= layout_.degree(); ++j) {
        gx.setZero();
        cost_.add_gradient(state_of(z, k, j), u, node_target(k, j), h * scheme_.quadrature(j), gx, gu);
        for (int i = 0; i < layout_.state_size(); ++i) gradient[layout_.state(k, j) + i] = gx(i);
      }
      for (int i = 0; i < layout_.control_size(); ++i) gradient[layout_.control(k) + i] = gu(i);
      if (layout_.soft_spatial())
        for (int s = 0; s < layout_.spatial_nodes_per_interval(); ++s)
          gradient[layout_.slack(k, s)] = transcription_.spatial_slack_penalty;
    }
    for_each_speed_slack([&](int, int, int, int slack) { gradient[slack] = transcription_.speed_slack_penalty; });
  }

  template <class Sink>
  void jacobian(const double* z, Sink& sink) const {
    const int nx = layout_.state_size();
    for (int i = 0; i < nx; ++i) sink(layout_.initial_condition() + i, layout_.initial_state() + i, 1.0);
    StateMatrix dfdx;
    StateByControl dfdu;
    for (int k = 0; k < layout_.intervals(); ++k) {
      const double h = grid_.length(k);
      for (int j = 1; j <= layout_.degree(); ++j) {
        dynamics_jacobian(model_, state_of(z, k, j), control_of(z, k), disturbance_, dfdx, dfdu);
        const int row = layout_.collocation(k, j);
        for (int r = 0; r <= layout_.degree(); ++r) {
          if (r == j) {
            for (const auto& [i, c] : dynamics_structure_.state_jacobian)
              sink(row + i, layout_.state(k, j) + c, h * dfdx(i, c) - (i == c ? scheme_.derivative(j, j) : 0.0));
          } else {
            for (int i = 0; i < nx; ++i) sink(row + i, layout_.state(k, r) + i, -scheme_.derivative(r, j));
          }
        }
        for (const auto& [i, c] : dynamics_structure_.control_jacobian)
          sink(row + i, layout_.control(k) + c, h * dfdu(i, c));
      }
      for (int i = 0; i < nx; ++i) {
        sink(layout_.continuity(k) + i, layout_.state(k + 1, 0) + i, 1.0);
        for (int r = 0; r <= layout_.degree(); ++r)
          sink(layout_.continuity(k) + i, layout_.state(k, r) + i, -scheme_.continuity(r));
      }
      // The path margin's bound over interval k, shared by its collocation points' rows.
      std::array<double, kMaxPoseVariables> pose;
      PathCurvatureDerivatives curvature;
      if (transcription_.path_margin) {
        interval_poses(z, k, pose);
        path_curvature_derivatives(path_scheme_, h, pose.data(), curvature, false);
      }
      for (int s = 0; s < layout_.spatial_nodes_per_interval(); ++s) {
        const Node node = layout_.spatial_node(k, s);
        const int x = layout_.state(node);
        const double spacing = node_spacing(k, s);
        const Rotation<double> rotation = rotation_of(z[x + kHeading]);
        // The node is collocation point s + 1: its heading is the pose's there.
        const PathPoint<double> point =
            path_row(s) ? path_point(path_scheme_, h, s + 1, pose.data(), rotation) : PathPoint<double>{};
        // The braking distance's gradient in (psi, u, v), per face (the same for every vertex).
        std::array<Eigen::Vector3d, kMaxFaces> braking;
        for (int f = 0; f < face_capacity_; ++f)
          braking[f] = envelope_acting() ? braking_gradient(envelope_, face_normal(k, s, f), rotation, z[x + kSurge], z[x + kSway])
                                         : Eigen::Vector3d::Zero();
        for (int v = 0; v < static_cast<int>(model_.safety_boundary().size()); ++v) {
          const Eigen::Vector2d& vertex = model_.safety_boundary()[v];
          Eigen::Vector3d motion = Eigen::Vector3d::Zero();
          if (node_motion_margin())
            motion = motion_margin_gradient(spacing, vertex, z[x + kSurge], z[x + kSway], z[x + kYawRate]);
          // The bound's gradient over interval k's poses: the same in every face's row of the vertex.
          PoseVector bound_gradient;
          if (path_row(s))
            bound_gradient = path_scheme_.curvature(s + 1) * h * h *
                             (curvature.translation_gradient + vertex.norm() * curvature.rotation_gradient);
          for (int f = 0; f < face_capacity_; ++f) {
            const int row = layout_.spatial(k, s, v, f);
            const Eigen::Vector2d normal = face_normal(k, s, f);
            const double heading = spatial_derivatives(normal, vertex, rotation).heading + braking[f](0);
            if (path_row(s)) {
              // Every pose of interval k: the bound's and the slope's, the face's own at its node.
              const int j = s + 1;
              PoseVector gradient = bound_gradient;
              add_path_slope_derivatives(path_scheme_, h, point, normal, vertex, 1.0, &gradient, nullptr);
              gradient(pose_slot(j, 0)) += normal.x();
              gradient(pose_slot(j, 1)) += normal.y();
              gradient(pose_slot(j, 2)) += heading;
              for (int r = 0; r <= layout_.degree(); ++r)
                for (int c = 0; c < 3; ++c) sink(row, layout_.state(k, r) + c, gradient(pose_slot(r, c)));
            } else {
              sink(row, x + kNorth, normal.x());
              sink(row, x + kEast, normal.y());
              sink(row, x + kHeading, heading);
            }
            if (node_motion_margin() || envelope_.enabled())
              for (int i = 0; i < 3; ++i) sink(row, x + kSurge + i, motion(i) + (i < 2 ? braking[f](1 + i) : 0.0));
            if (layout_.soft_spatial()) sink(row, layout_.slack(k, s), -1.0);
          }
        }
      }
    }
    for_each_speed_node([&](int k, int s, const Node node) {
      for (int c = 0; c < layout_.speed_count(); ++c)
        for (int side = 0; side < 2; ++side) {
          const int row = layout_.speed_row(k, s, c, side);
          sink(row, layout_.state(node) + layout_.speed_state(c), 1.0);
          sink(row, layout_.speed_slack(k, s, c), side == 0 ? -1.0 : 1.0);
        }
    });
  }

  template <class Sink>
  void hessian(const double* z, double objective_factor, const double* multipliers, Sink& sink) const {
    const int nx = layout_.state_size(), nu = layout_.control_size();
    StateMatrix hxx;
    ControlByState hux;
    ControlMatrix huu;
    // With the path margin every pose-pose entry of interval k's nodes is written from one block
    // (lower triangle), X(k,0)'s (psi, psi) from interval k - 1's end rows carried into it.
    const bool path = transcription_.path_margin;
    const int poses = 3 * (layout_.degree() + 1);
    std::array<double, kMaxPoseVariables> pose;
    PathCurvatureDerivatives curvature;
    PoseMatrix block;
    double carried = 0.0;
    for (int k = 0; k < layout_.intervals(); ++k) {
      const double h = grid_.length(k);
      huu.setZero(nu, nu);
      const auto u = control_of(z, k);
      if (path) {
        interval_poses(z, k, pose);
        path_curvature_derivatives(path_scheme_, h, pose.data(), curvature);
        block.setZero(poses, poses);
        block(pose_slot(0, 2), pose_slot(0, 2)) = carried;
      }
      for (int j = 1; j <= layout_.degree(); ++j) {
        hxx.setZero(nx, nx);
        hux.setZero(nu, nx);
        const auto x = state_of(z, k, j);
        cost_.add_hessian(x, objective_factor * h * scheme_.quadrature(j), hxx, huu);
        const Eigen::Map<const Eigen::VectorXd> lambda(multipliers + layout_.collocation(k, j), nx);
        add_dynamics_hessian(model_, x, u, disturbance_, lambda, h, hxx, hux);
        // The node's heading's rotation, read by its spatial rows and its path rows.
        const Rotation<double> rotation =
            spatial_at_collocation_points() || path ? rotation_of(x[kHeading]) : Rotation<double>{1.0, 0.0};
        if (spatial_at_collocation_points()) add_spatial_hessian(z, multipliers, k, j - 1, rotation, hxx);
        if (path) {
          for (int c = 0; c < 3; ++c)
            for (int r = c; r < 3; ++r) block(pose_slot(j, r), pose_slot(j, c)) += hxx(r, c);
          add_path_hessian(multipliers, k, j - 1, pose.data(), rotation, curvature, block);
        }
        const int first = layout_.state(k, j);
        for (const auto& [r, c] : state_hessian_) sink(first + r, first + c, hxx(r, c));
        for (const auto& [r, c] : control_state_hessian_) sink(layout_.control(k) + r, first + c, hux(r, c));
      }
      for (const auto& [r, c] : control_hessian_) sink(layout_.control(k) + r, layout_.control(k) + c, huu(r, c));
      hxx.setZero(nx, nx);
      add_spatial_hessian(z, multipliers, k, layout_.spatial_nodes_per_interval() - 1,
                          rotation_of(z[layout_.state(k + 1, 0) + kHeading]), hxx);
      const int end = layout_.state(k + 1, 0);
      for (const auto& [r, c] : interval_end_hessian_) sink(end + r, end + c, hxx(r, c));
      if (path) {
        carried = hxx(kHeading, kHeading);
        for (int c = 0; c < poses; ++c)
          for (int r = c; r < poses; ++r) sink(layout_.state(k, r / 3) + r % 3, layout_.state(k, c / 3) + c % 3, block(r, c));
      }
    }
    if (path) sink(layout_.final_state() + kHeading, layout_.final_state() + kHeading, carried);
  }

 private:
  template <class Scalar>
  Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> state_of(const Scalar* z, int k, int j) const {
    return {z + layout_.state(k, j), layout_.state_size()};
  }
  template <class Scalar>
  Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> control_of(const Scalar* z, int k) const {
    return {z + layout_.control(k), layout_.control_size()};
  }
  Eigen::Vector2d face_normal(int k, int s, int face) const {
    return node_normals_.row(layout_.spatial_node_number(k, s) * face_capacity_ + face).transpose();
  }
  double face_offset(int k, int s, int face) const {
    return node_offsets_(layout_.spatial_node_number(k, s) * face_capacity_ + face);
  }
  static int checked_face_capacity(int requested, const ConvexRegion& region) {
    if (region.face_count() > kMaxFaces)
      throw std::invalid_argument("region: at most " + std::to_string(kMaxFaces) + " faces, got " +
                                  std::to_string(region.face_count()));
    if (requested == 0) return region.face_count();
    if (requested < region.face_count() || requested > kMaxFaces)
      throw std::invalid_argument("region_faces: must be 0 or in [" + std::to_string(region.face_count()) +
                                  " (the region's faces), " + std::to_string(kMaxFaces) + "], got " + std::to_string(requested));
    return requested;
  }
  bool spatial_at_collocation_points() const { return layout_.spatial_nodes_per_interval() > 1; }
  // The node-local motion margin acts unless the path margin replaces it.
  bool node_motion_margin() const { return transcription_.motion_margin && !transcription_.path_margin; }
  // Spatial node s of interval k carries the path margin: a collocation point's (s < d).
  bool path_row(int s) const { return transcription_.path_margin && s < layout_.degree(); }
  // Interval k's node poses [x, y, psi] for r = 0..d, in PathMarginScheme's local order.
  template <class Scalar>
  void interval_poses(const Scalar* z, int k, std::array<Scalar, kMaxPoseVariables>& pose) const {
    for (int r = 0; r <= layout_.degree(); ++r)
      for (int c = 0; c < 3; ++c) pose[pose_slot(r, c)] = z[layout_.state(k, r) + c];
  }
  // Interval k's poses and the path margin's bound M's parts over them: what every row of its
  // collocation points shares (path_curvature).
  template <class Scalar>
  struct IntervalPath {
    std::array<Scalar, kMaxPoseVariables> pose;
    Scalar translation, rotation;
  };
  template <class Scalar>
  void interval_path(const Scalar* z, int k, IntervalPath<Scalar>& path) const {
    interval_poses(z, k, path.pose);
    path_curvature(path_scheme_, grid_.length(k), path.pose.data(), path.translation, path.rotation);
  }

  // The time of spatial node s of interval k on this NLP's grid, and the wider of its gaps to the
  // spatial nodes before and after it (before the first: t = 0, where the state is the measured
  // one; after the last: none): the spacing its motion margin covers on either side.
  double node_time(int k, int s) const { return spatial_node_time(layout_.spatial_node_number(k, s), grid_); }
  double node_spacing(int k, int s) const {
    const int node = layout_.spatial_node_number(k, s);
    const double here = spatial_node_time(node, grid_);
    double widest = here - (node == 0 ? 0.0 : spatial_node_time(node - 1, grid_));
    if (node + 1 < spatial_node_count()) widest = std::max(widest, spatial_node_time(node + 1, grid_) - here);
    return widest;
  }

  // Row (k, s, v, f)'s value at the state x of its node is face_row + vertex_motion_margin: the
  // face's margin of the vertex, and the motion margin that keeps the vertex inside between the
  // nodes (Transcription::motion_margin; zero without it), the same for every face of a vertex.
  template <class Scalar>
  Scalar face_row(int k, int s, int v, int f, const Scalar* x, const Rotation<Scalar>& rotation) const {
    return spatial_margin(face_normal(k, s, f), face_offset(k, s, f), model_.safety_boundary()[v], x[kNorth], x[kEast],
                          rotation);
  }
  template <class Scalar>
  Scalar vertex_motion_margin(int k, int s, int v, const Scalar* x) const {
    if (!node_motion_margin()) return Scalar(0.0);
    return motion_margin(node_spacing(k, s), model_.safety_boundary()[v], x[kSurge], x[kSway], x[kYawRate]);
  }
  // Visits every row (v, f) of spatial node (k, s) with its value at z (before the slack):
  // face_row + vertex_motion_margin (or, at a collocation point with the path margin, the path
  // margin of interval k's polynomials, from `path`: interval_path(z, k)) + the fault envelope's
  // braking distance towards face f (zero without the envelope; the same in every vertex's row of a face).
  template <class Scalar, class Visit>
  void for_each_row_value(int k, int s, const Scalar* z, const IntervalPath<Scalar>& path, Visit&& visit) const {
    const Scalar* x = z + layout_.state(layout_.spatial_node(k, s));
    const Rotation<Scalar> rotation = rotation_of(x[kHeading]);
    std::array<Scalar, kMaxFaces> braking;
    for (int f = 0; f < face_capacity_; ++f)
      braking[f] = envelope_acting() ? braking_distance(envelope_, face_normal(k, s, f), rotation, x[kSurge], x[kSway])
                                       : Scalar(0.0);
    const bool on_path = path_row(s);
    const PathPoint<Scalar> point = on_path ? path_point(path_scheme_, grid_.length(k), s + 1, path.pose.data()) : PathPoint<Scalar>{};
    for (int v = 0; v < static_cast<int>(model_.safety_boundary().size()); ++v) {
      const Eigen::Vector2d& vertex = model_.safety_boundary()[v];
      const Scalar motion = vertex_motion_margin(k, s, v, x);
      for (int f = 0; f < face_capacity_; ++f) {
        Scalar value = face_row(k, s, v, f, x, rotation) + motion + braking[f];
        if (on_path)
          value += path_margin(path_scheme_, grid_.length(k), point, face_normal(k, s, f), vertex, path.translation, path.rotation);
        visit(v, f, value);
      }
    }
  }

  // The speed limits as bounds on state i (u, v or r): [-limit, limit], surge at least -astern.
  double speed_upper(int i) const { return velocity_limit_(i - kSurge); }
  double speed_lower(int i) const {
    return i == kSurge ? -std::min(velocity_limit_(0), astern_limit_) : -velocity_limit_(i - kSurge);
  }
  // The limited speeds (u, v, r) when the transcription softens them (speed_slack_penalty > 0).
  static std::vector<int> soft_speed_states(const DockingProblem& problem) {
    std::vector<int> speeds;
    if (!(problem.transcription.speed_slack_penalty > 0.0)) return speeds;
    for (int i = 0; i < 3; ++i)
      if (std::isfinite(problem.velocity_limit(i)) || (i == 0 && std::isfinite(problem.astern_limit))) speeds.push_back(kSurge + i);
    return speeds;
  }
  template <class Visit>
  void for_each_speed_node(Visit&& visit) const {
    if (!layout_.soft_speed()) return;
    for (int k = 0; k < layout_.intervals(); ++k)
      for (int s = 0; s < layout_.speed_nodes_per_interval(); ++s) visit(k, s, layout_.speed_node(k, s));
  }
  template <class Visit>
  void for_each_speed_slack(Visit&& visit) const {
    for_each_speed_node([&](int k, int s, const Node) {
      for (int c = 0; c < layout_.speed_count(); ++c) visit(k, s, c, layout_.speed_slack(k, s, c));
    });
  }

  template <class Visit>
  void for_each_spatial_row(Visit&& visit) const {
    for (int k = 0; k < layout_.intervals(); ++k)
      for (int s = 0; s < layout_.spatial_nodes_per_interval(); ++s)
        for (int v = 0; v < static_cast<int>(model_.safety_boundary().size()); ++v)
          for (int f = 0; f < face_capacity_; ++f) visit(layout_.spatial(k, s, v, f), layout_.spatial_node(k, s), v, f);
  }

  // Adds sum_rows multiplier * (d2g/dpsi2 into hxx(psi, psi), and the motion margin's Hessian
  // into the (u, v, r) block) of spatial node s of interval k.
  // `rotation`: the node's heading's.
  void add_spatial_hessian(const double* z, const double* multipliers, int k, int s, const Rotation<double>& rotation,
                           StateMatrix& hxx) const {
    const double* x = z + layout_.state(layout_.spatial_node(k, s));
    const double spacing = node_motion_margin() ? node_spacing(k, s) : 0.0;
    double sum = 0.0;
    std::array<double, kMaxFaces> face_sum{};  // the braking distance is the same in every vertex's row of a face
    for (int v = 0; v < static_cast<int>(model_.safety_boundary().size()); ++v) {
      const Eigen::Vector2d& vertex = model_.safety_boundary()[v];
      double vertex_sum = 0.0;  // the motion margin is the same in every face's row of a vertex
      for (int f = 0; f < face_capacity_; ++f) {
        const double multiplier = multipliers[layout_.spatial(k, s, v, f)];
        sum += multiplier * spatial_derivatives(face_normal(k, s, f), vertex, rotation).heading_second;
        vertex_sum += multiplier;
        face_sum[f] += multiplier;
      }
      if (node_motion_margin() && vertex_sum != 0.0)
        hxx.block<3, 3>(kSurge, kSurge) +=
            vertex_sum * motion_margin_derivatives(spacing, vertex, x[kSurge], x[kSway], x[kYawRate]).hessian;
    }
    hxx(kHeading, kHeading) += sum;
    if (!envelope_acting()) return;
    static_assert(kSurge == kHeading + 1 && kSway == kHeading + 2);
    for (int f = 0; f < face_capacity_; ++f)
      if (face_sum[f] != 0.0)
        hxx.block<3, 3>(kHeading, kHeading) +=
            face_sum[f] * braking_derivatives(envelope_, face_normal(k, s, f), rotation, x[kSurge], x[kSway]).hessian;
  }

  // Adds sum_rows multiplier * the path margin's Hessian over interval k's poses, for the rows of
  // its collocation point s + 1.
  // `rotation`: psi_{s+1}'s.
  void add_path_hessian(const double* multipliers, int k, int s, const double* pose, const Rotation<double>& rotation,
                        const PathCurvatureDerivatives& curvature, PoseMatrix& block) const {
    const int j = s + 1;
    const double h = grid_.length(k);
    const PathPoint<double> point = path_point(path_scheme_, h, j, pose, rotation);
    double total = 0.0, radius_weighted = 0.0;
    for (int v = 0; v < static_cast<int>(model_.safety_boundary().size()); ++v) {
      const Eigen::Vector2d& vertex = model_.safety_boundary()[v];
      for (int f = 0; f < face_capacity_; ++f) {
        const double multiplier = multipliers[layout_.spatial(k, s, v, f)];
        if (multiplier == 0.0) continue;
        total += multiplier;
        radius_weighted += multiplier * vertex.norm();
        add_path_slope_derivatives(path_scheme_, h, point, face_normal(k, s, f), vertex, multiplier, nullptr, &block);
      }
    }
    const double scale = path_scheme_.curvature(j) * h * h;
    block += scale * (total * curvature.translation_hessian + radius_weighted * curvature.rotation_hessian);
  }

  // Which entries of a collocation node's Hessian blocks can be nonzero (lower triangle of the
  // state block): the cost's diagonal, position and angle blocks, the rotation terms, the
  // T(alpha) f terms.
  void build_hessian_structure() {
    const int nx = model_.state_size();
    for (int c = 0; c < nx; ++c) {
      for (int r = c; r < nx; ++r) {
        const bool diagonal = r == c;
        const bool rotation = c == kHeading && (r == kSurge || r == kSway);
        const bool motion = node_motion_margin() && c >= kSurge && c <= kYawRate && r > c && r <= kYawRate;
        const bool braking = envelope_.enabled() && c >= kHeading && r > c && r <= kSway;
        const bool position = c == kNorth && r == kEast && cost_.weights().berth_weight > 0.0;  // the berth pull
        const bool angles = r >= kFirstAngle && c >= kFirstAngle;
        const bool in_pose_block = transcription_.path_margin && r <= kHeading;  // written by the interval's block
        if ((diagonal || rotation || position || angles || motion || braking) && !in_pose_block) state_hessian_.emplace_back(r, c);
      }
    }
    // An interval end's state enters only its spatial rows: the heading, the motion margin's
    // (u, v, r) and the braking distance's (psi, u, v).
    for (int c = kHeading; c <= kYawRate; ++c)
      for (int r = c; r <= kYawRate; ++r) {
        const bool motion = node_motion_margin() && c >= kSurge;
        const bool braking = envelope_.enabled() && r <= kSway;
        // (psi, psi) always, but with the path margin it is carried into the next interval's pose block.
        const bool psi_psi = r == kHeading && c == kHeading;
        if (psi_psi ? !transcription_.path_margin : (motion || braking)) interval_end_hessian_.emplace_back(r, c);
      }
    for (int i = 0; i < model_.thruster_count(); ++i) {
      if (model_.angle_state(i) >= 0) control_state_hessian_.emplace_back(model_.force_control(i), model_.angle_state(i));
      control_hessian_.emplace_back(model_.force_control(i), model_.force_control(i));
    }
  }

  VesselModel model_;
  ConvexRegion region_;
  int face_capacity_;
  // Per spatial node, face_capacity_ rows of A_s and b_s (absent faces: zero normal).
  Eigen::Matrix<double, Eigen::Dynamic, 2> node_normals_;
  Eigen::VectorXd node_offsets_;
  CollocationScheme scheme_;
  PathMarginScheme path_scheme_;
  Transcription transcription_;
  BrakingEnvelope envelope_;  // the fault envelope (Transcription::braking_deceleration; off at 0)
  StageCost cost_;
  DynamicsStructure dynamics_structure_;
  NlpLayout layout_;
  Eigen::Vector3d dock_pose_;
  // Per cost node, its pose target; own_targets_: set node by node, not from the dock pose.
  Eigen::Matrix<double, Eigen::Dynamic, 3> node_targets_;
  bool own_targets_ = false;
  Eigen::Vector3d velocity_limit_;
  double astern_limit_;
  StateVector<double> initial_state_;
  std::vector<ThrusterStatus> thruster_status_;
  Eigen::Vector3d disturbance_ = Eigen::Vector3d::Zero();
  TimeGrid grid_;
  LocalPattern state_hessian_, control_state_hessian_, control_hessian_, interval_end_hessian_;
};

}  // namespace dockmpc::internal
