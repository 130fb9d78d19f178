// The way in (issue "The way in, not just the berth"): stalls found and recovered from, and the
// final approach that converges whatever the weights. Whole dockings (label closed_loop).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "dockmpc/closed_loop.hpp"
#include "dockmpc/scenario.hpp"
#include "nlp_fixtures.hpp"

namespace dockmpc {
namespace {

ClosedLoopRun fly(const Scenario& s) {
  return run_closed_loop(s.problem, s.solver, testing::generous_budget(s.controller), s.simulation, s.initial_state);
}

// The Trondheim calm campaign's two stalls (docs/benchmarks.md, class 2), replayed from their
// scenario files: run 16 starts bow first in the corner between the quay and the region's
// western face and, without the recovery, never moves (230.9 m off at 600 s); run 178 passed the
// berth and came to rest 36 m beyond it. With it, one stall each was found and both docked
// (measured: 236.7 s and 424.5 s).
class Stall : public ::testing::TestWithParam<const char*> {};

TEST_P(Stall, IsFoundAndTheRunDocks) {
  const Scenario s = load_scenario(std::string(DOCKMPC_SOURCE_DIR "/tests/data/") + GetParam() + ".json");
  ASSERT_TRUE(s.controller.stall.enabled);
  const ClosedLoopRun run = fly(s);
  const ClosedLoopSummary& summary = run.summary;
  std::printf("%s: docked %d in %.1f s, %d stalls, final %.3f m\n", GetParam(), summary.docked, summary.time_to_dock_s,
              summary.stalls, summary.final_position_error_m);
  EXPECT_TRUE(summary.success);
  // Run 16 still stalls (measured: 1 stall, docked at 139 s); run 178, with the motion margin and
  // the penalty of 1e7, no longer comes to rest beyond the berth (docked at 88 s without a stall).
  if (std::string(GetParam()) == "trondheim_calm_run16") EXPECT_GE(summary.stalls, 1);
  EXPECT_LE(summary.stalls, 3);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
  int flagged = 0;
  for (const Sample& sample : run.samples) flagged += sample.stall_recovery;
  EXPECT_EQ(flagged, summary.stalls);
}

INSTANTIATE_TEST_SUITE_P(TrondheimCalm, Stall, ::testing::Values("trondheim_calm_run16", "trondheim_calm_run178"),
                         [](const auto& info) { return std::string(info.param); });

// A step's own solve (warm from the plan) is counted apart from the other guesses' cold solves of
// a recovery: without a recovery the two counts are one, and the summary's warm-solve figures
// are those of the steps after the first. Returns the recovery steps whose flown plan came from
// another guess (their counts differ).
int recovery_steps_counted_apart(const ClosedLoopRun& run) {
  int most = 0, over_100 = 0, apart = 0;
  for (std::size_t i = 0; i < run.samples.size(); ++i) {
    const Sample& sample = run.samples[i];
    const bool recovery =
        sample.stall_recovery || sample.left_region_recovery || sample.failure_recovery || sample.reach_recovery;
    if (!recovery) EXPECT_EQ(sample.own_solve_iterations, sample.iterations) << "at " << sample.time << " s";
    apart += recovery && sample.own_solve_iterations != sample.iterations;
    if (i == 0) continue;
    most = std::max(most, sample.own_solve_iterations);
    over_100 += sample.own_solve_iterations > ClosedLoopSummary::kLongWarmSolveIterations;
  }
  EXPECT_EQ(run.summary.own_solve_iterations_max, most);
  EXPECT_EQ(run.summary.own_solves_over_100, over_100);
  return apart;
}

// A run replayed from a campaign that fell into a stall class at the rounding it was found with:
// it docks, within `bound_s` (between what it measures now and what the class cost), with S_b
// inside. Whether a replay falls into the class at all follows rounding (built with -mavx2 -mfma
// neither run below does: docked at 87.1 s and 59.6 s, no stall), so the stall is asserted where
// the run was slow enough to have been in it.
void expect_stall_found_and_docked(const Scenario& s, double bound_s) {
  const ClosedLoopRun run = fly(s);
  const ClosedLoopSummary& summary = run.summary;
  std::printf("docked %d in %.1f s, %d stalls, S_b %.3f m inside\n", summary.docked, summary.time_to_dock_s,
              summary.stalls, summary.min_boundary_distance_m);
  EXPECT_TRUE(summary.success);
  if (summary.time_to_dock_s > 120.0) EXPECT_GE(summary.stalls, 1);
  EXPECT_LE(summary.stalls, 3);
  const int apart = recovery_steps_counted_apart(run);
  std::printf("recovery steps flying another guess's plan: %d; warm solves: max %d iterations, %d over 100\n", apart,
              summary.own_solve_iterations_max, summary.own_solves_over_100);
  if (summary.stalls >= 1) EXPECT_GE(apart, 1);
  EXPECT_LT(summary.time_to_dock_s, bound_s);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
}

// A plan that waits: the reference calm campaign with the path margin, run 14. From 60 s on
// every warm plan ended within 0.03 m of the berth but started later at every step, and the
// vessel drifted from 94 to 111 m off, every step "solved", until it went at 270 s (docked at
// 341.1 s, no stall found: the plans did not end where they started). A plan that comes no nearer
// the berth in its own next 60 s is a stall now (measured: found at 80 s, docked at 148.2 s).
TEST(WaitingPlan, IsAStallAndTheRunDocks) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/reference_path_calm_run14.json");
  ASSERT_TRUE(s.problem.transcription.path_margin);
  expect_stall_found_and_docked(s, 250.0);  // between the measured 148.2 s and the waiting run's 341.1 s
}

// A vessel that swings through the berth: the reference calm campaign's run 231. From 100 s its
// azimuths idled at zero thrust while the tunnel thruster swung the hull 2-17 m about the berth
// for 250 s, every plan ending at the berth; each pass within stall.distance restarted the stall
// search, so none was found until 360 s (docked at 380.9 s). Now a pass near the berth does not
// restart it, and a vessel that made less than half the progress its plan of stall.time ago
// promised is stalled (measured: found at 191 s, docked at 229.4 s).
TEST(SwingingThroughTheBerth, IsAStallAndTheRunDocks) {
  expect_stall_found_and_docked(load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/reference_calm_run231.json"),
                                300.0);  // between the measured 229.4 s and the swinging run's 380.9 s
}

// A vessel at rest near the berth but off it: the reference fault campaign with the path margin
// and the fault envelope, run 104 (session 28). Azimuth 2 stuck at 55 s; from 250 s the vessel
// rested 0.32 m and 6.1 deg off the berth with every thrust at zero, each plan "solved" and
// resting too, to the 600 s limit: within stall.distance of the berth was no stall. A rest off the
// berth tolerances whose plans mean to close less than half of it for stall.time is one now
// (measured: one stall, docked at 297.7 s).
TEST(RestOffTheBerth, IsAStallAndTheRunDocks) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/reference_faults_run104_path_envelope.json");
  ASSERT_EQ(s.simulation.faults.size(), 1u);
  expect_stall_found_and_docked(s, 450.0);  // between the measured 297.7 s and the time limit the rest ran to
}

