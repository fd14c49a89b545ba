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
planner::PowerParams power_params(const Scenario& s);
/// GN positions in the world frame (K x [x, y, height]), m.
std::vector<Eigen::Vector3d> gn_positions_world_m(const Scenario& s);
planner::Problem planner_problem(const Scenario& s);
planner::PlannerOptions planner_options(const Scenario& s);

/// Paper frame limits used in validation: RIS elements of side lambda/10 tiling the
/// frame area, FDR antennas at lambda/2 along the frame diagonal.
int max_ris_elements(const Scenario& s);
int max_fdr_antennas(const Scenario& s);

}  // namespace skyrelay::scenarios
