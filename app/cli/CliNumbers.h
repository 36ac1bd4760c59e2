#pragma once
// Strict number parsing for pamc-cli's device commands: the whole word must be a finite number,
// else a UsageError naming what was expected and the word given.

#include "CliArgs.h"

#include <charconv>
#include <cmath>
#include <string>

namespace pamc::cli {

inline double parseNumber(const std::string& word, const std::string& what) {
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
  if (word.empty() || ec != std::errc() || ptr != word.data() + word.size() || !std::isfinite(value))
    throw UsageError(what + ": expected a number, got \"" + word + "\"");
  return value;
}

inline int parseCount(const std::string& word, const std::string& what) {
  const double value = parseNumber(word, what);
  if (value < 1 || value > 1e9 || value != std::floor(value))
    throw UsageError(what + ": expected a whole number >= 1, got \"" + word + "\"");
  return static_cast<int>(value);
}

}  // namespace pamc::cli