// The channel water campaign's run 452: the corridor's last region held the berth's S_b only
// 0.24 m inside one face, where the plan keeps its 1.5 m back-off, and the vessel stopped 2.5 m
// short of the berth for 1200 s, every step "solved" (not docked in 1800 s). Now the chain goes on
// into the region grown from the berth (measured: 4 regions, docked at 537.0 s).
TEST(CorridorEnd, TheBerthIsReachedWithTheBackOff) {
  const ClosedLoopRun run = fly(load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/channel_water_run452.json"));
  const ClosedLoopSummary& summary = run.summary;
  std::printf("docked %d in %.1f s, %zu regions, S_b %.3f m from land\n", summary.docked, summary.time_to_dock_s,
              run.corridor.regions.size(), summary.min_boundary_distance_m);
  EXPECT_TRUE(summary.success);
  EXPECT_LE(summary.time_to_dock_s, 700.0);  // measured 537.0 s; the time limit here is 900 s
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
}

// The channel water campaign's run 514: the start's region holds the berth's S_b, but with less
// than the back-off to spare, so the corridor has a second region (the berth's own). The berth is
// still in plain sight from the start: no route, every node drawn to the berth as with one region
// (measured: docked at 178.5 s; guided along the route at the nominal pace, 333.7 s; the start's
// region alone, 170.3 s, 0.47 m off the berth).
TEST(CorridorEnd, ABerthInPlainSightIsNotApproachedAlongTheRoute) {
  const ClosedLoopRun run = fly(load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/channel_water_run514.json"));
  const ClosedLoopSummary& summary = run.summary;
  std::printf("docked %d in %.1f s, %zu regions, S_b %.3f m from land\n", summary.docked, summary.time_to_dock_s,
              run.corridor.regions.size(), summary.min_boundary_distance_m);
  EXPECT_EQ(run.corridor.regions.size(), 2u);
  EXPECT_TRUE(summary.success);
  EXPECT_LE(summary.time_to_dock_s, 260.0);  // between the measured 178.5 s and the route's 333.7 s
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
}

// The breakwater water campaign's run 57: no corridor can be had from the start (its stern a few
// metres off the mole's corner, across the path). Before, every step was the safe stop and the
// vessel coasted to rest 92 m from the berth (run 21 of that campaign coasted onto the shore so).
// Now every node keeps S_b in a region grown around the vessel's, the corridor is tried again
// every 10 steps, and once the vessel has moved one is found (measured: 40 steps without, docked
// at 287.2 s).
TEST(NoCorridor, HeldInARegionAroundTheVesselUntilOneIsFound) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/breakwater_water_run57.json");
  const ClosedLoopRun run = fly(s);
  const ClosedLoopSummary& summary = run.summary;
  std::printf("docked %d in %.1f s, %d steps without a corridor (%s), S_b %.3f m from land\n", summary.docked,
              summary.time_to_dock_s, summary.steps_without_corridor, run.corridor_error.c_str(),
              summary.min_boundary_distance_m);
  EXPECT_NE(run.corridor_error.find("no corridor"), std::string::npos) << run.corridor_error;
  EXPECT_GE(summary.steps_without_corridor, 10);
  EXPECT_LE(summary.steps_without_corridor, 400);  // measured: 40
  EXPECT_EQ(summary.safe_stops, 0);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
  EXPECT_FALSE(run.corridor.regions.empty());
  EXPECT_TRUE(summary.success);
}

// The breakwater water campaign's run 125: from the start (bow 7 m from the breakwater, heading
// 123 deg, the way in north) the cold solve found the soft constraints' local minimum that turns
// to port on the spot, its plan 10 m through the breakwater; flown, the hull went 2.26 m onto it.
// A plan that lets S_b out by more than replan_slack is planned again from other guesses, the
// lowest cost kept: measured over the first 60 s, S_b 2.50 m clear with it, 1 re-plan (at t = 0);
// without it, S_b into the breakwater from t = 9 s.
// The sweep came from nodes handed on at the nominal pace (hand_over_at_pace, as then); handed on
// by the plan's progress (the default) no plan leaves: measured S_b 2.50 m clear, no re-plan.
TEST(LeftRegion, ABowSweptThroughTheBreakwaterIsPlannedAgain) {
  Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/breakwater_water_run125.json");
  s.simulation.time_limit = 60.0;
  ASSERT_FALSE(s.controller.regions.corridor.hand_over_at_pace);
  const ClosedLoopSummary by_plan = fly(s).summary;
  std::printf("handed on by the plan: S_b %.3f m from land, %d re-plans\n", by_plan.min_boundary_distance_m,
              by_plan.left_region_recoveries);
  EXPECT_GT(by_plan.min_boundary_distance_m, 1.0);
  EXPECT_EQ(by_plan.fallbacks, 0);
  s.controller.regions.corridor.hand_over_at_pace = true;
  ASSERT_GT(s.controller.replan_slack, 0.0);
  const ClosedLoopRun run = fly(s);
  const ClosedLoopSummary& summary = run.summary;
  std::printf("with re-planning: S_b %.3f m, hull %.3f m from land, %d re-plans\n", summary.min_boundary_distance_m,
              summary.min_hull_distance_m, summary.left_region_recoveries);
  ASSERT_FALSE(run.samples.empty());
  EXPECT_TRUE(run.samples.front().left_region_recovery);
  EXPECT_GE(summary.left_region_recoveries, 1);
  EXPECT_LE(summary.left_region_recoveries, 10);  // measured: 1
  EXPECT_GT(summary.min_boundary_distance_m, 1.0);  // measured: 2.50 (the start: 3.67)
  EXPECT_EQ(summary.fallbacks, 0);

  // Without the re-plan, the plan-slack check (max_plan_slack, 5 m) keeps the 10 m plan from being
  // flown (measured: S_b 2.513 m clear, session 15); without either, S_b goes onto the breakwater.
  s.controller.replan_slack = 0.0;
  ASSERT_GT(s.controller.max_plan_slack, 0.0);
  const ClosedLoopSummary checked = fly(s).summary;
  std::printf("without the re-plan: S_b %.3f m, hull %.3f m from land, %d plans not flown\n",
              checked.min_boundary_distance_m, checked.min_hull_distance_m, checked.rejected_plans);
  EXPECT_GE(checked.rejected_plans, 1);
  EXPECT_GT(checked.min_boundary_distance_m, 1.0);
  s.controller.max_plan_slack = 0.0;
  const ClosedLoopSummary without = fly(s).summary;
  std::printf("without either: S_b %.3f m, hull %.3f m from land\n", without.min_boundary_distance_m, without.min_hull_distance_m);
  EXPECT_EQ(without.left_region_recoveries, 0);
  EXPECT_EQ(without.rejected_plans, 0);
  EXPECT_LT(without.min_boundary_distance_m, 0.0);  // measured: S_b on land from t = 9 s
}

// A scenario without a berth_weight: the controller's default berth pull brings the vessel onto
// the berth (0.2 m, 0.5 deg) within 30 s of first meeting the criterion. Measured on Trondheim's
// weights without the pull: docked at 316.7 s and still 0.564 m off 30 s later; with the default:
// docked at 196.1 s, 0.003 m off at the end of a 30 s dwell.
TEST(BerthPull, WithoutABerthWeightTheVesselStillComesOntoTheBerth) {
  Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/data/trondheim.json");
  s.problem.weights.berth_weight = 0.0;
  s.simulation.dwell_time = 30.0;
  ASSERT_GT(s.controller.berth_pull_time_constant, 0.0);
  EXPECT_GT(with_berth_pull(s.problem.weights, s.controller).berth_weight, 0.0);
  const ClosedLoopSummary summary = fly(s).summary;
  std::printf("docked %d at %.1f s, on the berth at %.1f s, final %.3f m %.3f deg\n", summary.docked, summary.time_to_dock_s,
              summary.time_to_berth_s, summary.final_position_error_m, summary.final_heading_error_deg);
  ASSERT_TRUE(summary.success);
  ASSERT_GE(summary.time_to_berth_s, 0.0);
  EXPECT_LE(summary.time_to_berth_s - summary.time_to_dock_s, 30.0);
  EXPECT_LT(summary.final_position_error_m, 0.2);
  EXPECT_LT(summary.final_heading_error_deg, 0.5);
  // A problem's own pull is kept; a time constant of 0 turns the default off.
  CostWeights own = s.problem.weights;
  own.berth_weight = 7.0;
  EXPECT_EQ(with_berth_pull(own, s.controller).berth_weight, 7.0);
  ControllerOptions off = s.controller;
  off.berth_pull_time_constant = 0.0;
  EXPECT_EQ(with_berth_pull(s.problem.weights, off).berth_weight, 0.0);
}

// The marina water campaign's run 2: the vessel starts across the slip's mouth. With the
// nodes handed into the slip's region at the nominal pace, the vessel, still turning, could
// not be there yet, and backing in was the cheapest plan: it jammed 9.98 m short, 158.6 deg
// off (as runs 0, 10, 12 and 25). Handed on by the plan's own progress it docks bow first
// (measured: 161.0 s, 0.004 m, 0.001 deg).
TEST(SternFirst, TheMarinaFromAcrossTheSlipsMouthDocksBowFirst) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/marina_water_run2.json");
  const ClosedLoopSummary summary = fly(s).summary;
  std::printf("docked %d at %.1f s, final %.3f m %.3f deg\n", summary.docked, summary.time_to_dock_s,
              summary.final_position_error_m, summary.final_heading_error_deg);
  ASSERT_TRUE(summary.success);
  EXPECT_LT(summary.time_to_dock_s, 400.0);  // 161 s measured; stern first it never docks
  EXPECT_LT(summary.final_heading_error_deg, 1.0);
  EXPECT_GE(summary.min_hull_distance_m, 0.0);
}

