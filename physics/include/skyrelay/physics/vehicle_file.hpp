#pragma once
// Vehicle files (physics/vehicles/*.yaml): the hardware of one rotorcraft, each number with its
// source. Keys (SI, units in the names):
//   name, source
//   frame:     mass_kg, side_m, height_m, drag_area_m2 ([x, y, z] body axes, frame alone)
//   rotor:     radius_m, blades, hub_radius_over_R, geometry (list of [r/R, c/R, beta_deg]),
//              airfoil (optional map overriding AirfoilPolar's generic fields)
//   motor:     kv_rpm_per_v, winding_resistance_ohm, no_load_current_a, max_current_a,
//              esc_efficiency, rotor_inertia_kgm2, governor_gain_v_per_radps (optional)
//   battery:   cells_series, and the reference cell: cell_capacity_ah, r0_ohm_per_cell,
//              r1_ohm_per_cell, c1_f_per_cell; cutoff_v_per_cell, cutoff_filter_s (optional)
//   zeng:      optional: Zeng et al. 2019 power-model parameters stated by the source
//              (weight_n, disc_area_m2, solidity, tip_speed_mps, profile_drag_coefficient,
//              induced_correction_k, fuselage_drag_ratio); without it they are derived from the
//              rotor (zeng_parameters()).
// The battery's capacity is not in the file: it follows the scenario's nominal energy, and the
// cells in parallel and the group resistances follow from it (BatteryModel).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "skyrelay/common/zeng_params.hpp"
#include "skyrelay/physics/vehicle.hpp"

namespace skyrelay::physics {

/// Zeng, Xu and Zhang (IEEE TWC 2019) rotary-wing model parameters of a vehicle (disc area:
/// all rotors together).
using ZengVehicleParams = skyrelay::ZengParams;

struct VehicleFile {
  std::string name;
  std::string source;
  double mass_kg = 0.0;  ///< frame with battery, no payload
  double side_m = 0.5;
  double height_m = 0.15;
  RotorcraftModel rotorcraft;
  std::optional<ZengVehicleParams> zeng;  ///< as stated by the source, if it states them
};

/// Names of the vehicle files compiled into the binary (physics/vehicles/*.yaml), sorted.
std::vector<std::string> available_vehicle_names();
/// Names (file stems) of the vehicle files in `dir`, sorted; a folder that cannot be read is an
/// error (std::runtime_error).
std::vector<std::string> available_vehicle_names(const std::filesystem::path& dir);
/// Parses a vehicle file's text; `where` names it in errors, `stem` is the default name.
/// Throws std::runtime_error naming the file, the key and the problem.
VehicleFile parse_vehicle_file(const std::string& text, const std::string& where,
                               const std::string& stem);
/// Reads a vehicle file. Throws std::runtime_error naming the file, the key and the problem.
VehicleFile load_vehicle_file(const std::filesystem::path& path);
/// The compiled-in vehicle `name`; unknown name: std::runtime_error listing the available ones.
VehicleFile load_vehicle_by_name(const std::string& name);
/// Reads `<dir>/<name>.yaml` from a folder named explicitly; missing folder or file: an error.
VehicleFile load_vehicle_by_name(const std::string& name, const std::filesystem::path& dir);

/// Static (hover, still air) operating point of one rotor of a vehicle model carrying
/// thrust_n at bus voltage v_bus_v.
struct RotorOperatingPoint {
  double omega_radps = 0.0;
  double torque_nm = 0.0;
  double shaft_power_w = 0.0;
  double electrical_power_w = 0.0;  ///< at the bus, motor + ESC losses included
  double duty = 0.0;                ///< > 1: the motor cannot reach it at this voltage
  double time_constant_s = 0.0;     ///< small-signal rotor-speed time constant there
};
RotorOperatingPoint static_operating_point(const RotorcraftModel& m, double thrust_n,
                                           double air_density_kgpm3, double v_bus_v);
/// Largest static thrust of one rotor [N] at full duty, bus voltage v_bus_v (current-limited).
double max_static_thrust_n(const RotorcraftModel& m, double air_density_kgpm3, double v_bus_v);

/// One row of a motor manufacturer's static test table, from the flight's models: the ESC at
/// duty `throttle` of the bus voltage v_bus_v drives the motor (u = throttle V, i = (u - K w) / R
/// up to max_current_a) until its torque K (i - i_0) equals the BEMT rotor's static torque.
struct ThrustStandRow {
  double throttle = 0.0;   ///< duty in [0, 1]
  double rpm = 0.0;        ///< rotor speed [rev/min]
  double thrust_n = 0.0;   ///< static thrust [N]
  double torque_nm = 0.0;  ///< shaft torque [N m]
  double current_a = 0.0;  ///< drawn from the bus: power_w / v_bus_v [A]
  double power_w = 0.0;    ///< electrical, at the bus: u i / esc_efficiency [W]
};
ThrustStandRow thrust_stand_row(const RotorcraftModel& m, double throttle, double v_bus_v,
                                double air_density_kgpm3);

/// Zeng's parameters for a vehicle: the file's if stated, else derived from the rotor:
/// W = m g, A = 4 pi R^2, s = solidity, U_tip = hover omega R, delta = the airfoil's c_d0 at the
/// hover Reynolds number, k = 0.1 (Zeng's value), d0 = mean horizontal C_D A / (s A); rho is
/// air_density_kgpm3 in both cases.
ZengVehicleParams zeng_parameters(const VehicleFile& v, double total_mass_kg, double gravity_mps2,
                                  double air_density_kgpm3);

}  // namespace skyrelay::physics
