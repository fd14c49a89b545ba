// Closed-loop flights with the first-principles power source (BEMT rotors, brushless motors,
// battery circuit) and the ground: invariants that no construction can make true.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bemt_vehicle.hpp"
#include "skyrelay/physics/simulator.hpp"
#include "skyrelay/physics/vehicle_file.hpp"

namespace sp = skyrelay::physics;
using Eigen::Vector3d;

namespace {

constexpr double kG = 9.8;
constexpr double kRho = 1.225;

using sp::testing::bemt_vehicle;

sp::Simulator make_sim(const sp::VehicleModel& m, std::vector<Vector3d> q,
                       const sp::WindModel& wind = {}, double accel = 4.0) {
  const sp::ControllerGains g = sp::derive_gains(sp::hover_rotor_time_constant_s(m));
  return sp::Simulator(m, g, wind, sp::Reference(std::move(q), 1.0, accel), 7);
}

std::vector<Vector3d> hover_at(const Vector3d& p, int slots) {
  return std::vector<Vector3d>(static_cast<std::size_t>(slots), p);
}

// Below this the body rests on the ground (half its height, 0.15 m frames, plus a margin).
double m_frame_top() {
  return 0.2;
}

const std::vector<std::string>& vehicles() {
  static const std::vector<std::string> v = sp::available_vehicle_names();
  return v;
}

}  // namespace

TEST(BemtFlight, EveryShippedVehicleLoadsAndHoversWithItsThrustEqualToWeight) {
  ASSERT_GE(vehicles().size(), 3u);
  for (const std::string& name : vehicles()) {
    const sp::VehicleModel m = bemt_vehicle(name);
    sp::Simulator sim = make_sim(m, hover_at({0, 0, 50}, 10));
    sim.run_until(8.0);
    const sp::VehicleState& s = sim.state();
    EXPECT_EQ(s.outcome, sp::FlightOutcome::flying) << name;
    double thrust = 0.0;
    for (double t : s.motor_thrust_n) thrust += t;
    EXPECT_NEAR(thrust / (m.mass_kg() * kG), 1.0, 0.01) << name;
    EXPECT_NEAR(s.p_world_m.z(), 50.0, 0.05) << name;
    // Momentum theory is a lower bound on the shaft power of each rotor (figure of merit < 1).
    const double disc = 3.141592653589793 * std::pow(m.rotorcraft.rotor.blade.radius_m, 2);
    const double ideal = 4.0 * std::pow(thrust / 4.0, 1.5) / std::sqrt(2.0 * kRho * disc);
    EXPECT_GT(s.shaft_power_w, ideal) << name;
    // The motors and ESCs lose something: electrical power above shaft power.
    double electrical = 0.0;
    for (double p : s.motor_power_w) electrical += p;
    EXPECT_GT(electrical, s.shaft_power_w) << name;
  }
}

TEST(BemtFlight, BatteryEnergyEqualsMotorsPlusPayloadPlusExternalLoad) {
  const sp::VehicleModel m = bemt_vehicle("at4130");
  sp::Simulator sim = make_sim(m, {{0, 0, 50}, {20, 0, 50}, {40, 0, 50}, {20, 0, 50}, {0, 0, 50}});
  double external_j = 0.0;
  for (int i = 0; i < 5000; ++i) {
    const double p = 0.5 + 0.5 * std::sin(1e-3 * i);
    sim.set_external_power_w(p);
    sim.step();
    external_j += p * 1e-3;
  }
  const sp::VehicleState& s = sim.state();
  EXPECT_NEAR((s.motor_energy_j + s.payload_energy_j) / s.energy_j, 1.0, 1e-9);
  EXPECT_NEAR(s.payload_energy_j, (m.payload_power_w + m.navigation_power_w) * 5.0 + external_j,
              1e-6 * s.energy_j);
}

