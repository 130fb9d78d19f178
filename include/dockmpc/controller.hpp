// The receding-horizon docking controller (PROBLEM.md section 4), for embedding in a control loop.
//
// Built once from a problem (everything is allocated there); then, at every sample, step() takes
// the measured state [x, y, psi, u, v, r, alpha...] and the time [s], solves the docking NLP from
// that state, warm-started from the previous plan shifted in time, and returns the command to
// hold until the next sample: one force per thruster [N] and one rate per azimuth [rad/s].
//
// step() never throws. When Ipopt fails or runs out of its budget the command comes from the
// previous plan at the current time (status kFallback); after more than max_consecutive_failures
// failures in a row, or with no plan at all, it is the safe stop: every force and rate zero, so
// the thrusters go idle and the vessel coasts to rest under its damping (status kSafeStop). A
// measurement of the wrong size or with a non-finite value yields kInvalidMeasurement and the
// same fallback command. The spatial constraints are soft (ControllerOptions::spatial_slack_penalty),
// so a vessel pushed slightly outside the region still gets a plan back in.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "dockmpc/problem.hpp"
#include "dockmpc/simulator.hpp"
#include "dockmpc/solver.hpp"

namespace dockmpc {

enum class ControllerStatus { kSolved, kSolvedAcceptably, kFallback, kSafeStop, kInvalidMeasurement };
const char* to_string(ControllerStatus status);

enum class WarmStart {
  kShiftedPrimalDual,  // previous primal re-sampled at t + dt, duals shifted by whole intervals
  kShiftedPrimal,      // the primal only; Ipopt initialises the duals
  kPreviousPrimalDual, // the previous primal and duals as they were (no time shift), X(0,0) replaced
  kCold,               // the trivial guess every time
};

struct ControllerOptions {
  double sample_period = 1.0;      // [s], for the first warm start; later ones use the real time step
  double max_solve_time = 1.0;     // [s] Ipopt's max_cpu_time per warm-started step
  int max_iterations = 200;        // Ipopt's max_iter per warm-started step
  // Budget of a cold solve (the first step, or after reset): planning before getting under way.
  double cold_solve_time = 20.0;   // [s]
  int cold_iterations = 1000;
  int max_consecutive_failures = 10;
  WarmStart warm_start = WarmStart::kShiftedPrimalDual;
  // Replaces the problem's transcription.spatial_slack_penalty; 0 makes the constraints hard.
  double spatial_slack_penalty = 1e5;
  // Replaces the problem's transcription.spatial_backoff [m]: the plan keeps the hull this far
  // inside the region, since the plant moves between the spatial nodes too.
  double spatial_backoff = 0.25;
  // Ipopt's mu_init and warm-start bound pushes for warm-started solves.
  double warm_start_barrier = 1e-6;

  bool IsValid(std::string* error) const;
};

struct ControllerOutput {
  ControllerStatus status = ControllerStatus::kSafeStop;
  Command command;
  std::string solver_status;  // Ipopt's status of this step's solve ("" when none ran)
  int iterations = 0;
  double solve_time_s = 0.0;
  double plan_start_time = 0.0;  // [s] time at which the plan's t = 0 lies
};

class Controller {
 public:
  // Throws std::invalid_argument (naming the field) for a bad problem or bad options.
  Controller(const DockingProblem& problem, const SolverOptions& solver_options, const ControllerOptions& options);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  ControllerOutput step(double time, const Eigen::VectorXd& measured_state) noexcept;

  // The plan behind the last successful solve (time relative to plan_start_time).
  const Trajectory& plan() const;
  // Forgets the previous plan: the next step starts cold.
  void reset();
  // Overrides Ipopt's iteration limit for the following steps (e.g. to force failures in
  // tests); 0 returns to the limits of the options.
  void set_iteration_limit(int iterations);

 private:
  struct Implementation;
  std::unique_ptr<Implementation> implementation_;
};

}  // namespace dockmpc
