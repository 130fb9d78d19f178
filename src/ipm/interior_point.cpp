#include "ipm/interior_point.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "sensitivity/solution_barrier_terms.hpp"

namespace dockmpc::internal {
namespace {

// Ipopt's defaults (Waechter and Biegler 2006; Ipopt's option reference).
constexpr double kTauMin = 0.99;             // tau_min
constexpr double kBarrierDamping = 1e-5;     // kappa_d
constexpr double kMuMin = 1e-11;             // mu_min
constexpr double kKappaEpsilon = 10.0;       // barrier_tol_factor
constexpr double kKappaMu = 0.2;             // mu_linear_decrease_factor
constexpr double kThetaMu = 1.5;             // mu_superlinear_decrease_power
constexpr double kKappaSigma = 1e10;         // kappa_sigma
constexpr double kSMax = 100.0;              // s_max
constexpr double kGammaTheta = 1e-5, kGammaPhi = 1e-8, kDelta = 1.0, kSTheta = 1.1, kSPhi = 2.3, kEtaPhi = 1e-8;
constexpr double kAlphaMinFraction = 0.05;   // alpha_min_frac
constexpr int kMaxSoc = 4;                   // max_soc
constexpr double kKappaSoc = 0.99;           // kappa_soc
constexpr double kFirstDelta = 1e-4, kMinDelta = 1e-20, kMaxDelta = 1e40;
constexpr double kDeltaDecrease = 1.0 / 3.0, kDeltaIncrease = 8.0, kDeltaFirstIncrease = 100.0;
constexpr double kMonotoneInitFactor = 0.8;  // adaptive_mu_monotone_init_factor
constexpr double kKktReduction = 0.9999;     // adaptive_mu_kkterror_red_fact

bool finite_bound(double b) { return std::isfinite(b); }

// total + the derivative of -mu ln(value - lower) - mu ln(upper - value) + kappa_d mu (distance
// to a one-sided bound) over the finite bounds: the barrier's part of grad phi_mu.
double add_barrier_gradient(double total, double value, double lower, double upper, double mu) {
  const bool has_lower = finite_bound(lower), has_upper = finite_bound(upper);
  if (has_lower && !has_upper) total += kBarrierDamping * mu;
  if (has_upper && !has_lower) total -= kBarrierDamping * mu;
  if (has_lower) total -= mu / (value - lower);
  if (has_upper) total += mu / (upper - value);
  return total;
}

}  // namespace

InteriorPointSolver::InteriorPointSolver(ScaledNlp& nlp)
    : nlp_(nlp), kkt_(nlp), n_(nlp.variable_count()), m_(nlp.constraint_count()) {
  x_lower_.resize(n_);
  x_upper_.resize(n_);
  g_lower_.resize(m_);
  g_upper_.resize(m_);
  nlp.bounds(x_lower_.data(), x_upper_.data(), g_lower_.data(), g_upper_.data());
  is_inequality_.assign(m_, 0);
  for (int r : kkt_.map().inequality_rows()) {
    inequality_.push_back(r);
    is_inequality_[r] = 1;
  }
  for (auto* v : {&x_, &z_lower_, &z_upper_, &gradient_, &x_trial_, &dx_, &dz_lower_, &dz_upper_, &sigma_x_, &r_x_,
                  &b_x_, &jt_})
    v->assign(n_, 0.0);
  for (auto* v : {&s_, &lambda_, &v_lower_, &v_upper_, &g_, &s_trial_, &g_trial_, &ds_, &dlambda_, &dv_lower_,
                  &dv_upper_, &sigma_rows_, &r_s_, &c_, &c_soc_, &b_c_})
    v->assign(m_, 0.0);
  jacobian_.assign(nlp.jacobian_pattern().size(), 0.0);
  for (int e = 0; e < nlp.jacobian_pattern().size(); ++e)
    if (is_inequality_[nlp.jacobian_pattern().rows[e]]) inequality_entries_.push_back(e);
  row_weights_.assign(m_, 0.0);
  hessian_.assign(nlp.hessian_pattern().size(), 0.0);
  zero_hessian_.assign(nlp.hessian_pattern().size(), 0.0);
  for (auto* v : {&packed_distance_, &packed_distance_affine_, &packed_distance_centre_, &packed_multiplier_,
                  &packed_multiplier_affine_, &packed_multiplier_centre_})
    v->assign(2 * (n_ + m_), 0.0);
  affine_.copy_from(*this);
  centre_.copy_from(*this);
  filter_.reserve(1000);
  progress_filter_.reserve(1000);
}

bool InteriorPointSolver::time_up() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time_).count() > options_.max_cpu_time;
}

