// What the interior-point solver's source files share (interior_point.cpp: the iteration and
// the line search; barrier_update.cpp: the barrier parameter's oracles; initial_point.cpp: the
// starting point and multipliers): Ipopt's constants and the walk over every finite bound.
#pragma once

#include <cmath>

#include "ipm/interior_point.hpp"

namespace dockmpc::internal::interior_point_parts {

// Ipopt's defaults (Waechter and Biegler 2006; Ipopt's option reference).
inline constexpr double kTauMin = 0.99;             // tau_min
inline constexpr double kBarrierDamping = 1e-5;     // kappa_d
inline constexpr double kMuMin = 1e-11;             // mu_min
inline constexpr double kKappaEpsilon = 10.0;       // barrier_tol_factor
inline constexpr double kKappaMu = 0.2;             // mu_linear_decrease_factor
inline constexpr double kThetaMu = 1.5;             // mu_superlinear_decrease_power
inline constexpr double kKappaSigma = 1e10;         // kappa_sigma
inline constexpr double kSMax = 100.0;              // s_max
inline constexpr double kGammaTheta = 1e-5;         // gamma_theta
inline constexpr double kGammaPhi = 1e-8;           // gamma_phi
inline constexpr double kDelta = 1.0;               // delta
inline constexpr double kSTheta = 1.1;              // s_theta
inline constexpr double kSPhi = 2.3;                // s_phi
inline constexpr double kEtaPhi = 1e-8;             // eta_phi
inline constexpr double kAlphaMinFraction = 0.05;   // alpha_min_frac
inline constexpr int kMaxSoc = 4;                   // max_soc
inline constexpr double kKappaSoc = 0.99;           // kappa_soc
inline constexpr double kFirstDelta = 1e-4;         // first_hessian_perturbation
inline constexpr double kMinDelta = 1e-20;          // min_hessian_perturbation
inline constexpr double kMaxDelta = 1e40;           // max_hessian_perturbation (not its default: Ipopt's is 1e20)
inline constexpr double kDeltaDecrease = 1.0 / 3.0;  // perturb_dec_fact
inline constexpr double kDeltaIncrease = 8.0;        // perturb_inc_fact
inline constexpr double kDeltaFirstIncrease = 100.0;  // perturb_inc_fact_first
// Ours (not Ipopt's): the damped steps tried when the line search fails (recover()).
inline constexpr double kRecoveryDampingIncrease = 100.0;
inline constexpr double kRecoveryDampingMax = 1e4;
inline constexpr double kMonotoneInitFactor = 0.8;  // adaptive_mu_monotone_init_factor
inline constexpr double kKktReduction = 0.9999;     // adaptive_mu_kkterror_red_fact

inline bool finite_bound(double b) { return std::isfinite(b); }

// The fraction to the boundary of the packed step (affine + mu centre): the same value, to the
// last bit, as the plain loop `if (step < 0) alpha = min(alpha, -tau distance / step)` (a
// minimum is exact in any order). A quotient q = x / s below alpha needs x > alpha s (1 + 2u)
// for s < 0 (u the unit roundoff, normal numbers), so a test against alpha (1 + 1e-10) s passes
// every bound that can lower alpha and almost no other: the loop divides only there and its one
// branch is almost never taken, where the plain loop's sign test is a coin toss over thousands
// of bounds (session 30's profile: the quality function, 11.6 % of a cold solve, mostly that
// test and its divisions).
inline double packed_fraction_to_boundary(const double* distance, const double* affine, const double* centre, double mu,
                                          double tau, int count) {
  constexpr double kLooser = 1.0 + 1e-10;
  double alpha = 1.0, alpha_looser = kLooser;
  for (int b = 0; b < count; ++b) {
    const double step = affine[b] + mu * centre[b], reach = -tau * distance[b];
    if (reach > alpha_looser * step && step < 0.0) [[unlikely]] {
      const double quotient = reach / step;
      if (quotient < alpha) {
        alpha = quotient;
        alpha_looser = kLooser * alpha;
      }
    }
  }
  return alpha;
}

}  // namespace dockmpc::internal::interior_point_parts

namespace dockmpc::internal {

// Every finite bound of a variable or a slack, always in the same order:
// visit(distance, distance step, multiplier, multiplier step) for the current step vectors.
template <class Self, class Visit>
void InteriorPointSolver::for_each_bound(Self& self, Visit&& visit) {
  for (int i = 0; i < self.n_; ++i) {
    if (interior_point_parts::finite_bound(self.x_lower_[i]))
      visit(self.x_[i] - self.x_lower_[i], self.dx_[i], self.z_lower_[i], self.dz_lower_[i]);
    if (interior_point_parts::finite_bound(self.x_upper_[i]))
      visit(self.x_upper_[i] - self.x_[i], -self.dx_[i], self.z_upper_[i], self.dz_upper_[i]);
  }
  for (int r : self.inequality_) {
    if (interior_point_parts::finite_bound(self.g_lower_[r]))
      visit(self.s_[r] - self.g_lower_[r], self.ds_[r], self.v_lower_[r], self.dv_lower_[r]);
    if (interior_point_parts::finite_bound(self.g_upper_[r]))
      visit(self.g_upper_[r] - self.s_[r], -self.ds_[r], self.v_upper_[r], self.dv_upper_[r]);
  }
}

}  // namespace dockmpc::internal
