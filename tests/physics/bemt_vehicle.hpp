#pragma once
// A first-principles vehicle model from a shipped vehicle file (tests only).

#include <string>

#include "skyrelay/physics/simulator.hpp"
#include "skyrelay/physics/vehicle_file.hpp"

namespace skyrelay::physics::testing {

/// Vehicle file `name` with power bemt, 10 W of payload, a battery of battery_wh and T_max at
/// the pack's cut-off.
inline VehicleModel bemt_vehicle(const std::string& name, double battery_wh = 45.0) {
  const VehicleFile f = load_vehicle_by_name(name);
  VehicleModel m;
  m.power = PowerSource::bemt;
  m.frame_mass_kg = f.mass_kg;
  m.frame_side_m = f.side_m;
  m.frame_height_m = f.height_m;
  m.rotorcraft = f.rotorcraft;
  m.payload_power_w = 10.0;
  m.battery_energy_j = battery_wh * 3600.0;
  m.rotorcraft.battery.capacity_ah =
      m.rotorcraft.battery.capacity_for_nominal_energy_ah(m.battery_energy_j);
  m.max_thrust_n = max_collective_thrust_n(m);
  return m;
}

}  // namespace skyrelay::physics::testing
