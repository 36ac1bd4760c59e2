#pragma once
// What the long-running benchmarks read of their environment: the machine's load (to print next
// to a timing figure measured on a shared machine) and a session length from an environment
// variable. Linux only (/proc); any thread.

#include <cstdlib>
#include <fstream>

namespace pamc::bench {

// The 1-minute load average.
inline double loadAverage() {
  std::ifstream load("/proc/loadavg");
  double one = 0.0;
  load >> one;
  return one;
}

// A positive number of seconds from the environment variable name, else fallback.
inline double envSeconds(const char* name, double fallback) {
  const char* value = std::getenv(name);
  return value && std::atof(value) > 0.0 ? std::atof(value) : fallback;
}

}  // namespace pamc::bench
