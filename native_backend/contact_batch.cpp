// Which compilation of the contact law's pass the force loop runs (native_backend/contact_batch.h).
#include "native_backend/contact_batch.h"

#include <atomic>
#include <stdexcept>

namespace silo {

bool cpu_has_avx2() {
  __builtin_cpu_init();  // may run before the constructors that would otherwise call it
  return __builtin_cpu_supports("avx2");
}

namespace {
std::atomic<LawVectors>& chosen() {
  static std::atomic<LawVectors> v{cpu_has_avx2() ? LawVectors::avx2 : LawVectors::sse2};
  return v;
}
}  // namespace

LawVectors law_vectors() { return chosen().load(std::memory_order_relaxed); }

void set_law_vectors(LawVectors v) {
  if (v == LawVectors::avx2 && !cpu_has_avx2()) throw std::invalid_argument("set_law_vectors: this CPU has no AVX2");
  chosen().store(v, std::memory_order_relaxed);
}

}  // namespace silo
