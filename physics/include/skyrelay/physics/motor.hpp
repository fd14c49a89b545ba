#pragma once
// Motors: electrical power versus thrust (the paper's Sec. II-C fit, or a datasheet table) and
// the first-order thrust lag of one rotor.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "skyrelay/common/thrust_power_fit.hpp"

namespace skyrelay::physics {

/// The paper's thrust-power fit (eq. 17, ThrustPowerFit: P_th(W) = c1 W^2 + c2 W + c3, with W
/// the total weight carried in kilogram-force and P_th the power of all `rotors` motors
/// together), with what it takes to share it among the rotors.
struct PaperPowerFit : ThrustPowerFit {
  double gravity_mps2 = 9.8;  ///< g used to turn newtons into kilogram-force
  int rotors = 4;

  PaperPowerFit() = default;
  PaperPowerFit(ThrustPowerFit fit, double gravity, int rotor_count)
      : ThrustPowerFit(std::move(fit)), gravity_mps2(gravity), rotors(rotor_count) {}
  /// The coefficients c1 [W/kg^2], c2 [W/kg], c3 [W] of an unnamed fit.
  PaperPowerFit(double c1, double c2, double c3, double gravity, int rotor_count)
      : PaperPowerFit(ThrustPowerFit{"", c1, c2, c3}, gravity, rotor_count) {}

  /// Per-motor share of the fit at per-motor thrust T [N]:
  /// (c1 (rotors T/g)^2 + c2 (rotors T/g) + c3) / rotors. Not clamped: it can be negative.
  double per_motor_power_w(double thrust_n) const;
};

/// Electrical power of one motor (with its ESC and propeller) as a function of its thrust.
///
/// Interpolation: piecewise cubic Hermite through the table, with the slope at each node taken
/// from the parabola through that node and its two neighbours (one-sided at the ends). It is C1,
/// local, and reproduces any quadratic exactly, so a table sampled from the paper's quadratic fit
/// gives back the fit to rounding (< 1e-9 W), whatever the table spacing. It does not enforce
/// monotonicity: on a measured table it can overshoot by a fraction of the local curvature.
/// Beyond the last node the curve continues linearly with the end slope; thrust below the first
/// node is clamped to it. The result is clamped at 0 W: a motor does not return energy (the
/// MN505S fit is negative below 0.061 kg-force per motor).
struct MotorCurve {
  std::string name;                    ///< e.g. "MN505S_KV320"
  std::string source;                  ///< where the numbers come from
  std::vector<double> table_thrust_n;  ///< strictly increasing, per motor [N]
  std::vector<double> table_power_w;   ///< electrical power at each thrust [W]
  std::optional<PaperPowerFit> fit;    ///< the fit the table was sampled from, if any

  /// Electrical power [W] at per-motor thrust [N].
  double power_w(double thrust_n) const;
  /// Thrust of the last table node [N].
  double max_table_thrust_n() const { return table_thrust_n.back(); }

  /// Checks sizes, ordering and finiteness and computes the node slopes; throws
  /// std::invalid_argument. Called by the loaders and tabulate_fit(); call it after filling the
  /// table by hand.
  void finalize();

  /// Samples `fit` from 0 to `max_thrust_n` (per motor) at `step_n` (the last node is exactly
  /// max_thrust_n) into a finalized curve.
  static MotorCurve tabulate_fit(std::string name, std::string source, const PaperPowerFit& fit,
                                 double max_thrust_n, double step_n);

 private:
  std::vector<double> slope_w_per_n_;  // dP/dT at each node, from finalize()
};

/// Names of the motor files compiled into the binary (physics/motors/*.yaml), sorted.
std::vector<std::string> available_motor_names();
/// Names (file stems) of the *.yaml motor files in `dir`, sorted. A folder that does not
/// exist or cannot be read is an error (std::runtime_error), never an empty list.
std::vector<std::string> available_motor_names(const std::filesystem::path& dir);

/// Parses a motor file's text (YAML: name, source, optional paper_fit, table of {thrust_n,
/// power_w}); `where` names it in errors, `stem` is the name when the file gives none.
/// Throws std::runtime_error naming the file and the problem.
MotorCurve parse_motor_curve(const std::string& text, const std::string& where,
                             const std::string& stem);
/// Reads a motor file. Throws std::runtime_error naming the file and the problem.
MotorCurve load_motor_curve(const std::filesystem::path& path);

/// The compiled-in motor `name`. Unknown name: std::runtime_error listing the available names.
MotorCurve load_motor_curve_by_name(const std::string& name);
/// Reads `<dir>/<name>.yaml` from a folder named explicitly; a missing folder or file is an
/// error listing what the folder holds.
MotorCurve load_motor_curve_by_name(const std::string& name, const std::filesystem::path& dir);

/// First-order thrust lag of one rotor, dT/dt = (T_cmd - T) / tau, with the command clamped to
/// [0, max_thrust_n]. Discretised exactly for a command held over the step, so the step response
/// is T_cmd (1 - exp(-t / tau)) at every step boundary whatever dt is.
class MotorLag {
 public:
  MotorLag(double time_constant_s, double max_thrust_n, double initial_thrust_n = 0.0);

  /// Advances by dt_s under `command_n`; returns the thrust at the end of the step [N].
  double step(double command_n, double dt_s);
  /// Mean thrust over the step just taken [N] (the exact integral of the lag over the step /
  /// dt): the impulse the rotor delivered, used as the force during the step.
  double mean_thrust_n() const { return mean_thrust_n_; }
  double thrust_n() const { return thrust_n_; }
  double max_thrust_n() const { return max_thrust_n_; }

 private:
  double time_constant_s_;
  double max_thrust_n_;
  double thrust_n_;
  double mean_thrust_n_;
  double cached_dt_s_ = -1.0;  // exp(-dt/tau) cached for the last dt: dt is constant in use
  double decay_ = 0.0;
  double mean_gain_ = 0.0;
};

}  // namespace skyrelay::physics
