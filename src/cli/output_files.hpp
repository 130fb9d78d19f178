// Output files of the dockmpc program. Every output path is checked before the work starts, so
// that a long run is never lost to an unwritable log; files are written whole or not at all.
#pragma once

#include <string>

namespace dockmpc::cli {

// Throws std::runtime_error "OPTION PATH: REASON" unless a file can be written at `path`
// (its folder exists and is writable, and `path` is not a folder). Creates nothing.
void check_output_file(const std::string& path, const std::string& option);
// Creates the folder (and its parents) if needed; throws like check_output_file unless files
// can be written in it.
void prepare_output_folder(const std::string& path, const std::string& option);
// Writes through a temporary sibling and a rename, so that a failure leaves no half file.
void write_atomically(const std::string& path, const std::string& contents);
// The whole file; throws std::runtime_error "PATH: cannot be opened".
std::string read_file(const std::string& path);

}  // namespace dockmpc::cli
