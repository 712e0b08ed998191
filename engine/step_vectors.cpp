// Which compilation of the step's vectorised loops runs (engine/step_vectors.h).
#include "engine/step_vectors.h"

#include <atomic>
#include <stdexcept>

namespace silo {

bool cpu_has_avx2() {
  __builtin_cpu_init();  // may run before the constructors that would otherwise call it
  return __builtin_cpu_supports("avx2");
}

namespace {
std::atomic<StepVectors>& chosen() {
  static std::atomic<StepVectors> v{cpu_has_avx2() ? StepVectors::avx2 : StepVectors::sse2};
  return v;
}
}  // namespace

StepVectors step_vectors() { return chosen().load(std::memory_order_relaxed); }

void set_step_vectors(StepVectors v) {
  if (v == StepVectors::avx2 && !cpu_has_avx2()) throw std::invalid_argument("set_step_vectors: this CPU has no AVX2");
  chosen().store(v, std::memory_order_relaxed);
}

const char* name(StepVectors v) { return v == StepVectors::avx2 ? "avx2" : "sse2"; }

}  // namespace silo
