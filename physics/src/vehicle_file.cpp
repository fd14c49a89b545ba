#include "skyrelay/physics/vehicle_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "data_files.hpp"
#include "skyrelay/common/units.hpp"

namespace skyrelay::physics {

std::vector<std::string> available_vehicle_names() {
  return detail::names_of(detail::embedded_vehicles());
}

std::vector<std::string> available_vehicle_names(const std::filesystem::path& dir) {
  return detail::yaml_stems(dir, "vehicle");
}

namespace {

struct Reader {
  std::string file;

  [[noreturn]] void fail(const YAML::Node& n, const std::string& key,
                         const std::string& what) const {
    std::ostringstream o;
    o << file;
    if (n && n.Mark().line >= 0) o << ":" << n.Mark().line + 1;
    o << ": " << key << ": " << what;
    throw std::runtime_error(o.str());
  }
  YAML::Node map(const YAML::Node& parent, const std::string& key) const {
    const YAML::Node n = parent[key];
    if (!n || !n.IsMap()) fail(parent, key, "expected a mapping");
    return n;
  }
  double number(const YAML::Node& parent, const std::string& section, const std::string& key,
                double lo, double hi) const {
    const YAML::Node n = parent[key];
    const std::string full = section + "." + key;
    if (!n) fail(parent, full, "missing");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, full, "expected a number, got '" + (n.IsScalar() ? n.Scalar() : "?") + "'");
    }
    if (!std::isfinite(v) || v < lo || v > hi) {
      std::ostringstream o;
      o << "expected a number in [" << lo << ", " << hi << "], got " << v;
      fail(n, full, o.str());
    }
    return v;
  }
  double optional_number(const YAML::Node& parent, const std::string& section,
                         const std::string& key, double lo, double hi, double fallback) const {
    return parent[key] ? number(parent, section, key, lo, hi) : fallback;
  }
};

}  // namespace

