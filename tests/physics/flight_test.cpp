// Closed-loop flights of the Bullet quadrotor: hover balance, power and energy, drag in cruise,
// tracking, saturation, battery depletion and determinism. Flights are short (<= 60 s simulated)
// to keep the suite fast under ASan.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "skyrelay/physics/motor.hpp"
#include "skyrelay/physics/rigid_body.hpp"
#include "skyrelay/physics/simulator.hpp"

namespace sp = skyrelay::physics;
using Eigen::Vector3d;

namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kG = 9.8;

// The paper's UAV-mounted FDR: U_w = 3.25 kg plus 12 antennas of 8 g, AT4130 motors, the relay's
// consumption P_u (1 + alpha) + A_n P_R^C with P_u = 0 dBm.
sp::VehicleModel fdr_vehicle() {
  sp::VehicleModel m;
  m.frame_mass_kg = 3.25;
  m.payload_mass_kg = 12 * 8e-3;
  m.motor = sp::load_motor_curve_by_name("AT4130_KV230");
  m.payload_power_w = 1e-3 * (1.0 + 1.875) + 12 * 1.5;
  m.navigation_power_w = 0.5;
  return m;
}

sp::WindModel calm() {
  return {};
}

sp::WindModel light_air() {  // Table I: v_a = 2.5 m/s
  sp::WindModel w;
  w.mean_speed_mps = 2.5;
  w.direction_rad = 0.3;
  return w;
}

// Out along +x at `speed` for `slots` slots, then back: a closed loop.
std::vector<Vector3d> out_and_back(double speed, int slots) {
  std::vector<Vector3d> q;
  for (int n = 0; n <= slots; ++n) q.emplace_back(speed * n, 0.0, 100.0);
  for (int n = slots - 1; n >= 0; --n) q.emplace_back(speed * n, 0.0, 100.0);
  return q;
}

// Circle through `slots` waypoints (the closing one is appended by Reference).
std::vector<Vector3d> circle(double radius, int slots) {
  std::vector<Vector3d> q;
  for (int n = 0; n < slots; ++n) {
    const double th = 2.0 * kPi * n / slots;
    q.emplace_back(radius * std::cos(th), radius * std::sin(th), 100.0);
  }
  return q;
}

// Flies the whole reference plus `extra_s`; returns the RMS of |p - p_ref| over every step.
double fly_and_rms(sp::Simulator& sim, double extra_s = 1.0) {
  const double end = sim.reference().duration_s() + extra_s;
  double sum2 = 0.0;
  long n = 0;
  while (sim.state().t_s < end && !sim.state().battery_depleted) {
    sim.step();
    sum2 += (sim.state().p_world_m - sim.state().p_ref_world_m).squaredNorm();
    ++n;
  }
  return std::sqrt(sum2 / static_cast<double>(n));
}

double total_thrust(const sp::VehicleState& s) {
  return s.motor_thrust_n[0] + s.motor_thrust_n[1] + s.motor_thrust_n[2] + s.motor_thrust_n[3];
}

}  // namespace

TEST(Flight, HoverThrustEqualsWeight) {
  const auto model = fdr_vehicle();
  sp::Simulator sim(model, {}, light_air(), sp::Reference::hover(Vector3d(0, 0, 100), 30.0), 1);
  sim.run_until(20.0);
  const double weight = model.mass_kg() * kG;
  EXPECT_NEAR(total_thrust(sim.state()) / weight, 1.0, 1e-3);
  EXPECT_NEAR((sim.state().p_world_m - Vector3d(0, 0, 100)).norm(), 0.0, 0.05);
}

TEST(Flight, HoverPowerMatchesMotorCurve) {
  const auto model = fdr_vehicle();
  sp::Simulator sim(model, {}, light_air(), sp::Reference::hover(Vector3d(0, 0, 100), 30.0), 1);
  sim.run_until(20.0);
  const double per_motor = model.motor.power_w(model.mass_kg() * kG / 4.0);
  double motors = 0.0;
  for (double p : sim.state().motor_power_w) {
    EXPECT_NEAR(p / per_motor, 1.0, 1e-3);
    motors += p;
  }
  EXPECT_NEAR(motors / (4.0 * per_motor), 1.0, 1e-3);
  EXPECT_NEAR(sim.state().power_w - model.payload_power_w - model.navigation_power_w, motors, 1e-9);
}

