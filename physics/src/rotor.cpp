// Blade-element momentum theory (BEMT) of one rotor; equations in docs/PHYSICS.md.
#include "skyrelay/physics/rotor.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace skyrelay::physics {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kReynoldsFloor = 1.0e4;  // below it the Re scaling of c_d is not extrapolated
constexpr int kMaxAzimuths = 64;

double sq(double x) {
  return x * x;
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

bool finite(double x) {
  return std::isfinite(x);
}

// Ratio v_i / v_h of the induced to the hover induced velocity of a rotor in axial flow, as a
// function of x = V_c / v_h, continuous over all x (Leishman 2nd ed. sec. 2.13-2.14):
//   x >= 0 (climb):          v/v_h = -x/2 + sqrt(x^2/4 + 1)          (momentum theory)
//   x <= -2 (windmill brake): v/v_h = -x/2 - sqrt(x^2/4 - 1)          (momentum theory)
//   -2 < x < 0 (vortex ring, turbulent wake): Leishman's empirical fit, eq. 2.136,
//     kappa + k1 x + k2 x^2 + k3 x^3 + k4 x^4 with kappa 1.15, k1..k4 = -1.125, -1.372,
//     -1.718, -0.655, shifted linearly so that it meets momentum theory at x = 0 and x = -2
//     (kappa is an induced-power factor the BEMT already resolves with tip loss and
//     non-uniform inflow).
double axial_induced_ratio(double x) {
  if (x >= 0.0) return -0.5 * x + std::sqrt(0.25 * x * x + 1.0);
  if (x <= -2.0) return -0.5 * x - std::sqrt(std::max(0.25 * x * x - 1.0, 0.0));
  const auto fit = [](double y) {
    return 1.15 + y * (-1.125 + y * (-1.372 + y * (-1.718 + y * -0.655)));
  };
  const double at0 = fit(0.0) - 1.0, at2 = fit(-2.0) - 1.0;
  return fit(x) - at0 * (1.0 + 0.5 * x) - at2 * (-0.5 * x);
}

// Induced velocity v [m/s] of an annulus whose momentum-theory loading is written as
// dT = 4 pi rho F r s|s| dr (s: the local "hover" induced velocity, signed like the thrust),
// for axial speed vc and edgewise speed vx.
//  - s >= 0, vc >= 0: Glauert's momentum equation s^2 = v sqrt(vx^2 + (vc + v)^2), solved by
//    Newton's method from an upper bound (the function is increasing and convex in v >= 0).
//  - s >= 0, vc < 0: the axial curve above gives v_ax = s G(vc/s); edgewise flow enters through
//    Glauert's form with the normal flow scaled so that it is exact at vx = 0 and at vc = 0:
//    s^2 = v sqrt(vx^2 + (v / G^2)^2), solved in closed form.
//  - s < 0 (negative thrust): the same relations with the flow reversed, v(s) = -v(-s, -vc).
double induced_from_loading(double s, double vc, double vx) {
  if (s < 0.0) return -induced_from_loading(-s, -vc, vx);
  if (s == 0.0) return 0.0;
  const double s2 = s * s;
  if (vc >= 0.0) {
    const double v_axial = -0.5 * vc + std::sqrt(0.25 * vc * vc + s2);
    if (vx == 0.0) return v_axial;
    double v = std::min(v_axial, s2 / std::sqrt(vx * vx + vc * vc));
    for (int it = 0; it < 30; ++it) {
      const double u = vc + v;
      const double g = std::sqrt(vx * vx + u * u);
      const double f = v * g - s2;
      const double df = g + v * u / g;
      const double step = f / df;
      v -= step;
      if (std::abs(step) <= 1e-12 * (s + vc + vx)) break;
    }
    return std::max(v, 0.0);
  }
  const double ratio = axial_induced_ratio(vc / s);
  const double k = 1.0 / (ratio * ratio);
  if (vx == 0.0) return s * ratio;
  const double vx2 = vx * vx;
  const double v2 = 2.0 * s2 * s2 / (vx2 + std::sqrt(vx2 * vx2 + 4.0 * k * k * s2 * s2));
  return std::sqrt(v2);
}

struct Station {
  double r_m = 0.0;
  double x = 0.0;  // r / R
  double dr_m = 0.0;
  double chord_m = 0.0;
  double pitch_rad = 0.0;
};

struct AnnulusLoads {
  double thrust_n = 0.0;
  double torque_nm = 0.0;
  double h_n = 0.0;
};

// Everything one evaluation of the rotor needs, precomputed once per call.
struct Flow {
  const RotorModel* model = nullptr;
  double omega = 0.0, vc = 0.0, vx = 0.0, rho = 0.0;
  int n_az = 1;
  std::array<double, kMaxAzimuths> sin_psi{};  // unique values of sin(psi)
  double x_hub = 0.0;
};

// Blade-element loads of all B blades in one annulus at induced velocity v, averaged over
// azimuth: U_T = omega r + V_x sin(psi), U_P = V_c + v (radial flow ignored). Uniform azimuths
// psi_k = (k + 1/2) 2 pi / N pair up with equal sin(psi) (psi and pi - psi), so only N / 2
// distinct sines are evaluated (a Gauss-Chebyshev rule in sin(psi)).
AnnulusLoads element_loads(const Flow& f, const Station& st, double v, double v_swirl) {
  const RotorModel& m = *f.model;
  const double up = f.vc + v;
  const double ut0 = f.omega * st.r_m - v_swirl;
  const double q_scale = 0.5 * f.rho * st.chord_m * m.blade.blades * st.dr_m;
  AnnulusLoads out;
  for (int k = 0; k < f.n_az; ++k) {
    const double sp = f.sin_psi[k];
    const double ut = ut0 + f.vx * sp;
    const double w2 = ut * ut + up * up;
    if (!(w2 > 0.0)) continue;
    const double w = std::sqrt(w2);
    const double phi = std::atan2(up, ut);
    double cl = 0.0, cd = 0.0;
    m.airfoil.coefficients_rotating(st.pitch_rad - phi,
                                    w * st.chord_m / m.air_kinematic_viscosity_m2ps,
                                    m.rotational_augmentation ? st.chord_m / st.r_m : 0.0, cl, cd);
    const double q = q_scale * w2;
    const double cos_phi = ut / w, sin_phi = up / w;
    const double fn = q * (cl * cos_phi - cd * sin_phi);  // along +z
    const double ft = q * (cl * sin_phi + cd * cos_phi);  // opposing the blade's motion
    out.thrust_n += fn;
    out.torque_nm += ft * st.r_m;
    out.h_n += ft * sp;  // in-plane force, resolved along the edgewise air velocity
  }
  const double inv = 1.0 / f.n_az;
  out.thrust_n *= inv;
  out.torque_nm *= inv;
  out.h_n *= inv;
  return out;
}

// Prandtl tip and root loss factor F (Leishman eq. 3.96; root form as in AeroDyn), with the
// inflow angle phi = atan(max(|V_c + v|, |v|) / (omega r)). Floored so the momentum term stays
// invertible.
double loss_factor(const Flow& f, const Station& st, double v) {
  if (!f.model->tip_loss) return 1.0;
  // Helix angle of the tip vortices: from the through-flow, but in descent (vortex ring,
  // windmill brake) not below the induced velocity, so F stays smooth where V_c + v crosses 0.
  const double up = std::max(std::abs(f.vc + v), std::abs(v));
  const double ut = f.omega * st.r_m;
  const double sin_phi = std::max(up / std::sqrt(up * up + ut * ut), 1e-6);
  const double half_b = 0.5 * f.model->blade.blades;
  const double f_tip = half_b * (1.0 - st.x) / (st.x * sin_phi);
  double factor = (2.0 / kPi) * std::acos(std::exp(-f_tip));
  if (f.x_hub > 0.0) {
    const double f_root = half_b * (st.x - f.x_hub) / (st.x * sin_phi);
    factor *= (2.0 / kPi) * std::acos(std::exp(-f_root));
  }
  return std::max(factor, 1e-3);
}

// Solves one annulus: blade-element thrust = momentum thrust, for the signed loading
// velocity s (see induced_from_loading) by a bracketed Illinois (modified regula falsi) search.
// Starts from s_guess; returns the loads and sets v_out and the solution s_out.
AnnulusLoads solve_annulus(const Flow& f, const Station& st, double s_guess, double& v_out,
                           double& s_out) {
  const double mom_scale = 4.0 * kPi * f.rho * st.r_m * st.dr_m;
  const bool swirl = f.model->swirl;
  const auto residual = [&](double s, double& v, AnnulusLoads& loads) {
    v = induced_from_loading(s, f.vc, f.vx);
    const double loss = loss_factor(f, st, v);
    loads = element_loads(f, st, v, 0.0);
    if (swirl) {
      // Swirl v_t at the disc from the angular momentum balance dQ = k v_t,
      // k = 4 pi rho F r^2 sqrt(V_x^2 + (V_c + v)^2) dr. The blade torque falls as v_t grows, so
      // the root lies in [0, dQ(0) / k]; one secant step between its ends places it (second
      // order), and the loads are interpolated there.
      const double k = mom_scale * loss * st.r_m * std::hypot(f.vx, f.vc + v);
      const double vt_max = 0.3 * f.omega * st.r_m;
      const double vt1 = k > 0.0 ? std::clamp(loads.torque_nm / k, -vt_max, vt_max)
                                 : std::copysign(vt_max, loads.torque_nm);
      if (vt1 != 0.0) {
        const AnnulusLoads l1 = element_loads(f, st, v, vt1);
        const double g0 = loads.torque_nm, g1 = l1.torque_nm - k * vt1;
        const double t = g0 != g1 ? std::clamp(g0 / (g0 - g1), 0.0, 1.0) : 1.0;
        loads.thrust_n += t * (l1.thrust_n - loads.thrust_n);
        loads.torque_nm += t * (l1.torque_nm - loads.torque_nm);
        loads.h_n += t * (l1.h_n - loads.h_n);
      }
    }
    return loads.thrust_n - mom_scale * loss * s * std::abs(s);
  };
  // Bracket: from the neighbouring annulus' solution (or 0), step toward the root, doubling.
  const double scale = f.omega * st.r_m + f.vx + std::abs(f.vc);
  double a = s_guess, va = 0.0;
  AnnulusLoads la;
  double fa = residual(a, va, la);
  if (fa == 0.0 || !finite(fa)) {
    v_out = finite(fa) ? va : 0.0;
    return finite(fa) ? la : AnnulusLoads{};
  }
  // The residual falls with s (more loading, more inflow, less blade thrust): step up if > 0.
  const double dir = fa > 0.0 ? 1.0 : -1.0;
  double step = std::max(0.15 * std::abs(a), 0.02 * scale) + 1e-6;
  double b = a + dir * step, vb = 0.0;
  AnnulusLoads lb;
  double fb = residual(b, vb, lb);
  for (int i = 0; i < 60 && fb * fa > 0.0; ++i) {
    a = b;
    fa = fb;
    step *= 2.0;
    b = a + dir * step;
    fb = residual(b, vb, lb);
  }
  if (fb * fa > 0.0) {  // no sign change in any finite range: keep the last finite state
    v_out = vb;
    s_out = b;
    return lb;
  }
  // Illinois iterations on [a, b].
  const double tol = 1e-7 * scale + 1e-12;
  int side = 0;
  double c = b, vc = vb;
  AnnulusLoads lc = lb;
  for (int it = 0; it < 60 && std::abs(b - a) > tol; ++it) {
    c = (a * fb - b * fa) / (fb - fa);
    const double fc = residual(c, vc, lc);
    if (fc == 0.0) break;
    if (fc * fb > 0.0) {
      b = c;
      fb = fc;
      if (side == -1) fa *= 0.5;
      side = -1;
    } else {
      a = c;
      fa = fc;
      if (side == 1) fb *= 0.5;
      side = 1;
    }
  }
  v_out = vc;
  s_out = c;
  return lc;
}

}  // namespace