VehicleFile parse_vehicle_file(const std::string& text, const std::string& where,
                               const std::string& stem) {
  const Reader r{where};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(r.file + ": " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error(r.file + ": expected a mapping at top level");
  VehicleFile v;
  try {
    v.name = root["name"] ? root["name"].as<std::string>() : stem;
    if (!root["source"]) r.fail(root, "source", "missing");
    v.source = root["source"].as<std::string>();

    const YAML::Node frame = r.map(root, "frame");
    v.mass_kg = r.number(frame, "frame", "mass_kg", 1e-3, 1e3);
    v.side_m = r.number(frame, "frame", "side_m", 1e-2, 20.0);
    v.height_m = r.number(frame, "frame", "height_m", 1e-3, 5.0);
    const YAML::Node drag = frame["drag_area_m2"];
    if (!drag || !drag.IsSequence() || drag.size() != 3) {
      r.fail(frame, "frame.drag_area_m2", "expected [x, y, z] in m^2");
    }
    for (int i = 0; i < 3; ++i) {
      const double a = drag[static_cast<std::size_t>(i)].as<double>();
      if (!std::isfinite(a) || a < 0.0 || a > 100.0) {
        r.fail(drag, "frame.drag_area_m2", "expected areas in [0, 100] m^2");
      }
      v.rotorcraft.drag_area_body_m2[i] = a;
    }

    const YAML::Node rotor = r.map(root, "rotor");
    BladeGeometry& b = v.rotorcraft.rotor.blade;
    b.radius_m = r.number(rotor, "rotor", "radius_m", 1e-2, 10.0);
    b.blades = static_cast<int>(r.number(rotor, "rotor", "blades", 2, 8));
    b.hub_radius_over_R = r.number(rotor, "rotor", "hub_radius_over_R", 0.0, 0.5);
    // Rotors at the corners of the square frame: adjacent hubs are side_m apart, so two discs
    // of 2 R overlap by 2 R - side_m.
    if (2.0 * b.radius_m > v.side_m) {
      std::ostringstream o;
      o << "expected propellers that clear each other on the " << v.side_m
        << " m frame (2 radius_m <= frame.side_m, adjacent hubs frame.side_m apart), got 2 x "
        << b.radius_m << " m: the discs overlap by " << std::setprecision(3)
        << 1e3 * (2.0 * b.radius_m - v.side_m) << " mm";
      r.fail(rotor["radius_m"], "rotor.radius_m", o.str());
    }
    const YAML::Node geo = rotor["geometry"];
    if (!geo || !geo.IsSequence() || geo.size() < 2) {
      r.fail(rotor, "rotor.geometry", "expected a list of [r/R, c/R, beta_deg] (two or more)");
    }
    for (const YAML::Node& row : geo) {
      if (!row.IsSequence() || row.size() != 3) {
        r.fail(row, "rotor.geometry", "expected [r/R, c/R, beta_deg]");
      }
      b.r_over_R.push_back(row[0].as<double>());
      b.chord_over_R.push_back(row[1].as<double>());
      b.pitch_rad.push_back(row[2].as<double>() * kPi / 180.0);
    }
    if (const YAML::Node af = rotor["airfoil"]) {
      AirfoilPolar& a = v.rotorcraft.rotor.airfoil;
      a.lift_slope_per_rad = r.optional_number(af, "rotor.airfoil", "lift_slope_per_rad", 0.5, 10.0,
                                               a.lift_slope_per_rad);
      a.zero_lift_alpha_rad = r.optional_number(af, "rotor.airfoil", "zero_lift_alpha_rad", -0.3,
                                                0.3, a.zero_lift_alpha_rad);
      a.cl_max = r.optional_number(af, "rotor.airfoil", "cl_max", 0.2, 3.0, a.cl_max);
      a.cd0 = r.optional_number(af, "rotor.airfoil", "cd0", 1e-4, 0.5, a.cd0);
      a.cd_lift_factor =
          r.optional_number(af, "rotor.airfoil", "cd_lift_factor", 0.0, 1.0, a.cd_lift_factor);
      a.reynolds_exponent = r.optional_number(af, "rotor.airfoil", "reynolds_exponent", -1.0, 0.0,
                                              a.reynolds_exponent);
    }
    try {
      b.validate();
    } catch (const std::invalid_argument& e) {
      r.fail(geo, "rotor.geometry", e.what());
    }

    const YAML::Node motor = r.map(root, "motor");
    BldcModel& m = v.rotorcraft.motor;
    m.kv_rpm_per_v = r.number(motor, "motor", "kv_rpm_per_v", 1.0, 1e5);
    m.winding_resistance_ohm = r.number(motor, "motor", "winding_resistance_ohm", 1e-4, 100.0);
    m.no_load_current_a = r.number(motor, "motor", "no_load_current_a", 0.0, 100.0);
    m.max_current_a = r.number(motor, "motor", "max_current_a", 0.1, 1e4);
    m.esc_efficiency = r.number(motor, "motor", "esc_efficiency", 0.5, 1.0);
    m.rotor_inertia_kgm2 = r.number(motor, "motor", "rotor_inertia_kgm2", 1e-8, 10.0);
    m.governor_gain_v_per_radps = r.optional_number(motor, "motor", "governor_gain_v_per_radps",
                                                    0.0, 10.0, m.governor_gain_v_per_radps);

    const YAML::Node bat = r.map(root, "battery");
    BatteryModel& c = v.rotorcraft.battery;
    c.cells_series = static_cast<int>(r.number(bat, "battery", "cells_series", 1, 30));
    c.cell_capacity_ah = r.number(bat, "battery", "cell_capacity_ah", 1e-3, 1e3);
    c.capacity_ah = c.cell_capacity_ah;  // until the scenario's energy sizes the pack
    c.r0_ohm_per_cell = r.number(bat, "battery", "r0_ohm_per_cell", 0.0, 1.0);
    c.r1_ohm_per_cell = r.number(bat, "battery", "r1_ohm_per_cell", 0.0, 1.0);
    c.c1_f_per_cell = r.number(bat, "battery", "c1_f_per_cell", 1.0, 1e7);
    c.cutoff_v_per_cell = r.number(bat, "battery", "cutoff_v_per_cell", 2.5, 4.0);
    c.cutoff_filter_s =
        r.optional_number(bat, "battery", "cutoff_filter_s", 0.0, 60.0, c.cutoff_filter_s);

    if (const YAML::Node z = root["zeng"]) {
      ZengVehicleParams p;
      p.weight_n = r.number(z, "zeng", "weight_n", 1e-3, 1e5);
      p.disc_area_m2 = r.number(z, "zeng", "disc_area_m2", 1e-4, 1e3);
      p.solidity = r.number(z, "zeng", "solidity", 1e-3, 1.0);
      p.tip_speed_mps = r.number(z, "zeng", "tip_speed_mps", 1.0, 340.0);
      p.profile_drag_coefficient = r.number(z, "zeng", "profile_drag_coefficient", 1e-4, 0.5);
      p.induced_correction_k = r.number(z, "zeng", "induced_correction_k", 0.0, 2.0);
      p.fuselage_drag_ratio = r.number(z, "zeng", "fuselage_drag_ratio", 0.0, 100.0);
      v.zeng = p;
    }
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(r.file + ": " + e.what());
  }
  return v;
}

VehicleFile load_vehicle_file(const std::filesystem::path& path) {
  return parse_vehicle_file(detail::read_file_text(path, "vehicle file"), path.string(),
                            path.stem().string());
}

VehicleFile load_vehicle_by_name(const std::string& name) {
  return detail::parse_embedded(detail::embedded_vehicles(), name, "vehicle", parse_vehicle_file);
}

VehicleFile load_vehicle_by_name(const std::string& name, const std::filesystem::path& dir) {
  return detail::load_from_folder(
      dir, name, "vehicle", [](const std::filesystem::path& p) { return load_vehicle_file(p); });
}

namespace {

double static_thrust_n(const RotorcraftModel& m, double omega, double rho) {
  return rotor_loads(m.rotor, omega, 0.0, 0.0, rho).thrust_n;
}

// Speed at which one rotor gives `thrust_n` in still air (bisection: thrust rises with speed).
double hover_omega(const RotorcraftModel& m, double thrust_n, double rho) {
  double lo = 0.0, hi = 100.0;
  while (static_thrust_n(m, hi, rho) < thrust_n && hi < 1e5) hi *= 2.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (static_thrust_n(m, mid, rho) < thrust_n ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

RotorOperatingPoint static_operating_point(const RotorcraftModel& m, double thrust_n, double rho,
                                           double v_bus_v) {
  RotorOperatingPoint op;
  op.omega_radps = hover_omega(m, thrust_n, rho);
  const RotorLoads l = rotor_loads(m.rotor, op.omega_radps, 0.0, 0.0, rho);
  op.torque_nm = l.torque_nm;
  op.shaft_power_w = l.shaft_power_w;
  const double k = m.motor.torque_constant_nm_per_a();
  const double i = op.torque_nm / k + m.motor.no_load_current_a;
  const double u = k * op.omega_radps + i * m.motor.winding_resistance_ohm;
  op.duty = u / v_bus_v;
  op.electrical_power_w = u * i / m.motor.esc_efficiency;
  const double h = 1e-3 * op.omega_radps;
  const double dq = (rotor_loads(m.rotor, op.omega_radps + h, 0.0, 0.0, rho).torque_nm -
                     rotor_loads(m.rotor, op.omega_radps - h, 0.0, 0.0, rho).torque_nm) /
                    (2.0 * h);
  op.time_constant_s = bldc_time_constant_s(m.motor, dq);
  return op;
}

double max_static_thrust_n(const RotorcraftModel& m, double rho, double v_bus_v) {
  // Full duty: the speed where motor torque K (i - i0), i = min((V - K w) / R, i_max), equals
  // the rotor's torque. Motor torque falls and rotor torque rises with speed: bisection.
  const double k = m.motor.torque_constant_nm_per_a();
  auto excess = [&](double w) {
    const double i =
        std::min((v_bus_v - k * w) / m.motor.winding_resistance_ohm, m.motor.max_current_a);
    return k * (i - m.motor.no_load_current_a) - rotor_loads(m.rotor, w, 0.0, 0.0, rho).torque_nm;
  };
  double lo = 0.0, hi = v_bus_v / k;
  if (excess(1e-6) <= 0.0) return 0.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) > 0.0 ? lo : hi) = mid;
  }
  return static_thrust_n(m, lo, rho);
}

ThrustStandRow thrust_stand_row(const RotorcraftModel& m, double throttle, double v_bus_v,
                                double rho) {
  ThrustStandRow row;
  row.throttle = throttle;
  const double u = throttle * v_bus_v;
  const double k = m.motor.torque_constant_nm_per_a();
  const double r = m.motor.winding_resistance_ohm;
  auto current = [&](double w) { return std::min((u - k * w) / r, m.motor.max_current_a); };
  auto excess = [&](double w) {
    return k * (current(w) - m.motor.no_load_current_a) -
           rotor_loads(m.rotor, w, 0.0, 0.0, rho).torque_nm;
  };
  if (!(u > 0.0) || excess(1e-6) <= 0.0) return row;
  double lo = 0.0, hi = u / k;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) > 0.0 ? lo : hi) = mid;
  }
  const RotorLoads l = rotor_loads(m.rotor, lo, 0.0, 0.0, rho);
  row.rpm = lo * 30.0 / kPi;
  row.thrust_n = l.thrust_n;
  row.torque_nm = l.torque_nm;
  row.power_w = u * current(lo) / m.motor.esc_efficiency;
  row.current_a = row.power_w / v_bus_v;
  return row;
}

