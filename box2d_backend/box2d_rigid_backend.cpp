// Box2D's rigid-body solver as a backend (see box2d_rigid_backend.h for the parameter mapping).
#include "box2d_backend/box2d_rigid_backend.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <box2d/box2d.h>

namespace silo {
namespace {

constexpr std::uintptr_t kWallTag = ~std::uintptr_t{0};  // body user data of the wall body

// Distance from p to the segment a-b, and the closest point.
double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  const Vec2 q = a + t * ab - p;
  return std::sqrt(dot(q, q));
}

}  // namespace

// Box2D mixes the two fixtures' values (friction sqrt(f1 f2), restitution max); the scenario
// gives grain-grain and grain-wall values instead, so each contact gets its pair's values when
// it begins touching (once per contact, not per step).
class Box2DRigidBackend::ContactSetup final : public b2ContactListener {
 public:
  ContactSetup(const BackendConfig& c, const b2Body* const* wall_body) : wall_body_(wall_body) {
    grain_ = {c.effects.normal_damping ? c.contact.restitution : 1.0, c.effects.friction ? c.contact.friction : 0.0};
    wall_ = {c.effects.normal_damping ? c.walls.restitution : 1.0, c.effects.friction ? c.walls.friction : 0.0};
    threshold_ = static_cast<float>(c.rigid.restitution_threshold);
  }
  void BeginContact(b2Contact* contact) override {
    const bool wall = contact->GetFixtureA()->GetBody() == *wall_body_ || contact->GetFixtureB()->GetBody() == *wall_body_;
    const Pair& p = wall ? wall_ : grain_;
    contact->SetRestitution(static_cast<float>(p.restitution));
    contact->SetFriction(static_cast<float>(p.friction));
    contact->SetRestitutionThreshold(threshold_);
  }

 private:
  struct Pair {
    double restitution, friction;
  };
  const b2Body* const* wall_body_;
  Pair grain_{}, wall_{};
  float threshold_ = 1;
};

Box2DRigidBackend::Box2DRigidBackend(GrainState initial, const BackendConfig& config,
                                     const std::vector<WallSegment>& walls, SceneEvents* events)
    : cfg_(config), events_(events), s_(std::move(initial)) {
  listener_ = std::make_unique<ContactSetup>(cfg_, &wall_body_);
  world_ = std::make_unique<b2World>(b2Vec2(0.0f, cfg_.effects.gravity ? -static_cast<float>(cfg_.gravity) : 0.0f));
  world_->SetAllowSleeping(false);
  world_->SetContinuousPhysics(false);
  world_->SetContactListener(listener_.get());
  b2BodyDef wall_def;  // static
  wall_def.userData.pointer = kWallTag;
  wall_body_ = world_->CreateBody(&wall_def);
  rebuild_bodies();
  set_walls(walls);
}

Box2DRigidBackend::~Box2DRigidBackend() = default;

void Box2DRigidBackend::set_walls(const std::vector<WallSegment>& walls) {
  walls_ = walls;
  while (b2Fixture* f = wall_body_->GetFixtureList()) wall_body_->DestroyFixture(f);
  if (cfg_.effects.walls)
    for (std::size_t k = 0; k < walls_.size(); ++k) {
      b2EdgeShape edge;
      edge.SetTwoSided(b2Vec2(static_cast<float>(walls_[k].a.x), to_box2d_y(walls_[k].a.y)),
                       b2Vec2(static_cast<float>(walls_[k].b.x), to_box2d_y(walls_[k].b.y)));
      b2CircleShape disc;  // a fixed grain (a rough base): a point with a radius
      disc.m_p = edge.m_vertex1;
      disc.m_radius = static_cast<float>(walls_[k].radius);
      if (walls_[k].radius > 0 && !(walls_[k].a.x == walls_[k].b.x && walls_[k].a.y == walls_[k].b.y))
        throw std::invalid_argument("box2d_rigid: a wall segment with a radius (only fixed discs, of zero length, are walls with one)");
      b2FixtureDef def;
      def.shape = walls_[k].radius > 0 ? static_cast<const b2Shape*>(&disc) : &edge;
      def.userData.pointer = k;  // the wall's index, for the contact records
      wall_body_->CreateFixture(&def);
    }
  deepest_ = {};
  inspect_contacts();
}

