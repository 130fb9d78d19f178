// The figures of the dockmpc program are drawn by Python scripts (matplotlib), found in
// $DOCKMPC_SCRIPTS_DIR, the source tree's scripts/ or the installed share/dockmpc/.
#pragma once

#include <string>
#include <vector>

namespace dockmpc::cli {

// Runs `/usr/bin/python3 SCRIPT ARGUMENTS...`; the script prints the figures it wrote, one per
// line, which are returned. Throws std::runtime_error when the script is missing or fails.
std::vector<std::string> run_plot_script(const std::string& script_name, const std::vector<std::string>& arguments,
                                         const std::string& listing_path);

// `text` quoted for /bin/sh.
std::string shell_quote(const std::string& text);

}  // namespace dockmpc::cli
