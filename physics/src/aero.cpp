#include "skyrelay/physics/aero.hpp"

#include <algorithm>
#include <cmath>

#include "skyrelay/common/units.hpp"

namespace skyrelay::physics {

Eigen::Vector3d body_drag_n(const Eigen::Vector3d& v_rel_mps, double air_density_kgpm3,
                            double drag_coefficient, double area_m2) {
  return -0.5 * air_density_kgpm3 * drag_coefficient * area_m2 * v_rel_mps.norm() * v_rel_mps;
}

Eigen::Vector3d rotor_drag_body_n(const Eigen::Vector3d& v_rel_body_mps, double total_thrust_n,
                                  double rotor_drag_coefficient_spm) {
  return {-rotor_drag_coefficient_spm * total_thrust_n * v_rel_body_mps.x(),
          -rotor_drag_coefficient_spm * total_thrust_n * v_rel_body_mps.y(), 0.0};
}

MomentumInflow momentum_inflow(double thrust_n, double disc_area_m2, double air_density_kgpm3,
                               double axial_speed_mps, double edgewise_speed_mps) {
  MomentumInflow out;
  if (!(thrust_n > 0.0)) return out;
  const double vh = std::sqrt(thrust_n / (2.0 * air_density_kgpm3 * disc_area_m2));
  const double vh4 = vh * vh * vh * vh;
  const double vx2 = edgewise_speed_mps * edgewise_speed_mps;
  const double vc = axial_speed_mps;
  auto f = [&](double v) {
    const double u = vc + v;
    return v * v * (vx2 + u * u) - vh4;
  };
  auto df = [&](double v) {
    const double u = vc + v;
    return 2.0 * v * (vx2 + u * u) + 2.0 * v * v * u;
  };
  // Bracket [lo, hi] with f(lo) < 0 <= f(hi); Newton from hi, bisection if a step leaves it.
  double lo = 0.0, hi = vh + std::max(0.0, -vc);
  double v = hi;
  for (int it = 0; it < 60; ++it) {
    const double fv = f(v);
    if (fv > 0.0)
      hi = v;
    else
      lo = v;
    const double d = df(v);
    double next = (d > 0.0) ? v - fv / d : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - v) <= 1e-12 * vh) {
      v = next;
      break;
    }
    v = next;
  }
  out.hover_induced_mps = vh;
  out.induced_mps = v;
  out.ideal_power_w = thrust_n * (vc + v);
  out.ideal_hover_power_w = thrust_n * vh;
  return out;
}

Eigen::Vector3d WindModel::mean_world_mps() const {
  return {mean_speed_mps * std::cos(direction_rad), mean_speed_mps * std::sin(direction_rad), 0.0};
}

namespace {
constexpr double kFtPerM = 1.0 / 0.3048;
double altitude_ft(double altitude_m) {
  return std::clamp(altitude_m * kFtPerM, 10.0, 1000.0);
}
}  // namespace

Eigen::Vector3d DrydenTurbulence::sigma_mps(double w20_mps, double altitude_m) {
  const double h = altitude_ft(altitude_m);
  const double sigma_w = 0.1 * w20_mps;
  const double sigma_uv = sigma_w / std::pow(0.177 + 0.000823 * h, 0.4);
  return {sigma_uv, sigma_uv, sigma_w};
}

Eigen::Vector3d DrydenTurbulence::length_scale_m(double altitude_m) {
  const double h = altitude_ft(altitude_m);
  const double l_uv = h / std::pow(0.177 + 0.000823 * h, 1.2);
  return Eigen::Vector3d(l_uv, l_uv, h) / kFtPerM;
}

DrydenTurbulence::DrydenTurbulence(const WindModel& wind, std::uint64_t seed)
    : rng_(seed), w20_mps_(wind.turbulence_w20_mps) {
  const double dir = (wind.mean_speed_mps > 0.0) ? wind.direction_rad : 0.0;
  u_axis_ = {std::cos(dir), std::sin(dir), 0.0};
  v_axis_ = {-std::sin(dir), std::cos(dir), 0.0};
  // Stationary start: no transient while the filters fill.
  for (int i = 0; i < 3; ++i) normalized_[i] = gaussian();
}

double DrydenTurbulence::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = 1.0 - rng_.uniform();  // (0, 1]: log is finite
  const double u2 = rng_.uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return r * std::cos(2.0 * kPi * u2);
}

const Eigen::Vector3d& DrydenTurbulence::step(double dt_s, double altitude_m, double airspeed_mps) {
  const Eigen::Vector3d sigma = sigma_mps(w20_mps_, altitude_m);
  const Eigen::Vector3d length = length_scale_m(altitude_m);
  const double v = std::max(airspeed_mps, 0.0);
  for (int i = 0; i < 3; ++i) {
    const double a = std::exp(-v * dt_s / length[i]);
    // Draw even when a == 1 so that the random stream does not depend on the airspeed.
    const double n = gaussian();
    normalized_[i] = a * normalized_[i] + std::sqrt(std::max(0.0, 1.0 - a * a)) * n;
  }
  gust_world_mps_ = sigma.x() * normalized_.x() * u_axis_ + sigma.y() * normalized_.y() * v_axis_ +
                    Eigen::Vector3d(0.0, 0.0, sigma.z() * normalized_.z());
  return gust_world_mps_;
}

}  // namespace skyrelay::physics
