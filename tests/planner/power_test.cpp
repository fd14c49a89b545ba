#include "skyrelay/planner/power.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace skyrelay::planner {
namespace {

// Table I: RIS with M elements on the MN505-s motors.
PowerParams ris_params(int elements) {
  PowerParams p;
  p.motor = motor_mn505s_kv320();
  p.payload_weight_kg = elements * 3.43e-3;
  p.payload_fixed_power_w = elements * 2e-6 + 0.05;
  return p;
}

// Table I: FDR with A_n antennas on the AT4130 motors.
PowerParams fdr_params(int antennas) {
  PowerParams p;
  p.motor = motor_at4130_kv230();
  p.payload_weight_kg = antennas * 8e-3;
  p.payload_fixed_power_w = antennas * 1.5;
  p.relay_power_factor = 1.0 + 1.875;
  return p;
}

TEST(Power, DragWeightMatchesEquation19) {
  const PowerParams p;
  // rho v_a^2 C_d A / (2 g) = 1.225 * 6.25 * 0.005 * 0.25 / 19.6
  EXPECT_NEAR(drag_weight_kg(p), 4.8828125e-4, 1e-12);
}

TEST(Power, RisHoverMatchesTableOneSanityValue) {
  // The sanity value: RIS M = 1400 hovering draws 930.74 W, N = 174 slots.
  const PowerParams p = ris_params(1400);
  EXPECT_NEAR(slot_power_w(p, 0.0, 0.0), 930.74, 0.01);
  EXPECT_EQ(max_slots(p, 0.0), 174);
}

TEST(Power, FdrHoverMatchesTableOneSanityValue) {
  // FDR A_n = 12 hovering: 725.65 W plus (1 + alpha) P_u, N = 223.
  const PowerParams p = fdr_params(12);
  EXPECT_NEAR(slot_power_w(p, 0.0, 0.0), 725.65, 0.01);
  EXPECT_NEAR(slot_power_w(p, 0.0, 1e-3) - slot_power_w(p, 0.0, 0.0), 2.875e-3, 1e-12);
  EXPECT_EQ(max_slots(p, 1e-3), 223);
}

TEST(Power, SpeedWeightReachesSpareThrustAtMaxSpeed) {
  const PowerParams p = ris_params(1000);
  EXPECT_DOUBLE_EQ(speed_weight_kg(p, 0.0), 0.0);
  EXPECT_NEAR(total_weight_kg(p, p.max_speed_mps), p.max_thrust_kg, 1e-12);
  EXPECT_NEAR(speed_weight_kg(p, p.max_speed_mps / 2), speed_weight_kg(p, p.max_speed_mps) / 2,
              1e-12);
}

TEST(Power, MinSlotsBelowMaxSlots) {
  for (const PowerParams& p : {ris_params(1400), fdr_params(12)}) {
    EXPECT_LT(min_slots(p, 1e-3), max_slots(p, 0.0));
    EXPECT_GT(min_slots(p, 1e-3), 0);
  }
}

TEST(Power, SlotsForPowerIsFloorOfBatteryOverEnergyPerSlot) {
  PowerParams p;
  p.battery_j = 1000.0;
  p.slot_s = 2.0;
  EXPECT_EQ(slots_for_power(p, 100.0), 5);
  EXPECT_EQ(slots_for_power(p, 99.0), 5);
  EXPECT_EQ(slots_for_power(p, 2000.0), 0);
}

TEST(Power, SlotSpeedsCloseTheLoop) {
  const std::vector<Eigen::Vector3d> q{{0, 0, 100}, {3, 4, 100}, {3, 4, 100}, {0, 0, 100}};
  const std::vector<double> v = slot_speeds_mps(q, 0.5);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_DOUBLE_EQ(v[0], 0.0);  // q[N] == q[1]: take-off slot
  EXPECT_DOUBLE_EQ(v[1], 10.0);
  EXPECT_DOUBLE_EQ(v[2], 0.0);
  EXPECT_DOUBLE_EQ(v[3], 10.0);
}

TEST(Power, PowerGrowsWithSpeed) {
  const PowerParams p = fdr_params(12);
  double last = slot_power_w(p, 0.0, 0.0);
  for (double v = 1.0; v <= p.max_speed_mps; v += 1.0) {
    const double now = slot_power_w(p, v, 0.0);
    EXPECT_GT(now, last) << v;
    last = now;
  }
}

}  // namespace
}  // namespace skyrelay::planner

