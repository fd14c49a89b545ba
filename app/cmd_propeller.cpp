// skyrelay propeller: BEMT coefficients of one propeller from its blade geometry.
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "skyrelay/common/json_text.hpp"
#include "skyrelay/physics/rotor.hpp"
#include "skyrelay/scenarios/scenario.hpp"

namespace skyrelay::app {
namespace {

using scenarios::ScenarioError;

[[noreturn]] void fail(const std::string& file, int line, const std::string& what) {
  throw ScenarioError(file + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
}

std::vector<std::string> split(const std::string& line, bool csv) {
  std::vector<std::string> out;
  std::string cell;
  if (csv) {
    std::stringstream ss(line);
    while (std::getline(ss, cell, ',')) {
      const auto b = cell.find_first_not_of(" \t\r");
      const auto e = cell.find_last_not_of(" \t\r");
      out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
    }
  } else {
    std::istringstream ss(line);
    while (ss >> cell) out.push_back(cell);
  }
  return out;
}

// Reads r/R, c/R and beta [deg] from a CSV with a header naming them (any order, other columns
// ignored) or from UIUC's whitespace-separated "r/R c/R beta" text files.
physics::BladeGeometry read_geometry(const std::string& file) {
  // A regular file of at most kMaxInputFileBytes, checked before reading: a FIFO or
  // /dev/zero is refused instead of read for ever.
  std::istringstream in(scenarios::read_input_file(file));
  std::string line;
  int line_no = 0, col_r = -1, col_c = -1, col_b = -1;
  bool csv = false;
  physics::BladeGeometry g;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (col_r < 0) {  // header
      csv = line.find(',') != std::string::npos;
      const auto cols = split(line, csv);
      for (std::size_t i = 0; i < cols.size(); ++i) {
        if (cols[i] == "r/R") col_r = static_cast<int>(i);
        if (cols[i] == "c/R") col_c = static_cast<int>(i);
        if (cols[i] == "beta") col_b = static_cast<int>(i);
      }
      if (col_r < 0 || col_c < 0 || col_b < 0) {
        fail(file, line_no,
             "expected a header naming the columns r/R, c/R and beta, got \"" + line + "\"");
      }
      continue;
    }
    const auto cols = split(line, csv);
    const int need = std::max({col_r, col_c, col_b}) + 1;
    if (static_cast<int>(cols.size()) < need) {
      fail(file, line_no,
           "expected at least " + std::to_string(need) + " columns, got " +
               std::to_string(cols.size()));
    }
    const auto number = [&](int col, const char* name) {
      const std::string& s = cols[static_cast<std::size_t>(col)];
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(s, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != s.size() || s.empty() || !std::isfinite(v)) {
        fail(file, line_no, std::string(name) + ": expected a number, got \"" + s + "\"");
      }
      return v;
    };
    const double r = number(col_r, "r/R"), c = number(col_c, "c/R"), b = number(col_b, "beta");
    if (!(r > 0.0 && r <= 1.0)) fail(file, line_no, "r/R: expected in (0, 1], got " + cols[col_r]);
    if (!g.r_over_R.empty() && !(r > g.r_over_R.back())) {
      fail(file, line_no,
           "r/R: expected increasing, got " + cols[col_r] + " after " +
               std::to_string(g.r_over_R.back()));
    }
    if (!(c > 0.0 && c < 1.0)) fail(file, line_no, "c/R: expected in (0, 1), got " + cols[col_c]);
    if (!(std::abs(b) < 90.0)) {
      fail(file, line_no, "beta: expected degrees in (-90, 90), got " + cols[col_b]);
    }
    g.r_over_R.push_back(r);
    g.chord_over_R.push_back(c);
    g.pitch_rad.push_back(b * std::numbers::pi / 180.0);
  }
  if (col_r < 0) fail(file, 0, "expected a header naming r/R, c/R and beta, got an empty file");
  if (g.r_over_R.size() < 2) {
    fail(file, line_no,
         "expected at least 2 radial stations, got " + std::to_string(g.r_over_R.size()));
  }
  return g;
}

void check_range(const char* option, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi) || !std::isfinite(v)) {
    std::ostringstream os;
    os << option << ": expected a value in [" << lo << ", " << hi << "], got " << v;
    throw ScenarioError(os.str());
  }
}

}  // namespace

