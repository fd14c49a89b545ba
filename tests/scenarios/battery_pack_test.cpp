// The vehicle's pack as the scenario sizes it: capacity from uav.battery_wh, cells in parallel
// from the reference cell, and what it delivers to a hovering vehicle.

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "skyrelay/physics/battery.hpp"
#include "skyrelay/physics/vehicle_file.hpp"
#include "skyrelay/scenarios/physics_model.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::scenarios {
namespace {

std::vector<std::string> ris_1400(double battery_wh) {
  return {"payload.type=ris", "payload.elements=1400", "radio.noise_power_dbm=-114",
          "uav.battery_wh=" + std::to_string(battery_wh)};
}

// Electrical power of the static hover: four rotors at m g / 4 on a full pack, plus the payload.
double hover_w(const physics::VehicleModel& v) {
  const physics::BatteryState full = physics::battery_initial_state(v.rotorcraft.battery, 1.0);
  return 4.0 * physics::static_operating_point(v.rotorcraft, v.mass_kg() * v.gravity_mps2 / 4.0,
                                               v.air_density_kgpm3, full.voltage_v)
                   .electrical_power_w +
         v.payload_power_w + v.navigation_power_w;
}

}  // namespace

TEST(BatteryPack, A450WhPackDeliversAtLeast85PercentOfItsEnergyToAHoveringRis) {
  const Scenario s = load_default_scenario(ris_1400(450.0));
  const physics::VehicleModel v = vehicle_model(s);
  const physics::BatteryModel& b = v.rotorcraft.battery;
  EXPECT_NEAR(b.nominal_energy_j(), 450.0 * 3600.0, 1e-6 * 450.0 * 3600.0);
  // 450 Wh of 6S is about 19.5 Ah: four 5 Ah cells in parallel, a quarter of one cell's
  // resistance per group.
  EXPECT_EQ(b.cells_parallel(), 4);
  EXPECT_LT(b.pack_resistance_ohm(), 6.0 * (b.r0_ohm_per_cell + b.r1_ohm_per_cell) / 3.5);
  const double p = hover_w(v);
  const double usable = physics::battery_usable_energy_j(b, p, 0.1);
  EXPECT_GE(usable / b.nominal_energy_j(), 0.85) << "hover " << p << " W";
  std::printf("450 Wh, %dS%dP, %.4f ohm: hover %.1f W (%.2fC), %.1f %% of the nominal energy\n",
              b.cells_series, b.cells_parallel(), b.pack_resistance_ohm(), p,
              p / b.nominal_energy_j() * 3600.0, 100.0 * usable / b.nominal_energy_j());
}

TEST(BatteryPack, ResistanceFallsAsTheScenarioEnlargesThePack) {
  double last = 1e9;
  for (double wh : {45.0, 90.0, 180.0, 450.0}) {
    const physics::BatteryModel b =
        vehicle_model(load_default_scenario(ris_1400(wh))).rotorcraft.battery;
    EXPECT_LT(b.pack_resistance_ohm(), last) << wh;
    // R Q is the reference cell's: the pack resistance times its capacity is fixed.
    EXPECT_NEAR(b.pack_resistance_ohm() * b.capacity_ah,
                b.cells_series * (b.r0_ohm_per_cell + b.r1_ohm_per_cell) * b.cell_capacity_ah,
                1e-12);
    last = b.pack_resistance_ohm();
  }
}

TEST(BatteryPack, A5WhPackOnTheRisIsRefusedNamingItsSagAndTheSmallestPackThatHolds) {
  try {
    (void)load_default_scenario(ris_1400(5.0));
    FAIL() << "a 5 Wh pack under a 1400-element RIS loaded";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("uav.battery_wh"), std::string::npos) << what;
    EXPECT_NE(what.find("expected a pack that holds the hover load above its cut-off"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("the smallest pack that holds it is"), std::string::npos) << what;
  }
}

}  // namespace skyrelay::scenarios
