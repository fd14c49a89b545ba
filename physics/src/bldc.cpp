#include "skyrelay/physics/bldc.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace skyrelay::physics {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Inputs beyond this are clamped: far past anything physical, small enough that products of
// two of them stay finite.
constexpr double kInputLimit = 1e12;

double sanitize(double x) {
  if (!std::isfinite(x)) return 0.0;
  return std::clamp(x, -kInputLimit, kInputLimit);
}

double sign(double x) {
  return (x > 0.0) - (x < 0.0);
}

// phi(x) = (1 - e^-x) / x, psi(x) = (x - 1 + e^-x) / x^2,
// chi(x) = (x - 2 (1 - e^-x) + (1 - e^-2x) / 2) / x^3: the exponential solution and its first
// two moments over a sub-step, written so that they stay accurate as x -> 0 (pure ramp). All
// three from one expm1 (e^-2x - 1 = (e^-x - 1)(e^-x + 1)): this runs for every motor every step.
struct Moments {
  double phi, psi, chi;
};
// Inlined: these two run two or three times per motor per step.
[[gnu::always_inline]] inline Moments moments(double x) {
  Moments m;
  if (x < 1e-3) {
    m.phi = x < 1e-8 ? 1.0 - 0.5 * x : -std::expm1(-x) / x;
    m.psi = 0.5 - x / 6.0 + x * x / 24.0;
    m.chi = 1.0 / 3.0 - 0.25 * x + 7.0 / 60.0 * x * x;
    return m;
  }
  const double em = std::expm1(-x);
  const double inv_x = 1.0 / x;
  m.phi = -em * inv_x;
  m.psi = (x + em) * inv_x * inv_x;
  m.chi = (x + 2.0 * em - 0.5 * em * (em + 2.0)) * inv_x * inv_x * inv_x;
  return m;
}

// Everything fixed over one step. J domega/dt = f(omega) with f piecewise linear.
struct Context {
  double k = 0.0;  // torque constant
  double r = 0.0;  // winding resistance
  double v = 0.0;  // bus voltage (<= 0: no supply, the ESC can only short the phases)
  double i_max = 0.0;
  double i_0 = 0.0;
  double eta = 1.0;
  double g = 0.0;        // governor gain [V s/rad]
  double u_a = 0.0;      // unclamped phase voltage at omega = 0: d_ff V + g omega_cmd
  double q_load = 0.0;   // load torque at omega_start
  double q_slope = 0.0;  // its slope
  double omega_start = 0.0;
  // Reciprocals (of the model's, from BldcConstants; of the voltage, once per step): a motor
  // step would otherwise divide by these a dozen times.
  double inv_k = 0.0, inv_r = 0.0, inv_eta = 1.0, inv_v = 0.0;
  double inv_g = 0.0, inv_gk = 0.0, omega_limit = 0.0;
};

// f(omega) = c - lambda omega on one linear piece; bus power p0 + p1 omega + p2 omega^2 there.
struct Piece {
  double c = 0.0;
  double lambda = 0.0;
  double p0 = 0.0, p1 = 0.0, p2 = 0.0;
  // Which side of every kink the piece lies on (voltage clamp, current limit, friction sign,
  // effective-duty clamp, driving or braking): two speeds with the same regime lie in one piece,
  // since each side of a kink is a half-line and their intersection an interval.
  int regime = 0;
  double f(double omega) const { return c - lambda * omega; }
  double power(double omega) const { return p0 + omega * (p1 + omega * p2); }
};

// The linear piece containing `omega` (its regime read at omega, with the friction sign of
// `friction_sign`, so that callers pick the side of a kink).
[[gnu::always_inline]] inline Piece piece_at(const Context& x, double omega, double friction_sign) {
  // Phase voltage u = u0 + u1 omega, clamped to what the duty range allows.
  double u0 = 0.0, u1 = 0.0;
  int regime = friction_sign > 0.0 ? 1 : (friction_sign < 0.0 ? 2 : 0);
  if (x.v > 0.0) {
    const double u_raw = x.u_a - x.g * omega;
    if (u_raw >= x.v) {
      u0 = x.v;
      regime |= 4;
    } else if (u_raw > 0.0) {
      u0 = x.u_a;
      u1 = -x.g;
      regime |= 8;
    }
  }
  // Winding current i = i0 + i1 omega, clamped to the limit.
  double i0 = u0 * x.inv_r, i1 = (u1 - x.k) * x.inv_r;
  const double i_raw = i0 + i1 * omega;
  if (i_raw >= x.i_max) {
    i0 = x.i_max;
    i1 = 0.0;
    regime |= 16;
  } else if (i_raw <= -x.i_max) {
    i0 = -x.i_max;
    i1 = 0.0;
    regime |= 32;
  }
  Piece p;
  // f = K (i - i_0 sign) - q_load - slope (omega - omega_start)
  p.c = x.k * (i0 - x.i_0 * friction_sign) - x.q_load + x.q_slope * x.omega_start;
  p.lambda = -x.k * i1 + x.q_slope;
  if (x.v > 0.0) {
    // Bus power V d i with the effective duty d = (K omega + R i) / V in [0, 1] (under the current
    // limit the ESC lowers the duty), divided by eta when driving, times eta when braking.
    double e0 = x.r * i0, e1 = x.k + x.r * i1;
    const double u_eff = e0 + e1 * omega;
    if (u_eff <= 0.0) {
      e0 = 0.0;
      e1 = 0.0;
      regime |= 64;
    } else if (u_eff >= x.v) {
      e0 = x.v;
      e1 = 0.0;
      regime |= 128;
    }
    const bool driving = (i0 + i1 * omega) > 0.0;
    const double scale = driving ? x.inv_eta : x.eta;
    if (driving) regime |= 256;
    p.p0 = scale * e0 * i0;
    p.p1 = scale * (e0 * i1 + e1 * i0);
    p.p2 = scale * e1 * i1;
  }
  p.regime = regime;
  return p;
}