// The marina water campaign's run 18: at rest 116 m from the berth at 374 s, a plan that left its
// region is planned again from the other guesses, and the cheapest turns S_b up to 10 m out of
// its region in its first 10 s, 3 m clear of the land.
// Refused as "far out" (max_plan_slack 5 m, session 15's code), every later solve failed and the
// vessel stopped there (safe stop from 384 s, 116 m off at 1800 s); with the land charted, a plan
// that keeps S_b spatial_backoff from it is flown, and the run docks as it did before the check (measured: 481.8 s,
// no plan refused, the hull 3.99 m from land).
TEST(PlanSlack, APlanOutOfItsRegionButClearOfTheChartedLandIsFlown) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/marina_water_run18.json");
  ASSERT_EQ(s.controller.regions.source, RegionSource::kCorridor);
  ASSERT_GT(s.controller.max_plan_slack, 0.0);
  const ClosedLoopSummary summary = fly(s).summary;
  std::printf("docked %d at %.1f s, %d plans not flown, largest slack flown %.2f m, hull %.3f m from land\n",
              summary.docked, summary.time_to_dock_s, summary.rejected_plans, summary.max_plan_slack_m,
              summary.min_hull_distance_m);
  ASSERT_TRUE(summary.success);
  EXPECT_LT(summary.time_to_dock_s, 560.0);  // 481.8 s measured; refused, it never docks
  EXPECT_GT(summary.max_plan_slack_m, s.controller.max_plan_slack);  // the plan refused before was flown
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);                    // S_b off the land throughout
}

