// Small dense blocks of one collocation node (derivatives with respect to its state and
// control), with fixed maximum sizes (no heap).
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "dockmpc/model/vessel_model.hpp"

namespace dockmpc {

using StateMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxStates, kMaxStates>;
using StateByControl =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxStates, kMaxControls>;
using ControlByState =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxControls, kMaxStates>;
using ControlMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxControls, kMaxControls>;

// Local (row, column) pairs of a block that can be nonzero, fixed by the model's structure.
using LocalPattern = std::vector<std::pair<int, int>>;

}  // namespace dockmpc
