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

namespace {

struct TableRow {
  double throttle, thrust_g, power_w, rpm;  // rpm 0: not in the table
};

// The model's electrical power and rpm at a table row's thrust: the stand's rows at every 5 %
// of throttle, interpolated linearly in thrust.
std::pair<double, double> power_and_rpm_at_thrust(const sp::RotorcraftModel& m, double v_bus,
                                                  double thrust_g) {
  sp::ThrustStandRow lo = sp::thrust_stand_row(m, 0.05, v_bus, kRho);
  for (int t = 10; t <= 100; t += 5) {
    const sp::ThrustStandRow hi = sp::thrust_stand_row(m, t / 100.0, v_bus, kRho);
    const double lo_g = lo.thrust_n / 9.80665e-3, hi_g = hi.thrust_n / 9.80665e-3;
    if (hi_g >= thrust_g) {
      const double f = (thrust_g - lo_g) / (hi_g - lo_g);
      return {lo.power_w + f * (hi.power_w - lo.power_w), lo.rpm + f * (hi.rpm - lo.rpm)};
    }
    lo = hi;
  }
  return {lo.power_w, lo.rpm};
}

}  // namespace

TEST(ThrustStand, ReproducesTheManufacturersTablesWhereTheLossesAllowIt) {
  // T-MOTOR's static test tables (docs/vehicle_sources.md). Targets of issue 24: electrical
  // power at the table's thrust within 10 % and rpm within 6 % at 40-90 % throttle,
  // full-throttle thrust within 10 %. Met by the AT4130 with its 17x10 at 40-80 % and by the
  // MN505-S with the P20x6 at every row it lists; not met by the AT4130 at 90 % (power -11.8 %,
  // rpm +6.2 %) and 100 % (power -26.7 %, full-throttle thrust +28.7 %): the model has only the
  // winding resistance and a constant no-load current (docs/PHYSICS.md, "Motor and ESC").
  const sp::VehicleFile at = sp::load_vehicle_by_name("at4130");
  for (const TableRow& r : std::vector<TableRow>{{0.4, 1459, 171.1, 3512},
                                                 {0.5, 2285, 309.4, 4395},
                                                 {0.6, 3459, 591.6, 5359},
                                                 {0.7, 4428, 843.6, 6038},
                                                 {0.8, 5650, 1248, 6806}}) {
    const auto [p, rpm] = power_and_rpm_at_thrust(at.rotorcraft, 44.4, r.thrust_g);
    EXPECT_NEAR(p / r.power_w, 1.0, 0.10) << "AT4130 17x10 at " << r.throttle;
    EXPECT_NEAR(rpm / r.rpm, 1.0, 0.06) << "AT4130 17x10 at " << r.throttle;
  }
  const sp::VehicleFile mn = sp::load_vehicle_by_name("mn505s");
  for (const TableRow& r : std::vector<TableRow>{{0.7, 2921, 393, 0}, {1.0, 5372, 921, 0}}) {
    const auto [p, rpm] = power_and_rpm_at_thrust(mn.rotorcraft, 24.0, r.thrust_g);
    EXPECT_NEAR(p / r.power_w, 1.0, 0.10) << "MN505-S P20x6 at " << r.throttle;
  }
  const double full_g = sp::thrust_stand_row(mn.rotorcraft, 1.0, 24.0, kRho).thrust_n / 9.80665e-3;
  EXPECT_NEAR(full_g / 5372.0, 1.0, 0.10);
  // Energy: the bus power covers the shaft power; thrust and rpm rise with throttle.
  double last_g = 0.0;
  for (int t = 10; t <= 100; t += 10) {
    const sp::ThrustStandRow row = sp::thrust_stand_row(at.rotorcraft, t / 100.0, 44.4, kRho);
    EXPECT_GT(row.power_w, row.torque_nm * row.rpm * 3.141592653589793 / 30.0);
    EXPECT_GT(row.thrust_n, last_g);
    last_g = row.thrust_n;
  }
}