// Every omega where a regime can change (duty clamps, current limit, sign of the current, of
// the effective duty and of omega). Extra entries only split a piece; none may be missing.
struct Kinks {
  std::array<double, 16> at{};
  int n = 0;
  void add(double w) {
    if (std::isfinite(w)) at[static_cast<std::size_t>(n++)] = w;
  }
  double above(double omega) const {
    double best = kInf;
    for (int j = 0; j < n; ++j) {
      const double w = at[static_cast<std::size_t>(j)];
      if (w > omega) best = std::min(best, w);
    }
    return best;
  }
  double below(double omega) const {
    double best = -kInf;
    for (int j = 0; j < n; ++j) {
      const double w = at[static_cast<std::size_t>(j)];
      if (w < omega) best = std::max(best, w);
    }
    return best;
  }
};

Kinks kinks_of(const Context& x) {
  Kinks k;
  const double ri = x.r * x.i_max;
  k.add(0.0);
  k.add(x.omega_limit);
  k.add(-x.omega_limit);
  if (x.v > 0.0) {
    if (x.g > 0.0) {
      k.add(x.u_a * x.inv_g);
      k.add((x.u_a - x.v) * x.inv_g);
    }
    k.add((x.u_a - ri) * x.inv_gk);
    k.add((x.u_a + ri) * x.inv_gk);
    k.add(x.u_a * x.inv_gk);
    k.add((x.v - ri) * x.inv_k);
    k.add((x.v + ri) * x.inv_k);
    k.add(x.v * x.inv_k);
  }
  return k;
}

// The ESC's feed-forward: the duty whose phase voltage K omega + R_w i holds omega against the
// torque q (i = q / K + i_0 sign omega), within [0, 1]; inv_v = 1 / V_bus > 0.
double feedforward_duty(double k, double inv_k, double r, double i_0, double omega, double q,
                        double inv_v) {
  const double i = q * inv_k + i_0 * sign(omega);
  const double u = k * omega + r * i;
  return std::clamp(u * inv_v, 0.0, 1.0);
}

// A point strictly inside the piece that starts at omega and extends towards `edge`.
double inside(double omega, double edge, double dir) {
  if (std::isfinite(edge)) return 0.5 * (omega + edge);
  return omega + dir * std::max(1.0, std::abs(omega));
}

}  // namespace

double BldcModel::torque_constant_nm_per_a() const {
  return 60.0 / (2.0 * std::numbers::pi * kv_rpm_per_v);
}

BldcConstants::BldcConstants(const BldcModel& m)
    : model(m),
      k(m.torque_constant_nm_per_a()),
      inv_k(1.0 / k),
      inv_r(1.0 / m.winding_resistance_ohm),
      inv_eta(1.0 / m.esc_efficiency),
      inv_j(1.0 / m.rotor_inertia_kgm2),
      inv_g(m.governor_gain_v_per_radps > 0.0 ? 1.0 / m.governor_gain_v_per_radps : 0.0),
      inv_g_plus_k(1.0 / (m.governor_gain_v_per_radps + k)),
      omega_limit_radps(m.winding_resistance_ohm * m.max_current_a * inv_k) {}