void InteriorPointSolver::evaluate_functions(const std::vector<double>& x, std::vector<double>& g, double& f) {
  const auto start = std::chrono::steady_clock::now();
  nlp_.set_point(x.data());
  f = nlp_.objective();
  nlp_.constraints(g.data());
  evaluation_time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void InteriorPointSolver::evaluate_derivatives() {
  const auto start = std::chrono::steady_clock::now();
  nlp_.set_point(x_.data());
  nlp_.gradient(gradient_.data());
  nlp_.jacobian_values(jacobian_.data());
  nlp_.hessian_values(1.0, lambda_.data(), hessian_.data());
  const SparsityPattern& pattern = nlp_.jacobian_pattern();
  std::fill(jt_.begin(), jt_.end(), 0.0);
  for (int e = 0; e < pattern.size(); ++e) jt_[pattern.cols[e]] += jacobian_[e] * lambda_[pattern.rows[e]];
  evaluation_time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// phi_mu = f - mu sum ln(distances) + kappa_d mu (distances to one-sided bounds).
double InteriorPointSolver::barrier_value(const std::vector<double>& x, const std::vector<double>& s, double f) const {
  double phi = f;
  const double mu = mu_;
  auto add = [&](double value, double lower, double upper) {
    const bool has_lower = finite_bound(lower), has_upper = finite_bound(upper);
    if (has_lower) phi -= mu * std::log(value - lower);
    if (has_upper) phi -= mu * std::log(upper - value);
    if (has_lower && !has_upper) phi += kBarrierDamping * mu * (value - lower);
    if (has_upper && !has_lower) phi += kBarrierDamping * mu * (upper - value);
  };
  for (int i = 0; i < n_; ++i) add(x[i], x_lower_[i], x_upper_[i]);
  for (int r : inequality_) add(s[r], g_lower_[r], g_upper_[r]);
  return phi;
}

double InteriorPointSolver::infeasibility(const std::vector<double>& g, const std::vector<double>& s) const {
  double theta = 0.0;
  for (int r = 0; r < m_; ++r) theta += std::abs(is_inequality_[r] ? g[r] - s[r] : g[r] - g_lower_[r]);
  return theta;
}

void InteriorPointSolver::errors(double mu, double& dual, double& primal, double& complementarity,
                                 double& overall) const {
  dual = primal = complementarity = 0.0;
  double multiplier_sum = 0.0, bound_multiplier_sum = 0.0;
  int bound_count = 0;
  for (int i = 0; i < n_; ++i) dual = std::max(dual, std::abs(gradient_[i] + jt_[i] - z_lower_[i] + z_upper_[i]));
  for (int r = 0; r < m_; ++r) {
    multiplier_sum += std::abs(lambda_[r]);
    if (!is_inequality_[r]) {
      primal = std::max(primal, std::abs(g_[r] - g_lower_[r]));
      continue;
    }
    primal = std::max(primal, std::abs(g_[r] - s_[r]));
    dual = std::max(dual, std::abs(-lambda_[r] - v_lower_[r] + v_upper_[r]));
  }
  for_each_bound(*this, [&](double distance, double, double multiplier, double) {
    complementarity = std::max(complementarity, std::abs(distance * multiplier - mu));
    bound_multiplier_sum += std::abs(multiplier);
    ++bound_count;
  });
  const int unknowns = n_ + static_cast<int>(inequality_.size());
  const double s_d = std::max(kSMax, (multiplier_sum + bound_multiplier_sum) / std::max(1, m_ + unknowns)) / kSMax;
  const double s_c = std::max(kSMax, bound_multiplier_sum / std::max(1, bound_count)) / kSMax;
  overall = std::max({dual / s_d, primal, complementarity / s_c});
}

// Every finite bound of a variable or a slack, always in the same order:
// visit(distance, distance step, multiplier, multiplier step) for the current step vectors.
template <class Self, class Visit>
void InteriorPointSolver::for_each_bound(Self& self, Visit&& visit) {
  for (int i = 0; i < self.n_; ++i) {
    if (finite_bound(self.x_lower_[i]))
      visit(self.x_[i] - self.x_lower_[i], self.dx_[i], self.z_lower_[i], self.dz_lower_[i]);
    if (finite_bound(self.x_upper_[i]))
      visit(self.x_upper_[i] - self.x_[i], -self.dx_[i], self.z_upper_[i], self.dz_upper_[i]);
  }
  for (int r : self.inequality_) {
    if (finite_bound(self.g_lower_[r]))
      visit(self.s_[r] - self.g_lower_[r], self.ds_[r], self.v_lower_[r], self.dv_lower_[r]);
    if (finite_bound(self.g_upper_[r]))
      visit(self.g_upper_[r] - self.s_[r], -self.ds_[r], self.v_upper_[r], self.dv_upper_[r]);
  }
}

double InteriorPointSolver::average_complementarity() const {
  double sum = 0.0;
  int count = 0;
  for_each_bound(*this, [&](double distance, double, double multiplier, double) {
    sum += distance * multiplier;
    ++count;
  });
  return count > 0 ? sum / count : 0.0;
}

// Factors the Newton matrix at the current iterate, regularised as Ipopt does until its
// inertia is right. The matrix does not depend on mu.
bool InteriorPointSolver::compute_step(double mu) {
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < n_; ++i) {
    double sigma = 0.0;
    if (finite_bound(x_lower_[i])) sigma += z_lower_[i] / (x_[i] - x_lower_[i]);
    if (finite_bound(x_upper_[i])) sigma += z_upper_[i] / (x_upper_[i] - x_[i]);
    sigma_x_[i] = sigma;
  }
  auto factor_with = [&](double delta) {
    for (int r : inequality_) {
      double sigma = delta;
      if (finite_bound(g_lower_[r])) sigma += v_lower_[r] / (s_[r] - g_lower_[r]);
      if (finite_bound(g_upper_[r])) sigma += v_upper_[r] / (g_upper_[r] - s_[r]);
      sigma_rows_[r] = sigma;
    }
    return kkt_.factor(hessian_.data(), jacobian_.data(), sigma_x_.data(), sigma_rows_.data(), delta) ==
           RiccatiKkt::Factorisation::kOk;
  };
  bool ok = factor_with(0.0);
  delta_w_ = 0.0;
  if (!ok) {
    delta_w_ = last_delta_w_ == 0.0 ? kFirstDelta : std::max(kMinDelta, kDeltaDecrease * last_delta_w_);
    while (!(ok = factor_with(delta_w_))) {
      ++inertia_corrections_;
      delta_w_ *= last_delta_w_ == 0.0 ? kDeltaFirstIncrease : kDeltaIncrease;
      if (delta_w_ > kMaxDelta) break;
    }
    ++inertia_corrections_;
    if (ok) last_delta_w_ = delta_w_;
  }
  linear_algebra_time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!ok) return false;
  for (int r = 0; r < m_; ++r) c_[r] = is_inequality_[r] ? g_[r] - s_[r] : g_[r] - g_lower_[r];
  solve_condensed(mu, c_.data());
  return true;
}

