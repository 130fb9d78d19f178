#include "ipm/riccati_kkt.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace dockmpc::internal {
namespace {

constexpr int kMaxRefinements = 3;
constexpr double kRefinementTolerance = 1e-13;

// x = A^-T b from A's factors P A = L U (A' = U' L' P): Eigen's lu.transpose().solve() copies
// the factorisation, which allocates.
void solve_transposed(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu, const Eigen::Ref<const Eigen::VectorXd>& b,
                      Eigen::VectorXd& x, Eigen::VectorXd& scratch) {
  scratch = b;
  lu.matrixLU().triangularView<Eigen::Upper>().transpose().solveInPlace(scratch);
  lu.matrixLU().triangularView<Eigen::UnitLower>().transpose().solveInPlace(scratch);
  x.noalias() = lu.permutationP().transpose() * scratch;
}

// block += sum over the run's rows r of (sigma_r J_r,a) J_r,b, with the column count fixed at
// compile time where Columns > 0 (runtime `columns` otherwise). The rows with sigma_r != 0 are
// gathered first (`values` J_r and `scaled` sigma_r J_r, room for row_count x columns each); then
// each row a of the block is held in registers while every row's term is added to it, in row
// order: each entry receives exactly the additions, in the order, of a row-by-row update.
template <int Columns>
void add_outer_products(int columns, int row_count, const int* entries, const int* row_numbers, const double* jacobian,
                        const double* sigma_rows, double* block, double* values, double* scaled) {
  const int c = Columns > 0 ? Columns : columns;
  int kept = 0;
  for (int r = 0; r < row_count; ++r, entries += c) {
    const double sigma = sigma_rows[row_numbers[r]];
    if (sigma == 0.0) continue;
    double* value = values + kept * c;
    double* scaled_value = scaled + kept * c;
    for (int b = 0; b < c; ++b) {
      value[b] = jacobian[entries[b]];
      scaled_value[b] = sigma * value[b];
    }
    ++kept;
  }
  std::array<double, (Columns > 0 ? Columns : 1)> sum;  // block row a (fixed size only)
  for (int a = 0; a < c; ++a) {
    double* out = block + a * c;
    if constexpr (Columns > 0) {
      for (int b = 0; b < Columns; ++b) sum[b] = out[b];
      for (int r = 0; r < kept; ++r) {
        const double factor = scaled[r * Columns + a];
        const double* value = values + r * Columns;
        for (int b = 0; b < Columns; ++b) sum[b] += factor * value[b];
      }
      for (int b = 0; b < Columns; ++b) out[b] = sum[b];
    } else {
      for (int r = 0; r < kept; ++r) {
        const double factor = scaled[r * c + a];
        const double* value = values + r * c;
        for (int b = 0; b < c; ++b) out[b] += factor * value[b];
      }
    }
  }
}

// out = M_y - M_e E_y over M_e's structural nonzeros only (M = [M_y | M_e], M_y the first ny
// columns). Each entry is summed from zero in ascending e, as Eigen's blocked product sums it,
// and products with M_e's zeros add nothing to such a sum: out is bit for bit the dense result.
// `values`: room for the longest row's nonzeros.
void subtract_coupling(const Eigen::MatrixXd& M, int ny, const std::vector<int>& start, const std::vector<int>& columns,
                       const Eigen::MatrixXd& Ey, Eigen::MatrixXd& out, double* values) {
  for (int r = 0; r < M.rows(); ++r) {
    const int* e = columns.data() + start[r];
    const int count = start[r + 1] - start[r];
    for (int a = 0; a < count; ++a) values[a] = M(r, ny + e[a]);
    for (int j = 0; j < ny; ++j) {
      const double* column = Ey.data() + static_cast<std::ptrdiff_t>(j) * Ey.rows();
      double sum = 0.0;
      for (int a = 0; a < count; ++a) sum += values[a] * column[e[a]];
      out(r, j) = M(r, j) - sum;
    }
  }
}

}  // namespace