// Momentum theory: a rotor climbing at V_c needs P = T (V_c / 2 + sqrt(V_c^2 / 4 + v_h^2)), so
// the power above hover is at least T V_c / 2 (the wake's kinetic-energy loss falls as the climb
// speeds the inflow). A climb therefore costs at least half of m g dh above hovering, and its
// shaft work at least m g dh in total; a power that ignores the inflow (the Table I lookup) fails
// the first bound by two orders of magnitude.
TEST(BemtFlight, ClimbCostsAtLeastWhatMomentumTheoryAllows) {
  for (const std::string& name : vehicles()) {
    const sp::VehicleModel m = bemt_vehicle(name);
    // 30 m up at 2 m/s, then hold; against the same time holding at the start altitude.
    std::vector<Vector3d> climb = hover_at({0, 0, 50}, 3);
    for (int i = 1; i <= 15; ++i) climb.emplace_back(0, 0, 50 + 2.0 * i);
    for (int i = 0; i < 10; ++i) climb.emplace_back(0, 0, 80);
    const auto n = static_cast<int>(climb.size());
    sp::Simulator up = make_sim(m, climb);
    sp::Simulator level = make_sim(m, hover_at({0, 0, 50}, n));
    double shaft_up_j = 0.0, shaft_level_j = 0.0;
    while (up.state().t_s < n - 1.0) {
      up.step();
      level.step();
      shaft_up_j += up.state().shaft_power_w * m.physics_step_s;
      shaft_level_j += level.state().shaft_power_w * m.physics_step_s;
    }
    ASSERT_NEAR(up.state().p_world_m.z(), 80.0, 0.2) << name;
    const double dh = up.state().p_world_m.z() - level.state().p_world_m.z();
    const double mgh = m.mass_kg() * kG * dh;
    EXPECT_GE(up.state().energy_j - level.state().energy_j, 0.5 * mgh) << name;
    EXPECT_GE(shaft_up_j - shaft_level_j, 0.5 * mgh) << name;
    EXPECT_GE(shaft_up_j, mgh) << name;
  }
}

TEST(BemtFlight, MoreParasiteDragNeverLowersTheEnergyOfACruise) {
  for (const std::string& name : vehicles()) {
    sp::VehicleModel m = bemt_vehicle(name);
    std::vector<Vector3d> q;
    for (int i = 0; i <= 30; ++i) q.emplace_back(10.0 * i, 0, 50);
    for (int i = 29; i >= 0; --i) q.emplace_back(10.0 * i, 0, 50);
    const auto n = static_cast<double>(q.size());
    sp::Simulator base = make_sim(m, q);
    base.run_until(n);
    m.rotorcraft.drag_area_body_m2 *= 3.0;
    sp::Simulator draggy = make_sim(m, q);
    draggy.run_until(n);
    EXPECT_GT(draggy.state().energy_j, base.state().energy_j) << name;
  }
}

TEST(BemtFlight, FlyingIntoTheGroundIsACrashAndNothingGoesBelowIt) {
  const sp::VehicleModel m = bemt_vehicle("at4130");
  // A reference that dives 60 m into the ground at 10 m/s.
  std::vector<Vector3d> q = hover_at({0, 0, 20}, 2);
  for (int i = 1; i <= 6; ++i) q.emplace_back(0, 0, 20 - 10.0 * i);
  sp::Simulator sim = make_sim(m, q, {}, 12.0);
  const double half_height = 0.5 * m.frame_height_m;
  while (sim.state().outcome == sp::FlightOutcome::flying && sim.state().t_s < 10.0) {
    sim.step();
    EXPECT_GT(sim.state().p_world_m.z(), half_height - 0.05);
  }
  EXPECT_EQ(sim.state().outcome, sp::FlightOutcome::crashed);
  EXPECT_EQ(sim.state().crash_cause, sp::CrashCause::ground_impact);
  const double t_end = sim.state().t_s;
  sim.step();  // a no-op after the crash
  EXPECT_EQ(sim.state().t_s, t_end);
}

TEST(BemtFlight, ACutOffInTheAirStopsTheMotorsAndTheFlightEndsCrashed) {
  sp::VehicleModel m = bemt_vehicle("at4130", 3.0);  // 3 Wh: sags to its cut-off in seconds
  m.failsafe.action = sp::BatteryFailsafe::none;
  sp::Simulator sim = make_sim(m, hover_at({0, 0, 50}, 120));
  sim.run_until(120.0);
  const sp::VehicleState& s = sim.state();
  ASSERT_EQ(s.outcome, sp::FlightOutcome::crashed);
  EXPECT_EQ(s.crash_cause, sp::CrashCause::battery);
  EXPECT_TRUE(s.battery_depleted);
  EXPECT_TRUE(s.motors_off);
  EXPECT_LT(s.t_s, 110.0);
  EXPECT_GT(s.t_s - s.depletion_time_s, 2.0);  // it fell 50 m
  EXPECT_LE(s.battery_filtered_voltage_v,
            m.rotorcraft.battery.cells_series * m.rotorcraft.battery.cutoff_v_per_cell + 1e-9);
  // The pack delivers less than its nominal energy: the rest is lost in it or left at cut-off.
  EXPECT_LT(s.energy_j, m.battery_energy_j);
}