void AirfoilPolar::coefficients(double alpha_rad, double reynolds, double& cl, double& cd) const {
  coefficients_rotating(alpha_rad, reynolds, 0.0, cl, cd);
}

void AirfoilPolar::coefficients_rotating(double alpha_rad, double reynolds,
                                         double chord_over_radius, double& cl, double& cd) const {
  double a = alpha_rad;
  if (a > kPi || a < -kPi) a = std::remainder(a, 2.0 * kPi);
  const double re = std::max(finite(reynolds) ? reynolds : 0.0, kReynoldsFloor);
  const double cd_profile = cd0 * std::pow(re / reynolds_ref, reynolds_exponent);
  const double cl_linear = lift_slope_per_rad * (a - zero_lift_alpha_rad);
  const double alpha_stall_pos = zero_lift_alpha_rad + cl_max / lift_slope_per_rad;
  const double alpha_stall_neg = zero_lift_alpha_rad + cl_min / lift_slope_per_rad;
  if (a >= alpha_stall_neg && a <= alpha_stall_pos) {
    cl = cl_linear;
    cd = cd_profile + cd_lift_factor * sq(cl - cl_min_drag);
    return;
  }
  // Past stall: Viterna-Corrigan, continuous with the attached polar at the stall angle and
  // tending to a flat plate of normal-force coefficient cd_max at 90 deg; beyond 90 deg (reversed
  // flow over the section) a flat plate.
  const bool positive = a > alpha_stall_pos;
  const double a_s = positive ? alpha_stall_pos : alpha_stall_neg;
  const double cl_s = positive ? cl_max : cl_min;
  const double cd_s = cd_profile + cd_lift_factor * sq(cl_s - cl_min_drag);
  const double s = std::sin(a), c = std::cos(a);
  double cl_post = 0.0, cd_post = 0.0;
  if (std::abs(a) <= 0.5 * kPi) {
    const double ss = std::sin(a_s), cs = std::cos(a_s);
    const double a1 = 0.5 * cd_max;
    const double a2 = (cl_s - cd_max * ss * cs) * ss / (cs * cs);
    const double b2 = (cd_s - cd_max * ss * ss) / cs;
    cl_post = a1 * 2.0 * s * c + a2 * c * c / s;
    cd_post = cd_max * s * s + b2 * c;
  } else {
    cl_post = cd_max * s * c;
    cd_post = cd_max * s * s + cd_profile;
  }
  // Smooth the corner at the stall angle.
  const double w = smoothstep(std::abs(a - a_s) / stall_blend_rad);
  cl = (1.0 - w) * cl_s + w * cl_post;
  cd = (1.0 - w) * cd_s + w * cd_post;
  // Rotational augmentation (stall delay) of a rotating blade, Snel, Houwink and Bosschers
  // (1994): cl_3D = cl_2D + 3 (c/r)^2 (cl_linear - cl_2D), applied on the positive-stall side
  // and tapered to zero over the 30 deg past stall where the radial flow no longer keeps the
  // boundary layer attached.
  if (positive && chord_over_radius > 0.0) {
    const double f = std::min(3.0 * sq(chord_over_radius), 1.0);
    const double taper = 1.0 - smoothstep((a - a_s) / (kPi / 6.0));
    cl += f * taper * (cl_linear - cl);
  }
}