TEST(Flight, HoverEnergyIsPowerTimesTime) {
  const auto model = fdr_vehicle();
  sp::Simulator sim(model, {}, calm(), sp::Reference::hover(Vector3d(0, 0, 100), 30.0), 1);
  const double p0 = sim.state().power_w;
  sim.run_until(20.0);
  EXPECT_NEAR(sim.state().t_s, 20.0, 1e-9);
  EXPECT_NEAR(sim.state().energy_j / (p0 * 20.0), 1.0, 1e-6);
  EXPECT_NEAR(sim.state().motor_energy_j,
              sim.state().energy_j - 20.0 * (model.payload_power_w + model.navigation_power_w),
              1e-6 * sim.state().energy_j);
  EXPECT_NEAR(sim.state().state_of_charge, 1.0 - sim.state().energy_j / model.battery_energy_j,
              1e-12);
}

TEST(Flight, KnownDragForceAtKnownAirspeed) {
  // Steady level cruise in calm air: thrust balances weight and drag, so the body is pitched
  // forward by tan(theta) = F_drag / (m g). C_d = 1 (not the paper's 0.005) so that the angle is
  // large enough to measure well.
  auto model = fdr_vehicle();
  model.drag_coefficient = 1.0;
  const double speed = 10.0;
  sp::Simulator sim(model, {}, calm(), sp::Reference(out_and_back(speed, 25), 1.0, 5.0), 1);
  // Mid-cruise on the way out, well after the start-up transient.
  sim.run_until(sim.reference().waypoint_times_s()[18]);
  const auto& s = sim.state();
  ASSERT_NEAR(s.v_world_mps.x(), speed, 0.05);
  const double drag = 0.5 * 1.225 * 1.0 * 0.25 * s.v_world_mps.squaredNorm();
  const Vector3d b3 = s.q_world_body * Vector3d::UnitZ();
  EXPECT_NEAR((b3.x() / b3.z()) / (drag / (model.mass_kg() * kG)), 1.0, 0.01);
  EXPECT_NEAR(total_thrust(s) / std::hypot(drag, model.mass_kg() * kG), 1.0, 0.01);
}

TEST(Flight, StraightCruiseTracksWithinHalfMetre) {
  sp::Simulator sim(fdr_vehicle(), {}, calm(), sp::Reference(out_and_back(10.0, 20), 1.0, 5.0), 1);
  EXPECT_LT(fly_and_rms(sim), 0.5);
  EXPECT_NEAR((sim.state().p_world_m - Vector3d(0, 0, 100)).norm(), 0.0, 0.5);  // back home
}

TEST(Flight, CircleTracksWithinHalfMetre) {
  // R = 50 m in 32 slots: 9.8 m/s, centripetal 1.9 m/s^2.
  sp::Simulator sim(fdr_vehicle(), {}, calm(), sp::Reference(circle(50.0, 32), 1.0, 5.0), 1);
  EXPECT_LT(fly_and_rms(sim), 0.5);
}

TEST(Flight, ThrustSaturatesAtMaxPerMotor) {
  // 20 kg against T_max = 17 kg-force: every motor pinned at T_max / 4, the vehicle sinks at
  // (T_max - m g) / m, and stays level (attitude keeps priority in the mixer).
  auto model = fdr_vehicle();
  model.frame_mass_kg = 20.0;
  model.payload_mass_kg = 0.0;
  sp::Simulator sim(model, {}, calm(), sp::Reference::hover(Vector3d(0, 0, 100), 10.0), 1);
  sim.run_until(1.0);
  const double max_n = model.max_thrust_n / 4.0;
  const Vector3d v1 = sim.state().v_world_mps;
  sim.run_until(2.0);
  for (double t : sim.state().motor_thrust_n) {
    EXPECT_LE(t, max_n);
    EXPECT_NEAR(t, max_n, 1e-9);
  }
  const double expected_az = (model.max_thrust_n - model.mass_kg() * kG) / model.mass_kg();
  const double az = (sim.state().v_world_mps.z() - v1.z()) / 1.0;
  EXPECT_NEAR(az / expected_az, 1.0, 0.01);
  EXPECT_NEAR((sim.state().q_world_body * Vector3d::UnitZ()).z(), 1.0, 1e-9);
}

