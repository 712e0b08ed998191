// A worker thread started from a thread bound to one core (as OMP_PROC_BIND binds the first
// thread as libgomp loads) runs on every CPU the process started with (src/core/startup_cpus.h):
// an ensemble's members, a sweep's tasks and the bench's copies do not share one core.
#include <sched.h>

#include <thread>

#include <doctest/doctest.h>

#include "src/core/startup_cpus.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

namespace {
int cpus_of_this_thread() {
  cpu_set_t set;
  CPU_ZERO(&set);
  REQUIRE(sched_getaffinity(0, sizeof set, &set) == 0);
  return CPU_COUNT(&set);
}
}  // namespace

TEST_CASE("a_worker_started_from_a_thread_bound_to_one_core_runs_on_every_startup_cpu") {
  cpu_set_t mine;
  REQUIRE(sched_getaffinity(0, sizeof mine, &mine) == 0);
  silo::remember_startup_cpus();
  const int all = silo::startup_cpu_count();
  REQUIRE(all >= CPU_COUNT(&mine));  // more where OMP_PROC_BIND bound this thread already
  if (all < 2) {
    MESSAGE("one CPU: no binding to undo");
    return;
  }
  cpu_set_t one;  // this thread bound to its first CPU, as libgomp binds it
  CPU_ZERO(&one);
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &mine)) {
      CPU_SET(c, &one);
      break;
    }
  REQUIRE(sched_setaffinity(0, sizeof one, &one) == 0);
  int inherited = 0, given_back = 0;
  std::thread([&] {
    inherited = cpus_of_this_thread();
    silo::run_on_startup_cpus();
    given_back = cpus_of_this_thread();
  }).join();
  // The pools' helper: each of several workers on every CPU, a single one left bound (its one
  // OpenMP team is what OMP_PROC_BIND places).
  int pool_cpus[2] = {0, 0}, single_cpus = 0;
  for (std::thread& t : silo::start_workers(2, [&](int k) { pool_cpus[k] = cpus_of_this_thread(); })) t.join();
  for (std::thread& t : silo::start_workers(1, [&](int) { single_cpus = cpus_of_this_thread(); })) t.join();
  REQUIRE(sched_setaffinity(0, sizeof mine, &mine) == 0);
  CHECK(inherited == 1);  // what a worker gets without it
  CHECK(given_back == all);
  CHECK(pool_cpus[0] == all);
  CHECK(pool_cpus[1] == all);
  CHECK(single_cpus == 1);
}

TEST_SUITE_END();
