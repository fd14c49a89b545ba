#pragma once
// Scenario -> physics model structs (private to cosim: physics knows nothing of scenarios).

#include "skyrelay/physics/controller.hpp"
#include "skyrelay/physics/simulator.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::cosim::detail {

physics::VehicleModel vehicle_model(const scenarios::Scenario& s);
physics::ControllerGains controller_gains(const scenarios::Scenario& s);
physics::WindModel wind_model(const scenarios::Scenario& s);

}  // namespace skyrelay::cosim::detail
