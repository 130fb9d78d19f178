// The one place that knows how the docking NLP's variables and constraints are ordered.
//
// Variables, interval by interval: [X(k,0), X(k,1) .. X(k,d), U(k)] for k = 0..N-1, then the
// final state X(N,0). X(k,0) is the state at the start of interval k, X(k,j) (j = 1..d) at its
// collocation points; U(k) is the control held over interval k. With soft spatial constraints,
// one slack per spatial node follows (interval-major), shared by all rows of that node; with soft
// speed limits, one slack per speed node and limited speed (interval-major, node, speed).
// Constraints: the initial condition X(0,0) = x0 first, then per interval k: the collocation
// equations at j = 1..d, the continuity equation X(k+1,0) = sum_r D_r X(k,r), the spatial
// rows of that interval's spatial nodes (vertex-major, face-minor), and with soft speed limits
// two rows per speed node and limited speed (x - e <= upper, x + e >= lower).
// Every helper returns the first index of its block and checks its arguments in debug builds.
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <vector>

#include "dockmpc/problem.hpp"

namespace dockmpc::internal {

// A state node: X(interval, point), point 0 being the interval start.
struct Node {
  int interval;
  int point;
};

// A spatial node by its interval and its place s among that interval's spatial nodes.
struct SpatialSlot {
  int interval;
  int s;
};

class NlpLayout {
 public:
  NlpLayout(int intervals, int degree, int state_size, int control_size, int hull_vertices,
            int region_faces, SpatialPlacement placement, bool soft_spatial = false, std::vector<int> soft_speeds = {})
      : soft_spatial_(soft_spatial),
        soft_speeds_(std::move(soft_speeds)),
        intervals_(intervals),
        degree_(degree),
        state_size_(state_size),
        control_size_(control_size),
        spatial_rows_per_node_(hull_vertices * region_faces),
        region_faces_(region_faces),
        spatial_nodes_per_interval_(placement == SpatialPlacement::kIntervalEnds ? 1 : degree + 1),
        variable_stride_((degree + 1) * state_size + control_size),
        constraint_stride_((degree + 1) * state_size + spatial_nodes_per_interval_ * spatial_rows_per_node_ +
                           2 * speed_nodes_per_interval() * speed_count()) {}

  int intervals() const { return intervals_; }
  int degree() const { return degree_; }
  int state_size() const { return state_size_; }
  int control_size() const { return control_size_; }
  int variable_count() const { return first_speed_slack() + speed_slack_count(); }
  int constraint_count() const { return state_size_ + intervals_ * constraint_stride_; }

  // Variables.
  int state(int interval, int point) const {
    assert((interval >= 0 && interval < intervals_ && point >= 0 && point <= degree_) ||
           (interval == intervals_ && point == 0));
    return interval * variable_stride_ + point * state_size_;
  }
  int state(Node node) const { return state(node.interval, node.point); }
  int initial_state() const { return state(0, 0); }
  int final_state() const { return state(intervals_, 0); }
  int control(int interval) const {
    assert(interval >= 0 && interval < intervals_);
    return interval * variable_stride_ + (degree_ + 1) * state_size_;
  }

  bool soft_spatial() const { return soft_spatial_; }
  int slack_count() const { return intervals_ * spatial_nodes_per_interval_; }
  // The slack of spatial node s of interval k (soft spatial constraints only).
  int slack(int interval, int s) const {
    assert(soft_spatial_ && interval >= 0 && interval < intervals_ && s >= 0 && s < spatial_nodes_per_interval_);
    return first_slack() + interval * spatial_nodes_per_interval_ + s;
  }

  // Soft speed limits: the state indices of the limited speeds (u, v, r), each relaxed at every
  // speed node, X(k,1..d) and X(k+1,0) (every state node after t = 0), by a slack e >= 0.
  bool soft_speed() const { return !soft_speeds_.empty(); }
  int speed_count() const { return static_cast<int>(soft_speeds_.size()); }
  int speed_state(int speed) const { return soft_speeds_[speed]; }
  int speed_nodes_per_interval() const { return degree_ + 1; }
  int speed_slack_count() const { return intervals_ * speed_nodes_per_interval() * speed_count(); }
  // Speed node s of interval k: its collocation points, then its end X(k+1,0).
  Node speed_node(int interval, int s) const {
    assert(s >= 0 && s <= degree_);
    return s == degree_ ? Node{interval + 1, 0} : Node{interval, s + 1};
  }
  int speed_slack(int interval, int s, int speed) const {
    assert(interval >= 0 && interval < intervals_ && s >= 0 && s <= degree_ && speed >= 0 && speed < speed_count());
    return first_speed_slack() + (interval * speed_nodes_per_interval() + s) * speed_count() + speed;
  }

