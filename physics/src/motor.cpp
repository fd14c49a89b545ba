#include "skyrelay/physics/motor.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "data_files.hpp"

namespace skyrelay::physics {

double PaperPowerFit::per_motor_power_w(double thrust_n) const {
  const double n = static_cast<double>(rotors);
  const double w_kg = n * thrust_n / gravity_mps2;  // total weight carried, kilogram-force
  return power_w(w_kg) / n;
}

void MotorCurve::finalize() {
  const auto& x = table_thrust_n;
  const auto& y = table_power_w;
  if (x.size() != y.size()) {
    throw std::invalid_argument("motor curve '" + name +
                                "': thrust and power columns differ in length");
  }
  if (x.size() < 2)
    throw std::invalid_argument("motor curve '" + name + "': needs at least 2 rows");
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      throw std::invalid_argument("motor curve '" + name + "': non-finite value in row " +
                                  std::to_string(i));
    }
    if (i > 0 && !(x[i] > x[i - 1])) {
      throw std::invalid_argument("motor curve '" + name +
                                  "': thrust must increase strictly (row " + std::to_string(i) +
                                  ")");
    }
  }
  const std::size_t n = x.size();
  slope_w_per_n_.assign(n, 0.0);
  if (n == 2) {
    slope_w_per_n_[0] = slope_w_per_n_[1] = (y[1] - y[0]) / (x[1] - x[0]);
    return;
  }
  // Slope of the parabola through three neighbouring nodes: exact for quadratic data.
  auto secant = [&](std::size_t i) { return (y[i + 1] - y[i]) / (x[i + 1] - x[i]); };
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = x[i] - x[i - 1], h1 = x[i + 1] - x[i];
    slope_w_per_n_[i] = (h1 * secant(i - 1) + h0 * secant(i)) / (h0 + h1);
  }
  {
    const double h0 = x[1] - x[0], h1 = x[2] - x[1];
    slope_w_per_n_[0] = ((2.0 * h0 + h1) * secant(0) - h0 * secant(1)) / (h0 + h1);
  }
  {
    const double h1 = x[n - 1] - x[n - 2], h0 = x[n - 2] - x[n - 3];
    slope_w_per_n_[n - 1] = ((2.0 * h1 + h0) * secant(n - 2) - h1 * secant(n - 3)) / (h0 + h1);
  }
}

double MotorCurve::power_w(double thrust_n) const {
  const auto& x = table_thrust_n;
  const auto& y = table_power_w;
  if (slope_w_per_n_.size() != x.size() || x.size() < 2) {
    throw std::logic_error("motor curve '" + name + "' used before finalize()");
  }
  double p;
  if (thrust_n <= x.front()) {
    p = y.front();
  } else if (thrust_n >= x.back()) {
    p = y.back() + slope_w_per_n_.back() * (thrust_n - x.back());
  } else {
    const auto it = std::upper_bound(x.begin(), x.end(), thrust_n);
    const auto i = static_cast<std::size_t>(it - x.begin()) - 1;
    const double h = x[i + 1] - x[i];
    const double s = (thrust_n - x[i]) / h;
    const double s2 = s * s, s3 = s2 * s;
    // Cubic Hermite basis.
    p = (2 * s3 - 3 * s2 + 1) * y[i] + (s3 - 2 * s2 + s) * h * slope_w_per_n_[i] +
        (-2 * s3 + 3 * s2) * y[i + 1] + (s3 - s2) * h * slope_w_per_n_[i + 1];
  }
  return std::max(p, 0.0);
}

MotorCurve MotorCurve::tabulate_fit(std::string name, std::string source, const PaperPowerFit& fit,
                                    double max_thrust_n, double step_n) {
  if (!(max_thrust_n > 0.0) || !(step_n > 0.0)) {
    throw std::invalid_argument("tabulate_fit: max_thrust_n and step_n must be > 0");
  }
  MotorCurve c;
  c.name = std::move(name);
  c.source = std::move(source);
  c.fit = fit;
  // Nodes at k * step, plus max_thrust_n itself unless it is (almost) a node already.
  for (int k = 0;; ++k) {
    const double t = k * step_n;
    if (t >= max_thrust_n - 1e-9 * step_n) break;
    c.table_thrust_n.push_back(t);
  }
  c.table_thrust_n.push_back(max_thrust_n);
  for (double t : c.table_thrust_n) c.table_power_w.push_back(fit.per_motor_power_w(t));
  c.finalize();
  return c;
}