namespace {
double interp_table(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (x <= xs.front()) return ys.front();
  if (x >= xs.back()) return ys.back();
  const auto it = std::upper_bound(xs.begin(), xs.end(), x);
  const std::size_t i = static_cast<std::size_t>(it - xs.begin());
  const double t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
  return ys[i - 1] + t * (ys[i] - ys[i - 1]);
}
}  // namespace

double BladeGeometry::chord_m(double x) const {
  return radius_m * interp_table(r_over_R, chord_over_R, x);
}

double BladeGeometry::pitch_at_rad(double x) const {
  return interp_table(r_over_R, pitch_rad, x);
}

double BladeGeometry::solidity() const {
  // sigma_e = 3 int_{x_hub}^1 sigma(x) x^2 dx, sigma(x) = B c(x) / (pi R) (Leishman eq. 3.60)
  const int n = 200;
  const double x0 = std::max(hub_radius_over_R, r_over_R.empty() ? 0.0 : r_over_R.front());
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = x0 + (1.0 - x0) * (i + 0.5) / n;
    sum += blades * chord_m(x) / (kPi * radius_m) * x * x * (1.0 - x0) / n;
  }
  return 3.0 * sum;
}

void BladeGeometry::validate() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("BladeGeometry: " + what);
  };
  if (!(radius_m > 0.0) || !finite(radius_m)) fail("radius_m must be > 0");
  if (blades < 1 || blades > 16) fail("blades must be in 1..16");
  if (r_over_R.size() < 2) fail("need at least 2 radial stations");
  if (chord_over_R.size() != r_over_R.size() || pitch_rad.size() != r_over_R.size()) {
    fail("r_over_R, chord_over_R and pitch_rad must have the same length");
  }
  for (std::size_t i = 0; i < r_over_R.size(); ++i) {
    if (!(r_over_R[i] > 0.0 && r_over_R[i] <= 1.0)) fail("r_over_R must be in (0, 1]");
    if (i > 0 && !(r_over_R[i] > r_over_R[i - 1])) fail("r_over_R must be strictly increasing");
    if (!(chord_over_R[i] >= 0.0 && chord_over_R[i] < 2.0)) fail("chord_over_R must be in [0, 2)");
    if (!finite(pitch_rad[i]) || std::abs(pitch_rad[i]) > kPi / 2) {
      fail("pitch_rad must be within +-pi/2");
    }
  }
  if (!(hub_radius_over_R >= 0.0 && hub_radius_over_R < r_over_R.back())) {
    fail("hub_radius_over_R must be in [0, last r_over_R)");
  }
}

