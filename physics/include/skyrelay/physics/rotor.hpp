#pragma once
// Rotor aerodynamics by blade-element momentum theory (BEMT): thrust, torque and in-plane
// H-force of one rotor from its blade geometry, an airfoil polar, the rotor speed and the air
// velocity through the disc. Equations and references: docs/PHYSICS.md (Leishman, Principles of
// Helicopter Aerodynamics, 2nd ed., ch. 3 and 5; Johnson, Helicopter Theory, ch. 2 and 5).
//
// Rotor frame: the thrust axis is +z (body z); the disc is the x-y plane.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

namespace skyrelay::physics {

/// One generic low-Reynolds-number airfoil polar for every blade (never fitted per propeller).
/// Attached flow: c_l = a0 (alpha - alpha_0), c_d = c_d0 (Re / Re_ref)^f + k (c_l - c_l,dmin)^2,
/// for c_l in [c_l,min, c_l,max]; past stall (Viterna and Corrigan 1982) c_l = (c_d,max / 2)
/// sin 2a + A2 cos^2 a / sin a, c_d = c_d,max sin^2 a + B2 cos a, with A2, B2 making both
/// continuous at the stall angle (a flat plate beyond |a| = 90 deg); the corner is smoothed over
/// `stall_blend_rad`. Sources of the default numbers: docs/PHYSICS.md.
struct AirfoilPolar {
  double lift_slope_per_rad = 5.7;     ///< a0 [1/rad]
  double zero_lift_alpha_rad = -0.07;  ///< alpha_0 [rad] (cambered propeller sections)
  double cl_max = 1.2;                 ///< c_l,max
  double cl_min = -0.5;                ///< c_l,min
  double cd0 = 0.02;                   ///< profile drag at Re_ref
  double cd_lift_factor = 0.02;        ///< k
  double cl_min_drag = 0.3;            ///< c_l,dmin
  double reynolds_ref = 1.0e5;         ///< Re_ref
  double reynolds_exponent = -0.5;     ///< f (laminar-like scaling)
  double stall_blend_rad = 0.1;        ///< width of the attached -> post-stall blend
  double cd_max = 1.2;                 ///< post-stall c_d at 90 deg (Viterna: 1.11 + 0.018 AR)

  /// Lift and drag coefficients at an angle of attack [rad] and chord Reynolds number.
  void coefficients(double alpha_rad, double reynolds, double& cl, double& cd) const;
  /// As coefficients(), with the rotational augmentation (stall delay) of a section of chord c
  /// at radius r of a rotating blade (Snel et al. 1994): c_l += 3 (c/r)^2 (a0 (alpha - alpha_0)
  /// - c_l) past positive stall, tapered out over 30 deg. chord_over_radius = 0: plain 2-D.
  void coefficients_rotating(double alpha_rad, double reynolds, double chord_over_radius,
                             double& cl, double& cd) const;
};

/// Blade geometry, tabulated along the span (UIUC columns: r/R, c/R, beta).
struct BladeGeometry {
  double radius_m = 0.19;            ///< tip radius R
  int blades = 2;                    ///< B
  std::vector<double> r_over_R;      ///< strictly increasing, in (0, 1]
  std::vector<double> chord_over_R;  ///< c / R at each station
  std::vector<double> pitch_rad;     ///< beta: blade angle to the plane of rotation
  double hub_radius_over_R = 0.15;   ///< root cut-out; below it no lift

