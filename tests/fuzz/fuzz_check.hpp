// What every fuzz target asserts beyond "no crash": a failed expectation aborts with a message,
// so that libFuzzer (and the corpus replay in ctest) reports the input as a defect.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

namespace dockmpc::fuzz {

[[noreturn]] inline void defect(const std::string& what) {
  std::fprintf(stderr, "fuzz defect: %s\n", what.c_str());
  std::abort();
}

inline void expect(bool condition, const std::string& what) {
  if (!condition) defect(what);
}

}  // namespace dockmpc::fuzz