RotorLoads rotor_loads(const RotorModel& model, double omega_radps, double axial_speed_mps,
                       double edgewise_speed_mps, double air_density_kgpm3) {
  if (!(omega_radps > 0.0) || !finite(omega_radps) || !finite(axial_speed_mps) ||
      !finite(edgewise_speed_mps) || !(air_density_kgpm3 > 0.0) || !finite(air_density_kgpm3)) {
    return {};
  }
  const BladeGeometry& g = model.blade;
  g.validate();
  if (model.radial_stations < 1 || model.azimuth_stations < 1 || model.azimuth_stations > 128 ||
      !(model.air_kinematic_viscosity_m2ps > 0.0)) {
    throw std::invalid_argument(
        "RotorModel: radial_stations, azimuth_stations must be >= 1 "
        "(azimuth <= 128), nu > 0");
  }
  Flow f;
  f.model = &model;
  f.omega = omega_radps;
  f.vc = axial_speed_mps;
  f.vx = std::abs(edgewise_speed_mps);
  f.rho = air_density_kgpm3;
  // Azimuths psi_k = (k + 1/2) 2 pi / N: the distinct sines are those of the half in
  // [-pi/2, pi/2]; with an even N each appears twice, so N/2 (at least 1) values suffice.
  if (f.vx > 0.0) {
    const int n = std::max(2, model.azimuth_stations + (model.azimuth_stations % 2));
    f.n_az = std::min(n / 2, kMaxAzimuths);
    for (int k = 0; k < f.n_az; ++k) {
      f.sin_psi[k] = std::sin(-0.5 * kPi + (k + 0.5) * kPi / f.n_az);
    }
  } else {
    f.n_az = 1;
    f.sin_psi[0] = 0.0;
  }
  const double x_root = std::max(g.hub_radius_over_R, g.r_over_R.front());
  f.x_hub = model.tip_loss && g.hub_radius_over_R > 0.0 ? x_root : 0.0;

  // Annuli between edges cosine-spaced toward the tip: x_i = x_root + (1 - x_root) sin(theta_i).
  RotorLoads out;
  double thrust_v = 0.0, area_v = 0.0, area = 0.0;
  const int n = model.radial_stations;
  double s_prev = 0.0;  // warm start of each annulus from its inner neighbour
  for (int i = 0; i < n; ++i) {
    const double e0 = x_root + (1.0 - x_root) * std::sin(0.5 * kPi * i / n);
    const double e1 = x_root + (1.0 - x_root) * std::sin(0.5 * kPi * (i + 1) / n);
    Station st;
    st.x = 0.5 * (e0 + e1);
    st.r_m = st.x * g.radius_m;
    st.dr_m = (e1 - e0) * g.radius_m;
    st.chord_m = g.chord_m(st.x);
    st.pitch_rad = g.pitch_at_rad(st.x);
    double v = 0.0;
    const AnnulusLoads l = solve_annulus(f, st, s_prev, v, s_prev);
    out.thrust_n += l.thrust_n;
    out.torque_nm += l.torque_nm;
    out.h_force_n += l.h_n;
    thrust_v += l.thrust_n * v;
    area_v += st.r_m * st.dr_m * v;
    area += st.r_m * st.dr_m;
  }
  out.shaft_power_w = out.torque_nm * omega_radps;
  out.induced_mps = out.thrust_n > 0.0 ? thrust_v / out.thrust_n : area_v / area;
  if (!finite(out.thrust_n) || !finite(out.torque_nm) || !finite(out.h_force_n) ||
      !finite(out.induced_mps)) {
    return {};
  }
  return out;
}

