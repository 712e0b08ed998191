#pragma once
// What a finished member's result depends on besides its scenario, backend and member number.
// A member file or checkpoint is reused exactly when these match, so a rebuild or a refactor
// that keeps the bits keeps the results.
//  - kPhysicsVersion: the trajectories. Bump it whenever a change alters any bit of a run: the
//    contact law, the integrator, the filling, reinsertion, the order of floating-point sums.
//    tests/test_golden_bits.cpp holds the golden hash of a short run for the current version and
//    fails when the bits move without it.
//  - kSamplingVersion: what a member records (the profile sums, the series). Bump it when a
//    member file gains or changes a field.
namespace silo {
inline constexpr int kPhysicsVersion = 1;
inline constexpr int kSamplingVersion = 2;
}  // namespace silo
