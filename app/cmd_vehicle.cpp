// skyrelay vehicle: the vehicle files compiled into the binary, listed and shown resolved.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "skyrelay/common/json_text.hpp"
#include "skyrelay/physics/vehicle_file.hpp"

namespace skyrelay::app {
namespace {

physics::VehicleFile load(const std::string& name) {
  try {
    return physics::load_vehicle_by_name(name);
  } catch (const std::runtime_error& e) {
    throw BadInput(std::string("vehicle: ") + e.what());
  }
}

nlohmann::ordered_json vehicle_json(const physics::VehicleFile& v) {
  const auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
  const physics::RotorcraftModel& rc = v.rotorcraft;
  nlohmann::ordered_json j;
  j["name"] = v.name;
  j["source"] = v.source;
  j["frame"] = {{"mass_kg", num(v.mass_kg)},
                {"side_m", num(v.side_m)},
                {"height_m", num(v.height_m)},
                {"drag_area_m2",
                 {num(rc.drag_area_body_m2.x()), num(rc.drag_area_body_m2.y()),
                  num(rc.drag_area_body_m2.z())}}};
  const physics::BladeGeometry& b = rc.rotor.blade;
  nlohmann::ordered_json geometry = nlohmann::json::array();
  for (std::size_t i = 0; i < b.r_over_R.size(); ++i) {
    geometry.push_back({num(b.r_over_R[i]), num(b.chord_over_R[i]),
                        num(b.pitch_rad[i] * 180.0 / std::numbers::pi)});
  }
  const physics::AirfoilPolar& a = rc.rotor.airfoil;
  j["rotor"] = {{"radius_m", num(b.radius_m)},
                {"blades", b.blades},
                {"hub_radius_over_R", num(b.hub_radius_over_R)},
                {"tip_clearance_m", num(v.side_m - 2.0 * b.radius_m)},
                {"geometry", geometry},
                {"airfoil",
                 {{"lift_slope_per_rad", num(a.lift_slope_per_rad)},
                  {"zero_lift_alpha_rad", num(a.zero_lift_alpha_rad)},
                  {"cl_max", num(a.cl_max)},
                  {"cd0", num(a.cd0)},
                  {"cd_lift_factor", num(a.cd_lift_factor)},
                  {"reynolds_exponent", num(a.reynolds_exponent)}}}};
  const physics::BldcModel& m = rc.motor;
  j["motor"] = {{"kv_rpm_per_v", num(m.kv_rpm_per_v)},
                {"winding_resistance_ohm", num(m.winding_resistance_ohm)},
                {"no_load_current_a", num(m.no_load_current_a)},
                {"max_current_a", num(m.max_current_a)},
                {"esc_efficiency", num(m.esc_efficiency)},
                {"rotor_inertia_kgm2", num(m.rotor_inertia_kgm2)},
                {"governor_gain_v_per_radps", num(m.governor_gain_v_per_radps)}};
  const physics::BatteryModel& c = rc.battery;
  j["battery"] = {{"cells_series", c.cells_series},
                  {"cell_capacity_ah", num(c.cell_capacity_ah)},
                  {"r0_ohm_per_cell", num(c.r0_ohm_per_cell)},
                  {"r1_ohm_per_cell", num(c.r1_ohm_per_cell)},
                  {"c1_f_per_cell", num(c.c1_f_per_cell)},
                  {"cutoff_v_per_cell", num(c.cutoff_v_per_cell)},
                  {"cutoff_filter_s", num(c.cutoff_filter_s)},
                  {"full_v_per_cell", num(c.ocv_per_cell_v(1.0))}};
  return j;
}

// The resolved file as indented "key value" lines, the JSON's structure.
void print_text(const nlohmann::ordered_json& j, std::ostream& o, int indent = 0) {
  for (const auto& [key, value] : j.items()) {
    o << std::string(static_cast<std::size_t>(indent), ' ') << key << ":";
    if (value.is_object()) {
      o << "\n";
      print_text(value, o, indent + 2);
    } else if (value.is_string()) {
      std::string text = value.get<std::string>();
      while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
      o << " " << text << "\n";
    } else {
      o << " " << value.dump() << "\n";
    }
  }
}

}  // namespace

Command add_vehicle_command(CLI::App& app) {
  struct Opts {
    std::string name;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "vehicle", "The vehicle files compiled into skyrelay (uav.vehicle): list, show NAME");
  sub->require_subcommand(1);
  CLI::App* list = sub->add_subcommand("list", "Names of the vehicle files, one per line");
  CLI::App* show = sub->add_subcommand("show", "One vehicle file, resolved (every key, SI units)");
  show->add_option("NAME", o->name, "Vehicle name (skyrelay vehicle list)")->required();
  show->add_flag("--json", o->json, "Print one JSON object on stdout");
  return {sub, [o, list, show] {
            std::ostringstream out;
            out << std::setprecision(10);
            if (list->parsed()) {
              for (const std::string& n : physics::available_vehicle_names()) {
                const physics::VehicleFile v = load(n);
                out << n << "  (" << v.rotorcraft.battery.cells_series << "S, "
                    << 2.0 * v.rotorcraft.rotor.blade.radius_m / 0.0254 << " in rotors on a "
                    << v.side_m << " m frame, " << v.mass_kg << " kg)\n";
              }
            } else if (show->parsed()) {
              const nlohmann::ordered_json j = vehicle_json(load(o->name));
              if (o->json) {
                out << json_text(j) << "\n";
              } else {
                print_text(j, out);
              }
            }
            std::cout << out.str();
            return 0;
          }};
}

Command add_thrust_stand_command(CLI::App& app) {
  struct Opts {
    std::string name;
    double voltage_v = 0.0;
    double rho = 1.225;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "thrust-stand",
      "A motor manufacturer's static test table of one vehicle's motor and rotor, from the "
      "flight's models (throttle 10-100 %)");
  sub->add_option("VEHICLE", o->name, "Vehicle name (skyrelay vehicle list)")->required();
  CLI::Option* voltage =
      sub->add_option("--voltage", o->voltage_v,
                      "Bus voltage [V]; default: the full pack at rest (cells_series x 4.2 V)");
  sub->add_option("--air-density-kgpm3", o->rho, "Air density [kg/m^3]")->capture_default_str();
  sub->add_flag("--json", o->json, "Print {\"rows\": [...]} on stdout");
  return {sub, [o, voltage] {
            const physics::VehicleFile v = load(o->name);
            const physics::BatteryModel& b = v.rotorcraft.battery;
            const double volts =
                voltage->count() > 0 ? o->voltage_v : b.cells_series * b.ocv_per_cell_v(1.0);
            if (!(volts > 0.0 && volts < 1000.0) || !(o->rho > 0.01 && o->rho < 5.0)) {
              throw BadInput(
                  "thrust-stand: expected --voltage in (0, 1000) V and "
                  "--air-density-kgpm3 in (0.01, 5)");
            }
            const auto num = [](double x) {
              return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
            };
            nlohmann::ordered_json rows = nlohmann::json::array();
            std::ostringstream out;
            out << std::fixed;
            if (!o->json) {
              out << "# " << v.name << " at " << std::setprecision(1) << volts << " V, rho "
                  << std::setprecision(3) << o->rho << " kg/m^3\n"
                  << "throttle    rpm  thrust_g  torque_nm  current_a  power_w  g_per_w\n";
            }
            for (int t = 10; t <= 100; t += 10) {
              const physics::ThrustStandRow r =
                  physics::thrust_stand_row(v.rotorcraft, t / 100.0, volts, o->rho);
              const double grams = r.thrust_n / 9.80665 * 1e3;
              const double g_per_w = r.power_w > 0.0 ? grams / r.power_w : 0.0;
              if (o->json) {
                rows.push_back({{"throttle", num(r.throttle)},
                                {"rpm", num(r.rpm)},
                                {"thrust_g", num(grams)},
                                {"torque_nm", num(r.torque_nm)},
                                {"current_a", num(r.current_a)},
                                {"power_w", num(r.power_w)},
                                {"g_per_w", num(g_per_w)}});
              } else {
                out << std::setw(7) << t << " %" << std::setprecision(0) << std::setw(7) << r.rpm
                    << std::setw(10) << grams << std::setprecision(3) << std::setw(11)
                    << r.torque_nm << std::setprecision(2) << std::setw(11) << r.current_a
                    << std::setprecision(1) << std::setw(9) << r.power_w << std::setprecision(2)
                    << std::setw(9) << g_per_w << "\n";
              }
            }
            if (o->json) {
              nlohmann::ordered_json j;
              j["vehicle"] = v.name;
              j["voltage_v"] = num(volts);
              j["air_density_kgpm3"] = num(o->rho);
              j["rows"] = rows;
              out << json_text(j) << "\n";
            }
            std::cout << out.str();
            return 0;
          }};
}

}  // namespace skyrelay::app