RiccatiKkt::RiccatiKkt(const ScaledNlp& nlp)
    : map_(nlp), variable_count_(nlp.variable_count()), row_count_(nlp.constraint_count()) {
  const int N = map_.stage_count() - 1;
  stages_.resize(N + 1);
  for (int k = 0; k <= N; ++k) {
    Stage& st = stages_[k];
    st.dim = map_.dimensions(k);
    const int nx = st.dim.state, ne = st.dim.eliminated, nv = st.dim.free, nw = st.dim.size(), ny = nx + nv;
    st.H = Eigen::MatrixXd::Zero(nw, nw);
    st.G = Eigen::MatrixXd::Zero(ne, nw);
    st.F = Eigen::MatrixXd::Zero(nx, nw);
    st.E = Eigen::MatrixXd::Zero(nx, nx);
    st.collocation_lu = Eigen::PartialPivLU<Eigen::MatrixXd>(ne);
    st.next_state_lu = Eigen::PartialPivLU<Eigen::MatrixXd>(nx);
    st.Ey = Eigen::MatrixXd::Zero(ne, ny);
    st.HT = Eigen::MatrixXd::Zero(nw, ny);
    st.FT = Eigen::MatrixXd::Zero(nx, ny);
    st.reduced = Eigen::MatrixXd::Zero(ny, ny);
    st.A = Eigen::MatrixXd::Zero(nx, nx);
    st.B = Eigen::MatrixXd::Zero(nx, nv);
    st.PA = Eigen::MatrixXd::Zero(nx, nx);
    st.PB = Eigen::MatrixXd::Zero(nx, nv);
    st.Q = Eigen::MatrixXd::Zero(nx, nx);
    st.S = Eigen::MatrixXd::Zero(nv, nx);
    st.R = Eigen::MatrixXd::Zero(nv, nv);
    st.K = Eigen::MatrixXd::Zero(nv, nx);
    st.P = Eigen::MatrixXd::Zero(nx, nx);
    // Sized by factoring the identity: Eigen's LLT(size) leaves its status unset, and moving
    // such an object reads an indeterminate enum (UBSan found it).
    st.R_cholesky.compute(Eigen::MatrixXd::Identity(nv, nv));
    st.R_lu = Eigen::PartialPivLU<Eigen::MatrixXd>(nv);
    for (Eigen::VectorXd* v : {&st.r, &st.w, &st.rho, &st.r0, &st.w_sum}) v->setZero(nw);
    for (Eigen::VectorXd* v : {&st.rc, &st.e0, &st.lc, &st.transposed_scratch, &st.rc0, &st.lc_sum}) v->setZero(ne);
    for (Eigen::VectorXd* v : {&st.rd, &st.b, &st.p, &st.pi, &st.ld, &st.scratch, &st.rd0, &st.ld_sum}) v->setZero(nx);
    st.kvec.setZero(nv);
    st.g.setZero(ny);
  }
  const int nx = stages_[0].dim.state;
  initial_ = Eigen::MatrixXd::Zero(nx, nx);
  initial_lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(nx);
  r_initial_.setZero(nx);
  r_initial0_.setZero(nx);
  lambda_initial_.setZero(nx);
  lambda_initial_sum_.setZero(nx);

  for (int i = 0; i < static_cast<int>(map_.jacobian().size()); ++i) {
    const StageMap::JacobianPlace& j = map_.jacobian()[i];
    switch (j.kind) {
      case StageMap::RowKind::kInitial: jacobian_targets_.push_back({&initial_(j.row, j.local), i}); break;
      case StageMap::RowKind::kCollocation: jacobian_targets_.push_back({&stages_[j.stage].G(j.row, j.local), i}); break;
      case StageMap::RowKind::kContinuity:
        jacobian_targets_.push_back(
            {j.next ? &stages_[j.stage - 1].E(j.row, j.local) : &stages_[j.stage].F(j.row, j.local), i});
        break;
      case StageMap::RowKind::kInequality: break;
    }
  }
  for (const StageMap::HessianPlace& h : map_.hessian()) {
    Eigen::MatrixXd& H = stages_[h.stage].H;
    hessian_targets_.push_back({&H(h.row, h.col), h.row != h.col ? &H(h.col, h.row) : nullptr});
  }
  for (int i = 0; i < variable_count_; ++i) {
    const StageEntry place = map_.variable(i);
    diagonal_targets_.push_back(&stages_[place.stage].H(place.local, place.local));
  }
  // Runs of consecutive inequality rows with the same stage and local columns (in pattern order).
  const int inequalities = static_cast<int>(map_.inequality_rows().size());
  std::vector<std::vector<int>> entries_of(inequalities);
  for (int e = 0; e < static_cast<int>(map_.jacobian().size()); ++e)
    if (map_.jacobian()[e].kind == StageMap::RowKind::kInequality) entries_of[map_.jacobian()[e].row].push_back(e);
  auto key_of = [&](int i) {
    std::vector<int> key{entries_of[i].empty() ? -1 : map_.jacobian()[entries_of[i].front()].stage};
    for (int e : entries_of[i]) key.push_back(map_.jacobian()[e].local);
    return key;
  };
  auto repeats_a_column = [](std::vector<int> key) {
    std::sort(key.begin() + 1, key.end());
    return std::adjacent_find(key.begin() + 1, key.end()) != key.end();
  };
  int largest = 0;
  std::size_t largest_rows = 0;  // the most entries in one run
  for (int i = 0; i < inequalities;) {
    const std::vector<int> key = key_of(i);
    int end = i + 1;
    while (end < inequalities && key_of(end) == key) ++end;
    const int columns = static_cast<int>(key.size()) - 1;
    if (columns > 0) {
      groups_.push_back({key.front(), static_cast<int>(group_columns_.size()), columns, i, end - i,
                         static_cast<int>(group_entries_.size()), repeats_a_column(key)});
      group_columns_.insert(group_columns_.end(), key.begin() + 1, key.end());
      for (int r = i; r < end; ++r) group_entries_.insert(group_entries_.end(), entries_of[r].begin(), entries_of[r].end());
      largest = std::max(largest, columns);
      largest_rows = std::max(largest_rows, static_cast<std::size_t>(end - i) * columns);
    }
    i = end;
  }
  group_block_.assign(static_cast<std::size_t>(largest) * largest, 0.0);
  group_values_.assign(largest_rows, 0.0);
  group_scaled_.assign(largest_rows, 0.0);

  // The structural entries of each stage Hessian: one assembly with positive values everywhere
  // (no cancellation) marks every entry an assembly can touch.
  const std::vector<double> ones_hessian(map_.hessian().size(), 1.0), ones_jacobian(map_.jacobian().size(), 1.0),
      ones_variables(variable_count_, 1.0), ones_rows(row_count_, 1.0);
  assemble(ones_hessian.data(), ones_jacobian.data(), ones_variables.data(), ones_rows.data(), 1.0);
  for (Stage& st : stages_) {
    for (int position = 0; position < st.H.size(); ++position)
      if (st.H.data()[position] != 0.0) st.hessian_structure.push_back(position);
    const int ny = st.dim.kept(), ne = st.dim.eliminated;
    int longest = 0;
    auto record = [&](const Eigen::MatrixXd& M, std::vector<int>& start, std::vector<int>& columns) {
      start.assign(1, 0);
      for (int r = 0; r < M.rows(); ++r) {
        for (int e = 0; e < ne; ++e)
          if (M(r, ny + e) != 0.0) columns.push_back(e);
        start.push_back(static_cast<int>(columns.size()));
        longest = std::max(longest, start[r + 1] - start[r]);
      }
    };
    record(st.H, st.h_coupling_start, st.h_coupling_columns);
    record(st.F, st.f_coupling_start, st.f_coupling_columns);
    st.coupling_values.assign(std::max(1, longest), 0.0);
    st.H.setZero();
    st.G.setZero();
    st.F.setZero();
    st.E.setZero();
  }
  initial_.setZero();
}

