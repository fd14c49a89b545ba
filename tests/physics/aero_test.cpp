// Drag, momentum-theory inflow and Dryden turbulence.

#include "skyrelay/physics/aero.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace sp = skyrelay::physics;
using Eigen::Vector3d;

TEST(Aero, KnownDragForceAtKnownAirspeed) {
  // 1/2 rho C_d A V^2 = 0.5 * 1.225 * 1.0 * 0.25 * 10^2 = 15.3125 N, against the airspeed.
  const Vector3d f = sp::body_drag_n(Vector3d(10.0, 0.0, 0.0), 1.225, 1.0, 0.25);
  EXPECT_NEAR(f.x(), -15.3125, 1e-12);
  EXPECT_EQ(f.y(), 0.0);
  EXPECT_EQ(f.z(), 0.0);
  // Quadratic in speed, along -v_rel in any direction; the paper's C_d = 0.005 at 2.5 m/s.
  const Vector3d v(3.0, -4.0, 0.0);  // 5 m/s
  const Vector3d g = sp::body_drag_n(v, 1.225, 1.0, 0.25);
  EXPECT_NEAR(g.norm(), 0.5 * 1.225 * 0.25 * 25.0, 1e-12);
  EXPECT_NEAR(g.normalized().dot(v.normalized()), -1.0, 1e-12);
  EXPECT_NEAR(sp::body_drag_n(Vector3d(2.5, 0, 0), 1.225, 0.005, 0.25).x(),
              -0.5 * 1.225 * 0.005 * 0.25 * 6.25, 1e-15);
}

TEST(Aero, InflowEqualsHoverValueAtZeroAirspeed) {
  const double thrust = 8.2, area = 3.141592653589793 * 0.19 * 0.19;
  const auto in = sp::momentum_inflow(thrust, area, 1.225, 0.0, 0.0);
  EXPECT_NEAR(in.hover_induced_mps, std::sqrt(thrust / (2.0 * 1.225 * area)), 1e-12);
  EXPECT_NEAR(in.induced_mps, in.hover_induced_mps, 1e-9);
  EXPECT_NEAR(in.ideal_power_w, in.ideal_hover_power_w, 1e-9);
}

TEST(Aero, InflowSolvesGlauertAndPowerPerThrustFallsWithAirspeed) {
  const double thrust = 8.2, area = 3.141592653589793 * 0.19 * 0.19;
  double last = 1e300;
  for (double v = 0.0; v <= 20.0; v += 1.0) {
    const auto in = sp::momentum_inflow(thrust, area, 1.225, 0.0, v);
    const double vh2 = in.hover_induced_mps * in.hover_induced_mps;
    EXPECT_NEAR(in.induced_mps, vh2 / std::hypot(v, in.induced_mps), 1e-9) << v;
    EXPECT_LT(in.ideal_power_w / thrust, last + 1e-12) << v;
    last = in.ideal_power_w / thrust;
  }
  // Fast forward flight: v_i -> v_h^2 / V.
  const auto fast = sp::momentum_inflow(thrust, area, 1.225, 0.0, 40.0);
  EXPECT_NEAR(fast.induced_mps * 40.0 / (fast.hover_induced_mps * fast.hover_induced_mps), 1.0,
              2e-3);
  // Climb costs more than hover.
  const auto climb = sp::momentum_inflow(thrust, area, 1.225, 2.0, 0.0);
  EXPECT_GT(climb.ideal_power_w, climb.ideal_hover_power_w);
}

TEST(Aero, MeanWindPointsWhereTheAirGoes) {
  sp::WindModel w;
  w.mean_speed_mps = 2.5;
  w.direction_rad = 3.141592653589793 / 2.0;
  EXPECT_NEAR((w.mean_world_mps() - Vector3d(0.0, 2.5, 0.0)).norm(), 0.0, 1e-12);
}

TEST(Aero, DrydenGustsHaveTheStandardsSigmaAndCorrelation) {
  sp::WindModel w;
  w.mean_speed_mps = 5.0;
  w.direction_rad = 0.7;
  w.turbulence = true;
  w.turbulence_w20_mps = 7.7;
  const double h = 100.0, airspeed = 10.0, dt = 1.0;
  const Vector3d sigma = sp::DrydenTurbulence::sigma_mps(w.turbulence_w20_mps, h);
  const Vector3d length = sp::DrydenTurbulence::length_scale_m(h);
  // MIL-F-8785C at 328 ft: sigma_w = 0.77, sigma_u = sigma_w / 0.447^0.4, L_w = h.
  EXPECT_NEAR(sigma.z(), 0.77, 1e-12);
  EXPECT_NEAR(length.z(), h, 1e-9);
  EXPECT_NEAR(sigma.x(), 0.77 / std::pow(0.177 + 0.000823 * h / 0.3048, 0.4), 1e-12);

  sp::DrydenTurbulence turb(w, 3);
  const Vector3d u_axis(std::cos(0.7), std::sin(0.7), 0.0);
  const Vector3d v_axis(-std::sin(0.7), std::cos(0.7), 0.0);
  const int n = 400000;
  Vector3d sum = Vector3d::Zero(), sum2 = Vector3d::Zero(), lag = Vector3d::Zero();
  Vector3d prev = Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Vector3d g = turb.step(dt, h, airspeed);
    const Vector3d c(g.dot(u_axis), g.dot(v_axis), g.z());
    sum += c;
    sum2 += c.cwiseProduct(c);
    if (i > 0) lag += c.cwiseProduct(prev);
    prev = c;
  }
  for (int k = 0; k < 3; ++k) {
    const double mean = sum[k] / n;
    const double var = sum2[k] / n - mean * mean;
    EXPECT_NEAR(std::sqrt(var) / sigma[k], 1.0, 0.06) << "axis " << k;
    // Lag-one correlation of a Gauss-Markov process: exp(-V dt / L).
    EXPECT_NEAR(lag[k] / (n - 1) / var, std::exp(-airspeed * dt / length[k]), 0.02) << "axis " << k;
  }
}
