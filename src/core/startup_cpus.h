#pragma once
// The CPUs the process started on, given back to each worker std::thread. With OMP_PROC_BIND
// set, libgomp binds the first thread to one core as it loads, and a std::thread inherits its
// parent's binding: an ensemble's members, a sweep's tasks and the bench's copies would all
// share that core.
#include <thread>
#include <vector>

namespace silo {

// Called first in main(): this thread's CPUs, or with OMP_PROC_BIND (which bound it to one of
// OpenMP's places as the library loaded) every place's.
void remember_startup_cpus();
// Called first in each of several worker std::threads: the calling thread may run on every CPU
// remembered. (A single worker keeps the binding: it runs one team, which OMP_PROC_BIND places.)
void run_on_startup_cpus();
// How many CPUs were remembered (0: none were).
int startup_cpu_count();

// n worker threads, worker k calling f(k), each of several on every CPU remembered; the caller
// joins them. The pools of the bench's copies, an ensemble's members and a sweep's tasks.
template <class F>
std::vector<std::thread> start_workers(int n, F f) {
  std::vector<std::thread> pool;
  for (int k = 0; k < n; ++k)
    pool.emplace_back([n, k, f] {
      if (n > 1) run_on_startup_cpus();  // not all on the core OMP_PROC_BIND bound the caller to
      f(k);
    });
  return pool;
}

}  // namespace silo