void Box2DRigidBackend::rebuild_bodies() {
  for (b2Body* b : bodies_) world_->DestroyBody(b);
  bodies_.assign(s_.size(), nullptr);
  body_ids_ = s_.id;
  for (std::size_t i = 0; i < s_.size(); ++i) {
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position.Set(static_cast<float>(s_.x[i]), to_box2d_y(s_.y[i]));
    def.linearVelocity.Set(static_cast<float>(s_.vx[i]), static_cast<float>(s_.vy[i]));
    def.angularVelocity = cfg_.effects.rotation ? static_cast<float>(s_.omega[i]) : 0.0f;
    def.allowSleep = false;
    def.fixedRotation = !cfg_.effects.rotation;
    def.userData.pointer = i;  // the grain's index in s_
    b2CircleShape circle;
    circle.m_radius = static_cast<float>(s_.radius[i]);
    b2FixtureDef fixture;
    fixture.shape = &circle;
    fixture.density = static_cast<float>(s_.mass[i] / (std::numbers::pi * s_.radius[i] * s_.radius[i]));
    bodies_[i] = world_->CreateBody(&def);
    bodies_[i]->CreateFixture(&fixture);
  }
  read_state();  // the state is what Box2D holds (float), from the start
}

void Box2DRigidBackend::state_changed() {
  rebuild_bodies();
  deepest_ = {};
  inspect_contacts();
}

void Box2DRigidBackend::read_state() {
  for (std::size_t i = 0; i < s_.size(); ++i) {
    const b2Body* b = bodies_[i];
    s_.x[i] = b->GetPosition().x, s_.y[i] = from_box2d_y(b->GetPosition().y);
    s_.vx[i] = b->GetLinearVelocity().x, s_.vy[i] = b->GetLinearVelocity().y;
    s_.omega[i] = b->GetAngularVelocity();
  }
}

void Box2DRigidBackend::write_back() {
  if (s_.size() != bodies_.size()) {
    // Grains were removed (reinsertion off); the others kept their order.
    std::vector<b2Body*> kept;
    kept.reserve(s_.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < s_.size(); ++i, ++k) {
      // bodies_[k] was grain k before removal: skip (destroy) those whose grain left.
      while (k < bodies_.size() && body_ids_[k] != s_.id[i]) world_->DestroyBody(bodies_[k++]);
      if (k == bodies_.size()) throw std::logic_error("box2d_rigid: removed grains changed the order of the others");
      bodies_[k]->GetUserData().pointer = i;
      kept.push_back(bodies_[k]);
    }
    for (; k < bodies_.size(); ++k) world_->DestroyBody(bodies_[k]);
    bodies_ = std::move(kept);
    body_ids_ = s_.id;
  }
  // Reinserted grains moved; speed-capped grains slowed down. Everything else reads back equal.
  for (std::size_t i = 0; i < s_.size(); ++i) {
    b2Body* b = bodies_[i];
    if (static_cast<double>(b->GetPosition().x) != s_.x[i] || from_box2d_y(b->GetPosition().y) != s_.y[i])
      b->SetTransform(b2Vec2(static_cast<float>(s_.x[i]), to_box2d_y(s_.y[i])), b->GetAngle());
    if (static_cast<double>(b->GetLinearVelocity().x) != s_.vx[i] || static_cast<double>(b->GetLinearVelocity().y) != s_.vy[i])
      b->SetLinearVelocity(b2Vec2(static_cast<float>(s_.vx[i]), static_cast<float>(s_.vy[i])));
  }
  read_state();  // the float values, exactly
}