PropellerCoefficients propeller_coefficients(const RotorModel& model, double rpm,
                                             double advance_ratio, double air_density_kgpm3) {
  const double n = rpm / 60.0;
  if (!(n > 0.0) || !finite(n)) return {};
  const double d = 2.0 * model.blade.radius_m;
  const RotorLoads l =
      rotor_loads(model, 2.0 * kPi * n, advance_ratio * n * d, 0.0, air_density_kgpm3);
  const double rho = air_density_kgpm3;
  return {l.thrust_n / (rho * n * n * std::pow(d, 4)),
          l.shaft_power_w / (rho * n * n * n * std::pow(d, 5))};
}

// --- RotorTable ---------------------------------------------------------------------------

namespace {
constexpr int kOmegaPoints = 6;
constexpr int kLambdaPoints = 25;
constexpr int kMuPoints = 17;
constexpr double kLambdaStretch = 2.5;  // sinh mapping: denser near lambda = 0
constexpr double kMuStretch = 2.5;

}  // namespace

inline std::size_t RotorTable::index(int i, int j, int k) {
  return (static_cast<std::size_t>(i) * kLambdaPoints + j) * kMuPoints + k;
}

RotorTable::RotorTable(const RotorModel& model, double air_density_kgpm3, double omega_min_radps,
                       double omega_max_radps, double max_axial_mps, double max_edgewise_mps)
    : model_(model), rho_(air_density_kgpm3) {
  model_.blade.validate();
  if (!(omega_min_radps > 0.0) || !(omega_max_radps > omega_min_radps) ||
      !(air_density_kgpm3 > 0.0) || !(max_axial_mps >= 0.0) || !(max_edgewise_mps >= 0.0) ||
      !finite(omega_max_radps) || !finite(max_axial_mps) || !finite(max_edgewise_mps)) {
    throw std::invalid_argument(
        "RotorTable: need 0 < omega_min < omega_max, rho > 0, max speeds >= 0 (finite)");
  }
  const double r = model_.blade.radius_m;
  // The lowest omega sets the largest non-dimensional speeds; a small margin avoids falling off
  // the grid through rounding at the envelope's edge.
  max_lambda_ = std::max(1.02 * max_axial_mps / (omega_min_radps * r), 1e-3);
  max_mu_ = std::max(1.02 * max_edgewise_mps / (omega_min_radps * r), 1e-3);
  // omega spaced geometrically between the ends.
  const double log_omega_min = std::log(omega_min_radps);
  const double log_omega_step = (std::log(omega_max_radps) - log_omega_min) / (kOmegaPoints - 1);
  omega_grid_.resize(kOmegaPoints);
  lambda_grid_.resize(kLambdaPoints);
  mu_grid_.resize(kMuPoints);
  for (int i = 0; i < kOmegaPoints; ++i) {
    omega_grid_[i] = std::exp(log_omega_min + i * log_omega_step);
  }
  omega_grid_.back() = omega_max_radps;
  for (int j = 0; j < kLambdaPoints; ++j) {
    const double u = -1.0 + 2.0 * j / (kLambdaPoints - 1);
    lambda_grid_[j] = max_lambda_ * std::sinh(kLambdaStretch * u) / std::sinh(kLambdaStretch);
  }
  for (int k = 0; k < kMuPoints; ++k) {
    const double u = static_cast<double>(k) / (kMuPoints - 1);
    mu_grid_[k] = max_mu_ * std::sinh(kMuStretch * u) / std::sinh(kMuStretch);
  }
  const auto inverse_steps = [](const std::vector<double>& grid, std::vector<double>& inv) {
    inv.resize(grid.size() - 1);
    for (std::size_t c = 0; c + 1 < grid.size(); ++c) inv[c] = 1.0 / (grid[c + 1] - grid[c]);
  };
  inverse_steps(omega_grid_, omega_inv_step_);
  inverse_steps(lambda_grid_, lambda_inv_step_);
  inverse_steps(mu_grid_, mu_inv_step_);
  const std::size_t size = static_cast<std::size_t>(kOmegaPoints) * kLambdaPoints * kMuPoints;
  coef_.assign(size, {});
  const double area = kPi * r * r;
  for (int i = 0; i < kOmegaPoints; ++i) {
    const double om = omega_grid_[i];
    const double tip = om * r;
    const double norm = rho_ * area * tip * tip;
    for (int j = 0; j < kLambdaPoints; ++j) {
      for (int k = 0; k < kMuPoints; ++k) {
        const RotorLoads l =
            rotor_loads(model_, om, lambda_grid_[j] * tip, mu_grid_[k] * tip, rho_);
        coef_[index(i, j, k)] = {l.thrust_n / norm, l.torque_nm / (norm * r), l.h_force_n / norm,
                                 l.induced_mps / tip};
      }
    }
  }
}