ZengVehicleParams zeng_parameters(const VehicleFile& v, double total_mass_kg, double g,
                                  double rho) {
  ZengVehicleParams p;
  p.air_density_kgpm3 = rho;
  if (v.zeng) {
    p = *v.zeng;
    p.air_density_kgpm3 = rho;
    return p;
  }
  const RotorcraftModel& m = v.rotorcraft;
  const double radius = m.rotor.blade.radius_m;
  p.weight_n = total_mass_kg * g;
  p.disc_area_m2 = 4.0 * kPi * radius * radius;
  p.solidity = m.rotor.blade.solidity();
  const double omega = hover_omega(m, p.weight_n / 4.0, rho);
  p.tip_speed_mps = omega * radius;
  // Profile drag at the 75 % radius Reynolds number in hover.
  const double chord = m.rotor.blade.chord_m(0.75);
  const double re = 0.75 * omega * radius * chord / m.rotor.air_kinematic_viscosity_m2ps;
  double cl = 0.0, cd = 0.0;
  m.rotor.airfoil.coefficients(m.rotor.airfoil.zero_lift_alpha_rad + 0.1, re, cl, cd);
  p.profile_drag_coefficient = cd;
  p.induced_correction_k = 0.1;
  const double horizontal_area = 0.5 * (m.drag_area_body_m2.x() + m.drag_area_body_m2.y());
  p.fuselage_drag_ratio = horizontal_area / (p.solidity * p.disc_area_m2);
  return p;
}

}  // namespace skyrelay::physics
