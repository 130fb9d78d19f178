// Sinks for the fill routines of DockingNlp: one records the pattern once, the other writes
// values in the same order, scaled by row_scale[row] * column_scale[col].
#pragma once

#include <cassert>
#include <vector>

namespace dockmpc::internal {

struct SparsityPattern {
  std::vector<int> rows, cols;
  int size() const { return static_cast<int>(rows.size()); }
};

struct PatternSink {
  SparsityPattern* pattern;
  void operator()(int row, int col, double) {
    pattern->rows.push_back(row);
    pattern->cols.push_back(col);
  }
};

struct ScaledValueSink {
  double* values;
  const double* row_scale;
  const double* column_scale;
  const SparsityPattern* pattern;  // checked against in debug builds
  int count = 0;
  void operator()(int row, int col, double value) {
    assert(count < pattern->size() && pattern->rows[count] == row && pattern->cols[count] == col);
    values[count++] = row_scale[row] * column_scale[col] * value;
  }
};

}  // namespace dockmpc::internal
