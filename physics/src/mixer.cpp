#include "skyrelay/physics/mixer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace skyrelay::physics {

namespace {
constexpr std::array<double, 4> kSx{+1, +1, -1, -1};    // sign of x_i
constexpr std::array<double, 4> kSy{+1, -1, -1, +1};    // sign of y_i
constexpr std::array<double, 4> kSpin{+1, -1, +1, -1};  // sign of the reaction torque
}  // namespace

Mixer::Mixer(double arm_length_m, double yaw_moment_coefficient_m, double max_thrust_per_motor_n)
    : d_m_(arm_length_m / std::sqrt(2.0)),
      k_m_(yaw_moment_coefficient_m),
      max_n_(max_thrust_per_motor_n) {
  if (!(arm_length_m > 0) || !(yaw_moment_coefficient_m > 0) || !(max_thrust_per_motor_n > 0)) {
    throw std::invalid_argument("Mixer: arm, yaw coefficient and max thrust must be > 0");
  }
}

std::array<double, 4> Mixer::mix(double collective_n, const Eigen::Vector3d& torque_body_nm) const {
  // Exact inverse of wrench(): T_i = F/4 + tx y_i/(4 d^2) - ty x_i/(4 d^2) + tz s_i/(4 k).
  std::array<double, 4> rp{}, yaw{};
  for (int i = 0; i < 4; ++i) {
    rp[i] = (torque_body_nm.x() * kSy[i] - torque_body_nm.y() * kSx[i]) / (4.0 * d_m_);
    yaw[i] = torque_body_nm.z() * kSpin[i] / (4.0 * k_m_);
  }
  // 1. Roll/pitch alone must fit the range [0, max].
  double lo = *std::min_element(rp.begin(), rp.end());
  double hi = *std::max_element(rp.begin(), rp.end());
  if (hi - lo > max_n_) {
    const double scale = max_n_ / (hi - lo);
    for (auto& v : rp) v *= scale;
    lo *= scale;
    hi *= scale;
  }
  // 2. Collective shifted into what roll/pitch leaves.
  const double base = std::clamp(collective_n / 4.0, -lo, max_n_ - hi);
  // 3. Yaw scaled so that no motor leaves the range.
  double s = 1.0;
  for (int i = 0; i < 4; ++i) {
    const double t = base + rp[i];
    if (yaw[i] > 0.0) s = std::min(s, (max_n_ - t) / yaw[i]);
    if (yaw[i] < 0.0) s = std::min(s, -t / yaw[i]);
  }
  s = std::max(s, 0.0);
  std::array<double, 4> out{};
  for (int i = 0; i < 4; ++i) out[i] = std::clamp(base + rp[i] + s * yaw[i], 0.0, max_n_);
  return out;
}

void Mixer::wrench(const std::array<double, 4>& thrust_n, double& collective_n,
                   Eigen::Vector3d& torque_body_nm) const {
  collective_n = 0.0;
  torque_body_nm.setZero();
  for (int i = 0; i < 4; ++i) {
    collective_n += thrust_n[i];
    torque_body_nm.x() += d_m_ * kSy[i] * thrust_n[i];
    torque_body_nm.y() -= d_m_ * kSx[i] * thrust_n[i];
    torque_body_nm.z() += k_m_ * kSpin[i] * thrust_n[i];
  }
}

Eigen::Vector3d Mixer::rotor_position_body_m(int i) const {
  if (i < 0 || i > 3) throw std::out_of_range("Mixer: rotor index must be 0..3");
  const auto k = static_cast<std::size_t>(i);
  return {d_m_ * kSx[k], d_m_ * kSy[k], 0.0};
}

}  // namespace skyrelay::physics