void BldcModel::validate() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("BldcModel: ") + what);
  };
  require(std::isfinite(kv_rpm_per_v) && kv_rpm_per_v > 0.0, "kv_rpm_per_v must be > 0");
  require(std::isfinite(winding_resistance_ohm) && winding_resistance_ohm > 0.0,
          "winding_resistance_ohm must be > 0");
  require(std::isfinite(max_current_a) && max_current_a > 0.0, "max_current_a must be > 0");
  require(std::isfinite(no_load_current_a) && no_load_current_a >= 0.0 &&
              no_load_current_a < max_current_a,
          "no_load_current_a must be in [0, max_current_a)");
  require(std::isfinite(esc_efficiency) && esc_efficiency > 0.0 && esc_efficiency <= 1.0,
          "esc_efficiency must be in (0, 1]");
  require(std::isfinite(rotor_inertia_kgm2) && rotor_inertia_kgm2 > 0.0,
          "rotor_inertia_kgm2 must be > 0");
  require(std::isfinite(governor_gain_v_per_radps) && governor_gain_v_per_radps >= 0.0,
          "governor_gain_v_per_radps must be >= 0");
}

double bldc_feedforward_duty(const BldcModel& m, double omega_radps, double q_aero_nm,
                             double v_bus_v) {
  omega_radps = sanitize(omega_radps);
  q_aero_nm = sanitize(q_aero_nm);
  v_bus_v = sanitize(v_bus_v);
  if (!(v_bus_v > 0.0)) return 0.0;  // no supply: the duty has no effect
  const double k = m.torque_constant_nm_per_a();
  return feedforward_duty(k, 1.0 / k, m.winding_resistance_ohm, m.no_load_current_a, omega_radps,
                          q_aero_nm, 1.0 / v_bus_v);
}

void bldc_step(const BldcModel& m, BldcState& s, double omega_command_radps, double q_aero_nm,
               double v_bus_v, double dt_s) {
  bldc_step_with_load(m, s, omega_command_radps, BldcLoad{q_aero_nm, q_aero_nm, 0.0}, v_bus_v,
                      dt_s);
}

void bldc_step_with_load(const BldcModel& m, BldcState& s, double omega_command_radps,
                         const BldcLoad& load, double v_bus_v, double dt_s) {
  bldc_step_with_load(BldcConstants(m), s, omega_command_radps, load, v_bus_v, dt_s);
}

