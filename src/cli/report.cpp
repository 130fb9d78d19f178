#include "cli/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "cli/output_files.hpp"
#include "cli/plotting.hpp"
#include "statistics.hpp"

namespace dockmpc::cli {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// A run's result without what depends on the machine (timings), for comparing runs across shards.
json outcome(json result) {
  for (const char* key :
       {"wall_time_s", "solve_time_median_s", "solve_time_p95_s", "solve_time_max_s", "warm_solve_time_max_s", "budget_misses"})
    result.erase(key);
  return result;
}

bool ran(const json& run) { return run.value("error", json(nullptr)).is_null(); }

double number_or(const json& run, const char* key, double fallback) {
  const auto found = run.find(key);
  return found != run.end() && found->is_number() ? found->get<double>() : fallback;
}

struct Measure {
  const char* key;
  const char* label;
  bool worst_is_high;  // the worst runs are those with the highest values (else the lowest)
};

constexpr Measure kMeasures[] = {
    {"time_to_dock_s", "time to dock [s]", true},
    {"final_position_error_m", "final position error [m]", true},
    {"final_heading_error_deg", "final heading error [deg]", true},
    {"boundary_clearance_m", "clearance of S_b [m]", false},
    {"hull_clearance_m", "clearance of the hull S_v [m]", false},
    {"solve_time_median_s", "solve time, run median [s]", true},
    {"solve_time_p95_s", "solve time, run p95 [s]", true},
    {"solve_time_max_s", "solve time, run max [s]", true},
    {"warm_iterations_max", "iterations after the first step, run max", true},
    {"own_solve_iterations_max", "warm solves' own iterations (no recovery), run max", true},
    {"wall_time_s", "wall time per run [s]", true},
};

}  // namespace

CampaignResults read_campaign_results(const std::string& folder) {
  CampaignResults results;
  const std::string record = folder + "/campaign.json";
  try {
    results.campaign = json::parse(read_file(record));
  } catch (const json::exception& e) {
    throw std::runtime_error(record + ": not a campaign record (" + std::string(e.what()) + ")");
  }
  if (!results.campaign.contains("runs") || !results.campaign["runs"].is_number_integer() ||
      results.campaign["runs"].get<long long>() < 1 || results.campaign["runs"].get<long long>() > 10'000'000)
    throw std::runtime_error(record + ": runs: must be an integer from 1 to 10000000");
  const int expected = results.campaign["runs"].get<int>();
  std::vector<fs::path> files;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder + "/results", error))
    if (entry.path().extension() == ".jsonl") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  std::map<int, json> by_run;
  for (const fs::path& file : files) {
    std::ifstream in(file);
    int number = 0;
    for (std::string text; std::getline(in, text);) {
      ++number;
      if (text.empty()) continue;
      const std::string where = file.string() + ":" + std::to_string(number);
      json run;
      try {
        run = json::parse(text);
      } catch (const json::exception&) {
        results.warnings.push_back(where + ": not a JSON line, skipped");
        continue;
      }
      if (!run.is_object() || !run.contains("run") || !run["run"].is_number_integer() || run["run"].get<long long>() < 0 ||
          run["run"].get<long long>() >= expected) {
        results.warnings.push_back(where + ": run: not a run index of this campaign, skipped");
        continue;
      }
      const int index = run["run"].get<int>();
      const auto [place, inserted] = by_run.emplace(index, run);
      if (!inserted && outcome(place->second) != outcome(run))
        results.warnings.push_back(where + ": run " + std::to_string(index) + " differs from its earlier result; the first kept");
    }
  }
  for (int i = 0; i < expected; ++i) {
    const auto found = by_run.find(i);
    if (found == by_run.end()) results.missing.push_back(i);
    else results.runs.push_back(found->second);
  }
  return results;
}

