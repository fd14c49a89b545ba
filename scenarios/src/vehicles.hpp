#pragma once
// The scenario's view of the vehicle files (physics/vehicles): names, the vehicle a scenario
// flies and whether it can hover. Physics types stay behind this header.

#include <optional>
#include <string>
#include <vector>

#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::scenarios::detail {

/// Thrust-to-weight below which a vehicle is refused: 1.3 leaves 30 % of thrust for control
/// and wind at the battery's cut-off voltage (bemt) or at T_max (table_fit).
inline constexpr double kMinThrustToWeight = 1.3;

/// Names of the shipped vehicle files, sorted.
std::vector<std::string> vehicle_names();
/// uav.vehicle resolved: "auto" follows the payload (mn505s for the RIS, at4130 for the FDR).
std::string resolved_vehicle(const Scenario& s);

struct HoverMargin {
  std::string vehicle;        ///< what was checked (vehicle name, or "T_max" for table_fit)
  double max_thrust_n = 0.0;  ///< all rotors
  double weight_n = 0.0;      ///< frame + payload
  double thrust_to_weight = 0.0;
};
HoverMargin hover_margin(const Scenario& s);

/// The pack of a bemt vehicle at the hover load, full charge (physics.power: bemt only).
struct PackAtHover {
  double hover_w = 0.0;      ///< motors (static hover) + payload + navigation
  double loaded_v = 0.0;     ///< terminal voltage at that load, full pack
  double cutoff_v = 0.0;     ///< n_s cutoff_v_per_cell
  double current_a = 0.0;    ///< hover current
  double c_rate = 0.0;       ///< current / capacity [1/h]
  double capacity_ah = 0.0;  ///< pack capacity
  int cells_series = 0;
  int cells_parallel = 0;
  double resistance_ohm = 0.0;  ///< n_s (R_0 + R_1) of the pack
  double min_battery_wh = 0.0;  ///< smallest uav.battery_wh whose full pack holds the hover load
                                ///< above the cut-off (0 if this one does)
};
PackAtHover pack_at_hover(const Scenario& s);

/// Why physics.gain_* (physics.gains: manual) give an unstable attitude loop for the scenario's
/// vehicle (the message of controller_gains), or nothing if they are stable.
std::optional<std::string> unstable_manual_gains(const Scenario& s);

}  // namespace skyrelay::scenarios::detail