// The step for barrier parameter mu with constraint residual `constraints` (c, or the
// second-order correction's), from the last factorisation.
void InteriorPointSolver::solve_condensed(double mu, const double* constraints) {
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < n_; ++i) {
    r_x_[i] = add_barrier_gradient(gradient_[i] + jt_[i], x_[i], x_lower_[i], x_upper_[i], mu);
    b_x_[i] = -r_x_[i];
  }
  for (int r : inequality_) {
    r_s_[r] = add_barrier_gradient(-lambda_[r], s_[r], g_lower_[r], g_upper_[r], mu);
    row_weights_[r] = sigma_rows_[r] * constraints[r] + r_s_[r];
  }
  subtract_inequality_transposed(row_weights_.data(), b_x_.data());
  for (int r = 0; r < m_; ++r) b_c_[r] = is_inequality_[r] ? 0.0 : -constraints[r];
  kkt_.solve(b_x_.data(), b_c_.data(), dx_.data(), dlambda_.data());
  // Recover the slack and inequality multiplier steps: ds = J_I dx + c_I, dlambda_I = D ds + r_s,
  // and the bound multipliers' dz = (mu - z d_step) / distance - z.
  for (int r : inequality_) ds_[r] = constraints[r];
  add_inequality_product(dx_.data(), ds_.data());
  for (int r : inequality_) dlambda_[r] = sigma_rows_[r] * ds_[r] + r_s_[r];
  for_each_bound(*this, [&](double distance, double step, double& multiplier, double& multiplier_step) {
    multiplier_step = (mu - multiplier * step) / distance - multiplier;
  });
  linear_algebra_time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double InteriorPointSolver::fraction_to_boundary(double tau) const {
  double alpha = 1.0;
  for_each_bound(*this, [&](double distance, double step, double, double) {
    if (step < 0.0) alpha = std::min(alpha, -tau * distance / step);
  });
  return alpha;
}