// The marina water campaign's run 35: the vessel starts in the slip's band 276 m north of the
// berth, bow away from it. The slip's region held it already, so the corridor was that one
// region, 48 m across, where an 84 m S_b cannot turn, and the plan backed the whole way in: it
// jammed 14.02 m short, 158.6 deg off, after 21 stall recoveries. Now the corridor starts with a
// region of its own where the turn fits, and the vessel is not handed into the slip's region
// stern first: it turns there and docks bow first (measured: 220.9 s, 0.011 m, 0.078 deg).
TEST(SternFirst, TheMarinaFromTheSlipsBandBowAwayTurnsBeforeItGoesIn) {
  const Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/marina_water_run35.json");
  const ClosedLoopSummary summary = fly(s).summary;
  std::printf("docked %d at %.1f s, final %.3f m %.3f deg, %d stalls\n", summary.docked, summary.time_to_dock_s,
              summary.final_position_error_m, summary.final_heading_error_deg, summary.stalls);
  ASSERT_TRUE(summary.success);
  EXPECT_LT(summary.time_to_dock_s, 600.0);  // 220.9 s measured; backing in it never docks
  EXPECT_LT(summary.final_heading_error_deg, 1.0);
  EXPECT_GE(summary.min_hull_distance_m, 0.0);
}

