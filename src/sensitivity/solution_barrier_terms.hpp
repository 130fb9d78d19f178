// The barrier terms of the KKT matrix at a solution, as both sensitivity paths (UMFPACK and the
// Riccati recursion) use them: Sigma_x = z_L / (z - z_lower) + z_U / (z_upper - z) per variable,
// and per inequality row sigma = v_L / (g - g_lower) + v_U / (g_upper - g) with Ipopt's
// lambda = v_U - v_L (zero on equality rows). Distances are taken to the bounds as Ipopt relaxes
// them (bound_relax_factor), since Ipopt may return a point projected back onto a bound.
#pragma once

#include <algorithm>
#include <cmath>

namespace dockmpc::internal {

inline void solution_barrier_terms(int n, int m, const double* z, const double* g, const double* lambda,
                                   const double* z_lower, const double* z_upper, const double* variable_lower,
                                   const double* variable_upper, const double* row_lower, const double* row_upper,
                                   double bound_relax_factor, double* sigma_x, double* sigma_rows) {
  auto distance = [&](double gap, double bound) {
    return std::max(gap, 0.0) + bound_relax_factor * std::max(1.0, std::abs(bound));
  };
  for (int i = 0; i < n; ++i) {
    double sigma = 0.0;
    if (std::isfinite(variable_lower[i])) sigma += z_lower[i] / distance(z[i] - variable_lower[i], variable_lower[i]);
    if (std::isfinite(variable_upper[i])) sigma += z_upper[i] / distance(variable_upper[i] - z[i], variable_upper[i]);
    sigma_x[i] = sigma;
  }
  for (int r = 0; r < m; ++r) {
    double sigma = 0.0;
    if (row_lower[r] != row_upper[r]) {
      if (std::isfinite(row_lower[r])) sigma += std::max(-lambda[r], 0.0) / distance(g[r] - row_lower[r], row_lower[r]);
      if (std::isfinite(row_upper[r])) sigma += std::max(lambda[r], 0.0) / distance(row_upper[r] - g[r], row_upper[r]);
    }
    sigma_rows[r] = sigma;
  }
}

}  // namespace dockmpc::internal
