// The dockmpc program's command line, parsed into one value (no side effects, so that it can be
// tested and fuzzed on its own). parse_command_line() throws UsageError for anything it does
// not accept, naming the argument.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace dockmpc::cli {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

extern const char* const kUsage;

struct CommandLine {
  std::string command;      // solve, dock, sensitivity, campaign, report, braking or help
  std::string input;        // the scenario, the campaign spec or the campaign folder ("" for the embedded one)
  bool json = false;        // --json
  std::string trajectory;   // solve --trajectory FILE
  std::string log;          // dock --log FILE
  std::string figures;      // dock / report --figures DIR
  std::string regions;      // dock --regions given|corridor|sensed ("" keeps the scenario's)
  std::string out;          // campaign --out DIR
  int runs = 0;             // campaign --runs N (0: the spec's)
  int shard_index = 0;      // campaign --shard I/N: the runs i with i % N == I
  int shard_count = 1;
  int jobs = 1;             // campaign --jobs J: processes on this machine
  bool quiet = false;       // campaign --quiet: no progress on stderr
};

// `arguments` without the program name.
CommandLine parse_command_line(const std::vector<std::string>& arguments);

}  // namespace dockmpc::cli
