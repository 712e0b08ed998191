#pragma once
// Box2D's own rigid-body solver as a backend ("box2d_rigid"): a b2World of circle bodies and a
// static body of edge walls, advanced by b2World::Step with Box2D's sequential impulses,
// restitution and Coulomb friction. Not the paper's model: there are no springs and no dashpots,
// grains are hard and the solver removes overlap by position correction. It exists to measure
// what a game-physics solver at dt ~ 1/600..1/60 buys and loses against the soft-sphere reference.
//
// How the scenario maps onto Box2D:
//   restitution e_n    -> b2Contact restitution (grain-grain: contact.*, grain-wall: walls.*, set
//                         per contact when it begins, not Box2D's max() mixing); impacts slower
//                         than rigid.restitution_threshold are perfectly inelastic
//   friction mu        -> b2Contact friction (the same way; not Box2D's sqrt() mixing)
//   density, radius    -> circle fixtures; Box2D's disc mass rho pi r^2 and inertia m r^2 / 2
//   gravity            -> b2World gravity
//   effects.rotation   -> off: fixed-rotation bodies
// With no analogue: stiffness k_n (the overlap is what the position solver leaves, not k / m),
// the tangential damping ratio (Box2D's friction is an impulse cap with sticking), the
// elastic energy (0), and exact resumption (the contact cache with its warm-start impulses is
// not saved; a resumed run continues from the saved positions and velocities).
//
// Box2D's state is float32: the positions here are Box2D's, read back into the double state
// after each step (docs/USER_GUIDE.md, "Box2D's rigid solver"); the scene events write to that state and the changed
// grains are written back. Sleeping and continuous collision are off, as in the Box2D pairs
// backend; b2_maxTranslation (2 d per step) is checked by the scenario loader.
#include <cstdint>
#include <memory>
#include <vector>

#include "src/core/backend.h"

class b2World;
class b2Body;

namespace silo {

class Box2DRigidBackend final : public Backend {
 public:
  Box2DRigidBackend(GrainState initial, const BackendConfig& config, const std::vector<WallSegment>& walls,
                    SceneEvents* events);
  ~Box2DRigidBackend() override;

  std::string name() const override { return "box2d_rigid"; }
  void set_walls(const std::vector<WallSegment>& walls) override;
  void advance(long steps) override;
  GrainState& state() override { return s_; }
  void state_changed() override;
  long steps_done() const override { return steps_; }
  OverlapRecord take_largest_overlap() override;
  double elastic_energy() const override { return 0; }  // hard grains store nothing
  // Recorded forces are Box2D's contact impulses over dt (the mean force of the step).
  void set_contact_recording(bool on) override { record_ = on; }
  const std::vector<ContactRecord>& recorded_contacts() const override { return contacts_; }
  void save(CheckpointWriter& w) const override;
  void load(CheckpointReader& r) override;
  double resting_overlap() const override;

 private:
  class ContactSetup;  // the b2ContactListener that sets each contact's restitution and friction

  // Box2D's coordinates: y shifted by rigid.origin_y, in float32.
  float to_box2d_y(double y) const { return static_cast<float>(y - cfg_.rigid.origin_y); }
  double from_box2d_y(float y) const { return static_cast<double>(y) + cfg_.rigid.origin_y; }
  void rebuild_bodies();    // one body per grain, in the order of s_
  void write_back();        // grains the scene events changed -> their bodies
  void read_state();        // bodies -> s_
  void inspect_contacts();  // deepest overlap, and the contact records when recording

  BackendConfig cfg_;
  SceneEvents* events_;
  std::unique_ptr<ContactSetup> listener_;  // before world_: the world is destroyed first
  std::unique_ptr<b2World> world_;
  b2Body* wall_body_ = nullptr;
  std::vector<b2Body*> bodies_;  // bodies_[i] is grain i of s_
  std::vector<std::uint32_t> body_ids_;  // the grain id of each body
  std::vector<WallSegment> walls_;
  GrainState s_;
  long steps_ = 0;
  bool record_ = false;
  OverlapRecord deepest_;
  std::vector<ContactRecord> contacts_;
};

}  // namespace silo
