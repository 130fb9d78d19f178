// Errors for bad user input: every message names the field and the offending value.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace dockmpc {

// Shortest round-trip text of a number, for error messages.
inline std::string format_number(double value) {
  char buffer[32];
  if (value == std::floor(value) && std::abs(value) < 1e15) {  // whole numbers as such: 10, not 1e+01
    std::snprintf(buffer, sizeof buffer, "%.0f", value);
    return buffer;
  }
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  std::string text(buffer);
  // Prefer the short form when it reads back the same.
  for (int precision = 1; precision < 17; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) return buffer;
  }
  return text;
}

[[noreturn]] inline void throw_field_error(const std::string& field, const std::string& message) {
  throw std::invalid_argument(field + ": " + message);
}

}  // namespace dockmpc
