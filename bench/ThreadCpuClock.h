#pragma once
// This thread's CPU time (CLOCK_THREAD_CPUTIME_ID), for per-call percentiles that a shared
// machine cannot distort by preempting the thread: a steady-clock sample of a call that was
// preempted counts the other process's time slice (milliseconds), a CPU-time sample does not.
// Cache and memory contention from other processes still show. Threading: per thread by design.

#include <time.h>

namespace pamc::bench {

inline double threadCpuMicroseconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) * 1e6 + static_cast<double>(now.tv_nsec) * 1e-3;
}

}  // namespace pamc::bench