double InteriorPointSolver::dual_fraction_to_boundary(double tau) const {
  double alpha = 1.0;
  for_each_bound(*this, [&](double, double, double multiplier, double step) {
    if (step < 0.0) alpha = std::min(alpha, -tau * multiplier / step);
  });
  return alpha;
}

// grad phi_mu' (dx, ds).
double InteriorPointSolver::directional_derivative(double mu) const {
  double total = 0.0;
  for (int i = 0; i < n_; ++i) total += add_barrier_gradient(gradient_[i], x_[i], x_lower_[i], x_upper_[i], mu) * dx_[i];
  for (int r : inequality_) total += add_barrier_gradient(0.0, s_[r], g_lower_[r], g_upper_[r], mu) * ds_[r];
  return total;
}

// out[col] -= J(row, col) w[row] over the inequality rows' Jacobian entries.
void InteriorPointSolver::subtract_inequality_transposed(const double* row_weights, double* out) const {
  const SparsityPattern& pattern = nlp_.jacobian_pattern();
  for (int e : inequality_entries_) out[pattern.cols[e]] -= jacobian_[e] * row_weights[pattern.rows[e]];
}

// rows[row] += J(row, col) dz[col] over the inequality rows' Jacobian entries.
void InteriorPointSolver::add_inequality_product(const double* dz, double* rows) const {
  const SparsityPattern& pattern = nlp_.jacobian_pattern();
  for (int e : inequality_entries_) rows[pattern.rows[e]] += jacobian_[e] * dz[pattern.cols[e]];
}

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
    double ap = 1.0, ad = 1.0;
    for (int b = 0; b < count; ++b) {
      const double step = da[b] + mu * dc[b], multiplier_step = za[b] + mu * zc[b];
      if (step < 0.0) ap = std::min(ap, -tau * d[b] / step);
      if (multiplier_step < 0.0) ad = std::min(ad, -tau * z[b] / multiplier_step);
    }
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

// Keeps every bound multiplier within a factor kappa_sigma of its primal-dual value mu / distance.
void InteriorPointSolver::safeguard_bound_multipliers(double mu) {
  for_each_bound(*this, [&](double distance, double, double& multiplier, double) {
    multiplier = std::clamp(multiplier, mu / (kKappaSigma * distance), kKappaSigma * mu / distance);
  });
}

