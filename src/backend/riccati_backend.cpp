#include "backend/riccati_backend.hpp"

#include <chrono>

namespace dockmpc::internal {
namespace {

// The solver's ends, named as Ipopt names the same ends.
void describe(InteriorPointStatus status, BackendEnd& end) {
  switch (status) {
    case InteriorPointStatus::kSolved: end.status = SolveStatus::kSolved; end.detail = "Solve_Succeeded"; return;
    case InteriorPointStatus::kSolvedAcceptably:
      end.status = SolveStatus::kSolvedAcceptably; end.detail = "Solved_To_Acceptable_Level"; return;
    case InteriorPointStatus::kMaximumIterations:
      end.status = SolveStatus::kMaximumIterations; end.detail = "Maximum_Iterations_Exceeded"; return;
    case InteriorPointStatus::kMaximumTime:
      end.status = SolveStatus::kMaximumTime; end.detail = "Maximum_CpuTime_Exceeded"; return;
    case InteriorPointStatus::kRestorationNeeded:
      end.status = SolveStatus::kNoProgress; end.detail = "Restoration_Needed"; return;
    case InteriorPointStatus::kInertiaFailure:
      end.status = SolveStatus::kFailed; end.detail = "Error_In_Step_Computation"; return;
    case InteriorPointStatus::kEvaluationError:
      end.status = SolveStatus::kFailed; end.detail = "Invalid_Number_Detected"; return;
  }
  end.status = SolveStatus::kFailed;
  end.detail = "Unknown_Status";
}

}  // namespace

RiccatiBackend::RiccatiBackend(ScaledNlp& nlp, const SolverOptions& options) : solver_(nlp) {
  options_.tolerance = options.tolerance;
  options_.max_iterations = options.max_iterations;
  options_.max_cpu_time = options.max_cpu_time;
  options_.print_level = options.print_level;
  options_.adaptive_barrier = options.riccati.adaptive_barrier;
  options_.barrier_oracle =
      options.riccati.probing_oracle ? BarrierOracle::kProbing : BarrierOracle::kQualityFunction;
  options_.barrier_init = options.riccati.barrier_init;
}

void RiccatiBackend::set_limits(int max_iterations, double max_cpu_time) {
  options_.max_iterations = max_iterations;
  options_.max_cpu_time = max_cpu_time;
}

BackendEnd RiccatiBackend::solve(const BackendStart& start) {
  InteriorPointStart from;
  from.primal = start.primal;
  from.hessian_perturbation = start.hessian_perturbation;
  if (start.with_multipliers()) {
    from.constraint_multipliers = start.constraint_multipliers;
    from.lower_multipliers = start.lower_multipliers;
    from.upper_multipliers = start.upper_multipliers;
  }
  InteriorPointOptions options = options_;
  if (start.barrier > 0.0) {
    options.barrier_init = start.barrier;
    options.bound_push = options.bound_fraction = start.barrier;
    options.multiplier_push = start.barrier;
  }
  BackendEnd end;
  const auto start_time = std::chrono::steady_clock::now();
  const InteriorPointStatus status = solver_.solve(options, from);
  end.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  end.callback_time_s = solver_.evaluation_time_s();
  end.barrier = solver_.barrier();
  end.hessian_perturbation = solver_.hessian_perturbation();
  end.step_size = solver_.step_size();
  describe(status, end);
  end.iterations = solver_.iterations();
  end.damped_steps = solver_.recoveries();
  end.primal = solver_.primal().data();
  end.constraint_multipliers = solver_.constraint_multipliers().data();
  end.lower_multipliers = solver_.lower_multipliers().data();
  end.upper_multipliers = solver_.upper_multipliers().data();
  return end;
}

}  // namespace dockmpc::internal