Command add_propeller_command(CLI::App& app) {
  struct Opts {
    std::string file;
    double diameter_in = 0.0, rpm = 0.0, advance_ratio = 0.0, rho = 1.225;
    int blades = 2;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "propeller",
      "BEMT thrust and power of one propeller from its blade geometry (UIUC r/R, c/R, beta)");
  sub->add_option("GEOMETRY", o->file,
                  "Geometry file: CSV with a header naming r/R, c/R, beta [deg], or a UIUC "
                  "whitespace-separated geometry text file")
      ->required();
  sub->add_option("--diameter-in", o->diameter_in, "Propeller diameter [inch]")->required();
  sub->add_option("--blades", o->blades, "Number of blades")->capture_default_str();
  sub->add_option("--rpm", o->rpm, "Rotational speed [rev/min]")->required();
  sub->add_option("--advance-ratio", o->advance_ratio, "J = V / (n D); 0 is static")
      ->capture_default_str();
  sub->add_option("--air-density-kgpm3", o->rho, "Air density [kg/m^3]")->capture_default_str();
  sub->add_flag("--json", o->json, "Print one JSON object on stdout");
  return {
      sub, [o] {
        check_range("--diameter-in", o->diameter_in, 1.0, 200.0);
        check_range("--blades", o->blades, 1, 16);
        check_range("--rpm", o->rpm, 1.0, 100000.0);
        check_range("--advance-ratio", o->advance_ratio, 0.0, 3.0);
        check_range("--air-density-kgpm3", o->rho, 0.01, 5.0);
        physics::RotorModel m;
        m.blade = read_geometry(o->file);
        m.blade.radius_m = 0.5 * o->diameter_in * 0.0254;
        m.blade.blades = o->blades;
        m.blade.hub_radius_over_R = std::min(m.blade.hub_radius_over_R, m.blade.r_over_R.front());
        try {
          m.blade.validate();
        } catch (const std::invalid_argument& e) {
          fail(o->file, 0, e.what());
        }
        const double n = o->rpm / 60.0, d = 2.0 * m.blade.radius_m;
        const double omega = 2.0 * std::numbers::pi * n, v = o->advance_ratio * n * d;
        const physics::RotorLoads l = physics::rotor_loads(m, omega, v, 0.0, o->rho);
        const double ct = l.thrust_n / (o->rho * n * n * std::pow(d, 4));
        const double cp = l.shaft_power_w / (o->rho * n * n * n * std::pow(d, 5));
        std::ostringstream os;
        os << std::setprecision(6);
        if (o->json) {
          const auto num = [](double x) {
            return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
          };
          nlohmann::ordered_json j;
          j["ct"] = num(ct);
          j["cp"] = num(cp);
          j["thrust_n"] = num(l.thrust_n);
          j["torque_nm"] = num(l.torque_nm);
          j["shaft_power_w"] = num(l.shaft_power_w);
          j["advance_ratio"] = num(o->advance_ratio);
          j["rpm"] = num(o->rpm);
          j["air_speed_mps"] = num(v);
          j["air_density_kgpm3"] = num(o->rho);
          os << json_text(j) << "\n";
        } else {
          os << "CT               " << ct << "\nCP               " << cp << "\nthrust           "
             << l.thrust_n << " N\ntorque           " << l.torque_nm << " N m\nshaft power      "
             << l.shaft_power_w << " W\nair speed        " << v << " m/s\n";
        }
        std::cout << os.str();
        return 0;
      }};
}

}  // namespace skyrelay::app