json summarise(const CampaignResults& results, const std::string& folder) {
  const std::vector<json>& runs = results.runs;
  const int n = static_cast<int>(runs.size());
  int successes = 0, docked = 0, settled = 0, errors = 0, boundary_violations = 0, hull_violations = 0, held = 0, astern = 0,
      with_fallbacks = 0, safe_stops = 0, budget_misses = 0, with_misses = 0, steps = 0, faults = 0,
      stalls = 0, with_stalls = 0, corridor_replans = 0, rejected = 0, failure_recoveries = 0, corrected_iterates = 0, long_warm_solves = 0, with_long_warm_solves = 0;
  double largest_slack = 0.0;
  for (const json& run : runs) {
    successes += run.value("success", false);
    if (!ran(run)) {
      ++errors;
      continue;
    }
    docked += run.value("docked", false);
    settled += run.value("settled", false);
    boundary_violations += number_or(run, "boundary_clearance_m", 0.0) < 0.0;
    hull_violations += number_or(run, "hull_clearance_m", 0.0) < 0.0;
    held += run.value("held", false);
    astern += run.value("route_astern", false);
    rejected += run.value("rejected_plans", 0);
    failure_recoveries += run.value("failure_recoveries", 0);
    corrected_iterates += run.value("corrected_iterates", 0);
    largest_slack = std::max(largest_slack, run.value("max_plan_slack_m", 0.0));
    with_fallbacks += run.value("fallbacks", 0) > 0;
    safe_stops += run.value("safe_stops", 0);
    budget_misses += run.value("budget_misses", 0);
    with_misses += run.value("budget_misses", 0) > 0;
    steps += run.value("steps", 0);
    faults += run.value("faults", 0);
    stalls += run.value("stalls", 0);
    with_stalls += run.value("stalls", 0) > 0;
    corridor_replans += run.value("corridor_replans", 0);
    long_warm_solves += run.value("own_solves_over_100", 0);
    with_long_warm_solves += run.value("own_solves_over_100", 0) > 0;
  }
  const internal::Interval interval = internal::wilson_interval(successes, n);
  json summary = {{"name", results.campaign.value("name", "")},
                  {"runs_expected", results.campaign["runs"]},
                  {"runs", n},
                  {"missing", results.missing.size()},
                  {"success", {{"count", successes}, {"rate", n ? double(successes) / n : 0.0}, {"ci95", {interval.low, interval.high}}}},
                  {"docked", docked},
                  {"settled", settled},
                  {"errors", errors},
                  {"boundary_violations", boundary_violations},
                  {"hull_violations", hull_violations},
                  {"held", held},
                  {"route_astern", astern},
                  {"rejected_plans", rejected},
                  {"failure_recoveries", failure_recoveries},
                  {"corrected_iterates", corrected_iterates},
                  {"max_plan_slack_m", largest_slack},
                  {"faults", faults},
                  {"stalls", stalls},
                  {"runs_with_stalls", with_stalls},
                  {"corridor_replans", corridor_replans},
                  {"runs_with_fallbacks", with_fallbacks},
                  {"safe_stop_steps", safe_stops},
                  {"budget_misses", budget_misses},
                  {"runs_with_budget_misses", with_misses},
                  {"warm_solves_over_100", long_warm_solves},
                  {"runs_with_warm_solves_over_100", with_long_warm_solves},
                  {"steps", steps},
                  {"warnings", results.warnings}};
  json percentiles = json::object(), worst = json::object();
  for (const Measure& m : kMeasures) {
    std::vector<double> values;
    std::vector<std::pair<double, int>> ranked;  // (how bad, run)
    for (const json& run : runs) {
      if (!ran(run)) continue;
      const bool not_docked = std::string(m.key) == "time_to_dock_s" && !run.value("docked", false);
      const double value = number_or(run, m.key, NAN);
      if (!std::isnan(value)) values.push_back(value);
      ranked.emplace_back(not_docked ? HUGE_VAL : std::isnan(value) ? -HUGE_VAL : m.worst_is_high ? value : -value,
                          run["run"].get<int>());
    }
    if (values.empty()) continue;
    percentiles[m.key] = {{"label", m.label},
                          {"count", values.size()},
                          {"min", *std::min_element(values.begin(), values.end())},
                          {"p5", internal::quantile(values, 0.05)},
                          {"median", internal::quantile(values, 0.5)},
                          {"p95", internal::quantile(values, 0.95)},
                          {"max", *std::max_element(values.begin(), values.end())}};
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    json list = json::array();
    for (std::size_t i = 0; i < std::min<std::size_t>(3, ranked.size()); ++i) {
      const json& run = *std::find_if(runs.begin(), runs.end(), [&](const json& r) { return r["run"].get<int>() == ranked[i].second; });
      list.push_back({{"run", ranked[i].second},
                      {"value", run.contains(m.key) ? run[m.key] : json(nullptr)},
                      {"replay", "dockmpc dock " + folder + "/" + run.value("scenario", std::string())}});
    }
    worst[m.key] = list;
  }
  summary["percentiles"] = percentiles;
  summary["worst"] = worst;
  json failures = json::array();
  for (const json& run : runs)
    if (!run.value("success", false))
      failures.push_back({{"run", run["run"]},
                          {"error", run.value("error", json(nullptr))},
                          {"docked", run.value("docked", false)},
                          {"held", run.value("held", false)},
                          {"final_position_error_m", run.value("final_position_error_m", json(nullptr))},
                          {"hull_clearance_m", run.value("hull_clearance_m", json(nullptr))},
                          {"replay", "dockmpc dock " + folder + "/" + run.value("scenario", std::string())}});
  summary["failures"] = failures;
  return summary;
}

