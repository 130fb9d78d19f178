#include "ipopt/ipopt_backend.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>

#include <chrono>
#include <map>
#include <stdexcept>

#include "dockmpc/model/field_error.hpp"
#include "ipopt/ipopt_adapter.hpp"

namespace dockmpc::internal {
namespace {

const char* status_name(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "Unknown_Status";
}

SolveStatus outcome_of(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return SolveStatus::kSolved;
    case Ipopt::Solved_To_Acceptable_Level: return SolveStatus::kSolvedAcceptably;
    case Ipopt::Maximum_Iterations_Exceeded: return SolveStatus::kMaximumIterations;
    case Ipopt::Maximum_CpuTime_Exceeded: return SolveStatus::kMaximumTime;
    case Ipopt::Infeasible_Problem_Detected: return SolveStatus::kInfeasible;
    case Ipopt::Restoration_Failed:
    case Ipopt::Search_Direction_Becomes_Too_Small: return SolveStatus::kNoProgress;
    default: return SolveStatus::kFailed;
  }
}

// The Ipopt options that place a starting point, with the values a cold start uses: Ipopt's
// defaults, or what the user gave (SolverOptions::ipopt_numeric_options, set_option).
// A guess with a barrier overrides them for its solve only.
struct StartOptions {
  std::map<std::string, double> cold = {{"mu_init", 0.1},
                                         {"bound_push", 1e-2},
                                         {"bound_frac", 1e-2},
                                         {"warm_start_bound_push", 1e-3},
                                         {"warm_start_slack_bound_push", 1e-3},
                                         {"warm_start_mult_bound_push", 1e-3}};

  // Keeps a user's value of one of these options as the cold start's.
  void remember(const std::string& name, double value) {
    if (auto it = cold.find(name); it != cold.end()) it->second = value;
  }

  // A guess's barrier in Ipopt's terms: mu_init, and the pushes of the start inside its bounds
  // (warm_start_*_bound_push with multipliers, bound_push and bound_frac without them); no
  // barrier, the cold start's values.
  void apply(Ipopt::OptionsList& options, double barrier, bool with_multipliers) const {
    for (const auto& [name, value] : cold) options.SetNumericValue(name, value);
    if (!(barrier > 0.0)) return;
    options.SetNumericValue("mu_init", barrier);
    options.SetNumericValue("warm_start_bound_push", barrier);
    options.SetNumericValue("warm_start_slack_bound_push", barrier);
    options.SetNumericValue("warm_start_mult_bound_push", barrier);
    if (!with_multipliers) {
      options.SetNumericValue("bound_push", barrier);
      options.SetNumericValue("bound_frac", barrier);
    }
  }
};

// A user's options (SolverOptions::ipopt_*_options), each refused by its JSON path where Ipopt
// does not know it or refuses its value, rather than ignored with a message on Ipopt's console.
void set_user_options(Ipopt::OptionsList& list, const SolverOptions& options, StartOptions* start_options) {
  auto refuse = [](const std::string& name, const std::string& value) {
    throw std::invalid_argument("solver.ipopt." + name + ": Ipopt has no such option or refuses the value " + value);
  };
  for (const auto& [name, value] : options.ipopt_string_options)
    if (!list.SetStringValue(name, value)) refuse(name, "\"" + value + "\"");
  for (const auto& [name, value] : options.ipopt_integer_options)
    if (!list.SetIntegerValue(name, value)) refuse(name, std::to_string(value));
  for (const auto& [name, value] : options.ipopt_numeric_options) {
    if (!list.SetNumericValue(name, value)) refuse(name, format_number(value));
    if (start_options) start_options->remember(name, value);
  }
}

}  // namespace

void check_ipopt_options(const SolverOptions& options) {
  if (options.ipopt_string_options.empty() && options.ipopt_integer_options.empty() &&
      options.ipopt_numeric_options.empty())
    return;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> application = IpoptApplicationFactory();
  application->Options()->SetStringValue("sb", "yes");
  set_user_options(*application->Options(), options, nullptr);
}

struct IpoptBackend::State {
  explicit State(ScaledNlp& nlp) : adapter(new IpoptAdapter(nlp)), application(IpoptApplicationFactory()) {}
  Ipopt::SmartPtr<IpoptAdapter> adapter;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> application;
  StartOptions start_options;
  int variables = 0, constraints = 0;
};