namespace skyrelay::planner {
namespace {

TEST(KinematicPower, HoverInWindIsPaperHoverWithDragSideways) {
  // At rest in the mean wind the thrust balances weight and a horizontal wind drag:
  // |(F_d, m g)| = m g + O(F_d^2). The paper adds the drag weight D_w to the weight
  // instead, so the kinematic hover lies between P_th(W - D_w) and P_th(W) and within
  // 1e-4 of the paper's hover power.
  PowerParams p;
  p.motor = motor_at4130_kv230();
  p.payload_weight_kg = 0.096;
  const std::vector<Eigen::Vector3d> q(5, Eigen::Vector3d(0, 0, 100));
  const std::vector<double> kin = slot_thrust_powers_w(p, PowerModelKind::kinematic, q);
  PowerParams no_drag = p;
  no_drag.wind_speed_mps = 0.0;
  for (double w : kin) {
    EXPECT_LT(w, thrust_power_w(p, 0.0));
    EXPECT_GT(w, thrust_power_w(no_drag, 0.0) - 1e-9);
    EXPECT_NEAR(w / thrust_power_w(p, 0.0), 1.0, 1e-4);
  }
}

TEST(KinematicPower, ConstantSpeedCostsOnlyWeightAndDrag) {
  PowerParams p;
  p.motor = motor_mn505s_kv320();
  p.wind_speed_mps = 0.0;
  const double v = 10.0;
  const double m = p.frame_weight_kg + p.payload_weight_kg;
  const double drag_n = 0.5 * p.air_density_kgpm3 * p.drag_coefficient * p.frame_area_m2 * v * v;
  EXPECT_NEAR(kinematic_weight_kg(p, Eigen::Vector3d::Zero(), {v, 0, 0}),
              std::hypot(m * p.gravity_mps2, drag_n) / p.gravity_mps2, 1e-12);
  // The paper's speed term charges far more at the same speed (MODEL_NOTES: S_w).
  EXPECT_GT(total_weight_kg(p, v),
            kinematic_weight_kg(p, Eigen::Vector3d::Zero(), {v, 0, 0}) + 1.0);
}

TEST(KinematicPower, AccelerationAddsThrust) {
  PowerParams p;
  p.wind_speed_mps = 0.0;
  const double m = p.frame_weight_kg + p.payload_weight_kg;
  // Climbing acceleration of g doubles the thrust.
  EXPECT_NEAR(kinematic_weight_kg(p, {0, 0, p.gravity_mps2}, Eigen::Vector3d::Zero()), 2 * m,
              1e-12);
  // Square loop: corners accelerate, so slots there cost more than straight slots.
  std::vector<Eigen::Vector3d> q;
  for (int i = 0; i < 4; ++i) q.emplace_back(10.0 * i, 0, 100);
  for (int i = 0; i < 4; ++i) q.emplace_back(40.0, 10.0 * i, 100);
  for (int i = 0; i < 4; ++i) q.emplace_back(40.0 - 10.0 * i, 40, 100);
  for (int i = 0; i < 4; ++i) q.emplace_back(0, 40.0 - 10.0 * i, 100);
  p.motor = motor_mn505s_kv320();
  const std::vector<double> w = slot_thrust_powers_w(p, PowerModelKind::kinematic, q);
  EXPECT_GT(w[4], w[2]);  // turning at (40, 0)
}

}  // namespace
}  // namespace skyrelay::planner

