#pragma once

// Wall and CPU clocks of long runs.

#include <time.h>

#include <chrono>

namespace cohflow::coupling
{
  using Clock = std::chrono::steady_clock;

  inline double
  seconds_since(Clock::time_point start)
  {
    return std::chrono::duration<double>(Clock::now() - start).count();
  }

  /// CPU time of the calling thread: a run's cost on one core, whatever
  /// else the machine (or the process's other threads) runs.
  inline double
  thread_cpu_seconds()
  {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
  }

  /// CPU time of the whole process, every thread (the continuum solver's
  /// threaded assembly included).
  inline double
  process_cpu_seconds()
  {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
  }
} // namespace cohflow::coupling
