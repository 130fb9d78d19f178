// The program's argument parsing on arbitrary arguments (the input split at NUL bytes): a
// command line within its documented ranges, or UsageError; nothing else.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cli/command_line.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using dockmpc::fuzz::expect;
  std::vector<std::string> arguments(1);
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == 0) arguments.emplace_back();
    else arguments.back() += static_cast<char>(data[i]);
  }
  try {
    const dockmpc::cli::CommandLine line = dockmpc::cli::parse_command_line(arguments);
    const std::vector<std::string> commands = {"help", "solve", "dock", "sensitivity", "campaign", "report", "braking"};
    expect(std::find(commands.begin(), commands.end(), line.command) != commands.end(), "unknown command accepted: " + line.command);
    expect(line.shard_count >= 1 && line.shard_index >= 0 && line.shard_index < line.shard_count, "shard out of range");
    expect(line.jobs >= 1 && line.jobs <= 256, "jobs out of range");
    expect(line.runs >= 0, "negative runs");
    expect(line.regions.empty() || line.regions == "given" || line.regions == "corridor" || line.regions == "sensed",
           "unknown region source accepted: " + line.regions);
    expect(line.command != "campaign" || (!line.out.empty() && !line.input.empty()), "campaign without --out or spec");
  } catch (const dockmpc::cli::UsageError& e) {
    expect(std::string(e.what()).size() > 5, "an empty usage error");
  } catch (const std::exception& e) {
    dockmpc::fuzz::defect(std::string("unexpected exception type: ") + e.what());
  }
  return 0;
}
