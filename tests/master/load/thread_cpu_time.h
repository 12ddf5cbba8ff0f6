// threadCpuSeconds: the calling thread's CPU time (CLOCK_THREAD_CPUTIME_ID), by which the load
// run tells the master's loop thread from the simulated peers' threads. Thread-safe.
#pragma once

#include <time.h>

namespace slabfarm::master::load {

inline double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}

}  // namespace slabfarm::master::load