void RiccatiKkt::assemble(const double* hessian, const double* jacobian, const double* sigma_z,
                          const double* sigma_rows, double delta) {
  // G, F, E and J_ic are overwritten entry by entry (each pattern entry once; the rest stays
  // zero from construction); H accumulates, so its structural entries are cleared first.
  for (Stage& st : stages_)
    for (int position : st.hessian_structure) st.H.data()[position] = 0.0;
  for (std::size_t e = 0; e < hessian_targets_.size(); ++e) {
    *hessian_targets_[e].place += hessian[e];
    if (hessian_targets_[e].mirror) *hessian_targets_[e].mirror += hessian[e];
  }
  // Whether an equality entry changed (NaN compares unequal, so counts as changed): a factorisation
  // again with another regularisation, the same iterate's, keeps every stage's elimination.
  bool changed = false;
  for (const JacobianTarget& target : jacobian_targets_) {
    changed = changed || !(*target.place == jacobian[target.entry]);
    *target.place = jacobian[target.entry];
  }
  if (changed)
    for (Stage& st : stages_) st.eliminated = false;
  // Bound barrier and regularisation on the diagonal.
  for (int i = 0; i < variable_count_; ++i) *diagonal_targets_[i] += sigma_z[i] + delta;
  // J_I' diag(sigma_I) J_I, a run at a time: H's entries of the run's columns are read into a
  // small dense block, every row's outer product is added there, and the block is written back.
  // Each entry receives the same additions in the same order as row by row straight into H
  // (the cold solve of this non-convex NLP follows rounding: docs/benchmarks.md).
  const std::vector<int>& rows = map_.inequality_rows();
  for (const CondensationGroup& group : groups_) {
    const int c = group.columns;
    const int* columns = group_columns_.data() + group.first_column;
    Eigen::MatrixXd& H = stages_[group.stage].H;
    double* block = group_block_.data();
    if (group.repeats_a_column) {
      for (int r = 0; r < group.rows; ++r) {
        const double sigma = sigma_rows[rows[group.first_row + r]];
        if (sigma == 0.0) continue;
        const int* entries = group_entries_.data() + group.first_entry + r * c;
        for (int a = 0; a < c; ++a)
          for (int b = 0; b < c; ++b) H(columns[a], columns[b]) += sigma * jacobian[entries[a]] * jacobian[entries[b]];
      }
      continue;
    }
    for (int a = 0; a < c; ++a)
      for (int b = 0; b < c; ++b) block[a * c + b] = H(columns[a], columns[b]);
    const int* entries = group_entries_.data() + group.first_entry;
    const int* row_numbers = rows.data() + group.first_row;
    double *values = group_values_.data(), *scaled = group_scaled_.data();
    // The spatial rows' sizes at compile time: the reference case's 6 (7 soft); with the path
    // margin 12 (13 soft) and the first node's 3; with the path margin and the fault envelope 15 (16 soft).
    switch (c) {
      case 3: add_outer_products<3>(c, group.rows, entries, row_numbers, jacobian, sigma_rows, block, values, scaled); break;
      case 6: add_outer_products<6>(c, group.rows, entries, row_numbers, jacobian, sigma_rows, block, values, scaled); break;
      case 7: add_outer_products<7>(c, group.rows, entries, row_numbers, jacobian, sigma_rows, block, values, scaled); break;
      case 12: add_outer_products<12>(c, group.rows, entries, row_numbers, jacobian, sigma_rows, block, values, scaled); break;
      case 13: add_outer_products<13>(c, group.rows, entries, row_numbers, jacobian, sigma_rows, block, values, scaled); break;
      case 15: add_outer_products<15>(c, group.rows, entries, row_numbers, jacobian, sigma_rows, block, values, scaled); break;
      case 16: add_outer_products<16>(c, group.rows, entries, row_numbers, jacobian, sigma_rows, block, values, scaled); break;
      default: add_outer_products<0>(c, group.rows, entries, row_numbers, jacobian, sigma_rows, block, values, scaled); break;
    }
    for (int a = 0; a < c; ++a)
      for (int b = 0; b < c; ++b) H(columns[a], columns[b]) = block[a * c + b];
  }
}

