#include "ipm/interior_point.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "ipm/interior_point_parts.hpp"
#include "sensitivity/solution_barrier_terms.hpp"

namespace dockmpc::internal {

using namespace interior_point_parts;

namespace {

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
    if (is_inequality_[nlp.jacobian_pattern().rows[e]])
      inequality_entries_.push_back({e, nlp.jacobian_pattern().rows[e], nlp.jacobian_pattern().cols[e]});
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
// inertia is right, and (with_step) solves for the step at mu. The matrix does not depend on mu.
bool InteriorPointSolver::compute_step(double mu, bool with_step) {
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
  bool ok = factor_with(recovery_damping_);
  delta_w_ = recovery_damping_;
  if (!ok) {
    delta_w_ = std::max(recovery_damping_, last_delta_w_ == 0.0 ? kFirstDelta : std::max(kMinDelta, kDeltaDecrease * last_delta_w_));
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
  if (with_step) solve_condensed(mu, c_.data());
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
  for (const InequalityEntry& e : inequality_entries_) out[e.column] -= jacobian_[e.entry] * row_weights[e.row];
}

// rows[row] += J(row, col) dz[col] over the inequality rows' Jacobian entries.
void InteriorPointSolver::add_inequality_product(const double* dz, double* rows) const {
  for (const InequalityEntry& e : inequality_entries_) rows[e.row] += jacobian_[e.entry] * dz[e.column];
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
  last_delta_w_ = std::isfinite(start.hessian_perturbation) ? std::max(0.0, start.hessian_perturbation) : 0.0;
  recovery_damping_ = 0.0;
  recoveries_ = 0;
  step_size_ = 0.0;
  relax_bounds(options);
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
  BarrierMode barrier{options.adaptive_barrier, 0.0, 1000.0 * std::max(average_complementarity(), mu_)};
  progress_filter_.clear();
  const double theta_start = infeasibility(g_, s_);
  const FilterEnvelope envelope{1e-4 * std::max(1.0, theta_start), 1e4 * std::max(1.0, theta_start)};
  int acceptable_count = 0;

  for (;;) {
    evaluate_derivatives();
    double overall = 0.0;
    if (const std::optional<InteriorPointStatus> status = termination(acceptable_count, overall)) return *status;
    update_barrier(barrier, overall);
    // In free mode the oracle solves for its own steps (affine and centring), so the step at the
    // old mu would be thrown away.
    if (!compute_step(mu_, !barrier.free)) return InteriorPointStatus::kInertiaFailure;
    if (barrier.free) {
      double mu;
      if (options.barrier_oracle == BarrierOracle::kProbing) {
        mu = probe_barrier(options.tolerance / 10.0);
        solve_condensed(mu, c_.data());
      } else {
        mu = quality_function_barrier(options.tolerance / 10.0, barrier.ceiling);
      }
      if (mu != mu_) filter_.clear();
      mu_ = mu;
    }
    const double tau = std::max(kTauMin, 1.0 - mu_);
    const double alpha_max = fraction_to_boundary(tau);
    double alpha_dual = dual_fraction_to_boundary(tau);
    double alpha = alpha_max;
    bool f_type = false;
    if (!line_search(tau, envelope, alpha, f_type) && !recover(tau, envelope, alpha, alpha_dual, f_type))
      return InteriorPointStatus::kRestorationNeeded;
    if (options.print_level > 1) {
      std::fprintf(stderr, "      alpha %.3e (max %.3e) dual %.3e %s\n", alpha, alpha_max, alpha_dual, f_type ? "f" : "h");
      const int largest = static_cast<int>(std::max_element(dx_.begin(), dx_.end(), [](double a, double b) {
                                              return std::abs(a) < std::abs(b);
                                            }) - dx_.begin());
      std::fprintf(stderr, "      largest step %.3e in %s (at %.3e, scaled)\n", dx_[largest],
                   nlp_.nlp().layout().describe_variable(largest).c_str(), x_[largest]);
    }
    take_step(alpha, alpha_dual);
  }
}

// Ipopt relaxes every finite inequality bound (not the equalities) by bound_relax_factor.
void InteriorPointSolver::relax_bounds(const InteriorPointOptions& options) {
  nlp_.bounds(x_lower_.data(), x_upper_.data(), g_lower_.data(), g_upper_.data());
  auto relax = [&](double& lower, double& upper) {
    if (finite_bound(lower)) lower -= options.bound_relax_factor * std::max(1.0, std::abs(lower));
    if (finite_bound(upper)) upper += options.bound_relax_factor * std::max(1.0, std::abs(upper));
  };
  for (int i = 0; i < n_; ++i) relax(x_lower_[i], x_upper_[i]);
  for (int r : inequality_) relax(g_lower_[r], g_upper_[r]);
}

std::optional<InteriorPointStatus> InteriorPointSolver::termination(int& acceptable_count, double& overall) const {
  double dual, primal, complementarity;
  errors(0.0, dual, primal, complementarity, overall);
  if (options_.print_level > 0)
    std::fprintf(stderr, "ipm %3d  f %.10e  inf_pr %.2e  inf_du %.2e  compl %.2e  mu %.2e  dw %.1e\n", iterations_, f_,
                 primal, dual, complementarity, mu_, delta_w_);
  if (overall <= options_.tolerance && dual <= options_.dual_infeasibility_tolerance &&
      primal <= options_.constraint_violation_tolerance && complementarity <= options_.complementarity_tolerance)
    return InteriorPointStatus::kSolved;
  acceptable_count = overall <= options_.acceptable_tolerance ? acceptable_count + 1 : 0;
  if (acceptable_count >= options_.acceptable_iterations) return InteriorPointStatus::kSolvedAcceptably;
  if (iterations_ >= options_.max_iterations) return InteriorPointStatus::kMaximumIterations;
  if (time_up()) return InteriorPointStatus::kMaximumTime;
  return std::nullopt;
}

// The barrier parameter. Free mode (the oracle's mu) lasts while each iterate is acceptable to a
// filter of (infeasibility, objective) pairs of the earlier free iterates (Ipopt's
// obj-constr-filter globalisation); otherwise the monotone update takes over from mu = 0.8 x the
// average complementarity, and free mode resumes once the overall error is below its value at
// the switch.
void InteriorPointSolver::update_barrier(BarrierMode& mode, double overall) {
  const double theta_now = infeasibility(g_, s_);
  const double mu_floor = options_.tolerance / 10.0;
  if (mode.free) {
    bool progress = true;
    for (const auto& [theta_j, f_j] : progress_filter_)
      if (!(theta_now <= (1.0 - kGammaTheta) * theta_j || f_ <= f_j - kGammaPhi * theta_j)) progress = false;
    if (progress) {
      progress_filter_.emplace_back(theta_now, f_);
    } else {
      mode.free = false;
      mode.fixed_mode_reference = overall;
      mu_ = std::max(mu_floor, kMonotoneInitFactor * average_complementarity());
      filter_.clear();
    }
  } else if (options_.adaptive_barrier && overall <= kKktReduction * mode.fixed_mode_reference) {
    mode.free = true;
    progress_filter_.clear();
    progress_filter_.emplace_back(theta_now, f_);
  }
  if (mode.free) return;
  for (;;) {
    double barrier_dual, barrier_primal, barrier_complementarity, barrier_error;
    errors(mu_, barrier_dual, barrier_primal, barrier_complementarity, barrier_error);
    if (barrier_error > kKappaEpsilon * mu_ || mu_ <= mu_floor) break;
    mu_ = std::max(mu_floor, std::min(kKappaMu * mu_, std::pow(mu_, kThetaMu)));
    filter_.clear();
  }
}

// Ipopt's filter line search with second-order corrections, from `alpha` (the fraction to the
// boundary) down to its minimum step; the accepted trial point is left in x_trial_, s_trial_,
// g_trial_, f_trial_, and an h-type step widens the filter.
bool InteriorPointSolver::line_search(double tau, const FilterEnvelope& envelope, double& alpha, bool& f_type) {
  const double theta = infeasibility(g_, s_);
  const double phi = barrier_value(x_, s_, f_);
  const double slope = directional_derivative(mu_);
  double alpha_min = kGammaTheta;
  if (slope < 0.0) {
    alpha_min = std::min(kGammaTheta, kGammaPhi * theta / -slope);
    if (theta <= envelope.theta_min)
      alpha_min = std::min(alpha_min, kDelta * std::pow(theta, kSTheta) / std::pow(-slope, kSPhi));
  }
  alpha_min *= kAlphaMinFraction;
  bool accepted = false;
  f_type = false;
  auto acceptable_to_filter = [&](double theta_t, double phi_t) {
    if (theta_t > envelope.theta_max) return false;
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
    const bool switching = slope < 0.0 && alpha_armijo * std::pow(-slope, kSPhi) > kDelta * std::pow(theta, kSTheta);
    if (theta <= envelope.theta_min && switching) {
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
  if (!accepted) return false;
  if (!f_type) filter_.emplace_back((1.0 - kGammaTheta) * theta, phi - kGammaPhi * theta);
  return true;
}

// When the line search finds no acceptable step, the same iteration is tried again with the
// Hessian damped (delta I added, growing by kRecoveryDampingIncrease up to kRecoveryDampingMax):
// a damped step is shorter and turns towards steepest descent of the barrier function while it
// keeps the constraints' linearisation, so the filter often accepts it where the Newton step
// was rejected. Only when every damping fails does the solver stop with kRestorationNeeded.
bool InteriorPointSolver::recover(double tau, const FilterEnvelope& envelope, double& alpha, double& alpha_dual,
                                  bool& f_type) {
  bool recovered = false;
  for (double damping = std::max(kFirstDelta, kRecoveryDampingIncrease * delta_w_);
       damping <= kRecoveryDampingMax && !recovered; damping *= kRecoveryDampingIncrease) {
    recovery_damping_ = damping;
    if (!compute_step(mu_)) break;
    alpha = fraction_to_boundary(tau);
    alpha_dual = dual_fraction_to_boundary(tau);
    recovered = line_search(tau, envelope, alpha, f_type);
    if (options_.print_level > 0)
      std::fprintf(stderr, "      damped step (delta %.1e): %s\n", damping, recovered ? "accepted" : "rejected");
  }
  recovery_damping_ = 0.0;
  if (recovered) ++recoveries_;
  return recovered;
}

// Accept the trial point: primal and lambda with the primal step length, bound multipliers with
// the dual one.
void InteriorPointSolver::take_step(double alpha, double alpha_dual) {
  step_size_ = alpha;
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
