#include "cli/command_line.hpp"

#include <charconv>
#include <set>

namespace dockmpc::cli {

const char* const kUsage =
    "usage: dockmpc solve SCENARIO.json [--json] [--trajectory FILE.csv]\n"
    "       dockmpc dock  [SCENARIO.json] [--json] [--log FILE.csv] [--figures DIR]\n"
    "                     [--regions given|corridor|sensed]\n"
    "       dockmpc sensitivity SCENARIO.json [--json]\n"
    "       dockmpc campaign SPEC.json --out DIR [--runs N] [--shard I/N] [--jobs J] [--quiet]\n"
    "       dockmpc report DIR [--json] [--figures DIR]\n"
    "       dockmpc braking SCENARIO.json [--json]\n"
    "  solve   one open-loop optimal docking from the trivial guess\n"
    "  dock    the closed loop: NMPC on a simulated plant until docked or the time limit;\n"
    "          without a scenario it docks at Trondheim (embedded) and writes its figures to out/trondheim;\n"
    "          --regions replaces the scenario's region source: its hand-drawn region, a corridor\n"
    "          computed from its land, or regions from a simulated range sensor\n"
    "  sensitivity  the gain K = dU(0)/dx0 of the optimal first control at the start state (KKT\n"
    "          system, UMFPACK), its timing, and the advanced-step feedback latency\n"
    "  campaign  Monte-Carlo dockings drawn from SPEC (docs/scenarios.md); run i depends only on the\n"
    "          spec and i. --shard I/N runs the i with i % N == I (for a scheduler across machines),\n"
    "          --jobs J runs J processes here; a campaign interrupted resumes where it stopped\n"
    "  report  merges a campaign's shards: success rate, percentiles, worst runs, figures\n"
    "  braking  how far S_b travels towards a face before the vessel stops, after each single\n"
    "          thruster failure, from every direction and azimuth angle on a grid (the plant and a\n"
    "          simple stop law: an upper bound on the least distance), against the scenario's speed\n"
    "          envelope, and the reaction times that cover it\n";

namespace {

// A whole-string decimal integer in [low, high].
int parse_integer(const std::string& text, int low, int high, const std::string& option) {
  int value = 0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || error != std::errc() || stop != end || value < low || value > high)
    throw UsageError(option + " needs an integer from " + std::to_string(low) + " to " + std::to_string(high) +
                     ", got \"" + text + "\"");
  return value;
}

struct Grammar {
  bool input_required;
  std::set<std::string> flags;    // options without a value
  std::set<std::string> valued;   // options followed by a value
};

const Grammar& grammar(const std::string& command) {
  static const Grammar solve{true, {"--json"}, {"--trajectory"}};
  static const Grammar dock{false, {"--json"}, {"--log", "--figures", "--regions"}};
  static const Grammar sensitivity{true, {"--json"}, {}};
  static const Grammar campaign{true, {"--quiet"}, {"--out", "--runs", "--shard", "--jobs"}};
  static const Grammar report{true, {"--json"}, {"--figures"}};
  static const Grammar braking{true, {"--json"}, {}};
  if (command == "solve") return solve;
  if (command == "dock") return dock;
  if (command == "sensitivity") return sensitivity;
  if (command == "campaign") return campaign;
  if (command == "report") return report;
  if (command == "braking") return braking;
  throw UsageError("unknown command \"" + command + "\"");
}

}  // namespace

CommandLine parse_command_line(const std::vector<std::string>& arguments) {
  CommandLine line;
  if (arguments.empty()) throw UsageError("no command given");
  if (arguments[0] == "--help" || arguments[0] == "-h" || arguments[0] == "help") {
    line.command = "help";
    return line;
  }
  line.command = arguments[0];
  const Grammar& rules = grammar(line.command);
  for (std::size_t i = 1; i < arguments.size(); ++i) {
    const std::string& a = arguments[i];
    if (rules.flags.count(a)) {
      if (a == "--json") line.json = true;
      else if (a == "--quiet") line.quiet = true;
    } else if (rules.valued.count(a)) {
      if (i + 1 >= arguments.size() || arguments[i + 1].empty())
        throw UsageError(a + " needs a value");
      const std::string& value = arguments[++i];
      if (a == "--trajectory") line.trajectory = value;
      else if (a == "--log") line.log = value;
      else if (a == "--figures") line.figures = value;
      else if (a == "--regions") {
        if (value != "given" && value != "corridor" && value != "sensed")
          throw UsageError("--regions needs given, corridor or sensed, got \"" + value + "\"");
        line.regions = value;
      }
      else if (a == "--out") line.out = value;
      else if (a == "--runs") line.runs = parse_integer(value, 1, 10'000'000, "--runs");
      else if (a == "--jobs") line.jobs = parse_integer(value, 1, 256, "--jobs");
      else if (a == "--shard") {
        const std::size_t slash = value.find('/');
        if (slash == std::string::npos) throw UsageError("--shard needs I/N (e.g. 0/4), got \"" + value + "\"");
        line.shard_count = parse_integer(value.substr(slash + 1), 1, 1'000'000, "--shard's N");
        line.shard_index = parse_integer(value.substr(0, slash), 0, line.shard_count - 1, "--shard's I");
      }
    } else if (!a.empty() && a[0] == '-') {
      throw UsageError("unknown option " + a + " for " + line.command);
    } else if (line.input.empty() && !a.empty()) {
      line.input = a;
    } else {
      throw UsageError("unexpected argument \"" + a + "\"");
    }
  }
  if (rules.input_required && line.input.empty())
    throw UsageError(line.command + " needs " +
                     (line.command == "campaign" ? "a campaign spec" : line.command == "report" ? "a campaign folder" : "a scenario file"));
  if (line.command == "campaign" && line.out.empty()) throw UsageError("campaign needs --out DIR");
  return line;
}

}  // namespace dockmpc::cli
