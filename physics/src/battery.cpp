#include "skyrelay/physics/battery.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace skyrelay::physics {

namespace {

double finite_or_zero(double x) {
  return std::isfinite(x) ? x : 0.0;
}

// Resting voltage of a LiCoO2-graphite polymer (RC LiPo) cell at SoC = 0, 0.05, ..., 1: the
// chart the LiPo trade publishes for a rested cell (4.20 V full, 3.27 V empty); docs/PHYSICS.md.
constexpr int kOcvPoints = 21;
constexpr double kOcvV[kOcvPoints] = {3.27, 3.61, 3.69, 3.71, 3.73, 3.75, 3.77,
                                      3.79, 3.80, 3.82, 3.84, 3.85, 3.87, 3.91,
                                      3.95, 3.98, 4.02, 4.08, 4.11, 4.15, 4.20};

// Pack quantities at the start of a step: effective open-circuit voltage and series resistance.
struct PackNow {
  double e_v = 0.0;    // n_s (V_oc - v_1)
  double r_ohm = 0.0;  // n_s R_0
};

PackNow pack_now(const BatteryModel& m, const BatteryState& s) {
  const double n = static_cast<double>(m.cells_series);
  return {n * (m.ocv_per_cell_v(s.soc) - s.v_rc_per_cell), n * m.r0_group_ohm()};
}

// Current for load power p (> 0 discharging), the larger-voltage root; `overload` when p exceeds
// what the pack can deliver, and then the maximum-power point.
double load_current_a(const PackNow& pk, double p_w, bool& overload) {
  overload = false;
  if (p_w == 0.0) return 0.0;
  const double e = pk.e_v;
  if (p_w > 0.0 && !(e > 0.0)) {
    overload = true;
    return 0.0;
  }
  const double disc = e * e - 4.0 * pk.r_ohm * p_w;
  if (disc < 0.0) {  // only for p_w > 0
    overload = true;
    return e / (2.0 * pk.r_ohm);
  }
  // 2 P / (E + sqrt(disc)) instead of (E - sqrt(disc)) / (2 R): no cancellation for small P and
  // valid for R = 0 and for charging (p_w < 0, i < 0).
  const double denom = e + std::sqrt(disc);
  return denom > 0.0 ? 2.0 * p_w / denom : 0.0;
}

}  // namespace

double generic_lipo_ocv_per_cell_v(double soc) {
  const double x = std::clamp(finite_or_zero(soc), 0.0, 1.0) * (kOcvPoints - 1);
  const int j = std::min(static_cast<int>(x), kOcvPoints - 2);
  const double t = x - j;
  return kOcvV[j] + t * (kOcvV[j + 1] - kOcvV[j]);
}

int BatteryModel::cells_parallel() const {
  return std::max(1, static_cast<int>(std::lround(capacity_ah / cell_capacity_ah)));
}

double BatteryModel::ocv_per_cell_v(double soc) const {
  const double x = std::clamp(finite_or_zero(soc), 0.0, 1.0);
  if (ocv_soc.empty()) return generic_lipo_ocv_per_cell_v(x);
  if (x <= ocv_soc.front()) return ocv_v.front();
  if (x >= ocv_soc.back()) return ocv_v.back();
  const auto it = std::upper_bound(ocv_soc.begin(), ocv_soc.end(), x);
  const auto j = static_cast<std::size_t>(it - ocv_soc.begin());
  const double t = (x - ocv_soc[j - 1]) / (ocv_soc[j] - ocv_soc[j - 1]);
  return ocv_v[j - 1] + t * (ocv_v[j] - ocv_v[j - 1]);
}