// The basin water campaign's run 190: the vessel starts in the 70 m channel 364 m south of the
// basin, heading 166 deg, bow away from the way in. Drawn bow first along the route, the plan
// turned the 84 m S_b in the channel (after 150 safe-stop steps of failed solves): solved, its
// spatial slack up to 71 m, flown, and the hull went 20.7 m onto the bank. Where the vessel
// cannot turn (Corridor::room_to_turn) and points more than 90 deg off the way in, the route is
// followed stern first (regions.route.astern, off by default), its targets no faster than the
// 0.5 m/s astern limit: measured, docked at 821.5 s, no fallback, hull 3.93 m clear. (Bow first, the default, a plan that far out is no longer flown:
// docs/formulation.md, "A plan far out is not flown".)
TEST(SternFirst, TheBasinFromTheChannelBowAwayBacksUpTheChannel) {
  Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/basin_water_run190.json");
  ASSERT_FALSE(s.controller.regions.route.astern);
  s.controller.regions.route.astern = true;
  const ClosedLoopSummary summary = fly(s).summary;
  std::printf("docked %d at %.1f s, stern first %d, %d fallbacks, hull %.3f m from land\n", summary.docked,
              summary.time_to_dock_s, summary.route_astern, summary.fallbacks, summary.min_hull_distance_m);
  EXPECT_TRUE(summary.route_astern);
  ASSERT_TRUE(summary.success);
  EXPECT_LT(summary.time_to_dock_s, 1100.0);  // 821.5 s measured: 390 m astern at up to 0.5 m/s
  EXPECT_EQ(summary.safe_stops, 0);
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
  EXPECT_GE(summary.min_hull_distance_m, 0.0);
}