TEST(Flight, BatteryDepletionInTheAirStopsTheMotorsAndTheVehicleFalls) {
  auto model = fdr_vehicle();
  model.battery_energy_j = 2000.0;
  model.failsafe.action = sp::BatteryFailsafe::none;
  sp::Simulator sim(model, {}, calm(), sp::Reference::hover(Vector3d(0, 0, 100), 30.0), 1);
  const double power = sim.state().power_w;  // trimmed hover: constant
  while (!sim.state().battery_depleted && sim.state().t_s < 10.0) sim.step();
  const sp::VehicleState at_cutoff = sim.state();
  ASSERT_TRUE(at_cutoff.battery_depleted);
  EXPECT_NEAR(at_cutoff.depletion_time_s / (model.battery_energy_j / power), 1.0, 1e-6);
  EXPECT_LT(at_cutoff.t_s - at_cutoff.depletion_time_s, model.physics_step_s + 1e-12);
  EXPECT_EQ(at_cutoff.state_of_charge, 0.0);
  EXPECT_TRUE(at_cutoff.motors_off);
  EXPECT_EQ(at_cutoff.outcome, sp::FlightOutcome::flying);  // still in the air
  sim.run_until(30.0);
  const sp::VehicleState& s = sim.state();
  // Free fall from 100 m (drag slows it a little): about sqrt(2 h / g) = 4.5 s.
  EXPECT_EQ(s.outcome, sp::FlightOutcome::crashed);
  EXPECT_EQ(s.crash_cause, sp::CrashCause::battery);
  EXPECT_GT(s.t_s - at_cutoff.t_s, std::sqrt(2.0 * 99.9 / kG) - 0.01);
  EXPECT_LT(s.t_s - at_cutoff.t_s, 6.0);
  EXPECT_EQ(s.energy_j, at_cutoff.energy_j);  // nothing drawn from a cut-off pack
  for (int i = 0; i < 100; ++i) sim.step();
  EXPECT_EQ(sim.state().t_s, s.t_s);
}

TEST(Flight, SameSeedSameBits) {
  sp::WindModel gusty;
  gusty.mean_speed_mps = 5.0;
  gusty.direction_rad = 1.0;
  gusty.turbulence = true;
  const auto model = fdr_vehicle();
  auto make = [&](std::uint64_t seed) {
    return sp::Simulator(model, {}, gusty, sp::Reference(circle(30.0, 20), 1.0, 5.0), seed);
  };
  sp::Simulator a = make(99), b = make(99), c = make(100);
  auto same = [](const sp::VehicleState& x, const sp::VehicleState& y) {
    return std::memcmp(x.p_world_m.data(), y.p_world_m.data(), sizeof(double) * 3) == 0 &&
           std::memcmp(x.v_world_mps.data(), y.v_world_mps.data(), sizeof(double) * 3) == 0 &&
           std::memcmp(x.q_world_body.coeffs().data(), y.q_world_body.coeffs().data(),
                       sizeof(double) * 4) == 0 &&
           std::memcmp(x.omega_body_radps.data(), y.omega_body_radps.data(), sizeof(double) * 3) ==
               0 &&
           std::memcmp(x.motor_thrust_n.data(), y.motor_thrust_n.data(), sizeof(double) * 4) == 0 &&
           std::memcmp(&x.energy_j, &y.energy_j, sizeof(double)) == 0 &&
           std::memcmp(x.wind_world_mps.data(), y.wind_world_mps.data(), sizeof(double) * 3) == 0;
  };
  for (int i = 0; i < 8000; ++i) {
    a.step();
    b.step();
    c.step();
    ASSERT_TRUE(same(a.state(), b.state())) << "step " << i;
  }
  EXPECT_FALSE(same(a.state(), c.state()));  // the seed does reach the gusts
  EXPECT_GT((a.state().wind_world_mps - gusty.mean_world_mps()).norm(), 0.0);
}