IpoptBackend::IpoptBackend(ScaledNlp& nlp, const SolverOptions& options) : state_(std::make_unique<State>(nlp)) {
  state_->variables = nlp.variable_count();
  state_->constraints = nlp.constraint_count();
  auto& o = *state_->application->Options();
  o.SetStringValue("sb", "yes");
  o.SetIntegerValue("print_level", options.print_level);
  o.SetNumericValue("tol", options.tolerance);
  o.SetIntegerValue("max_iter", options.max_iterations);
  o.SetNumericValue("max_cpu_time", options.max_cpu_time);
  o.SetStringValue("linear_solver", "mumps");
  o.SetStringValue("hessian_approximation", "exact");
  // The NLP arrives scaled to order one (ScaledNlp); Ipopt's own gradient scaling would undo that.
  o.SetStringValue("nlp_scaling_method", "none");
  // Measured on the reference case (docs/benchmarks.md): the adaptive barrier update and
  // MUMPS's AMD ordering need the fewest iterations and the least time per iteration.
  o.SetStringValue("mu_strategy", "adaptive");
  o.SetIntegerValue("mumps_pivot_order", 0);
  set_user_options(o, options, &state_->start_options);
  if (state_->application->Initialize() != Ipopt::Solve_Succeeded)
    throw std::invalid_argument("solver.ipopt: Ipopt could not be initialised with these options");
}

IpoptBackend::~IpoptBackend() = default;

void IpoptBackend::set_limits(int max_iterations, double max_cpu_time) {
  state_->application->Options()->SetIntegerValue("max_iter", max_iterations);
  state_->application->Options()->SetNumericValue("max_cpu_time", max_cpu_time);
}

bool IpoptBackend::set_option(const std::string& name, const std::string& value) {
  return state_->application->Options()->SetStringValue(name, value);
}
bool IpoptBackend::set_option(const std::string& name, int value) {
  return state_->application->Options()->SetIntegerValue(name, value);
}
bool IpoptBackend::set_option(const std::string& name, double value) {
  if (!state_->application->Options()->SetNumericValue(name, value)) return false;
  state_->start_options.remember(name, value);
  return true;
}

double IpoptBackend::bound_relax_factor() const {
  double factor = 1e-8;
  state_->application->Options()->GetNumericValue("bound_relax_factor", factor, "");
  return factor;
}

// A hand-over leaves the start options as the user gave them or not set at all: not set is not
// the same as set to the documented default (measured, setting them so changed a hand-over's
// iterates: breakwater_water run 0 at 300 s).
BackendEnd IpoptBackend::solve(const BackendStart& start) {
  State& s = *state_;
  IpoptAdapter& adapter = *s.adapter;
  adapter.start_primal().assign(start.primal, start.primal + s.variables);
  const bool with_multipliers = start.with_multipliers();
  if (with_multipliers) {
    adapter.start_constraint_multipliers().assign(start.constraint_multipliers,
                                                  start.constraint_multipliers + s.constraints);
    adapter.start_lower_multipliers().assign(start.lower_multipliers, start.lower_multipliers + s.variables);
    adapter.start_upper_multipliers().assign(start.upper_multipliers, start.upper_multipliers + s.variables);
  }
  Ipopt::OptionsList& options = *s.application->Options();
  options.SetStringValue("warm_start_init_point", with_multipliers ? "yes" : "no");
  if (!start.hand_over) s.start_options.apply(options, start.barrier, with_multipliers);
  adapter.reset_statistics();

  BackendEnd end;
  const auto start_time = std::chrono::steady_clock::now();
  Ipopt::ApplicationReturnStatus status;
  try {
    status = s.application->OptimizeTNLP(s.adapter);
  } catch (...) {
    status = Ipopt::NonIpopt_Exception_Thrown;
  }
  end.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  end.callback_time_s = adapter.callback_seconds();
  end.barrier = adapter.final_barrier();
  end.step_size = adapter.final_step_size();
  end.detail = status_name(status);
  end.status = outcome_of(status);
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> statistics = s.application->Statistics(); Ipopt::IsValid(statistics))
    end.iterations = statistics->IterationCount();
  if (adapter.final_primal().size() != static_cast<std::size_t>(s.variables)) return end;
  end.primal = adapter.final_primal().data();
  end.constraint_multipliers = adapter.final_constraint_multipliers().data();
  end.lower_multipliers = adapter.final_lower_multipliers().data();
  end.upper_multipliers = adapter.final_upper_multipliers().data();
  return end;
}

}  // namespace dockmpc::internal