// A vessel held in the safe stop with a corridor planned before (channel run 906 of the
// fault-tolerant configuration: every warm solve failed at rest across the east-west leg for 644
// steps, then a turn let S_b onto the land). With CorridorOptions::replan_after_safe_stops, once
// the safe stop has lasted that many steps the next solve plans a new corridor from where the
// vessel is, and at most once per replan_interval after that; without it, never. Every solve is
// made to fail here, so only the corridor's bookkeeping is under test (no solve runs).
TEST(CorridorReplan, ALongSafeStopPlansANewCorridorFromWhereTheVesselIs) {
  Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/data/channel.json");
  ASSERT_EQ(s.controller.regions.source, RegionSource::kCorridor);
  s.controller.estimator.enabled = false;  // the corridor is planned from the measured pose itself
  Eigen::VectorXd rest = s.initial_state;
  rest.head<3>() << 419.0, 330.0, -0.82;  // run 906's rest pose in the leg north
  rest.segment<3>(3).setZero();
  for (const int after : {0, 20}) {
    ControllerOptions options = s.controller;
    options.regions.corridor.replan_after_safe_stops = after;
    options.regions.corridor.replan_interval = 60.0;
    Controller controller(s.problem, s.solver, options);
    controller.inject_solver_failure(true);
    std::vector<int> replanned;
    for (int k = 0; k < 100; ++k) {
      const ControllerOutput output = controller.step(k * options.sample_period, k == 0 ? s.initial_state : rest);
      EXPECT_EQ(output.status, ControllerStatus::kSafeStop) << k;
      ASSERT_NE(controller.corridor(), nullptr) << k;
      if (output.corridor_replanned) replanned.push_back(k);
    }
    const Eigen::Vector2d front = controller.corridor()->path.front();
    std::printf("after %d safe-stop steps: new corridors at %zu steps, path from (%.1f, %.1f)\n", after,
                replanned.size(), front.x(), front.y());
    if (after == 0) {
      EXPECT_TRUE(replanned.empty());
      EXPECT_LT((front - s.initial_state.head<2>()).norm(), 10.0);  // still the start's (a grid cell off at most)
    } else {
      // Failures before step k: k. The safe stop from the (max + 1)-th; a new corridor once more
      // than `after` further failures have passed, then again replan_interval later.
      const int first = options.max_consecutive_failures + after + 1;
      EXPECT_EQ(replanned, (std::vector<int>{first, first + 60}));
      EXPECT_LT((front - rest.head<2>()).norm(), 10.0);
    }
  }
}

