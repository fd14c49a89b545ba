#pragma once
// From a scenario (file units) to the SI model structs of radio/ and planner/.

#include <Eigen/Core>
#include <vector>

#include "skyrelay/planner/plan.hpp"
#include "skyrelay/planner/power.hpp"
#include "skyrelay/radio/link.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::scenarios {

radio::LinkModel link_model(const Scenario& s);
/// Radio v2 (radio.attitude_aware, radio.channel, radio.ris.*, radio.fdr.*, radio.a2g.*) in SI:
/// the RIS grid (rows x columns = payload.elements), angles in rad, gains linear.
radio::OrientedModel oriented_model(const Scenario& s);
/// radio.ris.rows resolved: the key, or for 0 the largest divisor of payload.elements that is
/// at most its square root.
int ris_rows(const Scenario& s);
/// Payload weight R_w,d: M E_w (RIS) or A_n A_w (FDR), kg.
double payload_weight_kg(const Scenario& s);
/// Zeng et al.'s rotor and airframe for planner.power_model = zeng: the weight of frame and
/// payload, the scenario's air density, the rest their Table I.
planner::ZengParams zeng_params(const Scenario& s);
/// The vehicle's steady-flight motor power (physics::steady_flight with the flight's rotor
/// table) on the grid the planner's physics power model interpolates: airspeed 0 .. v_max +
/// mean wind + 5 m/s in 1 m/s steps, load factor 0.5 .. 2 in steps of 0.125.
planner::SteadyPowerTable steady_power_table(const Scenario& s);
/// power_params without the budget: battery_j is the nominal B_c and there is no
/// steady-flight table (what the physics vehicle takes its payload and battery from).
planner::PowerParams nominal_power_params(const Scenario& s);
/// The planner's power model. battery_j is the energy a plan may use: B_c times
/// (1 - planner.energy_reserve_fraction), and for power_model physics B_c is first reduced to
/// what the pack delivers until its cut-off at the hover load (physics::usable_battery_energy_j).
/// With mission.takeoff_landing the budget is further reduced by takeoff_landing_energy_j.
planner::PowerParams power_params(const Scenario& s);
/// Energy [J] the planner budgets for the climb from the pad and the descent to it
/// (mission.takeoff_landing; 0 without): each climbing slot at the vertical speed priced by
/// p's model plus m g v_climb, each descending slot by p's model alone, the hop to and from the
/// plan's start as hover slots, the FDR relay at P_max throughout.
double takeoff_landing_energy_j(const Scenario& s, const planner::PowerParams& p);
/// Refuses (ScenarioError) a planner power model that a first-principles flight could not keep
/// to: for a Bullet flight with physics.power bemt and a model other than physics, if at some
/// speed in [0, v_max] the vehicle's steady-flight power exceeds the model's by a factor r with
/// r x (the model's budget) above what the pack delivers before its cut-off. The analytic
/// models then admit plans that empty the battery (Zeng's P(V) is aerodynamic power, without
/// motor and ESC losses). The message names the speed, both powers and the reserve that would do.
void check_power_model_covers_flight(const Scenario& s);
/// GN positions in the world frame (K x [x, y, height]), m.
std::vector<Eigen::Vector3d> gn_positions_world_m(const Scenario& s);
planner::Problem planner_problem(const Scenario& s);
planner::PlannerOptions planner_options(const Scenario& s);

/// Paper frame limits used in validation: RIS elements of side lambda/10 tiling the
/// frame area, FDR antennas at lambda/2 along the frame diagonal.
int max_ris_elements(const Scenario& s);
int max_fdr_antennas(const Scenario& s);

}  // namespace skyrelay::scenarios
