#pragma once
// Steady flight of the vehicle model: the trimmed state that holds a constant airspeed with
// a given load factor, and the electrical power it draws. The planner's `physics` power model
// is tabulated from this at load time, so it prices a slot with the same rotor, motor and drag
// models that the simulator integrates (docs/PHYSICS.md, "Steady flight").

#include <vector>

#include "skyrelay/physics/vehicle.hpp"

namespace skyrelay::physics {

/// Trimmed straight flight at airspeed V [m/s] along body x with load factor n: the rotors
/// hold the vehicle against the effective weight n m g (n = |a + g e_z| / g for an
/// acceleration a; n = 1 is level, unaccelerated flight) and against the body drag at V.
/// Forces, in the plane of the airspeed and the vertical (yaw 0, no sideslip, all four rotors
/// alike, no body rates):
///   R(theta) (-4 H, 0, 4 T) + D(R(theta), V) = (0, 0, n m g)
/// with theta the forward tilt of the disc, T and H one rotor's thrust and H-force at its air
/// velocity R^T (V, 0, 0) (axial V sin theta, edgewise V cos theta), D the drag of
/// drag_world_n's model. bemt: T, Q, H from rotor_loads (exact BEMT), rotor speed omega with
/// T(omega) = the needed thrust; the motor then holds omega against Q: i = Q / K + i0,
/// u = K omega + R_w i, P = u i / eta_esc per motor. table_fit: the motor curve of the thrust.
/// Solved by fixed-point iteration on theta (converges in a few rounds: H and D are small
/// against n m g) and a secant search on omega (T ~ omega^2).
struct SteadyFlight {
  double tilt_rad = 0.0;            ///< theta, disc tilted forward
  double thrust_per_rotor_n = 0.0;  ///< T
  double omega_radps = 0.0;         ///< bemt: rotor speed (0 for table_fit)
  double shaft_power_w = 0.0;       ///< bemt: 4 Q omega
  double motors_power_w = 0.0;      ///< electrical power of the four motors at the bus
  /// bemt: the winding current exceeds the ESC limit or the duty 1 at the pack's cut-off
  /// voltage: the vehicle cannot hold this state for a whole flight.
  bool saturated = false;
};
/// `table`: the rotor loads from a RotorTable (the flight's, flight_rotor_table()) instead of
/// the exact BEMT: about 10^4 times faster, within the table's 1-2 %.
SteadyFlight steady_flight(const VehicleModel& m, double airspeed_mps, double load_factor,
                           const RotorTable* table = nullptr);

/// steady_flight's motors_power_w on a grid, row-major [i_speed * load_factors.size() + j]:
/// the table the planner's `physics` power model interpolates.
std::vector<double> steady_flight_power_table_w(const VehicleModel& m,
                                                const std::vector<double>& airspeeds_mps,
                                                const std::vector<double>& load_factors,
                                                const RotorTable* table = nullptr);

/// Energy [J] the battery delivers to a constant load p_w from full until its cut-off
/// (bemt), integrated with battery_step at dt_s; for table_fit the nominal energy. Less than
/// the nominal energy: R_0 and R_1 losses and the charge left below the cut-off voltage.
double usable_battery_energy_j(const VehicleModel& m, double p_w, double dt_s = 1.0);

}  // namespace skyrelay::physics