RiccatiKkt::Factorisation RiccatiKkt::factor(const double* hessian, const double* jacobian, const double* sigma_z,
                                             const double* sigma_rows, double delta, bool definite) {
  assemble(hessian, jacobian, sigma_z, sigma_rows, delta);

  const int N = static_cast<int>(stages_.size()) - 1;
  for (int k = N; k >= 0; --k) {
    Stage& st = stages_[k];
    const int nx = st.dim.state, ne = st.dim.eliminated, nv = st.dim.free;
    if (k < N) {
      // Eliminate the collocation states: e = -(e0 + E_y y), w = T y + t0 with T = [I; -E_y].
      // E_y, A and B follow from the equality rows alone: computed again only where those changed
      // (about half of all factorisations are a retry with a larger regularisation).
      const int ny = nx + nv;
      if (!st.eliminated) {
        st.collocation_lu.compute(st.G.rightCols(ne));
        st.Ey = st.collocation_lu.solve(st.G.leftCols(ny));
        subtract_coupling(st.F, ny, st.f_coupling_start, st.f_coupling_columns, st.Ey, st.FT, st.coupling_values.data());
        st.next_state_lu.compute(st.E);
        st.A = st.next_state_lu.solve(st.FT.leftCols(nx));
        st.A *= -1.0;
        st.B = st.next_state_lu.solve(st.FT.rightCols(nv));
        st.B *= -1.0;
        st.eliminated = true;
      }
      subtract_coupling(st.H, ny, st.h_coupling_start, st.h_coupling_columns, st.Ey, st.HT, st.coupling_values.data());
      st.reduced = st.HT.topRows(ny);
      st.reduced.noalias() -= st.Ey.transpose() * st.HT.bottomRows(ne);
      const Eigen::MatrixXd& P = stages_[k + 1].P;
      st.PA.noalias() = P * st.A;
      st.PB.noalias() = P * st.B;
      st.Q = st.reduced.topLeftCorner(nx, nx);
      st.Q.noalias() += st.A.transpose() * st.PA;
      st.S = st.reduced.bottomLeftCorner(nv, nx);
      st.S.noalias() += st.B.transpose() * st.PA;
      st.R = st.reduced.bottomRightCorner(nv, nv);
      st.R.noalias() += st.B.transpose() * st.PB;
    } else {
      st.Q = st.H.topLeftCorner(nx, nx);
      st.S = st.H.bottomLeftCorner(nv, nx);
      st.R = st.H.bottomRightCorner(nv, nv);
    }
    if (nv > 0) {
      st.R_cholesky.compute(st.R);
      st.indefinite = st.R_cholesky.info() != Eigen::Success;
      if (st.indefinite) {
        if (definite) return Factorisation::kNotPositiveDefinite;
        st.R_lu.compute(st.R);
        if (!(std::abs(st.R_lu.determinant()) > 0.0)) return Factorisation::kSingular;
        st.K = st.R_lu.solve(st.S);
      } else {
        st.K = st.R_cholesky.solve(st.S);
      }
      st.K *= -1.0;
      st.P = st.Q;
      st.P.noalias() += st.S.transpose() * st.K;
    } else {
      st.P = st.Q;
    }
    for (int c = 0; c < nx; ++c)
      for (int r = c + 1; r < nx; ++r) st.P(r, c) = st.P(c, r) = 0.5 * (st.P(r, c) + st.P(c, r));
    if (!st.P.allFinite()) return Factorisation::kSingular;
  }
  initial_lu_.compute(initial_);
  return Factorisation::kOk;
}

