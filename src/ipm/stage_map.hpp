// Where every variable, constraint row, Jacobian entry and Hessian entry of the docking NLP lies
// in the stage structure that the Riccati recursion works on (docs/formulation.md, "Structured
// interior-point solver").
//
// Stage k = 0..N holds the vector w_k = [s_k | v_k | e_k] (y_k = [s_k | v_k] stays in the recursion):
//   s_k  the state at the start of interval k, X(k,0) (the final state X(N,0) for k = N);
//   e_k  the collocation states X(k,1..d), eliminated through their collocation rows (k < N);
//   v_k  the free variables: U(k) (k < N) and the slacks of the spatial and speed nodes that lie
//        in interval k's time (a node X(k+1,0) at an interval end belongs to stage k+1).
// Rows: the initial condition acts on s_0; interval k's collocation rows on stage k
// (square in e_k); its continuity rows link stage k to s_{k+1}; every inequality row (the
// spatial rows) touches one stage only, so its barrier term condenses into that stage's Hessian.
// Everything is recorded once, at construction, from the recorded sparsity patterns; a
// pattern that does not fit the structure throws std::logic_error.
#pragma once

#include <stdexcept>
#include <vector>

#include "nlp/scaled_nlp.hpp"

namespace dockmpc::internal {

struct StageDimensions {
  int state = 0;       // s_k
  int eliminated = 0;  // e_k
  int free = 0;        // v_k
  int size() const { return state + eliminated + free; }
  int kept() const { return state + free; }  // y_k = [s_k | v_k], first in w_k; e_k follows
};

// The place of an entry in a stage's dense blocks.
struct StageEntry {
  int stage = -1;
  int local = -1;  // position in w_k
};

class StageMap {
 public:
  enum class RowKind { kInitial, kCollocation, kContinuity, kInequality };
  struct RowPlace {
    RowKind kind;
    int stage;  // the interval for collocation and continuity rows, the stage for inequalities
    int local;  // row within its block (initial, collocation, continuity); position in inequality_rows()
  };
  // One Jacobian entry: its row's block and the column's place in the stage it touches.
  struct JacobianPlace {
    RowKind kind;
    int stage;     // the stage of the column
    int row;       // local row in its block (initial/collocation/continuity), the inequality's index otherwise
    int local;     // local column in w_stage
    bool next;     // a continuity entry on s_{k+1} (stage = k + 1)
  };
  struct HessianPlace {
    int stage, row, col;  // local, in w_stage
  };

