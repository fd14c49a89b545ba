#include "skyrelay/physics/rigid_body.hpp"

#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <stdexcept>

#ifndef BT_USE_DOUBLE_PRECISION
#error "physics needs Bullet in double precision (pkg-config module bullet-float64)"
#endif

namespace skyrelay::physics {

namespace {
btVector3 to_bt(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
Eigen::Vector3d to_eigen(const btVector3& v) {
  return {v.x(), v.y(), v.z()};
}
}  // namespace

// Every Bullet object lives here, declared in construction order so that the members are
// destroyed in reverse: body, shape, world, then what the world was built from.
struct RigidBody::World {
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;
  std::unique_ptr<btBoxShape> shape;
  std::unique_ptr<btRigidBody> body;
  std::unique_ptr<btStaticPlaneShape> ground_shape;
  std::unique_ptr<btRigidBody> ground;
  bool ground_in_world = false;
  double ground_height_m = 0.0;
  double reach_m = 0.0;  // farthest point of the box from its centre
  double mass_kg = 0.0;

  ~World() {
    // The world must not outlive a dangling pointer.
    if (world && ground && ground_in_world) world->removeRigidBody(ground.get());
    if (world && body) world->removeRigidBody(body.get());
  }
};

RigidBody::RigidBody(double mass_kg, const Eigen::Vector3d& inertia_diag_kgm2,
                     const Eigen::Vector3d& half_extents_m, double gravity_mps2,
                     const Eigen::Vector3d& p_world_m, const Eigen::Quaterniond& q_world_body)
    : world_(std::make_unique<World>()) {
  if (!(mass_kg > 0.0) || !(inertia_diag_kgm2.minCoeff() > 0.0)) {
    throw std::invalid_argument("RigidBody: mass and inertia must be > 0");
  }
  auto& w = *world_;
  w.mass_kg = mass_kg;
  w.collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  w.dispatcher = std::make_unique<btCollisionDispatcher>(w.collision_config.get());
  w.broadphase = std::make_unique<btDbvtBroadphase>();
  w.solver = std::make_unique<btSequentialImpulseConstraintSolver>();
  w.world = std::make_unique<btDiscreteDynamicsWorld>(w.dispatcher.get(), w.broadphase.get(),
                                                      w.solver.get(), w.collision_config.get());
  w.world->setGravity(btVector3(0.0, 0.0, -gravity_mps2));
  w.shape = std::make_unique<btBoxShape>(to_bt(half_extents_m));
  w.reach_m = half_extents_m.norm();

  const Eigen::Quaterniond q = q_world_body.normalized();
  btTransform start;
  start.setOrigin(to_bt(p_world_m));
  start.setRotation(btQuaternion(q.x(), q.y(), q.z(), q.w()));
  // No motion state: the body's own world transform is the state, read without interpolation.
  btRigidBody::btRigidBodyConstructionInfo info(mass_kg, nullptr, w.shape.get(),
                                                to_bt(inertia_diag_kgm2));
  info.m_startWorldTransform = start;
  info.m_linearDamping = 0.0;
  info.m_angularDamping = 0.0;
  info.m_additionalDamping = false;
  w.body = std::make_unique<btRigidBody>(info);
  w.body->setActivationState(DISABLE_DEACTIVATION);
  w.body->setFlags(w.body->getFlags() | BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
  w.world->addRigidBody(w.body.get());
}

RigidBody::~RigidBody() = default;
RigidBody::RigidBody(RigidBody&&) noexcept = default;
RigidBody& RigidBody::operator=(RigidBody&&) noexcept = default;

void RigidBody::step(double dt_s, const Eigen::Vector3d& force_world_n,
                     const Eigen::Vector3d& torque_world_nm) {
  auto& w = *world_;
  w.body->applyCentralForce(to_bt(force_world_n));
  w.body->applyTorque(to_bt(torque_world_nm));
  if (w.ground) {
    // The ground plane takes part only when the box could come near it: a static plane
    // overlaps everything in the broadphase, so far above it every step would still pay for
    // a contact query that finds nothing (a fifth of a step). Contacts form within a few
    // centimetres, so leaving the plane out beyond a metre changes no result. Hysteresis
    // (in below 1 m of clearance, out above 2 m) keeps it from toggling.
    const btRigidBody& b = *w.body;
    const double clearance = b.getWorldTransform().getOrigin().z() - w.ground_height_m - w.reach_m -
                             2.0 * std::abs(b.getLinearVelocity().z()) * dt_s;
    if (w.ground_in_world && clearance > 2.0) {
      w.world->removeRigidBody(w.ground.get());
      w.ground_in_world = false;
    } else if (!w.ground_in_world && !(clearance > 1.0)) {
      w.world->addRigidBody(w.ground.get());
      w.ground_in_world = true;
    }
  }
  // maxSubSteps = 0: exactly one internal step of dt_s, no interpolation, no accumulator.
  // stepSimulation adds gravity and clears the applied forces afterwards.
  w.world->stepSimulation(dt_s, 0);
}

void RigidBody::add_ground(double height_m) {
  auto& w = *world_;
  if (w.ground) throw std::logic_error("RigidBody: ground added twice");
  w.ground_shape = std::make_unique<btStaticPlaneShape>(btVector3(0.0, 0.0, 1.0), height_m);
  btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, w.ground_shape.get());
  info.m_friction = 0.8;
  info.m_restitution = 0.0;
  w.ground = std::make_unique<btRigidBody>(info);
  w.ground_height_m = height_m;
  w.world->addRigidBody(w.ground.get());
  w.ground_in_world = true;
  w.body->setFriction(0.8);
  w.body->setRestitution(0.0);
}

bool RigidBody::ground_contact() const {
  const auto& w = *world_;
  if (!w.ground_in_world) return false;
  btDispatcher* d = w.world->getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    for (int j = 0; j < m->getNumContacts(); ++j) {
      if (m->getContactPoint(j).getDistance() <= 1e-3) return true;
    }
  }
  return false;
}

void RigidBody::set_velocity(const Eigen::Vector3d& v_world_mps,
                             const Eigen::Vector3d& omega_body_radps) {
  auto& b = *world_->body;
  b.setLinearVelocity(to_bt(v_world_mps));
  b.setAngularVelocity(b.getWorldTransform().getBasis() * to_bt(omega_body_radps));
}

Eigen::Vector3d RigidBody::p_world_m() const {
  return to_eigen(world_->body->getWorldTransform().getOrigin());
}

Eigen::Vector3d RigidBody::v_world_mps() const {
  return to_eigen(world_->body->getLinearVelocity());
}

Eigen::Quaterniond RigidBody::q_world_body() const {
  const btQuaternion q = world_->body->getWorldTransform().getRotation();
  return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
}

Eigen::Matrix3d RigidBody::R_world_body() const {
  const btMatrix3x3& b = world_->body->getWorldTransform().getBasis();
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = b[i][j];
  return r;
}

Eigen::Vector3d RigidBody::omega_body_radps() const {
  const btRigidBody& b = *world_->body;
  return to_eigen(b.getWorldTransform().getBasis().transpose() * b.getAngularVelocity());
}

double RigidBody::mass_kg() const {
  return world_->mass_kg;
}

}  // namespace skyrelay::physics
