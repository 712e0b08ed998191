#include "src/core/startup_cpus.h"

#include <sched.h>

#include <omp.h>

namespace silo {

namespace {
cpu_set_t startup;
bool remembered = false;
}  // namespace

void remember_startup_cpus() {
  CPU_ZERO(&startup);
  remembered = sched_getaffinity(0, sizeof startup, &startup) == 0;
  // With OMP_PROC_BIND, libgomp bound this thread to the first of its places as it loaded, before
  // main(); the places together cover the CPUs the process started with.
  if (remembered && omp_get_proc_bind() != omp_proc_bind_false) {
    int ids[CPU_SETSIZE];
    for (int p = 0; p < omp_get_num_places(); ++p) {
      const int n = omp_get_place_num_procs(p);
      if (n <= 0 || n > CPU_SETSIZE) continue;
      omp_get_place_proc_ids(p, ids);
      for (int k = 0; k < n; ++k)
        if (ids[k] >= 0 && ids[k] < CPU_SETSIZE) CPU_SET(ids[k], &startup);
    }
  }
}

void run_on_startup_cpus() {
  if (remembered) sched_setaffinity(0, sizeof startup, &startup);  // on failure the thread keeps its binding
}

int startup_cpu_count() { return remembered ? CPU_COUNT(&startup) : 0; }

}  // namespace silo
