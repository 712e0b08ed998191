#pragma once
// Which vector instructions the step's vectorised loops run on: SSE2 (two doubles at a time,
// every x86-64) or AVX2 (four), chosen at run time by the CPU. The loops that have both
// compilations (the contact law's pass, engine/contact_batch.h; the kicks and drift,
// engine/soft_sphere_backend_impl.h) give the same bits on either: every element gets the
// same IEEE operations (+ - * / sqrt, compare and select) in the same order, and there is no fused
// multiply-add (AVX2 does not include FMA, and the build says -ffp-contract=off). Tests compare them.
namespace silo {

enum class StepVectors { sse2, avx2 };
bool cpu_has_avx2();
StepVectors step_vectors();            // AVX2 where the CPU has it, unless set otherwise
void set_step_vectors(StepVectors v);  // tests and benchmarks; AVX2 on a CPU without it throws
const char* name(StepVectors v);       // "sse2", "avx2"

}  // namespace silo