void RiccatiKkt::sweep() {
  const int N = static_cast<int>(stages_.size()) - 1;
  // Backward sweep.
  for (int k = N; k >= 0; --k) {
    Stage& st = stages_[k];
    const int nx = st.dim.state, ne = st.dim.eliminated, nv = st.dim.free;
    Eigen::VectorXd& q = st.g;
    if (k < N) {
      // q = T'(r + H t0) with t0 = (0, -e0); b = -E^-1 (r_d + F t0).
      const int ny = nx + nv;
      st.e0 = st.collocation_lu.solve(st.rc);
      st.rho = st.r;
      st.rho.noalias() -= st.H.rightCols(ne) * st.e0;
      q = st.rho.head(ny);
      q.noalias() -= st.Ey.transpose() * st.rho.tail(ne);
      st.scratch = st.rd;
      st.scratch.noalias() -= st.F.rightCols(ne) * st.e0;
      st.b = st.next_state_lu.solve(st.scratch);
      st.b *= -1.0;
      const Stage& next = stages_[k + 1];
      st.pi = next.p;
      st.pi.noalias() += next.P * st.b;
      q.head(nx).noalias() += st.A.transpose() * st.pi;
      q.tail(nv).noalias() += st.B.transpose() * st.pi;
    } else {
      q = st.r;
    }
    if (nv > 0) {
      if (st.indefinite) st.kvec = st.R_lu.solve(q.tail(nv));
      else st.kvec = st.R_cholesky.solve(q.tail(nv));
      st.kvec *= -1.0;
      st.p = q.head(nx);
      st.p.noalias() += st.S.transpose() * st.kvec;
    } else {
      st.p = q.head(nx);
    }
  }
  // Forward sweep: y_k = (s_k, v_k) in the head of w_k, then e_k.
  stages_[0].w.head(stages_[0].dim.state) = initial_lu_.solve(r_initial_);
  stages_[0].w.head(stages_[0].dim.state) *= -1.0;
  forward(true);
  // Multipliers, backwards from the stationarity of each stage.
  for (int k = N; k >= 0; --k) {
    Stage& st = stages_[k];
    const int nx = st.dim.state, ne = st.dim.eliminated;
    st.rho.noalias() = st.H * st.w;
    st.rho += st.r;
    if (k < N) {
      st.rho.noalias() += st.F.transpose() * st.ld;
      solve_transposed(st.collocation_lu, st.rho.tail(ne), st.lc, st.transposed_scratch);
      st.lc *= -1.0;
      st.rho.head(nx).noalias() += st.G.leftCols(nx).transpose() * st.lc;
    }
    if (k > 0) {
      Stage& previous = stages_[k - 1];
      solve_transposed(previous.next_state_lu, st.rho.head(nx), previous.ld, previous.scratch);
      previous.ld *= -1.0;
    } else {
      solve_transposed(initial_lu_, st.rho.head(nx), lambda_initial_, st.scratch);
      lambda_initial_ *= -1.0;
    }
  }
}