double BatteryModel::nominal_energy_j() const {
  double per_cell_v = 0.0;  // int_0^1 V_oc dSoC
  if (ocv_soc.empty()) {    // trapezoids of the generic table (exact for its interpolation)
    for (int j = 1; j < kOcvPoints; ++j) per_cell_v += 0.5 * (kOcvV[j] + kOcvV[j - 1]);
    per_cell_v /= kOcvPoints - 1;
  } else {
    // Flat outside the table, trapezoids inside (exact for linear interpolation).
    per_cell_v = ocv_v.front() * ocv_soc.front() + ocv_v.back() * (1.0 - ocv_soc.back());
    for (std::size_t j = 1; j < ocv_soc.size(); ++j) {
      per_cell_v += 0.5 * (ocv_v[j] + ocv_v[j - 1]) * (ocv_soc[j] - ocv_soc[j - 1]);
    }
  }
  return static_cast<double>(cells_series) * capacity_ah * 3600.0 * per_cell_v;
}

double BatteryModel::capacity_for_nominal_energy_ah(double energy_j) const {
  BatteryModel one_ah = *this;
  one_ah.capacity_ah = 1.0;
  return energy_j / one_ah.nominal_energy_j();  // nominal energy is linear in the capacity
}

void BatteryModel::validate() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("BatteryModel: " + what);
  };
  require(cells_series >= 1, "cells_series must be >= 1");
  require(std::isfinite(capacity_ah) && capacity_ah > 0.0, "capacity_ah must be > 0");
  require(std::isfinite(cell_capacity_ah) && cell_capacity_ah > 0.0,
          "cell_capacity_ah must be > 0");
  require(std::isfinite(cutoff_filter_s) && cutoff_filter_s >= 0.0, "cutoff_filter_s must be >= 0");
  require(std::isfinite(r0_ohm_per_cell) && r0_ohm_per_cell >= 0.0, "r0_ohm_per_cell must be >= 0");
  require(std::isfinite(r1_ohm_per_cell) && r1_ohm_per_cell >= 0.0, "r1_ohm_per_cell must be >= 0");
  require(std::isfinite(c1_f_per_cell) && c1_f_per_cell > 0.0, "c1_f_per_cell must be > 0");
  require(std::isfinite(cutoff_v_per_cell) && cutoff_v_per_cell > 0.0,
          "cutoff_v_per_cell must be > 0");
  require(ocv_soc.size() == ocv_v.size(), "ocv_soc and ocv_v differ in length");
  if (ocv_soc.empty()) return;
  require(ocv_soc.size() >= 2, "the OCV table needs at least 2 points");
  for (std::size_t j = 0; j < ocv_soc.size(); ++j) {
    const std::string row = " (point " + std::to_string(j) + ")";
    require(std::isfinite(ocv_soc[j]) && ocv_soc[j] >= 0.0 && ocv_soc[j] <= 1.0,
            "ocv_soc must lie in [0, 1]" + row);
    require(std::isfinite(ocv_v[j]) && ocv_v[j] > 0.0, "ocv_v must be > 0" + row);
    require(j == 0 || ocv_soc[j] > ocv_soc[j - 1], "ocv_soc must increase strictly" + row);
  }
}

BatteryState battery_initial_state(const BatteryModel& m, double soc) {
  BatteryState s;
  s.soc = std::clamp(finite_or_zero(soc), 0.0, 1.0);
  s.voltage_v = static_cast<double>(m.cells_series) * m.ocv_per_cell_v(s.soc);
  s.filtered_voltage_v = s.voltage_v;
  s.at_cutoff = s.voltage_v <= static_cast<double>(m.cells_series) * m.cutoff_v_per_cell;
  return s;
}

double battery_max_power_w(const BatteryModel& m, const BatteryState& s) {
  const PackNow pk = pack_now(m, s);
  if (!(pk.e_v > 0.0)) return 0.0;
  if (pk.r_ohm == 0.0) return std::numeric_limits<double>::infinity();
  return pk.e_v * pk.e_v / (4.0 * pk.r_ohm);
}

double battery_loaded_voltage_v(const BatteryModel& m, const BatteryState& s, double p_w) {
  const PackNow pk = pack_now(m, s);
  bool overload = false;
  const double i = load_current_a(pk, finite_or_zero(p_w), overload);
  return pk.e_v - pk.r_ohm * i;
}

