// From a scenario to the planner's power model: payload weight, motor fit, power_model.

#include "skyrelay/scenarios/model.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <string_view>

namespace skyrelay::scenarios {
namespace {

Scenario fdr_scenario() {
  Scenario s;  // the struct's defaults are the paper's Tables I-II (FDR, A_n = 12)
  s.uav.motor = motor_at4130_kv230();
  return s;
}

TEST(ScenarioModel, PayloadWeightIsElementsOrAntennasTimesTheirWeight) {
  Scenario s = fdr_scenario();
  EXPECT_DOUBLE_EQ(payload_weight_kg(s), 12 * 8e-3);  // A_n A_w
  EXPECT_EQ(power_params(s).payload_weight_kg, payload_weight_kg(s));
  s.payload.type = PayloadType::ris;
  EXPECT_DOUBLE_EQ(payload_weight_kg(s), 1400 * 3.43e-3);  // M E_w
  EXPECT_EQ(power_params(s).payload_weight_kg, payload_weight_kg(s));
}

TEST(ScenarioModel, MotorFitReachesThePlannerUnchanged) {
  const Scenario s = fdr_scenario();
  const planner::PowerParams p = power_params(s);
  EXPECT_EQ(p.motor.name, "AT4130_KV230");
  EXPECT_EQ(p.motor.power_w(3.346), s.uav.motor.power_w(3.346));
  EXPECT_EQ(p.model, planner::PowerModelKind::physics);  // the default: the vehicle's own power
  EXPECT_EQ(power_params(profile_defaults(Profile::paper)).model, planner::PowerModelKind::paper);
}

TEST(ScenarioModel, ZengPowerModelUsesTheScenariosWeightAndAir) {
  Scenario s = fdr_scenario();
  s.planner.power_model = planner::PowerModelKind::zeng;
  s.environment.air_density_kgpm3 = 1.1;
  s.environment.gravity_mps2 = 9.81;
  const planner::PowerParams p = power_params(s);
  EXPECT_EQ(p.model, planner::PowerModelKind::zeng);
  EXPECT_DOUBLE_EQ(p.zeng.weight_n, (3.25 + 12 * 8e-3) * 9.81);
  EXPECT_EQ(p.zeng.air_density_kgpm3, 1.1);
  // The rotor is Zeng et al.'s Table I until the vehicle file provides one.
  const planner::ZengParams table_one;
  EXPECT_EQ(p.zeng.disc_area_m2, table_one.disc_area_m2);
  EXPECT_EQ(p.zeng.solidity, table_one.solidity);
  EXPECT_EQ(p.zeng.tip_speed_mps, table_one.tip_speed_mps);
  EXPECT_EQ(p.zeng.profile_drag_coefficient, table_one.profile_drag_coefficient);
  EXPECT_EQ(p.zeng.induced_correction_k, table_one.induced_correction_k);
  EXPECT_EQ(p.zeng.fuselage_drag_ratio, table_one.fuselage_drag_ratio);
  EXPECT_EQ(zeng_params(s).weight_n, p.zeng.weight_n);
  // The hover slot costs Zeng's P(0) plus the FDR's transceivers (no relay power).
  EXPECT_DOUBLE_EQ(planner::slot_power_w(p, 0.0, 0.0),
                   planner::zeng_power_w(p.zeng, 0.0) + 12 * 1.5);
}

TEST(ScenarioModel, ScaKeysReachThePlannersOptions) {
  const Scenario d = load_default_scenario();
  EXPECT_EQ(planner_options(d).sca.rate_bound, planner::RateBound::exact);
  EXPECT_EQ(planner_options(d).sca.relay_power, planner::RelayPowerBound::tracking);
  const Scenario s =
      load_default_scenario({"planner.sca.rate_bound=high_snr", "planner.sca.relay_power=fixed"});
  EXPECT_EQ(planner_options(s).sca.rate_bound, planner::RateBound::high_snr);
  EXPECT_EQ(planner_options(s).sca.relay_power, planner::RelayPowerBound::fixed);
  EXPECT_THROW((void)load_default_scenario({"planner.sca.relay_power=tracked"}), ScenarioError);
}

TEST(ScenarioModel, KinematicPowerModelMaps) {
  Scenario s = fdr_scenario();
  s.planner.power_model = planner::PowerModelKind::kinematic;
  EXPECT_EQ(power_params(s).model, planner::PowerModelKind::kinematic);
}

// Each choice's one name table: every name maps back to its value and no name is spelt twice,
// and every named value of a scenario choice is what the loader stores for that name.
template <class E, std::size_t N>
void expect_table_is_a_bijection(const NameTable<E, N>& table, const std::string& key) {
  std::set<std::string_view> names;
  for (const auto& [name, value] : table) {
    EXPECT_TRUE(names.insert(name).second) << key << ": " << name << " twice";
    EXPECT_EQ(name_of(table, value), name) << key;
    EXPECT_EQ(value_of(table, name), value) << key;
  }
  EXPECT_FALSE(value_of(table, "no-such-name").has_value()) << key;
}

TEST(ScenarioModel, EveryChoiceTableNamesEachValueOnceAndTheLoaderStoresIt) {
  expect_table_is_a_bijection(planner::kAlgorithmNames, "planner.algorithm");
  expect_table_is_a_bijection(planner::kScheduleNames, "planner.schedule");
  expect_table_is_a_bijection(planner::kPowerModelNames, "planner.power_model");
  expect_table_is_a_bijection(planner::kInitNames, "planner.init");
  expect_table_is_a_bijection(planner::kNSearchNames, "planner.n_search");
  expect_table_is_a_bijection(kEngineNames, "physics.engine");
  expect_table_is_a_bijection(kPayloadTypeNames, "payload.type");
  expect_table_is_a_bijection(kGainsModeNames, "physics.gains");
  expect_table_is_a_bijection(physics::kPowerSourceNames, "physics.power");
  expect_table_is_a_bijection(render::kCameraNames, "render.camera");
  expect_table_is_a_bijection(render::kVideoFormatNames, "render.video");
  for (const auto& [name, value] : planner::kAlgorithmNames) {
    EXPECT_EQ(load_default_scenario({"planner.algorithm=" + std::string(name)}).planner.algorithm,
              value);
  }
  for (const auto& [name, value] : planner::kInitNames) {
    EXPECT_EQ(load_default_scenario({"planner.init=" + std::string(name)}).planner.init, value);
  }
  for (const auto& [name, value] : kEngineNames) {
    EXPECT_EQ(load_default_scenario({"physics.engine=" + std::string(name)}).physics.engine, value);
  }
  for (const auto& [name, value] : render::kCameraNames) {
    EXPECT_EQ(load_default_scenario({"render.camera=" + std::string(name)}).render.camera, value);
  }
  // No silent fallback: a name outside the table is refused, not mapped to a default.
  EXPECT_THROW((void)load_default_scenario({"planner.power_model=magic"}), ScenarioError);
  EXPECT_THROW((void)load_default_scenario({"physics.engine=ode"}), ScenarioError);
  EXPECT_THROW((void)load_default_scenario({"render.video=gif"}), ScenarioError);
}

}  // namespace
}  // namespace skyrelay::scenarios