  explicit StageMap(const ScaledNlp& nlp) {
    const NlpLayout& layout = nlp.nlp().layout();
    const int N = layout.intervals(), nx = layout.state_size(), d = layout.degree();
    stages_.resize(N + 1);
    variable_place_.assign(nlp.variable_count(), StageEntry{});
    auto owner_of_slack = [&](int k, int s) { return layout.spatial_node(k, s).interval; };
    for (int k = 0; k <= N; ++k) {
      stages_[k].state = nx;
      stages_[k].eliminated = k < N ? d * nx : 0;
      stages_[k].free = k < N ? layout.control_size() : 0;
    }
    if (layout.soft_spatial())
      for (int k = 0; k < N; ++k)
        for (int s = 0; s < layout.spatial_nodes_per_interval(); ++s) ++stages_[owner_of_slack(k, s)].free;
    for (int k = 0; k < N; ++k)
      for (int s = 0; s < layout.speed_nodes_per_interval(); ++s) stages_[layout.speed_node(k, s).interval].free += layout.speed_count();
    std::vector<int> next_free(N + 1);
    for (int k = 0; k <= N; ++k) {
      for (int i = 0; i < nx; ++i) variable_place_[layout.state(k, 0) + i] = {k, i};
      if (k == N) break;
      for (int j = 1; j <= d; ++j)
        for (int i = 0; i < nx; ++i) variable_place_[layout.state(k, j) + i] = {k, stages_[k].kept() + (j - 1) * nx + i};
      for (int i = 0; i < layout.control_size(); ++i) variable_place_[layout.control(k) + i] = {k, nx + i};
      next_free[k] = layout.control_size();
    }
    if (layout.soft_spatial())
      for (int k = 0; k < N; ++k)
        for (int s = 0; s < layout.spatial_nodes_per_interval(); ++s) {
          const int owner = owner_of_slack(k, s);
          variable_place_[layout.slack(k, s)] = {owner, nx + next_free[owner]++};
        }
    for (int k = 0; k < N; ++k)
      for (int s = 0; s < layout.speed_nodes_per_interval(); ++s)
        for (int c = 0; c < layout.speed_count(); ++c) {
          const int owner = layout.speed_node(k, s).interval;
          variable_place_[layout.speed_slack(k, s, c)] = {owner, nx + next_free[owner]++};
        }
    for (const StageEntry& place : variable_place_)
      if (place.stage < 0) throw std::logic_error("StageMap: a variable has no stage");

    // Rows.
    std::vector<double> zl(nlp.variable_count()), zu(nlp.variable_count()), gl(nlp.constraint_count()),
        gu(nlp.constraint_count());
    nlp.bounds(zl.data(), zu.data(), gl.data(), gu.data());
    row_place_.assign(nlp.constraint_count(), RowPlace{RowKind::kInequality, -1, -1});
    for (int i = 0; i < nx; ++i) row_place_[layout.initial_condition() + i] = {RowKind::kInitial, 0, i};
    for (int k = 0; k < N; ++k) {
      for (int j = 1; j <= d; ++j)
        for (int i = 0; i < nx; ++i) row_place_[layout.collocation(k, j) + i] = {RowKind::kCollocation, k, (j - 1) * nx + i};
      for (int i = 0; i < nx; ++i) row_place_[layout.continuity(k) + i] = {RowKind::kContinuity, k, i};
    }
    for (int r = 0; r < nlp.constraint_count(); ++r) {
      const bool equality = gl[r] == gu[r];
      if (row_place_[r].kind != RowKind::kInequality) {
        if (!equality) throw std::logic_error("StageMap: a dynamics row is not an equality");
        continue;
      }
      if (equality) throw std::logic_error("StageMap: an equality row outside the dynamics");
      row_place_[r].local = static_cast<int>(inequality_rows_.size());
      inequality_rows_.push_back(r);
    }

    // Jacobian entries.
    const SparsityPattern& jac = nlp.jacobian_pattern();
    jacobian_place_.resize(jac.size());
    for (int e = 0; e < jac.size(); ++e) {
      RowPlace& row = row_place_[jac.rows[e]];
      const StageEntry col = variable_place_[jac.cols[e]];
      JacobianPlace& place = jacobian_place_[e];
      place = {row.kind, col.stage, row.local, col.local, false};
      switch (row.kind) {
        case RowKind::kInitial:
          if (col.stage != 0 || col.local >= nx) throw std::logic_error("StageMap: initial condition off s_0");
          break;
        case RowKind::kCollocation:
          if (col.stage != row.stage) throw std::logic_error("StageMap: a collocation row leaves its interval");
          break;
        case RowKind::kContinuity:
          if (col.stage == row.stage + 1 && col.local < nx) place.next = true;
          else if (col.stage != row.stage) throw std::logic_error("StageMap: a continuity row reaches past s_{k+1}");
          break;
        case RowKind::kInequality:
          if (row.stage < 0) row.stage = col.stage;
          if (col.stage != row.stage) throw std::logic_error("StageMap: an inequality row spans two stages");
          break;
      }
    }
    // Hessian entries.
    const SparsityPattern& hes = nlp.hessian_pattern();
    hessian_place_.resize(hes.size());
    for (int e = 0; e < hes.size(); ++e) {
      const StageEntry r = variable_place_[hes.rows[e]], c = variable_place_[hes.cols[e]];
      if (r.stage != c.stage) throw std::logic_error("StageMap: a Hessian entry couples two stages");
      hessian_place_[e] = {r.stage, r.local, c.local};
    }
  }

  int stage_count() const { return static_cast<int>(stages_.size()); }
  const StageDimensions& dimensions(int stage) const { return stages_[stage]; }
  StageEntry variable(int index) const { return variable_place_[index]; }
  const RowPlace& row(int index) const { return row_place_[index]; }
  const std::vector<int>& inequality_rows() const { return inequality_rows_; }
  const std::vector<JacobianPlace>& jacobian() const { return jacobian_place_; }
  const std::vector<HessianPlace>& hessian() const { return hessian_place_; }

 private:
  std::vector<StageDimensions> stages_;
  std::vector<StageEntry> variable_place_;
  std::vector<RowPlace> row_place_;
  std::vector<int> inequality_rows_;
  std::vector<JacobianPlace> jacobian_place_;
  std::vector<HessianPlace> hessian_place_;
};

}  // namespace dockmpc::internal