void Box2DRigidBackend::advance(long steps) {
  const float dt = static_cast<float>(cfg_.dt);
  for (long k = 0; k < steps; ++k) {
    world_->Step(dt, cfg_.rigid.velocity_iterations, cfg_.rigid.position_iterations);
    read_state();
    if (events_) {
      events_->after_drift(s_);
      write_back();
    }
    inspect_contacts();
    ++steps_;
  }
}

void Box2DRigidBackend::inspect_contacts() {
  if (record_) contacts_.clear();
  const double dt = cfg_.dt;
  for (b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
    if (!c->IsTouching()) continue;
    b2Body* a = c->GetFixtureA()->GetBody();
    b2Body* b = c->GetFixtureB()->GetBody();
    b2WorldManifold wm;
    c->GetWorldManifold(&wm);
    Vec2 n{wm.normal.x, wm.normal.y};  // from A to B
    double overlap;
    std::size_t i;
    long partner = -1, wall = -1;
    if (a == wall_body_ || b == wall_body_) {
      const bool wall_is_a = a == wall_body_;
      i = (wall_is_a ? b : a)->GetUserData().pointer;
      wall = static_cast<long>((wall_is_a ? c->GetFixtureA() : c->GetFixtureB())->GetUserData().pointer);
      const WallSegment& w = walls_[static_cast<std::size_t>(wall)];
      overlap = s_.radius[i] - distance_to_segment({s_.x[i], s_.y[i]}, w.a, w.b);
      if (wall_is_a) n = -1.0 * n;  // from the grain towards the wall
    } else {
      i = a->GetUserData().pointer;
      const std::size_t j = b->GetUserData().pointer;
      partner = static_cast<long>(s_.id[j]);
      const double dx = s_.x[j] - s_.x[i], dy = s_.y[j] - s_.y[i];
      overlap = s_.radius[i] + s_.radius[j] - std::sqrt(dx * dx + dy * dy);
    }
    if (overlap > deepest_.overlap) deepest_ = {overlap, s_.id[i], partner};
    if (record_) {
      // Box2D applies -P n - T t to A (t = Box2D's tangent, n x z). On the grain, in the
      // records' convention (along -n repulsive, tangential along z x n), both signs come out +.
      const b2ManifoldPoint& p = c->GetManifold()->points[0];
      contacts_.push_back({s_.id[i], partner, wall, std::max(overlap, 0.0), p.normalImpulse / dt, p.tangentImpulse / dt,
                           n.x, n.y});
    }
  }
}

OverlapRecord Box2DRigidBackend::take_largest_overlap() {
  const OverlapRecord r = deepest_;
  deepest_ = {};
  return r;
}

double Box2DRigidBackend::resting_overlap() const { return b2_linearSlop; }

void Box2DRigidBackend::save(CheckpointWriter& w) const {
  w.i64(steps_);
  for (const auto* v : {&s_.x, &s_.y, &s_.vx, &s_.vy, &s_.omega, &s_.radius, &s_.mass}) w.doubles(*v);
  w.u32s(s_.id);
}

void Box2DRigidBackend::load(CheckpointReader& r) {
  steps_ = r.i64();
  for (auto* v : {&s_.x, &s_.y, &s_.vx, &s_.vy, &s_.omega, &s_.radius, &s_.mass}) *v = r.doubles();
  s_.id = r.u32s();
  for (const auto* v : {&s_.y, &s_.vx, &s_.vy, &s_.omega, &s_.radius, &s_.mass})
    if (v->size() != s_.size()) throw std::runtime_error("checkpoint: grain arrays of different lengths");
  if (s_.id.size() != s_.size()) throw std::runtime_error("checkpoint: grain ids do not match the grain count");
  rebuild_bodies();  // Box2D's contact cache starts empty: the continuation is not bit for bit
  deepest_ = {};
}

}  // namespace silo