InteriorPointStatus InteriorPointSolver::solve(const InteriorPointOptions& options, const InteriorPointStart& start) {
  options_ = options;
  start_time_ = std::chrono::steady_clock::now();
  iterations_ = inertia_corrections_ = 0;
  evaluation_time_s_ = linear_algebra_time_s_ = 0.0;
  last_delta_w_ = 0.0;
  // Ipopt relaxes every finite inequality bound (not the equalities) by bound_relax_factor.
  nlp_.bounds(x_lower_.data(), x_upper_.data(), g_lower_.data(), g_upper_.data());
  auto relax = [&](double& lower, double& upper) {
    if (finite_bound(lower)) lower -= options.bound_relax_factor * std::max(1.0, std::abs(lower));
    if (finite_bound(upper)) upper += options.bound_relax_factor * std::max(1.0, std::abs(upper));
  };
  for (int i = 0; i < n_; ++i) relax(x_lower_[i], x_upper_[i]);
  for (int r : inequality_) relax(g_lower_[r], g_upper_[r]);

  std::copy(start.primal, start.primal + n_, x_.begin());
  push_into_bounds(options);
  initialise_duals(options, start);
  if (!std::isfinite(f_)) return InteriorPointStatus::kEvaluationError;
  mu_ = options.barrier_init;
  filter_.clear();
  if (!start.constraint_multipliers && options.least_squares_multipliers) {
    evaluate_derivatives();
    least_squares_multipliers();
  }
  const double mu_ceiling = 1000.0 * std::max(average_complementarity(), mu_);
  const double theta_start = infeasibility(g_, s_);
  const double theta_max = 1e4 * std::max(1.0, theta_start), theta_min = 1e-4 * std::max(1.0, theta_start);
  bool free_mode = options.adaptive_barrier;
  progress_filter_.clear();
  double fixed_mode_reference = 0.0;
  int acceptable_count = 0;

  for (;;) {
    evaluate_derivatives();
    double dual, primal, complementarity, overall;
    errors(0.0, dual, primal, complementarity, overall);
    if (options.print_level > 0)
      std::fprintf(stderr, "ipm %3d  f %.10e  inf_pr %.2e  inf_du %.2e  compl %.2e  mu %.2e  dw %.1e\n", iterations_,
                   f_, primal, dual, complementarity, mu_, delta_w_);
    if (overall <= options.tolerance && dual <= options.dual_infeasibility_tolerance &&
        primal <= options.constraint_violation_tolerance && complementarity <= options.complementarity_tolerance)
      return InteriorPointStatus::kSolved;
    acceptable_count = overall <= options.acceptable_tolerance ? acceptable_count + 1 : 0;
    if (acceptable_count >= options.acceptable_iterations) return InteriorPointStatus::kSolvedAcceptably;
    if (iterations_ >= options.max_iterations) return InteriorPointStatus::kMaximumIterations;
    if (time_up()) return InteriorPointStatus::kMaximumTime;

    // The barrier parameter. Free mode (the oracle's mu) lasts while each iterate is acceptable
    // to a filter of (infeasibility, objective) pairs of the earlier free iterates (Ipopt's
    // obj-constr-filter globalisation); otherwise the monotone update takes over from mu = 0.8 x
    // the average complementarity, and free mode resumes once the overall error is below its
    // value at the switch.
    const double theta_now = infeasibility(g_, s_);
    const double mu_floor = options.tolerance / 10.0;
    if (free_mode) {
      bool progress = true;
      for (const auto& [theta_j, f_j] : progress_filter_)
        if (!(theta_now <= (1.0 - kGammaTheta) * theta_j || f_ <= f_j - kGammaPhi * theta_j)) progress = false;
      if (progress) {
        progress_filter_.emplace_back(theta_now, f_);
      } else {
        free_mode = false;
        fixed_mode_reference = overall;
        mu_ = std::max(mu_floor, kMonotoneInitFactor * average_complementarity());
        filter_.clear();
      }
    } else if (options.adaptive_barrier && overall <= kKktReduction * fixed_mode_reference) {
      free_mode = true;
      progress_filter_.clear();
      progress_filter_.emplace_back(theta_now, f_);
    }
    if (!free_mode) {
      for (;;) {
        double barrier_dual, barrier_primal, barrier_complementarity, barrier_error;
        errors(mu_, barrier_dual, barrier_primal, barrier_complementarity, barrier_error);
        if (barrier_error > kKappaEpsilon * mu_ || mu_ <= mu_floor) break;
        mu_ = std::max(mu_floor, std::min(kKappaMu * mu_, std::pow(mu_, kThetaMu)));
        filter_.clear();
      }
    }

    if (!compute_step(mu_)) return InteriorPointStatus::kInertiaFailure;
    if (free_mode) {
      double mu;
      if (options.barrier_oracle == BarrierOracle::kProbing) {
        mu = probe_barrier(options.tolerance / 10.0);
        solve_condensed(mu, c_.data());
      } else {
        mu = quality_function_barrier(options.tolerance / 10.0, mu_ceiling);
      }
      if (mu != mu_) filter_.clear();
      mu_ = mu;
    }
    const double tau = std::max(kTauMin, 1.0 - mu_);
    const double alpha_max = fraction_to_boundary(tau);
    const double alpha_dual = dual_fraction_to_boundary(tau);

    // Filter line search.
    const double theta = infeasibility(g_, s_);
    const double phi = barrier_value(x_, s_, f_);
    const double slope = directional_derivative(mu_);
    double alpha_min = kGammaTheta;
    if (slope < 0.0) {
      alpha_min = std::min(kGammaTheta, kGammaPhi * theta / -slope);
      if (theta <= theta_min) alpha_min = std::min(alpha_min, kDelta * std::pow(theta, kSTheta) / std::pow(-slope, kSPhi));
    }
    alpha_min *= kAlphaMinFraction;
    double alpha = alpha_max;
    bool accepted = false, f_type = false;
    auto acceptable_to_filter = [&](double theta_t, double phi_t) {
      if (theta_t > theta_max) return false;
      for (const auto& [theta_j, phi_j] : filter_)
        if (theta_t >= theta_j && phi_t >= phi_j) return false;
      return true;
    };
    auto try_point = [&](double alpha_step, double alpha_armijo) {
      for (int i = 0; i < n_; ++i) x_trial_[i] = x_[i] + alpha_step * dx_[i];
      for (int r : inequality_) s_trial_[r] = s_[r] + alpha_step * ds_[r];
      evaluate_functions(x_trial_, g_trial_, f_trial_);
      const double theta_t = infeasibility(g_trial_, s_trial_);
      const double phi_t = barrier_value(x_trial_, s_trial_, f_trial_);
      if (!std::isfinite(phi_t) || !std::isfinite(theta_t)) return false;
      if (!acceptable_to_filter(theta_t, phi_t)) return false;
      const bool switching =
          slope < 0.0 && alpha_armijo * std::pow(-slope, kSPhi) > kDelta * std::pow(theta, kSTheta);
      if (theta <= theta_min && switching) {
        f_type = phi_t <= phi + kEtaPhi * alpha_armijo * slope;
        return f_type;
      }
      f_type = false;
      return theta_t <= (1.0 - kGammaTheta) * theta || phi_t <= phi - kGammaPhi * theta;
    };
    // The step is tiny compared with the iterate: take it (Ipopt's tiny-step rule).
    double step_norm = 0.0;
    for (int i = 0; i < n_; ++i) step_norm = std::max(step_norm, std::abs(dx_[i]) / (1.0 + std::abs(x_[i])));
    if (step_norm < 10.0 * std::numeric_limits<double>::epsilon()) {
      alpha = alpha_max;
      for (int i = 0; i < n_; ++i) x_trial_[i] = x_[i] + alpha * dx_[i];
      for (int r : inequality_) s_trial_[r] = s_[r] + alpha * ds_[r];
      evaluate_functions(x_trial_, g_trial_, f_trial_);
      accepted = true;
      f_type = true;
    }
    for (int attempt = 0; !accepted; ++attempt) {
      if (try_point(alpha, alpha)) {
        accepted = true;
        break;
      }
      // Second-order corrections on the first trial when it did not reduce the infeasibility.
      if (attempt == 0 && infeasibility(g_trial_, s_trial_) >= theta) {
        double theta_previous = theta, alpha_soc = alpha;
        std::vector<double>& correction = c_soc_;
        std::copy(c_.begin(), c_.end(), correction.begin());
        for (int p = 0; p < kMaxSoc; ++p) {
          for (int r = 0; r < m_; ++r)
            correction[r] = alpha_soc * correction[r] +
                            (is_inequality_[r] ? g_trial_[r] - s_trial_[r] : g_trial_[r] - g_lower_[r]);
          solve_condensed(mu_, correction.data());
          alpha_soc = fraction_to_boundary(tau);
          if (try_point(alpha_soc, alpha)) {
            accepted = true;
            alpha = alpha_soc;
            break;
          }
          const double theta_soc = infeasibility(g_trial_, s_trial_);
          if (theta_soc > kKappaSoc * theta_previous) break;
          theta_previous = theta_soc;
        }
        if (accepted) break;
        solve_condensed(mu_, c_.data());  // back to the plain step
      }
      alpha *= 0.5;
      if (alpha < alpha_min) break;
    }
    if (!accepted) return InteriorPointStatus::kRestorationNeeded;
    if (!f_type) filter_.emplace_back((1.0 - kGammaTheta) * theta, phi - kGammaPhi * theta);
    if (options.print_level > 1)
      std::fprintf(stderr, "      alpha %.3e (max %.3e) dual %.3e %s\n", alpha, alpha_max, alpha_dual, f_type ? "f" : "h");

    // Accept: primal and lambda with the primal step length, bound multipliers with the dual one.
    for (int i = 0; i < n_; ++i) {
      x_[i] = x_trial_[i];
      z_lower_[i] += alpha_dual * dz_lower_[i];
      z_upper_[i] += alpha_dual * dz_upper_[i];
    }
    for (int r = 0; r < m_; ++r) {
      lambda_[r] += alpha * dlambda_[r];
      g_[r] = g_trial_[r];
    }
    for (int r : inequality_) {
      s_[r] = s_trial_[r];
      v_lower_[r] += alpha_dual * dv_lower_[r];
      v_upper_[r] += alpha_dual * dv_upper_[r];
    }
    f_ = f_trial_;
    safeguard_bound_multipliers(mu_);
    ++iterations_;
  }
}

bool InteriorPointSolver::factor_at(const double* z, const double* lambda, const double* z_lower,
                                    const double* z_upper) {
  std::copy(z, z + n_, x_.begin());
  std::copy(lambda, lambda + m_, lambda_.begin());
  evaluate_functions(x_, g_, f_);
  evaluate_derivatives();
  // The barrier terms as the UMFPACK sensitivity takes them (slack distances from g(z)).
  nlp_.bounds(x_lower_.data(), x_upper_.data(), g_lower_.data(), g_upper_.data());
  solution_barrier_terms(n_, m_, z, g_.data(), lambda, z_lower, z_upper, x_lower_.data(), x_upper_.data(),
                         g_lower_.data(), g_upper_.data(), options_.bound_relax_factor, sigma_x_.data(),
                         sigma_rows_.data());
  // The sensitivity needs the solve, not the inertia: an indefinite reduced block is factored by LU.
  return kkt_.factor(hessian_.data(), jacobian_.data(), sigma_x_.data(), sigma_rows_.data(), 0.0, false) ==
         RiccatiKkt::Factorisation::kOk;
}

}  // namespace dockmpc::internal