// Channel run 906 of the fault-tolerant configuration, from its scenario file: from the east-west
// leg every warm solve and recovery failed at rest (644 safe-stop steps), until at 320 s a plan
// with 200.7 m of slack flew and S_b went 1.23 m onto the north wall. With a new corridor after
// 20 safe-stop steps it is planned at 134 s and the vessel is under way by 150 s (measured over
// the whole run: docked at 572.8 s, S_b 2.30 m from land, 1 new corridor; here the first 260 s, at
// rest 459 m from the berth before).
TEST(CorridorReplan, TheChannelRunHeldAtRestGetsUnderWay) {
  Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/channel_path_envelope_run906.json");
  ASSERT_EQ(s.controller.regions.corridor.replan_after_safe_stops, 20);  // the default (the run's file does not set it)
  s.simulation.time_limit = 260.0;
  const ClosedLoopRun run = fly(s);
  const ClosedLoopSummary& summary = run.summary;
  const Eigen::Vector2d end = run.samples.back().state.head<2>();
  const double distance = (end - s.problem.dock_pose.head<2>()).norm();
  int solved_at_end = 0;
  for (const Sample& sample : run.samples)
    solved_at_end += sample.time >= 200.0 && (sample.status == ControllerStatus::kSolved ||
                                              sample.status == ControllerStatus::kSolvedAcceptably);
  std::printf("%d new corridors, %d safe-stop steps, at 260 s %.1f m from the berth, %d of the last 60 steps solved, "
              "S_b %.3f m from land\n",
              summary.corridor_replans, summary.safe_stops, distance, solved_at_end, summary.min_boundary_distance_m);
  EXPECT_EQ(summary.corridor_replans, 1);
  EXPECT_LT(distance, 440.0);       // measured 414 m; at rest without the new corridor: 459 m
  EXPECT_GE(solved_at_end, 54);     // measured: all 60
  EXPECT_LE(summary.safe_stops, 60);  // measured 31, all of the run's (before: 644, on to 774 s)
  EXPECT_GE(summary.min_boundary_distance_m, 0.0);
}

// Marina run 48 of data/campaigns/marina_faults.json (azimuth 1 lost at 16.6 s): on the corridor
// planned from the start the vessel came to rest in front of the slip, 121 m from the berth, and
// the plans no longer reached it, so the controller held there for good. With
// CorridorOptions::replan_before_holding it first plans a new corridor from there, and docks
// (measured: at 345.0 s, one new corridor, S_b 2.53 m from land); without it, held (at 240 s,
// to the time limit).
TEST(CorridorReplan, AFaultedVesselPlansANewCorridorBeforeItHolds) {
  for (const bool replan : {true, false}) {
    Scenario s = load_scenario(DOCKMPC_SOURCE_DIR "/tests/data/marina_faults_run48.json");
    s.controller.regions.corridor.replan_before_holding = replan;
    s.simulation.time_limit = 420.0;
    const ClosedLoopSummary summary = fly(s).summary;
    std::printf("new corridor before holding %s: docked %d at %.1f s, held %d, new corridors %d, S_b %.3f m from land\n",
                replan ? "on" : "off", summary.docked, summary.time_to_dock_s, summary.held, summary.corridor_replans,
                summary.min_boundary_distance_m);
    EXPECT_GE(summary.min_boundary_distance_m, 0.0);
    if (replan) {
      EXPECT_TRUE(summary.docked);
      EXPECT_FALSE(summary.held);
      EXPECT_EQ(summary.corridor_replans, 1);
      EXPECT_LT(summary.time_to_dock_s, 400.0);  // measured 345.0 s
    } else {
      EXPECT_FALSE(summary.docked);
      EXPECT_TRUE(summary.held);
      EXPECT_EQ(summary.corridor_replans, 0);
    }
  }
}

}  // namespace
}  // namespace dockmpc