namespace {

// What the failsafe sees of a full pack in hover after one step.
double failsafe_soc_at_start() {
  sp::VehicleModel m = bemt_vehicle("at4130");
  m.failsafe.action = sp::BatteryFailsafe::none;
  sp::Simulator sim = make_sim(m, hover_at({0, 0, 20}, 5));
  sim.step();
  return sim.state().failsafe_soc;
}

// A hover at 20 m whose failsafe levels lie just below the estimate at the start (the offsets
// below it are given), so that they are reached within seconds: the levels are the parameters
// under test, not the pack.
sp::VehicleModel failsafe_vehicle(sp::BatteryFailsafe action, double low, double critical,
                                  double emergency) {
  static const double start = failsafe_soc_at_start();
  sp::VehicleModel m = bemt_vehicle("at4130");
  m.failsafe.action = action;
  m.failsafe.low_soc = low > 0.0 ? start - low : 0.0;
  m.failsafe.critical_soc = critical > 0.0 ? start - critical : 0.0;
  m.failsafe.emergency_soc = emergency > 0.0 ? start - emergency : 0.0;
  m.failsafe.home_world_m = Vector3d(30.0, 0.0, 0.0);
  m.failsafe.descent_speed_mps = 2.0;
  m.failsafe.return_speed_mps = 5.0;
  return m;
}

struct Flown {
  sp::VehicleState end;
  double max_xy_before_critical_m = 0.0;  // distance from the hover point before critical
};

Flown fly_failsafe(const sp::VehicleModel& m, double limit_s = 120.0) {
  sp::Simulator sim = make_sim(m, hover_at({0, 0, 20}, 200));
  Flown f;
  while (sim.state().outcome == sp::FlightOutcome::flying && sim.state().t_s < limit_s) {
    sim.step();
    if (sim.state().failsafe_critical_s < 0.0) {
      f.max_xy_before_critical_m =
          std::max(f.max_xy_before_critical_m, sim.state().p_world_m.head<2>().norm());
    }
  }
  f.end = sim.state();
  return f;
}

}  // namespace

TEST(BemtFlight, FailsafeLandAtCriticalLandsWhereItIsAndIgnoresLow) {
  const Flown f = fly_failsafe(failsafe_vehicle(sp::BatteryFailsafe::land, 0.015, 0.02, 0.0));
  const sp::VehicleState& s = f.end;
  ASSERT_EQ(s.outcome, sp::FlightOutcome::landed);
  EXPECT_GT(s.failsafe_low_s, 0.0);
  EXPECT_GT(s.failsafe_critical_s, s.failsafe_low_s);
  EXPECT_LT(s.failsafe_emergency_s, 0.0);
  EXPECT_EQ(s.failsafe_level, sp::FailsafeLevel::critical);
  EXPECT_LT(f.max_xy_before_critical_m, 0.1);    // low alone changes nothing under `land`
  EXPECT_LT(s.p_world_m.head<2>().norm(), 0.5);  // down where it was
  EXPECT_LT(s.p_world_m.z(), m_frame_top());
  // 20 m at 2 m/s is 10 s, plus the smooth start and stop of the reference.
  EXPECT_GT(s.t_s - s.failsafe_critical_s, 10.0);
  EXPECT_LT(s.t_s - s.failsafe_critical_s, 16.0);
  EXPECT_FALSE(s.battery_depleted);
}

TEST(BemtFlight, FailsafeReturnAtLowFliesHomeAndLandsThere) {
  const Flown f = fly_failsafe(failsafe_vehicle(sp::BatteryFailsafe::return_home, 0.015, 0.0, 0.0));
  const sp::VehicleState& s = f.end;
  ASSERT_EQ(s.outcome, sp::FlightOutcome::landed);
  EXPECT_GT(s.failsafe_low_s, 0.0);
  EXPECT_LT((s.p_world_m.head<2>() - Eigen::Vector2d(30.0, 0.0)).norm(), 0.5);
  EXPECT_LT(s.p_world_m.z(), m_frame_top());
}

TEST(BemtFlight, FailsafeCriticalDuringTheReturnLandsWhereItIs) {
  // Low starts the return; critical comes a few seconds later, on the way.
  const Flown f =
      fly_failsafe(failsafe_vehicle(sp::BatteryFailsafe::return_home, 0.015, 0.025, 0.0));
  const sp::VehicleState& s = f.end;
  ASSERT_EQ(s.outcome, sp::FlightOutcome::landed);
  ASSERT_GT(s.failsafe_critical_s, s.failsafe_low_s);
  const double x = s.p_world_m.x();
  EXPECT_GT(x, 1.0);   // it had set off for home ...
  EXPECT_LT(x, 29.0);  // ... and came down before it got there
}

