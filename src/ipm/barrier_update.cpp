// The barrier parameter's oracles of InteriorPointSolver: Mehrotra's probing rule and Ipopt's
// quality function, both from the step's affine and centring parts.
#include "ipm/interior_point.hpp"

#include <algorithm>
#include <cmath>

#include "ipm/interior_point_parts.hpp"

namespace dockmpc::internal {

using namespace interior_point_parts;

// Mehrotra's probing rule: the complementarity an affine-scaling step (mu = 0) would reach,
// sigma = (mu_affine / mu_average)^3, mu = sigma mu_average. Leaves the affine step in the
// step vectors; the caller solves again for the returned mu.
double InteriorPointSolver::probe_barrier(double mu_floor) {
  const double average = average_complementarity();
  solve_condensed(0.0, c_.data());
  const double alpha_primal = fraction_to_boundary(1.0), alpha_dual = dual_fraction_to_boundary(1.0);
  double sum = 0.0;
  int count = 0;
  for_each_bound(*this, [&](double distance, double step, double multiplier, double multiplier_step) {
    sum += (distance + alpha_primal * step) * (multiplier + alpha_dual * multiplier_step);
    ++count;
  });
  const double affine = count > 0 ? sum / count : 0.0;
  const double sigma = average > 0.0 ? std::pow(std::clamp(affine / average, 0.0, 1.0), 3) : 0.0;
  return std::max(mu_floor, sigma * average);
}

// The step for any mu from two solves, since the right-hand side is affine in mu:
// step(mu) = affine + mu centre.
void InteriorPointSolver::store_affine_and_centre() {
  solve_condensed(0.0, c_.data());
  affine_.copy_from(*this);
  solve_condensed(1.0, c_.data());
  centre_.copy_from(*this);
  centre_.subtract(affine_);
}

void InteriorPointSolver::combine_step(double mu) {
  auto set = [&](std::vector<double>& out, const std::vector<double>& a, const std::vector<double>& c) {
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = a[i] + mu * c[i];
  };
  set(dx_, affine_.dx, centre_.dx);
  set(ds_, affine_.ds, centre_.ds);
  set(dlambda_, affine_.dlambda, centre_.dlambda);
  set(dz_lower_, affine_.dz_lower, centre_.dz_lower);
  set(dz_upper_, affine_.dz_upper, centre_.dz_upper);
  set(dv_lower_, affine_.dv_lower, centre_.dv_lower);
  set(dv_upper_, affine_.dv_upper, centre_.dv_upper);
}

// Ipopt's quality-function oracle: the mu = sigma mu_average whose step, cut by the fraction to
// the boundary, minimises the linearised KKT error
//   q = (1 - alpha_d)^2 |dual|^2 / n_d + (1 - alpha_p)^2 |primal|^2 / n_p + |complementarity(alpha)|^2 / n_c,
// by golden section over log sigma in [1e-6, 100] (Ipopt's sigma_min and sigma_max, 12 section
// steps). Leaves
// the chosen step in the step vectors.
double InteriorPointSolver::quality_function_barrier(double mu_floor, double mu_ceiling) {
  const double average = average_complementarity();
  store_affine_and_centre();
  double dual_sq = 0.0, primal_sq = 0.0;
  for (int i = 0; i < n_; ++i) dual_sq += std::pow(gradient_[i] + jt_[i] - z_lower_[i] + z_upper_[i], 2);
  for (int r = 0; r < m_; ++r) {
    primal_sq += c_[r] * c_[r];
    if (is_inequality_[r]) dual_sq += std::pow(-lambda_[r] - v_lower_[r] + v_upper_[r], 2);
  }
  const int nd = n_ + static_cast<int>(inequality_.size()), np = m_;
  // Every bound's distance and multiplier with their affine and centring steps, packed, so that
  // each trial of the search is three passes over contiguous arrays.
  int count = 0;
  auto pack = [&](double distance, double distance_affine, double distance_centre, double multiplier,
                  double multiplier_affine, double multiplier_centre) {
    packed_distance_[count] = distance;
    packed_distance_affine_[count] = distance_affine;
    packed_distance_centre_[count] = distance_centre;
    packed_multiplier_[count] = multiplier;
    packed_multiplier_affine_[count] = multiplier_affine;
    packed_multiplier_centre_[count] = multiplier_centre;
    ++count;
  };
  for (int i = 0; i < n_; ++i) {
    if (finite_bound(x_lower_[i]))
      pack(x_[i] - x_lower_[i], affine_.dx[i], centre_.dx[i], z_lower_[i], affine_.dz_lower[i], centre_.dz_lower[i]);
    if (finite_bound(x_upper_[i]))
      pack(x_upper_[i] - x_[i], -affine_.dx[i], -centre_.dx[i], z_upper_[i], affine_.dz_upper[i], centre_.dz_upper[i]);
  }
  for (int r : inequality_) {
    if (finite_bound(g_lower_[r]))
      pack(s_[r] - g_lower_[r], affine_.ds[r], centre_.ds[r], v_lower_[r], affine_.dv_lower[r], centre_.dv_lower[r]);
    if (finite_bound(g_upper_[r]))
      pack(g_upper_[r] - s_[r], -affine_.ds[r], -centre_.ds[r], v_upper_[r], affine_.dv_upper[r], centre_.dv_upper[r]);
  }
  const double* d = packed_distance_.data();
  const double* da = packed_distance_affine_.data();
  const double* dc = packed_distance_centre_.data();
  const double* z = packed_multiplier_.data();
  const double* za = packed_multiplier_affine_.data();
  const double* zc = packed_multiplier_centre_.data();
  auto quality = [&](double mu) {
    const double tau = std::max(kTauMin, 1.0 - mu);
    const double ap = packed_fraction_to_boundary(d, da, dc, mu, tau, count);
    const double ad = packed_fraction_to_boundary(z, za, zc, mu, tau, count);
    double compl_sq = 0.0;
    for (int b = 0; b < count; ++b) {
      const double product = (d[b] + ap * (da[b] + mu * dc[b])) * (z[b] + ad * (za[b] + mu * zc[b]));
      compl_sq += product * product;
    }
    return (1 - ad) * (1 - ad) * dual_sq / std::max(1, nd) + (1 - ap) * (1 - ap) * primal_sq / std::max(1, np) +
           compl_sq / std::max(1, count);
  };
  if (!(average > 0.0)) {
    combine_step(mu_floor);
    return mu_floor;
  }
  double lo = std::log(std::max(1e-6, mu_floor / average)), hi = std::log(std::max(1e-6, std::min(100.0, mu_ceiling / average)));
  if (hi <= lo) {
    combine_step(std::exp(lo) * average);
    return std::exp(lo) * average;
  }
  constexpr double kGolden = 0.6180339887498949;
  double a = hi - kGolden * (hi - lo), b = lo + kGolden * (hi - lo);
  double qa = quality(std::exp(a) * average), qb = quality(std::exp(b) * average);
  for (int step = 0; step < 12; ++step) {
    if (qa <= qb) {
      hi = b, b = a, qb = qa;
      a = hi - kGolden * (hi - lo);
      qa = quality(std::exp(a) * average);
    } else {
      lo = a, a = b, qa = qb;
      b = lo + kGolden * (hi - lo);
      qb = quality(std::exp(b) * average);
    }
  }
  const double mu = std::exp(qa <= qb ? a : b) * average;
  combine_step(mu);
  return mu;
}

}  // namespace dockmpc::internal
