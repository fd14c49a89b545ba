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
  // Stationary start: no transient while the filters fill (the states are independent with
  // unit variance in the stationary distribution).
  u_state_ = gaussian();
  v_state_ = {gaussian(), gaussian()};
  w_state_ = {gaussian(), gaussian()};
}

double DrydenTurbulence::advection_speed_mps(double w20_mps, double altitude_m,
                                             double airspeed_mps) {
  const double v = std::isfinite(airspeed_mps) ? std::max(airspeed_mps, 0.0) : 0.0;
  return std::sqrt(v * v + sigma_mps(w20_mps, altitude_m).squaredNorm());
}

double DrydenTurbulence::psd(int component, double omega, double sigma, double length,
                             double speed) {
  const double x = length * omega / speed;
  if (component == 0) return sigma * sigma * 2.0 * length / (kPi * speed) / (1.0 + x * x);
  return sigma * sigma * length / (kPi * speed) * (1.0 + 3.0 * x * x) /
         ((1.0 + x * x) * (1.0 + x * x));
}

namespace {

// The second-order Dryden filter (1 + sqrt(3) tau s) / (1 + tau s)^2 in states z = (z1, z2),
// each of unit stationary variance and uncorrelated (x1 = tau^2 z1 / 2, x2 = tau z2 / 2 of the
// controllable canonical form driven by white noise of intensity tau), output
// y = z1 / 2 + sqrt(3) z2 / 2 (unit variance). With s = dt / tau the transition is
// e^-s [[1 + s, s], [-s, 1 - s]] and the noise added over the step has covariance
// Q = 4 int_0^s e^(-2 x) [[x^2, x - x^2], [x - x^2, (1 - x)^2]] dx = I - Phi Phi^T.
struct SecondOrderStep {
  Eigen::Matrix2d phi;
  Eigen::Matrix2d chol;  // lower Cholesky factor of Q
};

// int_0^s x^k e^(-2 x) dx for k = 0, 1, 2: the series for small s (no cancellation), the
// closed form otherwise.
Eigen::Vector3d moments(double s) {
  if (s < 0.5) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    double c = 1.0;  // (-2)^j / j!
    double p = s;    // s^(j + 1)
    for (int j = 0; j < 30; ++j) {
      m += c * Eigen::Vector3d(p / (j + 1), p * s / (j + 2), p * s * s / (j + 3));
      c *= -2.0 / (j + 1);
      p *= s;
    }
    return m;
  }
  const double e = std::exp(-2.0 * s);
  return {(1.0 - e) / 2.0, (1.0 - e * (1.0 + 2.0 * s)) / 4.0,
          (1.0 - e * (1.0 + 2.0 * s + 2.0 * s * s)) / 4.0};
}

SecondOrderStep second_order_step(double s) {
  SecondOrderStep st;
  const double e = std::exp(-s);
  st.phi << e * (1.0 + s), e * s, -e * s, e * (1.0 - s);
  const Eigen::Vector3d m = moments(s);
  const double q11 = 4.0 * m[2], q12 = 4.0 * (m[1] - m[2]), q22 = 4.0 * (m[0] - 2.0 * m[1] + m[2]);
  const double l11 = std::sqrt(std::max(q11, 0.0));
  const double l21 = l11 > 0.0 ? q12 / l11 : 0.0;
  st.chol << l11, 0.0, l21, std::sqrt(std::max(q22 - l21 * l21, 0.0));
  return st;
}

}  // namespace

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
  const double v = advection_speed_mps(w20_mps_, altitude_m, airspeed_mps);
  const double dt = std::isfinite(dt_s) ? std::max(dt_s, 0.0) : 0.0;
  // Five draws every step, whatever the speed: the random stream does not depend on it.
  const double n_u = gaussian();
  const Eigen::Vector2d n_v(gaussian(), gaussian());
  const Eigen::Vector2d n_w(gaussian(), gaussian());
  const double a = std::exp(-v * dt / length.x());
  u_state_ = a * u_state_ + std::sqrt(std::max(0.0, 1.0 - a * a)) * n_u;
  const SecondOrderStep sv = second_order_step(v * dt / length.y());
  v_state_ = sv.phi * v_state_ + sv.chol * n_v;
  const SecondOrderStep sw = second_order_step(v * dt / length.z());
  w_state_ = sw.phi * w_state_ + sw.chol * n_w;
  const double half_sqrt3 = 0.5 * std::sqrt(3.0);
  const double y_v = 0.5 * v_state_.x() + half_sqrt3 * v_state_.y();
  const double y_w = 0.5 * w_state_.x() + half_sqrt3 * w_state_.y();
  gust_world_mps_ = sigma.x() * u_state_ * u_axis_ + sigma.y() * y_v * v_axis_ +
                    Eigen::Vector3d(0.0, 0.0, sigma.z() * y_w);
  return gust_world_mps_;
}

}  // namespace skyrelay::physics