std::vector<std::string> available_motor_names() {
  return detail::names_of(detail::embedded_motors());
}

std::vector<std::string> available_motor_names(const std::filesystem::path& dir) {
  return detail::yaml_stems(dir, "motor");
}

namespace {

double read_number(const YAML::Node& node, const std::string& key, const std::string& where) {
  if (!node[key]) throw std::runtime_error(where + ": missing key '" + key + "'");
  try {
    return node[key].as<double>();
  } catch (const YAML::Exception&) {
    throw std::runtime_error(where + ": '" + key + "' must be a number");
  }
}

}  // namespace

MotorCurve parse_motor_curve(const std::string& text, const std::string& where,
                             const std::string& stem) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error(where + ": expected a mapping at top level");
  MotorCurve c;
  try {
    c.name = root["name"] ? root["name"].as<std::string>() : stem;
    if (!root["source"]) throw std::runtime_error(where + ": missing key 'source'");
    c.source = root["source"].as<std::string>();
    if (const YAML::Node f = root["paper_fit"]) {
      PaperPowerFit fit;
      fit.name = c.name;
      fit.c1_w_per_kg2 = read_number(f, "c1_w_per_kg2", where + ": paper_fit");
      fit.c2_w_per_kg = read_number(f, "c2_w_per_kg", where + ": paper_fit");
      fit.c3_w = read_number(f, "c3_w", where + ": paper_fit");
      fit.gravity_mps2 = read_number(f, "gravity_mps2", where + ": paper_fit");
      fit.rotors = static_cast<int>(read_number(f, "rotors", where + ": paper_fit"));
      c.fit = fit;
    }
    const YAML::Node table = root["table"];
    if (!table || !table.IsSequence()) {
      throw std::runtime_error(where + ": 'table' must be a list of {thrust_n, power_w}");
    }
    for (std::size_t i = 0; i < table.size(); ++i) {
      const std::string row = where + ": table[" + std::to_string(i) + "]";
      c.table_thrust_n.push_back(read_number(table[i], "thrust_n", row));
      c.table_power_w.push_back(read_number(table[i], "power_w", row));
    }
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
  try {
    c.finalize();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
  return c;
}

MotorCurve load_motor_curve(const std::filesystem::path& path) {
  return parse_motor_curve(detail::read_file_text(path, "motor file"), path.string(),
                           path.stem().string());
}

MotorCurve load_motor_curve_by_name(const std::string& name) {
  return detail::parse_embedded(detail::embedded_motors(), name, "motor", parse_motor_curve);
}

MotorCurve load_motor_curve_by_name(const std::string& name, const std::filesystem::path& dir) {
  return detail::load_from_folder(
      dir, name, "motor", [](const std::filesystem::path& p) { return load_motor_curve(p); });
}

MotorLag::MotorLag(double time_constant_s, double max_thrust_n, double initial_thrust_n)
    : time_constant_s_(time_constant_s),
      max_thrust_n_(max_thrust_n),
      thrust_n_(std::clamp(initial_thrust_n, 0.0, max_thrust_n)),
      mean_thrust_n_(thrust_n_) {
  if (!(time_constant_s >= 0.0) || !(max_thrust_n > 0.0)) {
    throw std::invalid_argument("MotorLag: time constant must be >= 0 and max thrust > 0");
  }
}

double MotorLag::step(double command_n, double dt_s) {
  if (dt_s != cached_dt_s_) {
    cached_dt_s_ = dt_s;
    if (time_constant_s_ > 0.0) {
      decay_ = std::exp(-dt_s / time_constant_s_);
      mean_gain_ = time_constant_s_ / dt_s * (1.0 - decay_);
    } else {
      decay_ = 0.0;  // no lag: the rotor follows the command within the step
      mean_gain_ = 0.0;
    }
  }
  const double target = std::clamp(command_n, 0.0, max_thrust_n_);
  const double delta = thrust_n_ - target;
  mean_thrust_n_ = target + delta * mean_gain_;
  thrust_n_ = target + delta * decay_;
  return thrust_n_;
}

}  // namespace skyrelay::physics
