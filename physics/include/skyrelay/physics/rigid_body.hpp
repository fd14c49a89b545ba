#pragma once
// One Bullet rigid body in its own double-precision dynamics world. Bullet stays behind the
// pimpl: no Bullet type appears here.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>

namespace skyrelay::physics {

/// A rigid body under uniform gravity -g z (world frame: z up), zero damping, never
/// deactivated. The collision shape is a box of `half_extents_m`; with add_ground() a static
/// plane z = height stops it (no restitution, friction 0.8), otherwise it touches nothing. Bullet
/// integrates semi-implicit Euler with its implicit gyroscopic term
/// (BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY, Bullet's default), so torque-free rotation
/// conserves angular momentum to integration error.
class RigidBody {
 public:
  /// inertia_diag_kgm2: principal moments about the body x, y, z axes [kg m^2].
  RigidBody(double mass_kg, const Eigen::Vector3d& inertia_diag_kgm2,
            const Eigen::Vector3d& half_extents_m, double gravity_mps2,
            const Eigen::Vector3d& p_world_m,
            const Eigen::Quaterniond& q_world_body = Eigen::Quaterniond::Identity());
  ~RigidBody();
  RigidBody(RigidBody&&) noexcept;
  RigidBody& operator=(RigidBody&&) noexcept;
  RigidBody(const RigidBody&) = delete;
  RigidBody& operator=(const RigidBody&) = delete;

  /// One Bullet step of dt_s with a force through the centre of mass [N, world] and a torque
  /// [N m, world] held over the step, plus gravity.
  void step(double dt_s, const Eigen::Vector3d& force_world_n,
            const Eigen::Vector3d& torque_world_nm);

  /// Adds the ground plane z = height_m.
  void add_ground(double height_m);
  /// True if the last step ended with the box touching the ground.
  bool ground_contact() const;

  /// Sets the linear [m/s, world] and angular [rad/s, body] velocity.
  void set_velocity(const Eigen::Vector3d& v_world_mps, const Eigen::Vector3d& omega_body_radps);

  Eigen::Vector3d p_world_m() const;
  Eigen::Vector3d v_world_mps() const;
  Eigen::Quaterniond q_world_body() const;
  Eigen::Matrix3d R_world_body() const;
  Eigen::Vector3d omega_body_radps() const;
  double mass_kg() const;

 private:
  struct World;
  std::unique_ptr<World> world_;
};

}  // namespace skyrelay::physics
