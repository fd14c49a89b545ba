// Steady flight of the vehicle model (trim.hpp): force balance, agreement with static hover,
// with a closed-loop flight at constant speed, and physical bounds.

#include "skyrelay/physics/trim.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "bemt_vehicle.hpp"
#include "skyrelay/physics/simulator.hpp"
#include "skyrelay/physics/vehicle_file.hpp"

namespace sp = skyrelay::physics;
using Eigen::Vector3d;

namespace {

using sp::testing::bemt_vehicle;

}  // namespace

TEST(SteadyFlight, HoverIsTheStaticOperatingPointOfEveryRotor) {
  for (const std::string& name : sp::available_vehicle_names()) {
    const sp::VehicleModel m = bemt_vehicle(name);
    const sp::SteadyFlight s = sp::steady_flight(m, 0.0, 1.0);
    const sp::BatteryModel& b = m.rotorcraft.battery;
    const sp::RotorOperatingPoint op =
        sp::static_operating_point(m.rotorcraft, m.mass_kg() * m.gravity_mps2 / 4.0,
                                   m.air_density_kgpm3, b.cells_series * b.ocv_per_cell_v(1.0));
    EXPECT_NEAR(s.tilt_rad, 0.0, 1e-12) << name;
    EXPECT_NEAR(s.thrust_per_rotor_n, m.mass_kg() * m.gravity_mps2 / 4.0, 1e-9) << name;
    EXPECT_NEAR(s.motors_power_w, 4.0 * op.electrical_power_w, 1e-6 * s.motors_power_w) << name;
    EXPECT_FALSE(s.saturated) << name;
  }
}

TEST(SteadyFlight, RotorForcesBalanceWeightAndDragAtEverySpeed) {
  const sp::VehicleModel m = bemt_vehicle("at4130");
  for (double v : {0.0, 3.0, 8.0, 15.0, 20.0}) {
    for (double n : {0.8, 1.0, 1.3}) {
      const sp::SteadyFlight s = sp::steady_flight(m, v, n);
      const Eigen::Matrix3d R =
          Eigen::AngleAxisd(s.tilt_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
      const Vector3d v_b = R.transpose() * Vector3d(v, 0, 0);
      const sp::RotorLoads l = sp::rotor_loads(m.rotorcraft.rotor, s.omega_radps, v_b.z(),
                                               std::hypot(v_b.x(), v_b.y()), m.air_density_kgpm3);
      const Vector3d rotors = R * Vector3d(-4.0 * l.h_force_n, 0.0, 4.0 * l.thrust_n);
      const Vector3d residual = rotors + sp::drag_world_n(m, R, Vector3d(v, 0, 0)) -
                                Vector3d(0, 0, n * m.mass_kg() * m.gravity_mps2);
      EXPECT_LT(residual.norm(), 1e-6 * m.mass_kg() * m.gravity_mps2) << v << " m/s, n " << n;
      EXPECT_GE(s.tilt_rad, 0.0);                    // drag is balanced by tilting forward
      EXPECT_GT(s.motors_power_w, s.shaft_power_w);  // motor and ESC losses
    }
  }
}

TEST(SteadyFlight, PowerRisesWithLoadAndDipsBelowHoverAtModerateSpeed) {
  for (const std::string& name : sp::available_vehicle_names()) {
    const sp::VehicleModel m = bemt_vehicle(name);
    const double hover = sp::steady_flight(m, 0.0, 1.0).motors_power_w;
    EXPECT_GT(sp::steady_flight(m, 0.0, 1.2).motors_power_w, hover) << name;
    EXPECT_LT(sp::steady_flight(m, 0.0, 0.8).motors_power_w, hover) << name;
    // Translational lift: induced power falls with speed faster than profile and parasite
    // power rise (Leishman ch. 5); a multirotor's minimum-power speed is a few m/s.
    EXPECT_LT(sp::steady_flight(m, 8.0, 1.0).motors_power_w, hover) << name;
  }
}

// The trim is independent of the closed loop: the flight's controller, mixer, motor dynamics
// and Bullet body find their own balance at constant speed.
TEST(SteadyFlight, MatchesTheMeanPowerOfAClosedLoopFlightAtConstantSpeed) {
  const sp::VehicleModel m = bemt_vehicle("at4130");
  const double v = 8.0;
  std::vector<Vector3d> q;
  for (int i = 0; i <= 40; ++i) q.emplace_back(v * i, 0.0, 50.0);
  const sp::ControllerGains g = sp::derive_gains(sp::hover_rotor_time_constant_s(m));
  sp::Simulator sim(m, g, sp::WindModel{}, sp::Reference::open(q, 1.0, 4.0), 7);
  sim.run_until(15.0);  // past the acceleration
  const double e0 = sim.state().motor_energy_j;
  sim.run_until(30.0);
  const double flown_w = (sim.state().motor_energy_j - e0) / 15.0;
  const double trim_w = sp::steady_flight(m, v, 1.0).motors_power_w;
  EXPECT_NEAR(flown_w / trim_w, 1.0, 0.03) << "flown " << flown_w << " W, trim " << trim_w << " W";
}

TEST(UsableBatteryEnergy, IsBelowNominalAndFallsWithLoad) {
  const sp::VehicleModel m = bemt_vehicle("at4130");
  const double nominal = m.rotorcraft.battery.nominal_energy_j();
  const double light = sp::usable_battery_energy_j(m, 200.0, 0.1);
  const double heavy = sp::usable_battery_energy_j(m, 1500.0, 0.1);
  EXPECT_LT(light, nominal);
  EXPECT_GT(light, 0.8 * nominal);
  EXPECT_LT(heavy, light);
  sp::VehicleModel fit = m;
  fit.power = sp::PowerSource::table_fit;
  EXPECT_EQ(sp::usable_battery_energy_j(fit, 200.0), fit.battery_energy_j);
}