TEST(Flight, TurbulentHoverStaysWithinAMetre) {
  sp::WindModel gusty = light_air();
  gusty.turbulence = true;
  auto model = fdr_vehicle();
  model.drag_coefficient = 1.0;  // let the gusts push
  sp::Simulator sim(model, {}, gusty, sp::Reference::hover(Vector3d(0, 0, 100), 30.0), 5);
  double worst = 0.0;
  while (sim.state().t_s < 20.0) {
    sim.step();
    worst = std::max(worst, (sim.state().p_world_m - Vector3d(0, 0, 100)).norm());
  }
  EXPECT_LT(worst, 1.0);
  EXPECT_GT(worst, 1e-3);  // the gusts did move it
}

TEST(Flight, TurbulenceInStillAirMovesAHoveringVehicle) {
  // No mean wind: the gusts are advected by their own rms speed, so the tilt the controller
  // answers them with keeps changing (before, a frozen gust held one tilt to 0.001 deg).
  sp::WindModel still;
  still.turbulence = true;
  auto model = fdr_vehicle();
  model.drag_coefficient = 1.0;  // let the gusts push
  sp::Simulator sim(model, {}, still, sp::Reference::hover(Vector3d(0, 0, 100), 40.0), 5);
  double lo = 1e9, hi = -1e9, worst = 0.0;
  while (sim.state().t_s < 30.0) {
    sim.step();
    const double tilt_deg =
        std::acos(std::clamp((sim.state().q_world_body * Vector3d::UnitZ()).z(), -1.0, 1.0)) *
        180.0 / 3.141592653589793;
    if (sim.state().t_s > 5.0) {
      lo = std::min(lo, tilt_deg);
      hi = std::max(hi, tilt_deg);
    }
    worst = std::max(worst, (sim.state().p_world_m - Vector3d(0, 0, 100)).norm());
  }
  EXPECT_GT(hi - lo, 0.1);  // degrees of tilt over 25 s
  EXPECT_GT(worst, 0.01);   // metres
  EXPECT_LT(worst, 2.0);
}

TEST(Flight, InflowModelLowersCruisePowerOnly) {
  // With the inflow model the motor power at the same thrust falls with airspeed; in hover it
  // is the motor curve, exactly as with the model off.
  auto model = fdr_vehicle();
  const double t_hover = model.mass_kg() * kG / 4.0;
  const sp::Simulator off(model, {}, calm(), sp::Reference::hover(Vector3d(0, 0, 100), 1.0), 1);
  model.inflow_model = true;
  const sp::Simulator on(model, {}, calm(), sp::Reference::hover(Vector3d(0, 0, 100), 1.0), 1);
  EXPECT_NEAR(on.motor_power_w(t_hover, Vector3d::Zero()), model.motor.power_w(t_hover), 1e-9);
  double last = on.motor_power_w(t_hover, Vector3d::Zero());
  for (double v = 2.0; v <= 16.0; v += 2.0) {
    const Vector3d v_rel(-v, 0.0, 0.0);
    EXPECT_EQ(off.motor_power_w(t_hover, v_rel), model.motor.power_w(t_hover));
    const double p = on.motor_power_w(t_hover, v_rel);
    EXPECT_LT(p, last) << v;
    last = p;
  }
}

TEST(RigidBody, TorqueFreeBodyConservesAngularMomentum) {
  const Vector3d inertia(0.05, 0.1, 0.2);
  sp::RigidBody body(1.0, inertia, Vector3d(0.25, 0.25, 0.075), kG, Vector3d(0, 0, 100));
  body.set_velocity(Vector3d::Zero(), Vector3d(1.0, 0.1, 2.0));
  auto momentum = [&] {
    return Vector3d(body.R_world_body() * inertia.cwiseProduct(body.omega_body_radps()));
  };
  const Vector3d l0 = momentum();
  const Vector3d w0 = body.omega_body_radps();
  for (int i = 0; i < 5000; ++i) body.step(1e-3, Vector3d::Zero(), Vector3d::Zero());
  EXPECT_LT((momentum() - l0).norm() / l0.norm(), 1e-2);
  EXPECT_GT((body.omega_body_radps() - w0).norm(), 0.1);  // it precesses: gyroscopic term is on
  // Free fall under semi-implicit Euler: z_n = z_0 - g dt^2 n (n + 1) / 2.
  EXPECT_NEAR(body.p_world_m().z(), 100.0 - kG * 1e-6 * 5000.0 * 5001.0 / 2.0, 1e-9);
}