TEST(BemtFlight, FailsafeRecordsEveryLevelInOrderAndNoneDoesNothing) {
  const Flown f = fly_failsafe(failsafe_vehicle(sp::BatteryFailsafe::land, 0.01, 0.015, 0.02));
  EXPECT_EQ(f.end.outcome, sp::FlightOutcome::landed);
  EXPECT_GT(f.end.failsafe_low_s, 0.0);
  EXPECT_GT(f.end.failsafe_critical_s, f.end.failsafe_low_s);
  EXPECT_GT(f.end.failsafe_emergency_s, f.end.failsafe_critical_s);
  EXPECT_EQ(f.end.failsafe_level, sp::FailsafeLevel::emergency);
  // `none`: the levels are recorded, the vehicle keeps its hover.
  const Flown n = fly_failsafe(failsafe_vehicle(sp::BatteryFailsafe::none, 0.01, 0.015, 0.02), 40);
  EXPECT_EQ(n.end.outcome, sp::FlightOutcome::flying);
  EXPECT_GT(n.end.failsafe_emergency_s, 0.0);
  EXPECT_NEAR(n.end.p_world_m.z(), 20.0, 0.1);
}

TEST(BemtFlight, RotorLagEmergesFromTheMotorAndIsStableUnderDerivedGains) {
  for (const std::string& name : vehicles()) {
    const sp::VehicleModel m = bemt_vehicle(name);
    const double tau = sp::hover_rotor_time_constant_s(m);
    EXPECT_GT(tau, 1e-3) << name;
    EXPECT_LT(tau, 0.3) << name;
    // A 5 m step in the reference: settles without tipping over.
    std::vector<Vector3d> q = hover_at({5, 0, 50}, 15);
    q.front() = {0, 0, 50};
    sp::Simulator sim = make_sim(m, q, {}, 12.0);
    double max_tilt = 0.0;
    while (sim.state().t_s < 14.0 && sim.state().outcome == sp::FlightOutcome::flying) {
      sim.step();
      const Vector3d b3 = sim.state().q_world_body * Vector3d::UnitZ();
      max_tilt = std::max(max_tilt, std::acos(std::min(1.0, b3.z())));
    }
    EXPECT_EQ(sim.state().outcome, sp::FlightOutcome::flying) << name;
    EXPECT_LT(max_tilt, 0.8) << name;
    EXPECT_NEAR(sim.state().p_world_m.x(), 5.0, 0.25) << name;
  }
}

TEST(TableFitFlight, DerivedGainsKeepTheLoopStableForSlowRotors) {
  // With the legacy first-order thrust lag, the fixed default gains go unstable above ~0.117 s;
  // derived gains stay stable across the range.
  for (double tau : {0.01, 0.05, 0.12, 0.2, 0.3}) {
    sp::VehicleModel m;
    m.frame_mass_kg = 3.35;
    m.motor = sp::load_motor_curve_by_name("AT4130_KV230");
    m.motor_time_constant_s = tau;
    const sp::ControllerGains g = sp::derive_gains(tau);
    EXPECT_TRUE(sp::attitude_loop_stable(g, tau));
    sp::Simulator sim(m, g, {}, sp::Reference(hover_at({0, 0, 50}, 30), 1.0, 4.0), 3);
    double max_tilt = 0.0;
    while (sim.state().t_s < 29.0) {
      sim.step();
      const Vector3d b3 = sim.state().q_world_body * Vector3d::UnitZ();
      max_tilt = std::max(max_tilt, std::acos(std::min(1.0, b3.z())));
    }
    EXPECT_EQ(sim.state().outcome, sp::FlightOutcome::flying) << tau;
    EXPECT_LT(max_tilt, 0.05) << tau;
    EXPECT_NEAR(sim.state().p_world_m.z(), 50.0, 0.05) << tau;
  }
  EXPECT_FALSE(sp::attitude_loop_stable(sp::ControllerGains{}, 0.12));
}

TEST(VehicleFile, OverlappingRotorsAreRefusedSayingByHowMuch) {
  // 20 in propellers (R = 0.254 m) at the corners of the paper's 0.5 m square: 8 mm of overlap.
  const std::string text = R"(name: tight
source: test
frame: {mass_kg: 3.25, side_m: 0.5, height_m: 0.15, drag_area_m2: [0.06, 0.06, 0.1]}
rotor:
  radius_m: 0.254
  blades: 2
  hub_radius_over_R: 0.15
)";
  try {
    (void)sp::parse_vehicle_file(text, "tight.yaml", "tight");
    FAIL() << "overlapping rotors loaded";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("tight.yaml:5: rotor.radius_m"), std::string::npos) << what;
    EXPECT_NE(what.find("overlap by 8 mm"), std::string::npos) << what;
  }
  // Every shipped vehicle clears: its discs fit its frame.
  for (const std::string& name : vehicles()) {
    const sp::VehicleFile f = sp::load_vehicle_by_name(name);
    EXPECT_LE(2.0 * f.rotorcraft.rotor.blade.radius_m, f.side_m) << name;
  }
}
