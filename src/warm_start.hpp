// Shifting a solution of the docking NLP forward in time, for the next receding-horizon solve.
//
// The previous solution lives on the grid `from`, the new guess on the grid `to` (both relative
// to their own start; the new start lies `delta` seconds after the old one). Primal: every
// state node at time t of the new grid is set to the previous collocation polynomial evaluated at
// t + delta (nodes beyond the horizon take the previous final state, i.e. the tail holds its
// end), every control to the previous control of the interval holding the new interval's middle
// + delta (the last one beyond the horizon). Duals: interval blocks (rows and bound multipliers)
// are taken from that same interval, so a shift by whole intervals is exact and a shorter one
// keeps them in place. Headings are moved by whole turns so that X(0,0) matches `heading`.
// With a uniform grid (to == from) a delta that is not a multiple of the interval length puts the
// new nodes between the old ones; fixed_grid_shift keeps them on it instead.
#pragma once

#include <Eigen/Core>

#include "dockmpc/model/collocation.hpp"
#include "nlp/layout.hpp"
#include "nlp/time_grid.hpp"

namespace dockmpc::internal {

// The state of a solution's collocation polynomials at time t in [0, horizon] (the final state
// beyond it), written to out[0 .. state_size).
void sample_state(const NlpLayout& layout, const CollocationScheme& scheme, const TimeGrid& grid,
                  const Eigen::Ref<const Eigen::VectorXd>& primal, double t, double* out);

void shift_primal(const NlpLayout& layout, const CollocationScheme& scheme, const TimeGrid& from, const TimeGrid& to,
                  const Eigen::VectorXd& previous, double delta, double heading, Eigen::VectorXd& shifted);

// `constraint_multipliers` and bound multipliers of a previous solve, shifted as above.
void shift_duals(const NlpLayout& layout, const TimeGrid& from, const TimeGrid& to, double delta,
                 const Eigen::VectorXd& constraints, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                 Eigen::VectorXd& shifted_constraints, Eigen::VectorXd& shifted_lower, Eigen::VectorXd& shifted_upper);

// The grid that keeps `from`'s interval boundaries where they are in absolute time after a
// shift by delta: the first interval shortened by delta, or, once less than `shortest` would be
// left of it, dropped (the next interval becomes the first, and a new one is appended at the end).
TimeGrid fixed_grid_shift(const TimeGrid& from, double delta, double shortest);

}  // namespace dockmpc::internal
