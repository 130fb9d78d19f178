// Shifting a solution of the docking NLP forward in time, for the next receding-horizon solve.
//
// Primal: every state node at time t is set to the previous collocation polynomial evaluated at
// t + delta (nodes beyond the horizon take the previous final state, i.e. the tail holds its
// end), every control to the previous control at its interval's start + delta (the last one
// beyond the horizon). Duals: interval blocks (rows and bound multipliers) are taken from the
// interval that contains k h + delta, so a shift by whole intervals is exact and a shorter one
// keeps them in place. Headings are moved by whole turns so that X(0,0) matches `heading`.
#pragma once

#include <Eigen/Core>

#include "collocation.hpp"
#include "nlp/layout.hpp"

namespace dockmpc::internal {

// The state of a solution's collocation polynomials at time t in [0, horizon] (the final state
// beyond it), written to out[0 .. state_size).
void sample_state(const NlpLayout& layout, const CollocationScheme& scheme, double interval_length,
                  const Eigen::Ref<const Eigen::VectorXd>& primal, double t, double* out);

void shift_primal(const NlpLayout& layout, const CollocationScheme& scheme, double interval_length,
                  const Eigen::VectorXd& previous, double delta, double heading, Eigen::VectorXd& shifted);

// `constraint_multipliers` and bound multipliers of a previous solve, shifted as above.
void shift_duals(const NlpLayout& layout, double interval_length, double delta, const Eigen::VectorXd& constraints,
                 const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, Eigen::VectorXd& shifted_constraints,
                 Eigen::VectorXd& shifted_lower, Eigen::VectorXd& shifted_upper);

}  // namespace dockmpc::internal
