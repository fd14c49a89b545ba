// Drag, momentum-theory inflow and Dryden turbulence.

#include "skyrelay/physics/aero.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <unsupported/Eigen/FFT>
#include <vector>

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

TEST(Aero, DrydenIntensitiesAndScalesAreTheSpecsLowAltitudeTable) {
  // MIL-F-8785C / MIL-HDBK-1797 below 1000 ft: sigma_w = 0.1 W20, sigma_u / sigma_w =
  // 1 / (0.177 + 0.000823 h)^0.4, L_w = h, L_u = h / (0.177 + 0.000823 h)^1.2 (h in ft).
  // At 100 ft: 1.7158 and 505.2 ft; at 1000 ft the three are equal and L = 1000 ft.
  const double w20 = 7.7;  // 15 kt, the standard's light turbulence
  Vector3d sigma = sp::DrydenTurbulence::sigma_mps(w20, 30.48);
  Vector3d length = sp::DrydenTurbulence::length_scale_m(30.48);
  EXPECT_NEAR(sigma.z(), 0.77, 1e-12);
  EXPECT_NEAR(sigma.x() / sigma.z(), 1.71585, 1e-5);
  EXPECT_EQ(sigma.x(), sigma.y());
  EXPECT_NEAR(length.x(), 153.9756, 1e-3);
  EXPECT_NEAR(length.z(), 30.48, 1e-9);
  sigma = sp::DrydenTurbulence::sigma_mps(w20, 304.8);
  length = sp::DrydenTurbulence::length_scale_m(304.8);
  EXPECT_NEAR(sigma.x(), sigma.z(), 1e-12);
  EXPECT_NEAR(length.x(), 304.8, 1e-9);
  EXPECT_NEAR(length.z(), 304.8, 1e-9);
  // The floor of the advection speed: the gusts' own rms speed.
  EXPECT_NEAR(sp::DrydenTurbulence::advection_speed_mps(w20, 30.48, 0.0),
              sp::DrydenTurbulence::sigma_mps(w20, 30.48).norm(), 1e-12);
  EXPECT_NEAR(sp::DrydenTurbulence::advection_speed_mps(w20, 30.48, 20.0),
              std::hypot(20.0, sp::DrydenTurbulence::sigma_mps(w20, 30.48).norm()), 1e-12);
}

namespace {

// Welch estimate of the one-sided PSD per rad/s of x sampled at dt: Hann windows of m samples,
// half overlapping.
std::vector<double> welch_psd(const std::vector<double>& x, double dt, int m) {
  Eigen::FFT<double> fft;
  std::vector<double> w(m), seg(m), psd(m / 2 + 1, 0.0);
  double w2 = 0.0;
  for (int k = 0; k < m; ++k) {
    w[k] = 0.5 - 0.5 * std::cos(2.0 * 3.141592653589793 * k / m);
    w2 += w[k] * w[k];
  }
  std::vector<std::complex<double>> spec;
  int segments = 0;
  for (std::size_t start = 0; start + m <= x.size(); start += m / 2, ++segments) {
    double mean = 0.0;
    for (int k = 0; k < m; ++k) mean += x[start + k];
    mean /= m;
    for (int k = 0; k < m; ++k) seg[k] = w[k] * (x[start + k] - mean);
    fft.fwd(spec, seg);
    for (int j = 1; j < m / 2; ++j) psd[j] += 2.0 * dt * std::norm(spec[j]) / w2;
  }
  for (double& p : psd) p /= segments * 2.0 * 3.141592653589793;  // per Hz -> per rad/s
  return psd;
}

}  // namespace

TEST(Aero, DrydenGustSpectraMatchTheDrydenPsdsInStillAirAndInWind) {
  // Welch PSD of each gust component against the Dryden PSD at the advection speed, averaged
  // over bands of a fifth of a decade from 0.2 to 15 rad/s: within 10 % in every band (the
  // estimate's own scatter there is about 3 %). The sample standard deviations within 4 % of
  // the table's. Still air (hover: advected by the sweeping floor alone) and 10 m/s.
  const double h = 10.0, dt = 0.02;
  const int m = 8192, n = 1 << 21;
  for (double airspeed : {0.0, 10.0}) {
    SCOPED_TRACE(airspeed);
    sp::WindModel w;
    w.mean_speed_mps = airspeed;
    w.direction_rad = 0.7;
    w.turbulence = true;
    sp::DrydenTurbulence turb(w, 11);
    const double dir = airspeed > 0.0 ? 0.7 : 0.0;  // u along the mean wind, else along +x
    const Vector3d u_axis(std::cos(dir), std::sin(dir), 0.0);
    const Vector3d v_axis(-std::sin(dir), std::cos(dir), 0.0);
    std::vector<std::vector<double>> c(3, std::vector<double>(n));
    for (int i = 0; i < n; ++i) {
      const Vector3d g = turb.step(dt, h, airspeed);
      c[0][i] = g.dot(u_axis);
      c[1][i] = g.dot(v_axis);
      c[2][i] = g.z();
    }
    const Vector3d sigma = sp::DrydenTurbulence::sigma_mps(w.turbulence_w20_mps, h);
    const Vector3d length = sp::DrydenTurbulence::length_scale_m(h);
    const double speed =
        sp::DrydenTurbulence::advection_speed_mps(w.turbulence_w20_mps, h, airspeed);
    const double d_omega = 2.0 * 3.141592653589793 / (m * dt);
    for (int k = 0; k < 3; ++k) {
      SCOPED_TRACE(k);
      double sum2 = 0.0;
      for (double x : c[k]) sum2 += x * x;
      EXPECT_NEAR(std::sqrt(sum2 / n) / sigma[k], 1.0, 0.05);
      const std::vector<double> psd = welch_psd(c[k], dt, m);
      for (double lo = 0.2; lo < 15.0; lo *= std::pow(10.0, 0.2)) {
        const double hi = lo * std::pow(10.0, 0.2);
        double est = 0.0, model = 0.0;
        for (int j = static_cast<int>(std::ceil(lo / d_omega)); j * d_omega < hi; ++j) {
          est += psd[j];
          model += sp::DrydenTurbulence::psd(k, j * d_omega, sigma[k], length[k], speed);
        }
        EXPECT_NEAR(est / model, 1.0, 0.10) << "band " << lo << "-" << hi << " rad/s";
      }
    }
  }
}

TEST(Aero, DrydenPsdsIntegrateToTheVariance) {
  // int_0^inf Phi d omega = sigma^2 for each form (trapezoids on a log grid).
  for (int k = 0; k < 3; ++k) {
    double sum = 0.0, last_w = 0.0, last_p = sp::DrydenTurbulence::psd(k, 0.0, 1.3, 50.0, 4.0);
    for (double om = 1e-6; om < 1e6; om *= 1.001) {
      const double p = sp::DrydenTurbulence::psd(k, om, 1.3, 50.0, 4.0);
      sum += 0.5 * (p + last_p) * (om - last_w);
      last_w = om;
      last_p = p;
    }
    EXPECT_NEAR(sum / (1.3 * 1.3), 1.0, 2e-3) << k;
  }
}