  // A variable by the block it belongs to, for traces: "X(k,j)[i]", "U(k)[i]", "slack(k,s)",
  // "speed_slack(k,s,c)" (i the state's or control's index, c the limited speed's).
  std::string describe_variable(int index) const {
    assert(index >= 0 && index < variable_count());
    auto text = [](const char* name, const std::vector<int>& arguments, int element) {
      std::string out = std::string(name) + "(";
      for (std::size_t a = 0; a < arguments.size(); ++a) out += std::to_string(arguments[a]) + (a + 1 < arguments.size() ? "," : ")");
      return element < 0 ? out : out + "[" + std::to_string(element) + "]";
    };
    if (index >= first_speed_slack()) {
      const int offset = index - first_speed_slack(), per_interval = speed_nodes_per_interval() * speed_count();
      return text("speed_slack", {offset / per_interval, offset % per_interval / speed_count(), offset % speed_count()}, -1);
    }
    if (index >= first_slack())
      return text("slack", {(index - first_slack()) / spatial_nodes_per_interval_, (index - first_slack()) % spatial_nodes_per_interval_}, -1);
    const int interval = index / variable_stride_, offset = index % variable_stride_;
    if (interval == intervals_ || offset < (degree_ + 1) * state_size_)
      return text("X", {interval, offset / state_size_}, offset % state_size_);
    return text("U", {interval}, offset - (degree_ + 1) * state_size_);
  }

  // Constraints.
  int initial_condition() const { return 0; }
  // The rows of interval k: its collocation, continuity and spatial rows, contiguous.
  int interval_constraints(int interval) const {
    assert(interval >= 0 && interval < intervals_);
    return state_size_ + interval * constraint_stride_;
  }
  int constraints_per_interval() const { return constraint_stride_; }
  int collocation(int interval, int point) const {
    assert(interval >= 0 && interval < intervals_ && point >= 1 && point <= degree_);
    return interval_constraints(interval) + (point - 1) * state_size_;
  }
  int continuity(int interval) const {
    assert(interval >= 0 && interval < intervals_);
    return interval_constraints(interval) + degree_ * state_size_;
  }
  // The cost nodes: the collocation points X(k,j), j = 1..d, where the quadrature evaluates the
  // stage cost, each with its own pose target (a route hands them out along the horizon).
  int cost_node_count() const { return intervals_ * degree_; }
  int cost_node(int interval, int point) const {
    assert(interval >= 0 && interval < intervals_ && point >= 1 && point <= degree_);
    return interval * degree_ + point - 1;
  }
  Node cost_node_at(int node) const {
    assert(node >= 0 && node < cost_node_count());
    return {node / degree_, node % degree_ + 1};
  }
  int spatial_nodes_per_interval() const { return spatial_nodes_per_interval_; }
  // The s-th spatial node of interval k: its collocation points first (when imposed there),
  // then its end X(k+1,0).
  Node spatial_node(int interval, int s) const {
    assert(s >= 0 && s < spatial_nodes_per_interval_);
    if (s == spatial_nodes_per_interval_ - 1) return {interval + 1, 0};
    return {interval, s + 1};
  }
  // Spatial nodes numbered in time order over the horizon: n = k * spatial_nodes_per_interval() + s.
  int spatial_node_count() const { return intervals_ * spatial_nodes_per_interval_; }
  int spatial_node_number(int interval, int s) const {
    assert(interval >= 0 && interval < intervals_ && s >= 0 && s < spatial_nodes_per_interval_);
    return interval * spatial_nodes_per_interval_ + s;
  }
  // The interval k and place s of spatial node n (spatial_node_number's inverse).
  SpatialSlot spatial_slot(int node) const {
    assert(node >= 0 && node < spatial_node_count());
    return {node / spatial_nodes_per_interval_, node % spatial_nodes_per_interval_};
  }
  // The state nodes in time order, X(0,0) .. X(N-1,d) then X(N,0): a solution's trajectory samples.
  int state_node_count() const { return intervals_ * (degree_ + 1) + 1; }
  int spatial(int interval, int s, int vertex, int face) const {
    assert(interval >= 0 && interval < intervals_);
    return interval_constraints(interval) + (degree_ + 1) * state_size_ + s * spatial_rows_per_node_ +
           vertex * region_faces_ + face;
  }
  // Row `side` (0: x - e <= upper, 1: x + e >= lower) of speed `speed` at speed node s of interval k.
  int speed_row(int interval, int s, int speed, int side) const {
    assert(interval >= 0 && interval < intervals_ && s >= 0 && s <= degree_ && speed >= 0 && speed < speed_count());
    return interval_constraints(interval) + (degree_ + 1) * state_size_ +
           spatial_nodes_per_interval_ * spatial_rows_per_node_ + 2 * (s * speed_count() + speed) + side;
  }

 private:
  int first_slack() const { return intervals_ * variable_stride_ + state_size_; }
  int first_speed_slack() const { return first_slack() + (soft_spatial_ ? slack_count() : 0); }

  bool soft_spatial_;
  std::vector<int> soft_speeds_;
  int intervals_, degree_, state_size_, control_size_;
  int spatial_rows_per_node_, region_faces_, spatial_nodes_per_interval_;
  int variable_stride_, constraint_stride_;
};

}  // namespace dockmpc::internal
