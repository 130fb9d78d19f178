// dockmpc's structured interior-point solver (ipm/interior_point.hpp) behind the Backend
// boundary: SolverOptions and a guess's barrier in the solver's own terms.
#pragma once

#include "backend/backend.hpp"
#include "ipm/interior_point.hpp"

namespace dockmpc::internal {

class RiccatiBackend final : public Backend {
 public:
  RiccatiBackend(ScaledNlp& nlp, const SolverOptions& options);

  SolverBackend kind() const override { return SolverBackend::kRiccati; }
  BackendEnd solve(const BackendStart& start) override;
  void set_limits(int max_iterations, double max_cpu_time) override;

  // For the sensitivity: the same barrier KKT matrix, factored by the Riccati recursion.
  InteriorPointSolver& solver() { return solver_; }

 private:
  InteriorPointSolver solver_;
  InteriorPointOptions options_;  // a cold start's; a guess's barrier changes a copy
};

}  // namespace dockmpc::internal
