#pragma once
// Settings of a rigid-body (impulse) solver: the backend "box2d_rigid" runs Box2D's own solver
// instead of the soft-sphere law. They have no meaning for the soft-sphere backends; the
// scenario's rigid.* keys set them (docs/USER_GUIDE.md, "Box2D's rigid solver").
namespace silo {

struct RigidSolverParams {
  int velocity_iterations = 8;         // Box2D's recommended values
  int position_iterations = 3;
  double restitution_threshold = 1.0;  // impacts slower than this are perfectly inelastic (Box2D: 1 m/s)
  // The height of Box2D's origin in the silo. Box2D holds positions in float32, whose step is
  // finest near the origin: 2^-23 |y - origin_y| (3e-5 d at 300 d from it).
  double origin_y = 0;
};

inline constexpr double kRigidMaxTranslation = 2.0;  // Box2D's b2_maxTranslation, in d

// Which time-step rule a scenario is checked against: the soft-contact stability and accuracy
// bounds (src/core/time_step.h), or, for a rigid solver, only how far a grain may move per step.
enum class Solver { SoftContact, Rigid };

}  // namespace silo
