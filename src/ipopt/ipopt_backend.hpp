// Ipopt 3.11 with MUMPS behind the Backend boundary: SolverOptions and a guess's barrier in
// Ipopt's option names, Ipopt's return status in SolveStatus. Built only when Ipopt is the
// backend or the Riccati backend's hand-over target. Ipopt's headers stay in the .cpp.
#pragma once

#include <memory>
#include <string>

#include "backend/backend.hpp"
#include "nlp/scaled_nlp.hpp"

namespace dockmpc::internal {

// Throws std::invalid_argument naming the first of the options' Ipopt options (solver.ipopt.NAME)
// that Ipopt refuses, as IpoptBackend's constructor would: for a scenario reader.
void check_ipopt_options(const SolverOptions& options);

class IpoptBackend final : public Backend {
 public:
  // Throws std::invalid_argument naming the option (solver.ipopt.NAME) Ipopt refuses.
  IpoptBackend(ScaledNlp& nlp, const SolverOptions& options);
  ~IpoptBackend() override;

  SolverBackend kind() const override { return SolverBackend::kIpopt; }
  BackendEnd solve(const BackendStart& start) override;
  void set_limits(int max_iterations, double max_cpu_time) override;

  // Any Ipopt option by name (DockingSolver::set_ipopt_option): a start's options given here
  // are the cold start's. False, changing nothing, for a name Ipopt does not know or a value it
  // refuses.
  bool set_option(const std::string& name, const std::string& value);
  bool set_option(const std::string& name, int value);
  bool set_option(const std::string& name, double value);
  // Ipopt's bound_relax_factor, for a sensitivity at one of its solutions.
  double bound_relax_factor() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace dockmpc::internal