BatteryStepConstants battery_step_constants(const BatteryModel& m, double dt_s) {
  BatteryStepConstants c;
  c.dt_s = std::isfinite(dt_s) && dt_s > 0.0 ? dt_s : 0.0;
  if (m.r1_ohm_per_cell > 0.0) {
    c.rc_relaxed = -std::expm1(-c.dt_s / (m.r1_group_ohm() * m.c1_group_f()));
  }
  c.filter_relaxed = m.cutoff_filter_s > 0.0 ? -std::expm1(-c.dt_s / m.cutoff_filter_s) : 1.0;
  return c;
}

void battery_step(const BatteryModel& m, BatteryState& s, double p_w, double dt_s) {
  battery_step(m, s, p_w, battery_step_constants(m, dt_s));
}

void battery_step(const BatteryModel& m, BatteryState& s, double p_w,
                  const BatteryStepConstants& c) {
  p_w = finite_or_zero(p_w);
  const double dt = c.dt_s;
  const double n = static_cast<double>(m.cells_series);
  const PackNow pk = pack_now(m, s);
  bool overload = false;
  const double i = load_current_a(pk, p_w, overload);
  const double v_during = pk.e_v - pk.r_ohm * i;  // terminal voltage while the step starts

  // RC pair, exact for constant i: v_1 -> i R_1 with tau = R_1 C_1; its heat v_1^2 / R_1
  // integrated in closed form (tau / R_1 = C_1).
  const double r0 = m.r0_group_ohm(), r1 = m.r1_group_ohm(), c1 = m.c1_group_f();
  const double v_inf = i * r1;
  const double dv = s.v_rc_per_cell - v_inf;
  double v1_end = v_inf;
  double heat_rc_per_cell_j = 0.0;
  if (r1 > 0.0) {
    const double one_minus_e1 = c.rc_relaxed;
    const double one_minus_e2 = one_minus_e1 * (2.0 - one_minus_e1);  // 1 - e^-2x, one expm1
    v1_end = v_inf + dv * (1.0 - one_minus_e1);
    heat_rc_per_cell_j =
        i * i * r1 * dt + 2.0 * v_inf * dv * c1 * one_minus_e1 + 0.5 * dv * dv * c1 * one_minus_e2;
  }
  const double soc_end = std::clamp(s.soc - i * dt / (3600.0 * m.capacity_ah), 0.0, 1.0);

  s.current_a = i;
  s.v_rc_per_cell = v1_end;
  s.soc = soc_end;
  s.energy_drawn_j += v_during * i * dt;  // = p_w dt unless overloaded
  s.heat_j += n * (i * i * r0 * dt + heat_rc_per_cell_j);
  s.voltage_v = n * (m.ocv_per_cell_v(soc_end) - v1_end - i * r0);
  // The monitor's voltage: a first-order low-pass of the terminal voltage, which is v_during
  // through the step (the current is held); exact for that.
  if (dt > 0.0) s.filtered_voltage_v += c.filter_relaxed * (v_during - s.filtered_voltage_v);
  (void)overload;  // an overload collapses V_t to E / 2: the filtered voltage follows
  const double cutoff_v = n * m.cutoff_v_per_cell;
  if (s.filtered_voltage_v <= cutoff_v || (soc_end <= 0.0 && i > 0.0)) s.at_cutoff = true;
}

double battery_usable_energy_j(const BatteryModel& m, double load_w, double dt_s) {
  if (!(load_w > 0.0) || !(dt_s > 0.0) || !std::isfinite(load_w) || !std::isfinite(dt_s)) {
    return 0.0;
  }
  BatteryState s = battery_initial_state(m, 1.0);
  if (s.at_cutoff || load_w > battery_max_power_w(m, s)) return 0.0;
  const BatteryStepConstants c = battery_step_constants(m, dt_s);
  // Bounded: at most twice the nominal energy's worth of steps (the cut-off ends it long before).
  const double max_steps = 2.0 * m.nominal_energy_j() / (load_w * dt_s) + 10.0;
  for (double k = 0; k < max_steps && !s.at_cutoff; k += 1.0) battery_step(m, s, load_w, c);
  return s.energy_drawn_j;
}

}  // namespace skyrelay::physics