void RiccatiKkt::solve(const double* b_z, const double* b_E, double* dz, double* dlambda) {
  // Gather: the QP is min 1/2 w'Hw + r'w s.t. rows + rhs = 0, with r = -b_z, rhs = -b_E.
  for (int i = 0; i < variable_count_; ++i) {
    const StageEntry place = map_.variable(i);
    stages_[place.stage].r(place.local) = -b_z[i];
  }
  for (int row = 0; row < row_count_; ++row) {
    const StageMap::RowPlace& place = map_.row(row);
    switch (place.kind) {
      case StageMap::RowKind::kInitial: r_initial_(place.local) = -b_E[row]; break;
      case StageMap::RowKind::kCollocation: stages_[place.stage].rc(place.local) = -b_E[row]; break;
      case StageMap::RowKind::kContinuity: stages_[place.stage].rd(place.local) = -b_E[row]; break;
      case StageMap::RowKind::kInequality: break;
    }
  }
  const int N = static_cast<int>(stages_.size()) - 1;
  for (Stage& st : stages_) {
    st.r0 = st.r;
    st.rc0 = st.rc;
    st.rd0 = st.rd;
  }
  r_initial0_ = r_initial_;
  sweep();
  // Iterative refinement (as Ipopt refines its steps): near the solution Sigma spans many
  // orders of magnitude and one recursion leaves a residual that spoils the step. The
  // correction solves the same system for the residual of the current solution.
  double first = -1.0;
  for (int refinement = 0; refinement < kMaxRefinements; ++refinement) {
    for (Stage& st : stages_) {
      st.w_sum = st.w;
      st.lc_sum = st.lc;
      st.ld_sum = st.ld;
    }
    lambda_initial_sum_ = lambda_initial_;
    // r := r0 + H w + J' lambda, rc := rc0 + J w: minus the residual of each block.
    double residual = 0.0, scale = 0.0;
    for (int k = 0; k <= N; ++k) {
      Stage& st = stages_[k];
      const int nx = st.dim.state;
      st.r = st.r0;
      st.r.noalias() += st.H * st.w_sum;
      if (k < N) {
        st.r.noalias() += st.G.transpose() * st.lc_sum;
        st.r.noalias() += st.F.transpose() * st.ld_sum;
        st.rc = st.rc0;
        st.rc.noalias() += st.G * st.w_sum;
        st.rd = st.rd0;
        st.rd.noalias() += st.F * st.w_sum;
        st.rd.noalias() += st.E * stages_[k + 1].w_sum.head(nx);
        residual = std::max({residual, st.rc.cwiseAbs().maxCoeff(), st.rd.cwiseAbs().maxCoeff()});
        scale = std::max({scale, st.rc0.cwiseAbs().maxCoeff(), st.rd0.cwiseAbs().maxCoeff()});
      }
      if (k > 0) st.r.head(nx).noalias() += stages_[k - 1].E.transpose() * stages_[k - 1].ld_sum;
      else st.r.head(nx).noalias() += initial_.transpose() * lambda_initial_sum_;
      residual = std::max(residual, st.r.cwiseAbs().maxCoeff());
      scale = std::max(scale, st.r0.cwiseAbs().maxCoeff());
    }
    r_initial_ = r_initial0_;
    r_initial_.noalias() += initial_ * stages_[0].w_sum.head(stages_[0].dim.state);
    residual = std::max(residual, r_initial_.cwiseAbs().maxCoeff());
    scale = std::max(scale, r_initial0_.cwiseAbs().maxCoeff());
    if (first < 0.0) first = residual;
    if (!(residual > kRefinementTolerance * scale) || (refinement > 0 && residual > 0.5 * first)) break;
    sweep();
    for (Stage& st : stages_) {
      st.w += st.w_sum;
      st.lc += st.lc_sum;
      st.ld += st.ld_sum;
    }
    lambda_initial_ += lambda_initial_sum_;
  }
  // Scatter.
  scatter_primal(dz);
  for (int row = 0; row < row_count_; ++row) {
    const StageMap::RowPlace& place = map_.row(row);
    switch (place.kind) {
      case StageMap::RowKind::kInitial: dlambda[row] = lambda_initial_(place.local); break;
      case StageMap::RowKind::kCollocation: dlambda[row] = stages_[place.stage].lc(place.local); break;
      case StageMap::RowKind::kContinuity: dlambda[row] = stages_[place.stage].ld(place.local); break;
      case StageMap::RowKind::kInequality: dlambda[row] = 0.0; break;
    }
  }
}