  /// Linear interpolation of chord [m] and pitch [rad] at r/R (clamped to the table).
  double chord_m(double r_over_R) const;
  double pitch_at_rad(double r_over_R) const;
  /// Thrust-weighted solidity sigma_e = 3 int sigma(x) x^2 dx, sigma(x) = B c(x) / (pi R),
  /// over the lifting span x = r/R in [hub, 1] (Leishman eq. 3.60).
  double solidity() const;
  /// Throws std::invalid_argument naming the problem.
  void validate() const;
};

/// Everything one rotor needs. Immutable.
struct RotorModel {
  BladeGeometry blade;
  AirfoilPolar airfoil;
  int radial_stations = 24;   ///< annuli (cosine-spaced toward the tip)
  int azimuth_stations = 12;  ///< azimuths averaged in edgewise flow (1 is enough in axial flow)
  bool tip_loss = true;       ///< Prandtl tip- and root-loss factor F
  bool swirl = true;          ///< swirl (tangential induced velocity) from angular momentum
  bool rotational_augmentation = true;  ///< 3-D stall delay near the hub (Snel et al. 1994)
  double air_kinematic_viscosity_m2ps = 1.46e-5;  ///< nu, for the chord Reynolds number
};

/// Loads of one rotor, in the rotor frame.
struct RotorLoads {
  double thrust_n = 0.0;       ///< along +z
  double torque_nm = 0.0;      ///< aerodynamic torque resisting the rotation (> 0 when driven)
  double h_force_n = 0.0;      ///< in-plane force along the edgewise air velocity (drag-like)
  double shaft_power_w = 0.0;  ///< torque * omega
  double induced_mps = 0.0;    ///< thrust-weighted mean induced velocity through the disc
};

/// BEMT loads at rotor speed omega [rad/s] (> 0), axial speed V_c [m/s] of the rotor through
/// the air along +z (climb > 0; a propeller in a wind tunnel at speed V has V_c = V) and edgewise
/// speed V_x >= 0 [m/s] of the air in the disc plane, at air density rho [kg/m^3].
/// Per annulus, the blade-element thrust (averaged over azimuth when V_x > 0) is matched with
/// the annulus momentum balance dT = 4 pi rho F r sqrt(V_x^2 + (V_c + v_i)^2) v_i dr (Glauert's
/// form), solved for v_i by a bracketed root search. Descent faster than about the hover induced
/// velocity (vortex-ring and windmill states) falls back to the empirical induced-velocity curve
/// of Leishman eq. 2.x (documented in docs/PHYSICS.md). Deterministic; never returns non-finite.
RotorLoads rotor_loads(const RotorModel& model, double omega_radps, double axial_speed_mps,
                       double edgewise_speed_mps, double air_density_kgpm3);

/// Propeller coefficients of the UIUC database: C_T = T / (rho n^2 D^4), C_P = P / (rho n^3 D^5)
/// with n in rev/s, at advance ratio J = V / (n D) (axial inflow only).
struct PropellerCoefficients {
  double ct = 0.0;
  double cp = 0.0;
};
PropellerCoefficients propeller_coefficients(const RotorModel& model, double rpm,
                                             double advance_ratio, double air_density_kgpm3);

/// A precomputed table of rotor_loads over (omega, V_c, V_x) for the co-simulation step, with
/// trilinear interpolation of the non-dimensional C_T, C_Q, C_H against (omega, lambda_c, mu)
/// (lambda_c = V_c / (omega R), mu = V_x / (omega R)). Outside the table it calls rotor_loads.
/// The exact path stays available and the table is tested against it.
class RotorTable {
 public:
  /// omega range [rad/s] and the largest |V_c| and V_x [m/s] the table covers.
  RotorTable(const RotorModel& model, double air_density_kgpm3, double omega_min_radps,
             double omega_max_radps, double max_axial_mps, double max_edgewise_mps);
  RotorLoads loads(double omega_radps, double axial_speed_mps, double edgewise_speed_mps) const;
  const RotorModel& model() const { return model_; }

 private:
  RotorModel model_;
  double rho_;
  using Coefficients = std::array<double, 4>;  ///< C_T, C_Q, C_H, lambda_i = v_i / (omega R)
  static std::size_t index(int i_omega, int j_lambda, int k_mu);

  // Grids: omega geometric; lambda_c and mu sinh-stretched (denser near 0). inv_step[c] is
  // 1 / (grid[c + 1] - grid[c]), so that a lookup multiplies.
  std::vector<double> omega_grid_, lambda_grid_, mu_grid_;
  std::vector<double> omega_inv_step_, lambda_inv_step_, mu_inv_step_;
  std::vector<Coefficients> coef_;
  double max_lambda_ = 0.0, max_mu_ = 0.0;
};

}  // namespace skyrelay::physics
