// InteriorPointSolver's starting point: the primal pushed into its bounds, the bound multipliers,
// and Ipopt's least-squares constraint multipliers for a cold start.
#include "ipm/interior_point.hpp"

#include <algorithm>
#include <cmath>

#include "ipm/interior_point_parts.hpp"

namespace dockmpc::internal {

using namespace interior_point_parts;

// Ipopt's least-squares constraint multipliers for a cold start: lambda minimising the dual
// infeasibility |grad f + J' lambda - z_L + z_U|^2 (+ the slacks' part), from
// [I J'; J 0] (dz, lambda) = (-(grad f - z_L + z_U), 0); dropped when larger than 1000.
void InteriorPointSolver::least_squares_multipliers() {
  std::fill(zero_hessian_.begin(), zero_hessian_.end(), 0.0);
  std::fill(sigma_x_.begin(), sigma_x_.end(), 1.0);
  for (int r = 0; r < m_; ++r) sigma_rows_[r] = is_inequality_[r] ? 1.0 : 0.0;
  if (kkt_.factor(zero_hessian_.data(), jacobian_.data(), sigma_x_.data(), sigma_rows_.data(), 0.0) !=
      RiccatiKkt::Factorisation::kOk)
    return;
  for (int i = 0; i < n_; ++i) b_x_[i] = -(gradient_[i] - z_lower_[i] + z_upper_[i]);
  for (int r : inequality_) r_s_[r] = -v_lower_[r] + v_upper_[r];
  subtract_inequality_transposed(r_s_.data(), b_x_.data());
  std::fill(b_c_.begin(), b_c_.end(), 0.0);
  kkt_.solve(b_x_.data(), b_c_.data(), dx_.data(), dlambda_.data());
  for (int r : inequality_) dlambda_[r] = r_s_[r];
  add_inequality_product(dx_.data(), dlambda_.data());
  double largest = 0.0;
  for (double v : dlambda_) largest = std::max(largest, std::abs(v));
  if (largest <= 1000.0 && std::isfinite(largest)) std::copy(dlambda_.begin(), dlambda_.end(), lambda_.begin());
}

// Ipopt's initial point: every variable and slack at least min(kappa_1 max(1, |b|), kappa_2 (u - l))
// inside its bounds.
void InteriorPointSolver::push_into_bounds(const InteriorPointOptions& o) {
  auto push = [&](double value, double lower, double upper) {
    const bool has_lower = finite_bound(lower), has_upper = finite_bound(upper);
    if (has_lower && has_upper) {
      const double pl = std::min(o.bound_push * std::max(1.0, std::abs(lower)), o.bound_fraction * (upper - lower));
      const double pu = std::min(o.bound_push * std::max(1.0, std::abs(upper)), o.bound_fraction * (upper - lower));
      return std::clamp(value, lower + pl, upper - pu);
    }
    if (has_lower) return std::max(value, lower + o.bound_push * std::max(1.0, std::abs(lower)));
    if (has_upper) return std::min(value, upper - o.bound_push * std::max(1.0, std::abs(upper)));
    return value;
  };
  for (int i = 0; i < n_; ++i) x_[i] = push(x_[i], x_lower_[i], x_upper_[i]);
  evaluate_functions(x_, g_, f_);
  for (int r : inequality_) s_[r] = push(g_[r], g_lower_[r], g_upper_[r]);
}

void InteriorPointSolver::initialise_duals(const InteriorPointOptions& o, const InteriorPointStart& start) {
  const bool warm = start.constraint_multipliers && start.lower_multipliers && start.upper_multipliers;
  for (int i = 0; i < n_; ++i) {
    z_lower_[i] = finite_bound(x_lower_[i]) ? std::max(warm ? start.lower_multipliers[i] : 1.0, o.multiplier_push) : 0.0;
    z_upper_[i] = finite_bound(x_upper_[i]) ? std::max(warm ? start.upper_multipliers[i] : 1.0, o.multiplier_push) : 0.0;
  }
  for (int r = 0; r < m_; ++r) {
    lambda_[r] = warm ? start.constraint_multipliers[r] : 0.0;
    v_lower_[r] = v_upper_[r] = 0.0;
    if (!is_inequality_[r]) continue;
    // lambda_I = v_U - v_L.
    if (finite_bound(g_upper_[r])) v_upper_[r] = std::max(warm ? lambda_[r] : 1.0, o.multiplier_push);
    if (finite_bound(g_lower_[r])) v_lower_[r] = std::max(warm ? -lambda_[r] : 1.0, o.multiplier_push);
  }
}

}  // namespace dockmpc::internal
