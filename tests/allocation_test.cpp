// The Riccati backend allocates nothing per iteration: every buffer is sized when the solver is
// built, and a solve allocates only the SolveResult it returns (its vectors and trajectory).
// Counted by this test binary's own malloc, which forwards to glibc's (or, under
// AddressSanitizer, by its allocation hook).
#include <gtest/gtest.h>

#include <cstddef>

#include "dockmpc/controller.hpp"
#include "dockmpc/simulator.hpp"
#include "dockmpc/solver.hpp"
#include "nlp_fixtures.hpp"

namespace {
long allocations = 0;
}
// GCC says AddressSanitizer with __SANITIZE_ADDRESS__, clang 14 only through __has_feature.
#if defined(__SANITIZE_ADDRESS__)
#define DOCKMPC_UNDER_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DOCKMPC_UNDER_ADDRESS_SANITIZER 1
#endif
#endif
#if defined(DOCKMPC_UNDER_ADDRESS_SANITIZER)
// Under AddressSanitizer, which owns malloc, its allocation hook counts instead.
// (declared as in <sanitizer/allocator_interface.h>, which GCC does not install)
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void count_allocation(const volatile void*, std::size_t) { ++allocations; }
const int hook_installed = __sanitizer_install_malloc_and_free_hooks(count_allocation, nullptr);
}  // namespace
#else
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) {
  ++allocations;
  return __libc_malloc(size);
}
#endif

namespace dockmpc {
namespace {

TEST(Allocation, RiccatiSolvesAllocateOnlyTheirResult) {
  const Scenario s = testing::reference_scenario();
  SolverOptions options = s.solver;
  options.backend = SolverBackend::kRiccati;
  DockingSolver solver(s.problem, options);
  const SolveResult plan = solver.solve(s.initial_state);
  ASSERT_TRUE(plan.succeeded());
  Eigen::VectorXd state(solver.state_size());
  solver.state_at(plan, 1.0, state);
  InitialGuess guess = solver.shifted_guess(plan, 1.0, state, true, true);
  guess.barrier = 1e-6;
  solver.solve(state, guess);  // first use of every buffer

  long before = allocations;
  const SolveResult warm = solver.solve(state, guess);
  const long warm_allocations = allocations - before;
  InitialGuess cold;
  cold.primal = solver.trivial_guess(state);
  before = allocations;
  const SolveResult from_scratch = solver.solve(state, cold);
  const long cold_allocations = allocations - before;
  ASSERT_TRUE(warm.succeeded());
  ASSERT_TRUE(from_scratch.succeeded());
  ASSERT_GT(from_scratch.iterations, warm.iterations + 10);
  std::printf("warm solve: %d iterations, %ld allocations; cold solve: %d iterations, %ld allocations\n",
              warm.iterations, warm_allocations, from_scratch.iterations, cold_allocations);
  // The result's primal, three multiplier vectors and trajectory (time, states, controls).
  EXPECT_LE(warm_allocations, 8);
  EXPECT_EQ(cold_allocations, warm_allocations);
}

// Reconfiguring for a thruster failure changes bounds and the cost in place: nothing allocated,
// and a solve after it allocates only its result as before.
TEST(Allocation, ThrusterFailureReconfiguresWithoutAllocating) {
  const Scenario s = testing::reference_scenario();
  Controller controller(s.problem, s.solver, testing::generous_budget(s.controller));
  controller.step(0.0, s.initial_state);
  long before = allocations;
  ASSERT_TRUE(controller.set_thruster_status(0, ThrusterStatus::kLost));
  ASSERT_TRUE(controller.set_thruster_status(1, ThrusterStatus::kStuck));
  EXPECT_EQ(allocations - before, 0);
  EXPECT_FALSE(controller.set_thruster_status(2, ThrusterStatus::kStuck)) << "the tunnel thruster cannot be stuck";
  EXPECT_FALSE(controller.set_thruster_status(7, ThrusterStatus::kLost));
}

// The real-time loop's lifetimes: with the advanced step, feedback() (the measurement to the
// command: the prepared plan, the gain's correction, the estimator) into a ControllerOutput the
// loop keeps allocates nothing once warm; a whole step, whose preparation solves, allocates its
// SolveResult and the preparation's output.
TEST(Allocation, AdvancedStepFeedbackAllocatesNothingOnceWarm) {
  const Scenario s = testing::reference_scenario();
  ControllerOptions options = testing::generous_budget(s.controller);
  options.feedback = FeedbackScheme::kAdvancedStep;
  Controller controller(s.problem, s.solver, options);
  PlantSimulator plant(s.problem.vessel, s.simulation.disturbances);
  plant.reset(s.initial_state);
  ControllerOutput output;
  for (int sample = 0; sample < 5; ++sample) {  // warm-up: every buffer used once
    controller.step(plant.time(), plant.measure(), output);
    plant.advance(output.command, options.sample_period);
  }
  long feedback_allocations = 0, prepare_allocations = 0;
  for (int sample = 0; sample < 5; ++sample) {
    const Eigen::VectorXd measured = plant.measure();
    long before = allocations;
    controller.feedback(plant.time(), measured, output);
    feedback_allocations += allocations - before;
    ASSERT_EQ(output.status, ControllerStatus::kSolved) << "sample " << sample;
    before = allocations;
    const ControllerOutput preparation = controller.prepare();
    prepare_allocations += allocations - before;
    ASSERT_EQ(preparation.status, ControllerStatus::kSolved);
    plant.advance(output.command, options.sample_period);
  }
  std::printf("advanced step, 5 samples: feedback %ld allocations, prepare %ld\n", feedback_allocations,
              prepare_allocations);
  EXPECT_EQ(feedback_allocations, 0);
  // Measured: 12 per preparation, of which its SolveResult is 8 (RiccatiSolvesAllocateOnlyTheirResult).
  EXPECT_LE(prepare_allocations, 5 * 12);
}

}  // namespace
}  // namespace dockmpc
