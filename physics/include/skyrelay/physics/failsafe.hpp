#pragma once
// The battery failsafe of a flight controller, after PX4's (BAT_LOW_THR, BAT_CRIT_THR,
// BAT_EMERGEN_THR on the estimated state of charge, COM_LOW_BAT_ACT for the action) and
// ArduPilot's (BATT_FS_LOW_ACT, BATT_FS_CRT_ACT): levels of the state of charge counted, and
// what the vehicle does when it falls through them. docs/PHYSICS.md, "Battery failsafe".

#include <Eigen/Core>

#include "skyrelay/common/names.hpp"

namespace skyrelay::physics {

/// What the failsafe does (physics.battery_failsafe).
///   none:   nothing; the flight goes on until the cut-off, which stops the motors.
///   land:   at the critical level (and at the emergency level) land where it is.
///   return: at the low level fly back to home and land there; at the critical level land
///           where it is (PX4's "return at critical, land at emergency" one level earlier).
enum class BatteryFailsafe { none, land, return_home };
inline constexpr NameTable<BatteryFailsafe, 3> kBatteryFailsafeNames{
    {{"none", BatteryFailsafe::none},
     {"land", BatteryFailsafe::land},
     {"return", BatteryFailsafe::return_home}}};
constexpr const char* to_string(BatteryFailsafe a) {
  return name_of(kBatteryFailsafeNames, a).data();
}

/// The levels the state of charge has fallen through.
enum class FailsafeLevel { none, low, critical, emergency };
const char* to_string(FailsafeLevel l);

struct FailsafeModel {
  BatteryFailsafe action = BatteryFailsafe::land;
  double low_soc = 0.15;        ///< PX4 BAT_LOW_THR default
  double critical_soc = 0.07;   ///< PX4 BAT_CRIT_THR default
  double emergency_soc = 0.05;  ///< PX4 BAT_EMERGEN_THR default
  /// Where `return` flies to: a point on the ground (world frame, z ignored).
  Eigen::Vector3d home_world_m = Eigen::Vector3d::Zero();
  double descent_speed_mps = 2.0;  ///< vertical speed of a failsafe landing
  double return_speed_mps = 5.0;   ///< horizontal speed of the return
};

}  // namespace skyrelay::physics
