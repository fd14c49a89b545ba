#include "skyrelay/physics/controller.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace skyrelay::physics {

namespace {
Eigen::Vector3d vee(const Eigen::Matrix3d& s) {
  return {s(2, 1), s(0, 2), s(1, 0)};
}
}  // namespace

ControllerGains derive_gains(double tau, double rate_hz) {
  constexpr double kZeta = 0.7;
  ControllerGains g;
  const double w = tau > 0.0 ? std::min(12.0, kZeta / tau) : 12.0;
  g.attitude_1ps2 = w * w;
  g.rate_1ps = 2.0 * kZeta * w;
  const double wp = std::min(2.0, w / 4.0);
  g.position_1ps2 = wp * wp;
  g.velocity_1ps = 1.8 * wp;
  g.integral_1ps3 = 0.5 * std::pow(wp / 2.0, 3);
  g.rate_hz = rate_hz;
  return g;
}

bool attitude_loop_stable(const ControllerGains& g, double tau) {
  return g.rate_1ps > tau * g.attitude_1ps2;
}

GeometricController::GeometricController(const ControllerGains& gains, double mass_kg,
                                         const Eigen::Vector3d& inertia_diag_kgm2,
                                         double gravity_mps2)
    : gains_(gains),
      mass_kg_(mass_kg),
      inertia_(inertia_diag_kgm2),
      gravity_mps2_(gravity_mps2),
      tan_max_tilt_(std::tan(gains.max_tilt_rad)) {}

ControlCommand GeometricController::update(const ReferenceSample& ref,
                                           const Eigen::Vector3d& p_world_m,
                                           const Eigen::Vector3d& v_world_mps,
                                           const Eigen::Matrix3d& R_world_body,
                                           const Eigen::Vector3d& omega_body_radps, double dt_s) {
  const Eigen::Vector3d e_p = p_world_m - ref.p_world_m;
  const Eigen::Vector3d e_v = v_world_mps - ref.v_world_mps;
  integral_ms_ += e_p * dt_s;
  integral_ms_ =
      integral_ms_.cwiseMax(-gains_.integral_limit_ms).cwiseMin(gains_.integral_limit_ms);

  Eigen::Vector3d a = -gains_.position_1ps2 * e_p - gains_.velocity_1ps * e_v -
                      gains_.integral_1ps3 * integral_ms_ + ref.a_world_mps2;
  a.z() += gravity_mps2_;
  // Never command the thrust downwards, and keep it within max_tilt of vertical: beyond that
  // altitude is lost faster than the position loop can win it back.
  a.z() = std::max(a.z(), 0.1 * gravity_mps2_);
  // sqrt, not hypot: accelerations and forces cannot overflow here.
  const double horizontal = std::sqrt(a.x() * a.x() + a.y() * a.y());
  const double max_horizontal = a.z() * tan_max_tilt_;
  if (horizontal > max_horizontal) {
    a.x() *= max_horizontal / horizontal;
    a.y() *= max_horizontal / horizontal;
  }
  Eigen::Vector3d force_world = mass_kg_ * a;
  // Saturation: vertical first. Keep F_z (at most the limit), give the rest to horizontal.
  if (force_world.squaredNorm() > max_collective_n_ * max_collective_n_) {
    const double fz = std::min(force_world.z(), max_collective_n_);
    const double h_now =
        std::sqrt(force_world.x() * force_world.x() + force_world.y() * force_world.y());
    const double h_max = std::sqrt(std::max(0.0, max_collective_n_ * max_collective_n_ - fz * fz));
    const double scale = h_now > 0.0 ? std::min(1.0, h_max / h_now) : 0.0;
    force_world = {force_world.x() * scale, force_world.y() * scale, fz};
  }

  const Eigen::Vector3d b3 = R_world_body.col(2);
  ControlCommand cmd;
  cmd.collective_n = std::max(0.0, force_world.dot(b3));

  const Eigen::Vector3d b3d = force_world.normalized();
  if (ref.yaw_rad != heading_yaw_rad_) {
    heading_yaw_rad_ = ref.yaw_rad;
    heading_world_ = {std::cos(ref.yaw_rad), std::sin(ref.yaw_rad), 0.0};
  }
  const Eigen::Vector3d& b1c = heading_world_;
  const Eigen::Vector3d b2d = b3d.cross(b1c).normalized();  // b3d is within max_tilt < 90 deg
  const Eigen::Vector3d b1d = b2d.cross(b3d);
  Eigen::Matrix3d R_d;
  R_d.col(0) = b1d;
  R_d.col(1) = b2d;
  R_d.col(2) = b3d;

  const Eigen::Vector3d e_R =
      0.5 * vee(R_d.transpose() * R_world_body - R_world_body.transpose() * R_d);
  const Eigen::Vector3d& e_w = omega_body_radps;  // desired body rate taken as zero
  const Eigen::Vector3d j_w = inertia_.cwiseProduct(omega_body_radps);
  cmd.torque_body_nm = inertia_.cwiseProduct(-gains_.attitude_1ps2 * e_R - gains_.rate_1ps * e_w) +
                       omega_body_radps.cross(j_w);
  return cmd;
}

}  // namespace skyrelay::physics