RotorLoads RotorTable::loads(double omega_radps, double axial_speed_mps,
                             double edgewise_speed_mps) const {
  if (!(omega_radps > 0.0) || !finite(axial_speed_mps) || !finite(edgewise_speed_mps)) {
    return {};
  }
  const double r = model_.blade.radius_m;
  const double tip = omega_radps * r;
  const double inv_tip = 1.0 / tip;
  const double vx = std::abs(edgewise_speed_mps);
  const double lambda = axial_speed_mps * inv_tip, mu = vx * inv_tip;
  if (omega_radps < omega_grid_.front() || omega_radps > omega_grid_.back() ||
      std::abs(lambda) > max_lambda_ || mu > max_mu_) {
    return rotor_loads(model_, omega_radps, axial_speed_mps, vx, rho_);
  }
  // The cell along each axis by bisection of its grid (no logarithm or asinh: this runs four
  // times a step), then the fraction linear in the physical variable (exact for data linear in
  // omega, lambda and mu).
  const auto locate = [](const std::vector<double>& grid, const std::vector<double>& inv_step,
                         double y, int& cell, double& t) {
    const auto above = std::upper_bound(grid.begin() + 1, grid.end() - 1, y);
    cell = static_cast<int>(above - grid.begin()) - 1;
    t = std::clamp((y - grid[cell]) * inv_step[cell], 0.0, 1.0);
  };
  int i = 0, j = 0, k = 0;
  double ti = 0.0, tj = 0.0, tk = 0.0;
  locate(omega_grid_, omega_inv_step_, omega_radps, i, ti);
  locate(lambda_grid_, lambda_inv_step_, lambda, j, tj);
  locate(mu_grid_, mu_inv_step_, mu, k, tk);
  // Corner (i, j, k) and its neighbours one step along mu, lambda and omega in coef_.
  const std::size_t step_lambda = index(0, 1, 0), step_omega = index(1, 0, 0);
  const Coefficients* base = coef_.data() + index(i, j, k);
  std::array<double, 4> c{};
  for (int di = 0; di < 2; ++di) {
    const double wi = di ? ti : 1.0 - ti;
    for (int dj = 0; dj < 2; ++dj) {
      const double wij = wi * (dj ? tj : 1.0 - tj);
      const Coefficients* c0 = base + di * step_omega + dj * step_lambda;
      const Coefficients& c1 = c0[1];
      for (int q = 0; q < 4; ++q) c[q] += wij * ((1.0 - tk) * (*c0)[q] + tk * c1[q]);
    }
  }
  const double norm = rho_ * kPi * r * r * tip * tip;
  RotorLoads out;
  out.thrust_n = c[0] * norm;
  out.torque_nm = c[1] * norm * r;
  out.h_force_n = c[2] * norm;
  out.shaft_power_w = out.torque_nm * omega_radps;
  out.induced_mps = c[3] * tip;
  return out;
}

}  // namespace skyrelay::physics
