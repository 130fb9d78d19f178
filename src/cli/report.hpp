// `dockmpc report DIR`: merges the shards of a campaign (every results/*.jsonl, each run once),
// and prints the success rate with its 95 % (Wilson) interval, boundary violations, percentiles
// of time to dock, final error, clearance and solve time, and the worst runs by each measure with
// the command that replays them; writes DIR/merged.jsonl and draws the campaign's figures.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/command_line.hpp"

namespace dockmpc::cli {

struct CampaignResults {
  nlohmann::json campaign;            // DIR/campaign.json
  std::vector<nlohmann::json> runs;   // one per run index, in order
  std::vector<int> missing;           // run indices without a result
  std::vector<std::string> warnings;  // unreadable lines, conflicting duplicates
};

// Throws std::runtime_error naming the file for a folder that holds no campaign.
CampaignResults read_campaign_results(const std::string& folder);
// The summary the report prints, as data (the report's --json).
nlohmann::json summarise(const CampaignResults& results, const std::string& folder);

int run_report(const CommandLine& line);

}  // namespace dockmpc::cli