int run_report(const CommandLine& line) {
  const std::string& folder = line.input;
  const std::string figures_folder = line.figures.empty() ? folder + "/figures" : line.figures;
  const CampaignResults results = read_campaign_results(folder);
  if (results.runs.empty()) throw std::runtime_error(folder + "/results: no run results yet");
  prepare_output_folder(figures_folder, "--figures");
  check_output_file(folder + "/merged.jsonl", "report");
  std::string merged;
  for (const json& run : results.runs) merged += run.dump() + "\n";
  write_atomically(folder + "/merged.jsonl", merged);
  json summary = summarise(results, folder);
  summary["figures"] = run_plot_script("plot_campaign.py", {folder + "/merged.jsonl", folder, figures_folder},
                                       figures_folder + "/figures.txt");
  for (const std::string& warning : results.warnings) std::fprintf(stderr, "dockmpc report: %s\n", warning.c_str());
  if (line.json) {
    std::printf("%s\n", summary.dump(2).c_str());
    return 0;
  }
  const json& success = summary["success"];
  std::printf("campaign            %s\n", summary["name"].get<std::string>().c_str());
  std::printf("runs                %d of %d", summary["runs"].get<int>(), summary["runs_expected"].get<int>());
  if (!results.missing.empty()) std::printf(" (%zu missing, first %d)", results.missing.size(), results.missing.front());
  std::printf("\n");
  std::printf("success             %d (%.1f %%, 95 %% interval %.1f-%.1f %%)\n", success["count"].get<int>(),
              100 * success["rate"].get<double>(), 100 * success["ci95"][0].get<double>(), 100 * success["ci95"][1].get<double>());
  std::printf("docked / settled    %d / %d\n", summary["docked"].get<int>(), summary["settled"].get<int>());
  std::printf("left the region     S_b in %d runs, the hull S_v in %d runs\n", summary["boundary_violations"].get<int>(),
              summary["hull_violations"].get<int>());
  std::printf("faults / held       %d / %d\n", summary["faults"].get<int>(), summary["held"].get<int>());
  std::printf("stern first         %d runs followed the route stern first\n", summary["route_astern"].get<int>());
  std::printf("plan slack          %.2f m at most in a plan flown; %d plans not flown\n",
              summary["max_plan_slack_m"].get<double>(), summary["rejected_plans"].get<int>());
  std::printf("before a safe stop  %d failed solves re-planned from other guesses\n",
              summary["failure_recoveries"].get<int>());
  if (summary["corrected_iterates"].get<int>() > 0)
    std::printf("corrected iterates  %d real-time steps took more Newton steps (their iterate too far from the dynamics)\n",
                summary["corrected_iterates"].get<int>());
  std::printf("stalls              %d (in %d runs), each re-planned from other guesses\n", summary["stalls"].get<int>(),
              summary["runs_with_stalls"].get<int>());
  if (summary["corridor_replans"].get<int>() > 0)
    std::printf("new corridors       %d, planned from where the vessel was after a long safe stop or before holding\n",
                summary["corridor_replans"].get<int>());
  std::printf("fallbacks           in %d runs; %d safe-stop steps\n", summary["runs_with_fallbacks"].get<int>(),
              summary["safe_stop_steps"].get<int>());
  std::printf("budget misses       %d of %d steps (in %d runs) took longer than the sample period\n",
              summary["budget_misses"].get<int>(), summary["steps"].get<int>(), summary["runs_with_budget_misses"].get<int>());
  std::printf("long warm solves    %d warm solves (in %d runs) took over 100 iterations (recoveries' cold solves not counted)\n",
              summary["warm_solves_over_100"].get<int>(), summary["runs_with_warm_solves_over_100"].get<int>());
  if (summary["errors"].get<int>() > 0) std::printf("errors              %d runs did not run\n", summary["errors"].get<int>());
  std::printf("\n%-32s %10s %10s %10s %10s %10s\n", "", "min", "p5", "median", "p95", "max");
  for (const Measure& m : kMeasures) {
    if (!summary["percentiles"].contains(m.key)) continue;
    const json& p = summary["percentiles"][m.key];
    std::printf("%-32s %10.4g %10.4g %10.4g %10.4g %10.4g\n", p["label"].get<std::string>().c_str(), p["min"].get<double>(),
                p["p5"].get<double>(), p["median"].get<double>(), p["p95"].get<double>(), p["max"].get<double>());
  }
  std::printf("\nworst runs\n");
  for (const Measure& m : kMeasures) {
    if (!summary["worst"].contains(m.key)) continue;
    std::printf("  %s\n", m.label);
    for (const json& w : summary["worst"][m.key])
      if (w["value"].is_number())
        std::printf("    run %-6d %10.4g   %s\n", w["run"].get<int>(), w["value"].get<double>(), w["replay"].get<std::string>().c_str());
      else
        std::printf("    run %-6d %10s   %s\n", w["run"].get<int>(), "not docked", w["replay"].get<std::string>().c_str());
  }
  if (!summary["failures"].empty()) {
    std::printf("\nfailures\n");
    for (const json& f : summary["failures"])
      std::printf("  run %-6d %s  %s\n", f["run"].get<int>(),
                  !f["error"].is_null() ? f["error"].get<std::string>().c_str()
                  : f["held"].get<bool>() ? "held (berth out of reach)"
                  : f["docked"].get<bool>() ? "docked, did not settle or left the region"
                                            : "not docked",
                  f["replay"].get<std::string>().c_str());
  }
  for (const json& figure : summary["figures"]) std::printf("figure              %s\n", figure.get<std::string>().c_str());
  return 0;
}

}  // namespace dockmpc::cli
