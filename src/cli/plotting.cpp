#include "cli/plotting.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace dockmpc::cli {
namespace {

std::string find_script(const std::string& name) {
  std::vector<std::string> folders;
  if (const char* folder = std::getenv("DOCKMPC_SCRIPTS_DIR")) folders.push_back(folder);
  folders.push_back(DOCKMPC_SOURCE_SCRIPTS_DIR);
  folders.push_back(DOCKMPC_INSTALLED_SCRIPTS_DIR);
  for (const std::string& folder : folders) {
    const std::string path = folder + "/" + name;
    if (std::filesystem::exists(path)) return path;
  }
  throw std::runtime_error("the plotting script " + name + " was not found (set DOCKMPC_SCRIPTS_DIR)");
}

}  // namespace

std::string shell_quote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::vector<std::string> run_plot_script(const std::string& script_name, const std::vector<std::string>& arguments,
                                         const std::string& listing_path) {
  std::string command = "/usr/bin/python3 " + shell_quote(find_script(script_name));
  for (const std::string& argument : arguments) command += " " + shell_quote(argument);
  command += " > " + shell_quote(listing_path);
  if (std::system(command.c_str()) != 0) throw std::runtime_error("plotting failed: " + command);
  std::vector<std::string> figures;
  std::ifstream list(listing_path);
  for (std::string line; std::getline(list, line);)
    if (!line.empty()) figures.push_back(line);
  return figures;
}

}  // namespace dockmpc::cli
