#include "pneushield/core/error.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace pneushield {

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  // The shortest %g form that reads back as the same double. No form with fewer significant digits
  // than the shortest round-trip representation (std::to_chars) can read back, so the search starts
  // there instead of at 6: the same text for a fraction of the formatting work.
  char buffer[64];
  const auto shortest = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::scientific);
  int digits = 0;
  for (const char* c = buffer; c < shortest.ptr && *c != 'e'; ++c) digits += *c >= '0' && *c <= '9';
  for (int precision = std::max(6, digits); precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

std::string FormatSignificant(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

std::string Join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

namespace internal {
void CheckFailed(const char* condition, const char* file, int line, const std::string& what) noexcept {
  // One write of the whole line, so that lines of checks failing in two threads do not interleave.
  std::string message = std::string("internal check failed: ") + condition + " at " + file + ":" +
                        std::to_string(line);
  if (!what.empty()) message += " (" + what + ")";
  message += "\n";
  std::fwrite(message.data(), 1, message.size(), stderr);
  std::fflush(stderr);
  std::abort();
}
}  // namespace internal

}  // namespace pneushield