void bldc_step_with_load(const BldcConstants& c, BldcState& s, double omega_command_radps,
                         const BldcLoad& load, double v_bus_v, double dt_s) {
  const BldcModel& m = c.model;
  const double omega_cmd = sanitize(omega_command_radps);
  Context x;
  x.k = c.k;
  x.r = m.winding_resistance_ohm;
  x.v = sanitize(v_bus_v);
  x.i_max = m.max_current_a;
  x.i_0 = m.no_load_current_a;
  x.eta = m.esc_efficiency;
  x.g = m.governor_gain_v_per_radps;
  x.inv_k = c.inv_k;
  x.inv_r = c.inv_r;
  x.inv_eta = c.inv_eta;
  x.inv_g = c.inv_g;
  x.inv_gk = c.inv_g_plus_k;
  x.omega_limit = c.omega_limit_radps;
  x.inv_v = x.v > 0.0 ? 1.0 / x.v : 0.0;
  x.q_load = sanitize(load.q_load_nm);
  x.q_slope = std::max(0.0, sanitize(load.dq_load_domega_nm_s));  // > 0 keeps f monotone
  x.omega_start = sanitize(s.omega_radps);
  if (x.v > 0.0) {
    const double d_ff = feedforward_duty(x.k, x.inv_k, x.r, x.i_0, omega_cmd,
                                         sanitize(load.q_feedforward_nm), x.inv_v);
    x.u_a = d_ff * x.v + x.g * omega_cmd;
  }
  const double j = m.rotor_inertia_kgm2;
  const double inv_j = c.inv_j;
  double omega = x.omega_start;
  double t_left = (std::isfinite(dt_s) && dt_s > 0.0) ? dt_s : 0.0;
  double energy_j = 0.0;
  Piece here;  // the piece at the end of the step

  // Most steps start inside one linear piece and end in it (same regime, so no kink between:
  // each regime is an interval). Integrate them at once, without the kinks; this is what the
  // piecewise loop below does on such a step, in the same operations.
  bool integrated = false;
  if (t_left > 0.0 && omega != 0.0) {
    const Piece p = piece_at(x, omega, sign(omega));
    const double f0 = p.f(omega);
    if (f0 != 0.0) {
      const double t = t_left;
      const Moments mo = moments(p.lambda * t * inv_j);
      const double end = omega + f0 * t * inv_j * mo.phi;
      here = piece_at(x, end, sign(end));
      if (here.regime == p.regime && std::isfinite(end)) {
        const double i1 = f0 * t * t * inv_j * mo.psi;
        const double i2 = f0 * f0 * t * t * t * inv_j * inv_j * mo.chi;
        energy_j =
            p.p0 * t + p.p1 * (omega * t + i1) + p.p2 * (omega * omega * t + 2.0 * omega * i1 + i2);
        omega = end;
        integrated = true;
      }
    }
  }

  if (!integrated) {
    const Kinks kinks = kinks_of(x);
    // f(omega) is non-increasing, so omega moves monotonically towards where f changes sign,
    // crossing each kink at most once: integrate exactly piece by piece.
    for (int guard = 0; guard < 2 * 16 + 2 && t_left > 0.0; ++guard) {
      const double up_edge = kinks.above(omega);
      const double w_up = inside(omega, up_edge, 1.0);
      const Piece up = piece_at(x, w_up, sign(w_up));
      const double f_up = up.f(omega);
      double dir = 0.0, down_edge = -kInf, f_down = 0.0;
      Piece down;
      if (f_up > 0.0) {
        dir = 1.0;
      } else {
        down_edge = kinks.below(omega);
        const double w_down = inside(omega, down_edge, -1.0);
        down = piece_at(x, w_down, sign(w_down));
        f_down = down.f(omega);
        if (f_down < 0.0) dir = -1.0;
      }
      if (dir == 0.0) {  // at rest at a kink (friction at omega = 0) or exactly in equilibrium
        energy_j += up.power(omega) * t_left;
        break;
      }
      const Piece& p = dir > 0.0 ? up : down;
      const double edge = dir > 0.0 ? up_edge : down_edge;
      const double f0 = dir > 0.0 ? f_up : f_down;
      // delta(t) = (f0 t / J) phi(lambda t / J). Most steps stay inside their piece: try the whole
      // step first, and find the time to reach the edge (a log1p) only when delta passes it.
      double t = t_left;
      Moments mo = moments(p.lambda * t * inv_j);
      double delta = f0 * t * inv_j * mo.phi;
      bool reaches = false;
      if (std::isfinite(edge) && dir * (omega + delta - edge) >= 0.0) {
        const double gap = edge - omega;
        const double a = p.lambda * gap / f0;  // >= 0; >= 1: the edge lies past the equilibrium
        if (a < 1.0) {
          const double t_edge = p.lambda > 0.0 ? -j / p.lambda * std::log1p(-a) : j * gap / f0;
          if (t_edge < t_left) {
            reaches = true;
            t = t_edge;
            mo = moments(p.lambda * t * inv_j);
          }
        }
      }
      const double i1 = f0 * t * t * inv_j * mo.psi;                   // int (omega - omega0) dt
      const double i2 = f0 * f0 * t * t * t * inv_j * inv_j * mo.chi;  // int (omega - omega0)^2 dt
      energy_j +=
          p.p0 * t + p.p1 * (omega * t + i1) + p.p2 * (omega * omega * t + 2.0 * omega * i1 + i2);
      if (reaches) {
        omega = edge;
      } else {
        double next = omega + delta;
        if (std::isfinite(edge)) next = dir > 0.0 ? std::min(next, edge) : std::max(next, edge);
        omega = next;
      }
      t_left -= t;
    }
    if (!std::isfinite(omega)) omega = 0.0;  // unreachable with sanitized inputs; never NaN
    here = piece_at(x, omega, sign(omega));
  }

  // Outputs at the end of the step.
  double u = 0.0;
  if (x.v > 0.0) u = std::clamp(x.u_a - x.g * omega, 0.0, x.v);
  const double i = std::clamp((u - x.k * omega) * x.inv_r, -x.i_max, x.i_max);
  const double q_load_end = x.q_load + x.q_slope * (omega - x.omega_start);
  s.omega_radps = omega;
  s.current_a = i;
  s.shaft_torque_nm = omega != 0.0 ? x.k * (i - x.i_0 * sign(omega))
                                   : std::clamp(q_load_end, x.k * (i - x.i_0), x.k * (i + x.i_0));
  s.duty = x.v > 0.0 ? std::clamp((x.k * omega + x.r * i) * x.inv_v, 0.0, 1.0) : 0.0;
  s.electrical_power_w = here.power(omega);
  s.bus_current_a = s.electrical_power_w * x.inv_v;
  s.mean_electrical_power_w =
      dt_s > 0.0 && std::isfinite(dt_s) ? energy_j / dt_s : s.electrical_power_w;
  if (!std::isfinite(s.mean_electrical_power_w)) s.mean_electrical_power_w = 0.0;
}

double bldc_time_constant_s(const BldcModel& m, double dq_domega_nm_s) {
  const double k = m.torque_constant_nm_per_a();
  const double r = m.winding_resistance_ohm;
  const double damping = k * k / r + k * m.governor_gain_v_per_radps / r + dq_domega_nm_s;
  return damping > 0.0 ? m.rotor_inertia_kgm2 / damping : kInf;
}

}  // namespace skyrelay::physics
