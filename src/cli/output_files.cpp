#include "cli/output_files.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dockmpc::cli {
namespace {

namespace fs = std::filesystem;

// Creating and removing a probe file is the only check that sees permissions, read-only file
// systems and full quotas alike.
bool can_create_file_in(const fs::path& folder) {
  const fs::path probe = folder / ".dockmpc-write-probe";
  {
    std::ofstream out(probe, std::ios::binary | std::ios::trunc);
    if (!out) return false;
  }
  std::error_code ignored;
  fs::remove(probe, ignored);
  return true;
}

}  // namespace

void check_output_file(const std::string& path, const std::string& option) {
  const std::string where = option + " " + path;
  std::error_code error;
  if (fs::is_directory(path, error)) throw std::runtime_error(where + ": is a folder, not a file");
  const fs::path folder = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  if (!fs::exists(folder, error)) throw std::runtime_error(where + ": the folder " + folder.string() + " does not exist");
  if (!fs::is_directory(folder, error)) throw std::runtime_error(where + ": " + folder.string() + " is not a folder");
  if (!can_create_file_in(folder)) throw std::runtime_error(where + ": the folder " + folder.string() + " is not writable");
}

void prepare_output_folder(const std::string& path, const std::string& option) {
  const std::string where = option + " " + path;
  std::error_code error;
  fs::create_directories(path, error);
  if (error) throw std::runtime_error(where + ": cannot be created (" + error.message() + ")");
  if (!fs::is_directory(path, error)) throw std::runtime_error(where + ": is not a folder");
  if (!can_create_file_in(path)) throw std::runtime_error(where + ": is not writable");
}

void write_atomically(const std::string& path, const std::string& contents) {
  // The process id keeps two processes writing the same file (shards recording their campaign)
  // from sharing a temporary.
  const std::string temporary = path + ".partial." + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot be written");
    out << contents;
    out.flush();
    if (!out) {
      std::remove(temporary.c_str());
      throw std::runtime_error(path + ": writing failed");
    }
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) {
    std::remove(temporary.c_str());
    throw std::runtime_error(path + ": cannot be written (" + error.message() + ")");
  }
}

std::string read_file(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(path + ": cannot be opened");
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

}  // namespace dockmpc::cli
