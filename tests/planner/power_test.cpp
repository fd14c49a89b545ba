#include "skyrelay/planner/power.hpp"

#include <gtest/gtest.h>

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