void RiccatiKkt::tangent(const Eigen::Ref<const Eigen::VectorXd>& ds0, double* dz) {
  stages_[0].w.head(stages_[0].dim.state) = ds0;
  forward(false);
  scatter_primal(dz);
}

// v_k = K_k s_k (+ k_k), e_k = -(E_y y_k) (- e0_k), s_{k+1} = A s_k + B v_k (+ b_k), from s_0 in w_0.
void RiccatiKkt::forward(bool affine) {
  const int N = static_cast<int>(stages_.size()) - 1;
  for (int k = 0; k <= N; ++k) {
    Stage& st = stages_[k];
    const int nx = st.dim.state, nv = st.dim.free, ne = st.dim.eliminated, ny = nx + nv;
    auto s = st.w.head(nx);
    auto v = st.w.segment(nx, nv);
    if (affine) v = st.kvec;
    else v.setZero();
    v.noalias() += st.K * s;
    if (k == N) break;
    auto e = st.w.tail(ne);
    if (affine) e = -st.e0;
    else e.setZero();
    e.noalias() -= st.Ey * st.w.head(ny);
    auto next = stages_[k + 1].w.head(nx);
    if (affine) next = st.b;
    else next.setZero();
    next.noalias() += st.A * s;
    next.noalias() += st.B * v;
  }
}

void RiccatiKkt::scatter_primal(double* dz) const {
  for (int i = 0; i < variable_count_; ++i) {
    const StageEntry place = map_.variable(i);
    dz[i] = stages_[place.stage].w(place.local);
  }
}

}  // namespace dockmpc::internal