namespace skyrelay::planner {
namespace {

// Minimiser of f on [a, b] by golden section (f unimodal there).
template <class F>
double golden_min(F f, double a, double b) {
  const double r = 0.6180339887498949;
  for (int i = 0; i < 200 && b - a > 1e-9; ++i) {
    const double c = b - r * (b - a), d = a + r * (b - a);
    if (f(c) < f(d)) {
      b = d;
    } else {
      a = c;
    }
  }
  return 0.5 * (a + b);
}

TEST(ZengPower, ReproducesTheHoverComponentsOfTheirTableOne) {
  const ZengParams z;  // Table I: W = 20 N, rho = 1.225, A = 0.503 m^2, U_tip = 120 m/s, ...
  EXPECT_NEAR(zeng_blade_profile_power_w(z), 79.86, 0.005);
  EXPECT_NEAR(zeng_induced_power_w(z), 88.63, 0.005);
  EXPECT_NEAR(zeng_hover_induced_velocity_mps(z), 4.03, 0.005);
  // In hover P(0) = P0 + P_i.
  EXPECT_NEAR(zeng_power_w(z, 0.0), 168.49, 0.01);
  EXPECT_DOUBLE_EQ(zeng_power_w(z, 0.0), zeng_blade_profile_power_w(z) + zeng_induced_power_w(z));
}

TEST(ZengPower, FollowsEquationTwelveAtCruiseSpeeds) {
  const ZengParams z;
  // Eq. (12) evaluated independently (Python) at Table I.
  EXPECT_NEAR(zeng_power_w(z, 5.0), 143.5946, 1e-4);
  EXPECT_NEAR(zeng_power_w(z, 10.0), 126.0169, 1e-4);
  EXPECT_NEAR(zeng_power_w(z, 15.0), 138.5348, 1e-4);
  EXPECT_NEAR(zeng_power_w(z, 20.0), 178.2894, 1e-4);
  EXPECT_NEAR(zeng_power_w(z, 30.0), 356.2797, 1e-4);
  // The cancellation-free induced term still matches the textbook form at high speed.
  const double v = 60.0, v0 = zeng_hover_induced_velocity_mps(z);
  const double x = v * v / (2.0 * v0 * v0);
  const double textbook = zeng_blade_profile_power_w(z) * (1.0 + 3.0 * v * v / (120.0 * 120.0)) +
                          zeng_induced_power_w(z) * std::sqrt(std::sqrt(1.0 + x * x) - x) +
                          0.5 * 0.6 * 1.225 * 0.05 * 0.503 * v * v * v;
  EXPECT_NEAR(zeng_power_w(z, v), textbook, 1e-9 * textbook);
}

TEST(ZengPower, HasTheirMaximumEnduranceAndMaximumRangeSpeeds) {
  const ZengParams z;
  auto p = [&](double v) { return zeng_power_w(z, v); };
  // Minimum power (maximum endurance): P falls from hover to V_me, then rises.
  const double v_me = golden_min(p, 0.0, 40.0);
  EXPECT_GT(v_me, 10.0);
  EXPECT_LT(v_me, 30.0);
  EXPECT_NEAR(v_me, 10.21, 0.01);
  EXPECT_NEAR(p(v_me), 125.99, 0.01);
  for (double v = 0.5; v < v_me - 0.5; v += 0.5) EXPECT_LT(p(v), p(v - 0.5)) << v;
  for (double v = v_me + 0.5; v < 40.0; v += 0.5) EXPECT_GT(p(v), p(v - 0.5)) << v;
  // Minimum energy per metre (maximum range): the tangent from the origin, P'(V) = P(V) / V.
  const double v_mr = golden_min([&](double v) { return p(v) / v; }, 1.0, 40.0);
  EXPECT_NEAR(v_mr, 18.29, 0.01);
  EXPECT_NEAR(p(v_mr) / v_mr, 8.828, 0.001);  // J/m
  EXPECT_NEAR(zeng_power_slope_w_per_mps(z, v_mr), p(v_mr) / v_mr, 1e-6);
  EXPECT_NEAR(zeng_power_slope_w_per_mps(z, v_me), 0.0, 1e-6);
}

TEST(ZengPower, SlopeMatchesFiniteDifferences) {
  for (const ZengParams& z :
       {ZengParams{}, ZengParams{32.79, 1.1, 0.3, 0.07, 150.0, 0.015, 0.15, 0.4}}) {
    EXPECT_DOUBLE_EQ(zeng_power_slope_w_per_mps(z, 0.0), 0.0);  // hover is a stationary point
    for (double v : {0.3, 2.0, 4.0, 7.5, 12.0, 18.0, 25.0, 40.0}) {
      const double h = 1e-5;
      const double fd = (zeng_power_w(z, v + h) - zeng_power_w(z, v - h)) / (2.0 * h);
      EXPECT_NEAR(zeng_power_slope_w_per_mps(z, v), fd, 1e-6 * std::max(1.0, std::abs(fd))) << v;
    }
  }
}

PowerParams zeng_fdr_params() {
  PowerParams p = fdr_params(12);
  p.model = PowerModelKind::zeng;
  p.zeng.weight_n = (p.frame_weight_kg + p.payload_weight_kg) * p.gravity_mps2;
  return p;
}

TEST(ZengPower, PricesSlotsWithEquationTwelvePlusThePayload) {
  const PowerParams p = zeng_fdr_params();
  for (double v : {0.0, 4.0, 13.0}) {
    EXPECT_DOUBLE_EQ(propulsion_power_w(p, PowerModelKind::zeng, v), zeng_power_w(p.zeng, v));
    // eq. (14): propulsion + A_n P_R^C + (1 + alpha) P_u + P_tr; no motor efficiency.
    EXPECT_DOUBLE_EQ(slot_power_w(p, v, 1e-3), zeng_power_w(p.zeng, v) + 18.0 + 2.875e-3);
  }
  const std::vector<Eigen::Vector3d> q{{0, 0, 100}, {5, 0, 100}, {5, 12, 100}, {0, 0, 100}};
  const std::vector<double> thrust = slot_thrust_powers_w(p, PowerModelKind::zeng, q);
  const std::vector<double> v = slot_speeds_mps(q, p.slot_s);
  ASSERT_EQ(thrust.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(thrust[i], zeng_power_w(p.zeng, v[i]));
  EXPECT_NEAR(thrust[2], zeng_power_w(p.zeng, 12.0), 1e-12);
}

TEST(ZengPower, SlotRangeUsesTheDearerOfHoverAndMaxSpeed) {
  PowerParams p = zeng_fdr_params();
  // Up to v_max = 17.2 m/s every speed costs less than hovering: N_min = N_max = hover.
  ASSERT_LT(slot_power_w(p, p.max_speed_mps, 0.0), slot_power_w(p, 0.0, 0.0));
  EXPECT_EQ(max_slots(p, 0.0), slots_for_power(p, slot_power_w(p, 0.0, 0.0)));
  EXPECT_EQ(min_slots(p, 0.0), max_slots(p, 0.0));
  // Faster than where P(V) climbs back to hover (about 24 m/s at 32.8 N): N_min < N_max.
  p.max_speed_mps = 30.0;
  EXPECT_EQ(min_slots(p, 0.0), slots_for_power(p, slot_power_w(p, 30.0, 0.0)));
  EXPECT_LT(min_slots(p, 0.0), max_slots(p, 0.0));
}

TEST(ThrustPowerFit, TableOneMotorsEvaluateEquationSeventeen) {
  const ThrustPowerFit ris = motor_mn505s_kv320(), fdr = motor_at4130_kv230();
  EXPECT_EQ(ris.name, "MN505S_KV320");
  EXPECT_EQ(fdr.name, "AT4130_KV230");
  EXPECT_DOUBLE_EQ(ris.power_w(2.0), 4.0 * 4.0 + 86.0 * 2.0 - 21.2);
  EXPECT_DOUBLE_EQ(fdr.power_w(3.0), 10.5 * 9.0 - 46.0 * 3.0 + 744.0);
  EXPECT_DOUBLE_EQ(fdr.power_slope_w_per_kg(3.0), 2.0 * 10.5 * 3.0 - 46.0);
  // The planner's eq. (17) is this fit at eq. (18)'s weight.
  const PowerParams p = fdr_params(12);
  EXPECT_EQ(thrust_power_w(p, 5.0), p.motor.power_w(total_weight_kg(p, 5.0)));
}

}  // namespace
}  // namespace skyrelay::planner

namespace skyrelay::planner {

TEST(SteadyPowerTable, InterpolatesTheGridExactlyAndIsC1WithExactDerivatives) {
  SteadyPowerTable t;
  t.speeds = 8;
  t.loads = 5;
  auto f = [](double v, double n) { return 200.0 + 10.0 * std::sin(0.7 * v) * n + 30.0 * n * n; };
  for (int i = 0; i < t.speeds; ++i)
    for (int j = 0; j < t.loads; ++j) t.power_w.push_back(f(i * 1.0, 0.5 + 0.125 * j));
  for (int i = 0; i < t.speeds; ++i)
    for (int j = 0; j < t.loads; ++j)
      EXPECT_NEAR(steady_power_w(t, i * 1.0, 0.5 + 0.125 * j), f(i * 1.0, 0.5 + 0.125 * j), 1e-9);
  using Dual = Eigen::AutoDiffScalar<Eigen::Vector2d>;
  const double h = 1e-6;
  // Inside cells, on cell edges (the slopes must agree from both sides) and beyond the grid.
  for (double v : {0.3, 1.0, 2.5, 3.0, 6.9, 7.0, 8.5}) {
    for (double n : {0.55, 0.625, 0.8, 1.0, 1.05, 1.2}) {
      const Dual p = steady_power_w(t, Dual(v, 2, 0), Dual(n, 2, 1));
      const double dv = (steady_power_w(t, v + h, n) - steady_power_w(t, v - h, n)) / (2 * h);
      const double dn = (steady_power_w(t, v, n + h) - steady_power_w(t, v, n - h)) / (2 * h);
      EXPECT_NEAR(p.derivatives()[0], dv, 1e-4 * std::max(1.0, std::abs(dv))) << v << " " << n;
      EXPECT_NEAR(p.derivatives()[1], dn, 1e-4 * std::max(1.0, std::abs(dn))) << v << " " << n;
    }
  }
}

TEST(PhysicsPower, PricesAirspeedAndTheLoadFactorOfTheSlot) {
  PowerParams p;
  p.model = PowerModelKind::physics;
  p.steady.speeds = 30;
  p.steady.loads = 13;
  for (int i = 0; i < p.steady.speeds; ++i)
    for (int j = 0; j < p.steady.loads; ++j)
      p.steady.power_w.push_back(100.0 * (0.5 + 0.125 * j) + 2.0 * i);  // 100 n + 2 V
  p.wind_speed_mps = 3.0;
  p.wind_direction_rad = 0.0;
  // Hovering in a 3 m/s wind: airspeed 3, n = 1.
  EXPECT_NEAR(
      physics_thrust_power_w(p, Eigen::Vector3d::Zero().eval(), Eigen::Vector3d::Zero().eval()),
      106.0, 1e-3);
  // Flying with the wind at its speed: still air (the airspeed is smoothed to 1 mm/s there).
  EXPECT_NEAR(
      physics_thrust_power_w(p, Eigen::Vector3d(3, 0, 0).eval(), Eigen::Vector3d::Zero().eval()),
      100.0, 3e-3);
  // Accelerating up at g / 4: n = 1.25.
  EXPECT_NEAR(physics_thrust_power_w(p, Eigen::Vector3d(3, 0, 0).eval(),
                                     Eigen::Vector3d(0, 0, 0.25 * p.gravity_mps2).eval()),
              125.0, 3e-3);
  // Speed only: the dearest heading (into the wind, airspeed 8 at 5 m/s).
  EXPECT_NEAR(propulsion_power_w(p, PowerModelKind::physics, 5.0), 116.0, 1e-3);
}

}  // namespace skyrelay::planner
