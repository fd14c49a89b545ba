#include "skyrelay/planner/sca.hpp"

#include <nlopt.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <sstream>
#include <type_traits>
#include <unsupported/Eigen/AutoDiff>

#include "sca_model.hpp"

namespace skyrelay::planner {
namespace detail {
// The SCA's trust region may grow to this multiple of ScaOptions::trust_region_m.
constexpr double kTrustRegionGrowth = 8.0;
namespace {

constexpr double kLn2 = 0.69314718055994530942;
// Cap of the automatic control-point count: keeps the dense SLSQP dimension fixed for
// large N, so an SCA step costs O(N) (rows) instead of O(N^3).
constexpr int kMaxAutoControlPoints = 24;

// log2(1 + A u^-p) (exact) or log2(A u^-p) (high SNR), and its derivative in u.
void hop_bound(double a, double u, double p, RateBound rb, double& f, double& df) {
  const double g = a * std::pow(u, -p);
  if (rb == RateBound::exact) {
    f = std::log2(1.0 + g);
    df = -p * g / (u * (1.0 + g) * kLn2);
  } else {
    f = std::log2(g);
    df = -p / (u * kLn2);
  }
}

// Smooth minimum -ln(e^{-b a} + e^{-b c}) / b <= min(a, c), with its weights.
double softmin(double a, double c, double beta, double& wa, double& wc) {
  const double m = std::min(a, c);
  const double e = std::exp(-beta * std::abs(a - c));
  wa = a <= c ? 1.0 / (1.0 + e) : e / (1.0 + e);
  wc = 1.0 - wa;
  return m - std::log1p(e) / beta;
}

}  // namespace

ScaSubproblem::ScaSubproblem(const Problem& problem, const std::vector<Eigen::Vector3d>& q0_world_m,
                             const std::vector<int>& served_gn, const ScaOptions& options,
                             double knot_phase)
    : problem_(&problem), options_(options), q0_(q0_world_m) {
  n_slots_ = static_cast<int>(q0_.size());
  k_count_ = static_cast<int>(problem.gn_world_m.size());
  scale_m_ = problem.area_side_m;
  const int auto_ctrl = std::clamp(n_slots_ / 4, 8, kMaxAutoControlPoints);
  n_ctrl_ = std::min(options.control_points > 0 ? options.control_points : auto_ctrl, n_slots_);
  n_ctrl_ = std::max(n_ctrl_, std::min(n_slots_, 2));
  n_var_ = 2 * std::max(n_ctrl_ - 2, 0) + 1;

  // Knots n_0 = 0, n_j = round((j + phase) (N-1) / (M-1)), n_{M-1} = N-1; slot n in
  // [n_j, n_{j+1}). The phase is used only where it cannot merge knots.
  seg_.assign(static_cast<std::size_t>(n_slots_), 0);
  w_.assign(static_cast<std::size_t>(n_slots_), 0.0);
  if (n_ctrl_ >= 2) {
    const double spacing = static_cast<double>(n_slots_ - 1) / (n_ctrl_ - 1);
    const double phase = spacing >= 2.0 ? std::clamp(knot_phase, 0.0, 0.9) : 0.0;
    std::vector<int> knot(static_cast<std::size_t>(n_ctrl_));
    for (int j = 0; j < n_ctrl_; ++j) {
      const double at = j == 0 ? 0.0 : j == n_ctrl_ - 1 ? n_slots_ - 1 : (j + phase) * spacing;
      knot[static_cast<std::size_t>(j)] = static_cast<int>(std::lround(at));
    }
    int j = 0;
    for (int n = 0; n < n_slots_; ++n) {
      while (j + 2 < n_ctrl_ && n >= knot[static_cast<std::size_t>(j + 1)]) ++j;
      const int a = knot[static_cast<std::size_t>(j)], b = knot[static_cast<std::size_t>(j + 1)];
      seg_[static_cast<std::size_t>(n)] = j;
      w_[static_cast<std::size_t>(n)] = b > a ? static_cast<double>(n - a) / (b - a) : 0.0;
    }
  }

  const radio::LinkModel& lm = problem.link;
  const radio::LinkParams& lp = lm.params;
  const double p = lp.path_loss_exponent / 2.0;
  const double c0 = lp.reference_gain() * std::pow(lp.reference_distance_m, lp.path_loss_exponent);
  mbit_per_unit_rate_ = lp.bandwidth_hz * problem.power.slot_s / 1e6;
  const double rho_m = options.trust_region_m;
  const double reach_m = rho_m * std::sqrt(2.0);
  int served_count = 0;
  for (int n = 0; n < n_slots_; ++n) {
    const int k = served_gn[static_cast<std::size_t>(n)];
    if (k < 0) continue;
    ++served_count;
    const Eigen::Vector3d& gk = problem.gn_world_m[static_cast<std::size_t>(k)];
    const radio::LinkSample s =
        radio::evaluate(lm, gk, q0_[static_cast<std::size_t>(n)], problem.bs_world_m);
    if (!(s.rate_bps > 0.0)) continue;  // outage: contributes 0, a valid lower bound
    const Eigen::Vector2d qxy = q0_[static_cast<std::size_t>(n)].head<2>();
    SlotBound sb;
    sb.n = n;
    sb.k = k;
    sb.u1_0 = u1(qxy, k);
    sb.u2_0 = u2(qxy);
    const double h1 = (qxy - gk.head<2>()).norm(), h2 = (qxy - problem.bs_world_m.head<2>()).norm();
    const double dz1 = q0_[static_cast<std::size_t>(n)].z() - gk.z();
    const double dz2 = q0_[static_cast<std::size_t>(n)].z() - problem.bs_world_m.z();
    const double u1_reach = (h1 + reach_m) * (h1 + reach_m) + dz1 * dz1;
    const double u2_reach = (h2 + reach_m) * (h2 + reach_m) + dz2 * dz2;
    if (lm.payload == radio::Payload::fdr) {
      const double pu = s.relay_power_w;
      const double a1 = lp.gn_tx_power_w * c0 * lp.gain_tx * lm.fdr.antennas_rx /
                        (lm.fdr.antennas_tx * lp.gain_rx * pu * lm.fdr.sic + lp.noise_power_w);
      const double a2 = lm.fdr.antennas_tx * lp.gain_rx * pu * c0 / lp.noise_power_w;
      if (options.relay_power == RelayPowerBound::tracking && pu > 0.0 &&
          pu < lm.fdr.relay_max_power_w * (1.0 - 1e-9)) {
        // Below P_max the relay power can follow the move (see TrackingSlot); at P_max it
        // stays fixed, which is still a valid bound.
        TrackingSlot ts;
        ts.n = n;
        ts.k = k;
        ts.u1_0 = sb.u1_0;
        ts.u2_0 = sb.u2_0;
        ts.b_pu0 = lm.fdr.antennas_tx * lp.gain_rx * lm.fdr.sic * pu;
        ts.z0[0] = std::log(a1) - p * std::log(ts.u1_0);
        ts.z0[1] = std::log(a2) - p * std::log(ts.u2_0);
        ts.ln_num1 = ts.z0[0] + std::log(ts.b_pu0 + lp.noise_power_w);
        for (int i = 0; i < 2; ++i) {
          if (options.rate_bound == RateBound::exact) {
            ts.f0[i] = std::log1p(std::exp(ts.z0[i])) / kLn2;
            ts.df0[i] = 1.0 / ((1.0 + std::exp(-ts.z0[i])) * kLn2);
          } else {
            ts.f0[i] = ts.z0[i] / kLn2;
            ts.df0[i] = 1.0 / kLn2;
          }
        }
        ts.ln_headroom = std::log(lm.fdr.relay_max_power_w / pu);
        // Rows that the trust region cannot make bind are left out: delta_i rises by at
        // most D_i, z1 falls by at most p D1 + p/2 D2, z2 by p/2 (D1 + D2).
        const double d1_max = u1_reach / ts.u1_0 - 1.0, d2_max = u2_reach / ts.u2_0 - 1.0;
        const double ln_thr = std::log(lp.snr_threshold);
        ts.c7[0] = ts.z0[0] - p * d1_max - 0.5 * p * d2_max < ln_thr;
        ts.c7[1] = ts.z0[1] - 0.5 * p * (d1_max + d2_max) < ln_thr;
        ts.power_row = -ts.ln_headroom + 0.5 * p * (d2_max + 2.0 * h1 * reach_m / ts.u1_0) >= 0.0;
        tracking_rows_ += static_cast<int>(ts.c7[0]) + static_cast<int>(ts.c7[1]) +
                          static_cast<int>(ts.power_row);
        tracking_.push_back(ts);
        continue;
      }
      sb.branches = 2;
      double f, df;
      hop_bound(a1, sb.u1_0, p, options.rate_bound, f, df);
      sb.b[0] = {f, df, 0.0};
      hop_bound(a2, sb.u2_0, p, options.rate_bound, f, df);
      sb.b[1] = {f, 0.0, df};
      // C7 with P_u fixed: gamma_i = A_i / u_i^p >= gamma_thr  <=>  u_i <= (A_i / thr)^(1/p).
      const double u1_max = std::pow(a1 / lp.snr_threshold, 1.0 / p);
      const double u2_max = std::pow(a2 / lp.snr_threshold, 1.0 / p);
      if (u1_reach > u1_max) thresh_.push_back({n, k, 1.0 / u1_max, 0.0, 1.0});
      if (u2_reach > u2_max) thresh_.push_back({n, k, 0.0, 1.0 / u2_max, 1.0});
    } else {
      const double m = lm.ris.elements;
      const double a =
          lp.gn_tx_power_w / lp.noise_power_w * lp.gain_tx * lp.gain_rx * c0 * c0 * m * m;
      const double w0 = std::log(sb.u1_0) + std::log(sb.u2_0);
      const double g = a * std::exp(-p * w0);
      double f, dg;
      if (options.rate_bound == RateBound::exact) {
        f = std::log2(1.0 + g);
        dg = -p * g / ((1.0 + g) * kLn2);
      } else {
        f = std::log2(g);
        dg = -p / kLn2;
      }
      sb.branches = 1;
      sb.b[0] = {f, dg / sb.u1_0, dg / sb.u2_0};
      // C7: ln u1 + ln u2 <= ln(A / thr) / p with ln u bounded above by its tangent.
      LinearInU row{n, k, 1.0 / sb.u1_0, 1.0 / sb.u2_0,
                    2.0 - w0 + std::log(a / lp.snr_threshold) / p};
      if (row.a1 * u1_reach + row.a2 * u2_reach - row.c > 0.0) thresh_.push_back(row);
    }
    slots_.push_back(sb);
  }
  relay_energy_j_ = lm.payload == radio::Payload::fdr
                        ? problem.power.relay_power_factor * lm.fdr.relay_max_power_w *
                              problem.power.slot_s * served_count
                        : 0.0;
  const double half = 0.5 * problem.area_side_m;
  for (int n = 0; n < n_slots_; ++n) {
    for (int axis = 0; axis < 2; ++axis) {
      const double v = q0_[static_cast<std::size_t>(n)][axis];
      if (v + rho_m >= half) box_.push_back({n, axis, 1.0});
      if (-v + rho_m >= half) box_.push_back({n, axis, -1.0});
    }
  }
  // C2 rows: |d_n| <= |d0_n| + |move_n - move_{n-1}|, and the move difference is at most
  // the sum of the control weights' differences times the largest control move.
  const double vstep_m = problem.power.max_speed_mps * problem.power.slot_s;
  for (int n = 1; n < n_slots_; ++n) {
    double weight_change = 0.0;
    for (int c = 1; c + 1 < n_ctrl_; ++c) {
      weight_change += std::abs(control_weight(n, c) - control_weight(n - 1, c));
    }
    const double d0 =
        (q0_[static_cast<std::size_t>(n)] - q0_[static_cast<std::size_t>(n - 1)]).head<2>().norm();
    if (d0 + weight_change * reach_m >= vstep_m * (1.0 - 1e-6)) speed_rows_.push_back(n);
  }
  // Acceleration rows: |q[n+1] - 2 q[n] + q[n-1]| <= a_max delta_t^2 (cyclic: the flight
  // starts and ends at rest above the BS), kept where the trust region can make them bind.
  const PowerParams& pwr = problem.power;
  if (pwr.max_accel_mps2 < 1e300) {
    const double astep_m = pwr.max_accel_mps2 * pwr.slot_s * pwr.slot_s;
    for (int n = 0; n < n_slots_; ++n) {
      const int prev = (n + n_slots_ - 1) % n_slots_, next = (n + 1) % n_slots_;
      double weight_change = 0.0;
      for (int c = 1; c + 1 < n_ctrl_; ++c) {
        weight_change += std::abs(control_weight(next, c) - 2.0 * control_weight(n, c) +
                                  control_weight(prev, c));
      }
      const double d0 =
          (q0_[static_cast<std::size_t>(next)] - 2.0 * q0_[static_cast<std::size_t>(n)] +
           q0_[static_cast<std::size_t>(prev)])
              .head<2>()
              .norm();
      if (d0 + weight_change * reach_m >= astep_m * (1.0 - 1e-6)) accel_rows_.push_back(n);
    }
  }
  n_con_ = k_count_ + 1 + static_cast<int>(speed_rows_.size()) +
           static_cast<int>(accel_rows_.size()) + static_cast<int>(thresh_.size()) +
           tracking_rows_ + static_cast<int>(box_.size());
}

double ScaSubproblem::u1(const Eigen::Vector2d& qxy, int k) const {
  const Eigen::Vector3d& g = problem_->gn_world_m[static_cast<std::size_t>(k)];
  const double dz = problem_->altitude_m - g.z();
  return (qxy - g.head<2>()).squaredNorm() + dz * dz;
}

double ScaSubproblem::u2(const Eigen::Vector2d& qxy) const {
  const double dz = problem_->altitude_m - problem_->bs_world_m.z();
  return (qxy - problem_->bs_world_m.head<2>()).squaredNorm() + dz * dz;
}

double ScaSubproblem::control_weight(int n, int c) const {
  const int j = seg_[static_cast<std::size_t>(n)];
  const double w = w_[static_cast<std::size_t>(n)];
  return c == j ? 1.0 - w : c == j + 1 ? w : 0.0;
}

Eigen::Vector2d ScaSubproblem::move_m(const double* x, int n) const {
  const int j = seg_[static_cast<std::size_t>(n)];
  const double w = w_[static_cast<std::size_t>(n)];
  Eigen::Vector2d d = Eigen::Vector2d::Zero();
  if (j >= 1 && j <= n_ctrl_ - 2)
    d += (1.0 - w) * Eigen::Vector2d(x[2 * (j - 1)], x[2 * (j - 1) + 1]);
  if (j + 1 >= 1 && j + 1 <= n_ctrl_ - 2) d += w * Eigen::Vector2d(x[2 * j], x[2 * j + 1]);
  return d * scale_m_;
}

void ScaSubproblem::add_slot_grad(double* row, int n, const Eigen::Vector2d& g_m) const {
  const int j = seg_[static_cast<std::size_t>(n)];
  const double w = w_[static_cast<std::size_t>(n)];
  if (j >= 1 && j <= n_ctrl_ - 2) {
    row[2 * (j - 1)] += (1.0 - w) * scale_m_ * g_m.x();
    row[2 * (j - 1) + 1] += (1.0 - w) * scale_m_ * g_m.y();
  }
  if (j + 1 >= 1 && j + 1 <= n_ctrl_ - 2) {
    row[2 * j] += w * scale_m_ * g_m.x();
    row[2 * j + 1] += w * scale_m_ * g_m.y();
  }
}

std::vector<double> ScaSubproblem::start() const {
  std::vector<double> x(static_cast<std::size_t>(n_var_), 0.0);
  const Eigen::VectorXd bits = surrogate_bits(x.data());
  x.back() = k_count_ > 0 ? bits.minCoeff() / 1e6 : 0.0;
  return x;
}

void ScaSubproblem::bounds(std::vector<double>& lower, std::vector<double>& upper) const {
  const double r = options_.trust_region_m / scale_m_;
  lower.assign(static_cast<std::size_t>(n_var_), -r);
  upper.assign(static_cast<std::size_t>(n_var_), r);
  lower.back() = -1e9;
  upper.back() = 1e9;
}

double ScaSubproblem::objective(const double* x, double* grad) const {
  if (grad) {
    std::fill(grad, grad + n_var_, 0.0);
    grad[n_var_ - 1] = -1.0;
  }
  return -x[n_var_ - 1];
}

std::vector<Eigen::Vector3d> ScaSubproblem::positions(const double* x, double fraction) const {
  std::vector<Eigen::Vector3d> q = q0_;
  for (int n = 0; n < n_slots_; ++n) {
    q[static_cast<std::size_t>(n)].head<2>() += fraction * move_m(x, n);
  }
  return q;
}

Eigen::VectorXd ScaSubproblem::surrogate_bits(const double* x) const {
  std::vector<double> c(static_cast<std::size_t>(n_con_));
  constraints(x, c.data(), nullptr);
  Eigen::VectorXd bits(k_count_);
  for (int k = 0; k < k_count_; ++k)
    bits[k] = (x[n_var_ - 1] - c[static_cast<std::size_t>(k)]) * 1e6;
  return bits;
}

void ScaSubproblem::tracking_terms(const TrackingSlot& ts, const Eigen::Vector2d& q, double z[2],
                                   Eigen::Vector2d dz[2]) const {
  const double p = problem_->link.params.path_loss_exponent / 2.0;
  const double noise_w = problem_->link.params.noise_power_w;
  const Eigen::Vector2d gk = problem_->gn_world_m[static_cast<std::size_t>(ts.k)].head<2>();
  const Eigen::Vector2d bs = problem_->bs_world_m.head<2>();
  const double d1 = (u1(q, ts.k) - ts.u1_0) / ts.u1_0, d2 = (u2(q) - ts.u2_0) / ts.u2_0;
  const Eigen::Vector2d g1 = 2.0 * (q - gk) / ts.u1_0, g2 = 2.0 * (q - bs) / ts.u2_0;
  const double e = ts.b_pu0 * std::exp(0.5 * p * (d2 - d1));  // self-interference, W
  const double theta = e / (e + noise_w);
  z[0] = ts.ln_num1 - p * d1 - std::log(e + noise_w);
  dz[0] = (-p + 0.5 * p * theta) * g1 - 0.5 * p * theta * g2;
  z[1] = ts.z0[1] - 0.5 * p * (d1 + d2);
  dz[1] = -0.5 * p * (g1 + g2);
}

double ScaSubproblem::flight_energy_j(const std::vector<Eigen::Vector2d>& q,
                                      std::vector<Eigen::Vector2d>* grad) const {
  const PowerParams& pw = problem_->power;
  const double dt = pw.slot_s;
  const int count = n_slots_;
  if (grad) grad->assign(static_cast<std::size_t>(count), Eigen::Vector2d::Zero());
  double e_j = 0.0;
  if (pw.model == PowerModelKind::physics) return physics_flight_energy_j(q, grad);
  if (pw.model != PowerModelKind::kinematic) {
    // Eq. (14) at the slot's average speed, with eq. (20) (paper) or Zeng's eq. (12) (zeng);
    // |d| smoothed to sqrt(d^2 + eps^2) (differentiable at hover). Zeng's P(V) is not
    // convex (it falls from hover to its minimum-power speed), so this row is the exact
    // energy like the kinematic one, and the step is checked on the true model as always.
    const double eps = options_.speed_smoothing_m;
    const double sw = speed_weight_kg(pw, 1.0);
    for (int n = 0; n < count; ++n) {
      const int prev = n == 0 ? count - 1 : n - 1;
      const Eigen::Vector2d d = q[static_cast<std::size_t>(n)] - q[static_cast<std::size_t>(prev)];
      const double len = std::sqrt(d.squaredNorm() + eps * eps);
      const double v = len / dt;
      e_j += slot_power_w(pw, v, 0.0) * dt;
      if (grad) {
        const double dp_dv = pw.model == PowerModelKind::zeng
                                 ? zeng_power_slope_w_per_mps(pw.zeng, v)
                                 : pw.motor.power_slope_w_per_kg(total_weight_kg(pw, v)) * sw;
        const Eigen::Vector2d g = dp_dv * d / len;  // dE/dd: delta_t cancels
        (*grad)[static_cast<std::size_t>(n)] += g;
        (*grad)[static_cast<std::size_t>(prev)] -= g;
      }
    }
    return e_j;
  }
  // Kinematic model (power.hpp, kinematic_weight_kg): thrust T = m (a + g e_z) + k |v_rel| v_rel
  // with v and a by the same cyclic differences as slot_thrust_powers_w.
  const double mass_kg = pw.frame_weight_kg + pw.payload_weight_kg;
  const double k_drag = 0.5 * pw.air_density_kgpm3 * pw.drag_coefficient * pw.frame_area_m2;
  const Eigen::Vector3d wind(pw.wind_speed_mps * std::cos(pw.wind_direction_rad),
                             pw.wind_speed_mps * std::sin(pw.wind_direction_rad), 0.0);
  auto at = [&](int n) {
    const Eigen::Vector2d& xy = q[static_cast<std::size_t>(n)];
    return Eigen::Vector3d(xy.x(), xy.y(), q0_[static_cast<std::size_t>(n)].z());
  };
  for (int n = 0; n < count; ++n) {
    const int prev = (n + count - 1) % count, next = (n + 1) % count;
    const Eigen::Vector3d qp = at(prev), qn = at(n), qx = at(next);
    const Eigen::Vector3d v = (qn - qp) / dt;
    const Eigen::Vector3d a = (qx - 2.0 * qn + qp) / (dt * dt);
    const Eigen::Vector3d v_rel = v - wind;
    const double speed_rel = v_rel.norm();
    const Eigen::Vector3d thrust_n =
        mass_kg * (a + Eigen::Vector3d(0.0, 0.0, pw.gravity_mps2)) + k_drag * speed_rel * v_rel;
    const double t_norm = thrust_n.norm();
    const double w_kg = t_norm / pw.gravity_mps2;
    e_j += slot_power_from_thrust_w(pw, pw.motor.power_w(w_kg), 0.0) * dt;
    if (grad && t_norm > 0.0) {
      const Eigen::Vector3d de_dt =
          dt * pw.motor.power_slope_w_per_kg(w_kg) * thrust_n / (t_norm * pw.gravity_mps2);
      const Eigen::Vector3d de_da = mass_kg * de_dt;
      Eigen::Vector3d de_dv = Eigen::Vector3d::Zero();
      if (speed_rel > 0.0) {
        de_dv = k_drag * (speed_rel * de_dt + v_rel * (v_rel.dot(de_dt) / speed_rel));
      }
      const Eigen::Vector3d gv = de_dv / dt, ga = de_da / (dt * dt);
      (*grad)[static_cast<std::size_t>(n)] += (gv - 2.0 * ga).head<2>();
      (*grad)[static_cast<std::size_t>(prev)] += (-gv + ga).head<2>();
      (*grad)[static_cast<std::size_t>(next)] += ga.head<2>();
    }
  }
  return e_j;
}

// Physics model: physics_thrust_power_w (power.hpp) of each slot's cyclic-difference velocity
// and acceleration, differentiated by forward-mode AutoDiff in the six coordinates of
// q[n-1], q[n], q[n+1] (the one definition of the slot power, no hand-written Jacobian).
double ScaSubproblem::physics_flight_energy_j(const std::vector<Eigen::Vector2d>& q,
                                              std::vector<Eigen::Vector2d>* grad) const {
  using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, 6, 1>>;
  using Vec3 = Eigen::Matrix<Dual, 3, 1>;
  const PowerParams& pw = problem_->power;
  const double dt = pw.slot_s;
  const int count = n_slots_;
  double e_j = 0.0;
  for (int n = 0; n < count; ++n) {
    const int idx[3] = {(n + count - 1) % count, n, (n + 1) % count};
    Vec3 p[3];
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector2d& xy = q[static_cast<std::size_t>(idx[i])];
      // The altitude is fixed: a constant (zero derivatives).
      p[i] = Vec3(Dual(xy.x(), 6, 2 * i), Dual(xy.y(), 6, 2 * i + 1),
                  Dual(q0_[static_cast<std::size_t>(idx[i])].z()));
    }
    const Vec3 v = (p[1] - p[0]) / dt;
    const Vec3 a = (p[2] - 2.0 * p[1] + p[0]) / (dt * dt);
    const Dual thrust_w = physics_thrust_power_w(pw, v, a, options_.speed_smoothing_m / dt);
    e_j += slot_power_from_thrust_w(pw, thrust_w.value(), 0.0) * dt;
    if (grad) {
      const Eigen::Matrix<double, 6, 1> d = thrust_w.derivatives() * dt;
      for (int i = 0; i < 3; ++i) {
        (*grad)[static_cast<std::size_t>(idx[i])] += d.segment<2>(2 * i);
      }
    }
  }
  return e_j;
}

void ScaSubproblem::constraints(const double* x, double* c, double* jac) const {
  const std::size_t nv = static_cast<std::size_t>(n_var_);
  if (jac) std::fill(jac, jac + static_cast<std::size_t>(n_con_) * nv, 0.0);
  std::vector<Eigen::Vector2d> q(static_cast<std::size_t>(n_slots_));
  for (int n = 0; n < n_slots_; ++n) {
    q[static_cast<std::size_t>(n)] = q0_[static_cast<std::size_t>(n)].head<2>() + move_m(x, n);
  }
  const double t_mbit = x[n_var_ - 1];
  int row = 0;
  // Rate rows (C6/C8 of PQ.4): t - sum_n lb_n(q) <= 0, in Mbit.
  for (int k = 0; k < k_count_; ++k) {
    c[k] = t_mbit;
    if (jac) jac[static_cast<std::size_t>(k) * nv + nv - 1] = 1.0;
  }
  const Eigen::Vector2d bs = problem_->bs_world_m.head<2>();
  for (const SlotBound& sb : slots_) {
    const Eigen::Vector2d& qn = q[static_cast<std::size_t>(sb.n)];
    const Eigen::Vector2d gk = problem_->gn_world_m[static_cast<std::size_t>(sb.k)].head<2>();
    const double du1 = u1(qn, sb.k) - sb.u1_0, du2 = u2(qn) - sb.u2_0;
    double val, g1, g2;  // value and d/du1, d/du2, in bit/s/Hz
    if (sb.branches == 2) {
      const double b0 = sb.b[0].f0 + sb.b[0].a1 * du1;
      const double b1 = sb.b[1].f0 + sb.b[1].a2 * du2;
      double w0, w1;
      val = softmin(b0, b1, options_.softmin_sharpness, w0, w1);
      g1 = w0 * sb.b[0].a1;
      g2 = w1 * sb.b[1].a2;
    } else {
      val = sb.b[0].f0 + sb.b[0].a1 * du1 + sb.b[0].a2 * du2;
      g1 = sb.b[0].a1;
      g2 = sb.b[0].a2;
    }
    c[sb.k] -= val * mbit_per_unit_rate_;
    if (jac) {
      const Eigen::Vector2d g =
          -mbit_per_unit_rate_ * (g1 * 2.0 * (qn - gk) + g2 * 2.0 * (qn - bs));
      add_slot_grad(jac + static_cast<std::size_t>(sb.k) * nv, sb.n, g);
    }
  }
  // The tracked slots' hop bounds z_i and gradients, also used by their C7 rows below.
  std::vector<std::array<double, 2>> tz(tracking_.size());
  std::vector<std::array<Eigen::Vector2d, 2>> tdz(tracking_.size());
  for (std::size_t t = 0; t < tracking_.size(); ++t) {
    const TrackingSlot& ts = tracking_[t];
    double* z = tz[t].data();
    Eigen::Vector2d* dz = tdz[t].data();
    tracking_terms(ts, q[static_cast<std::size_t>(ts.n)], z, dz);
    const double r0 = ts.f0[0] + ts.df0[0] * (z[0] - ts.z0[0]);
    const double r1 = ts.f0[1] + ts.df0[1] * (z[1] - ts.z0[1]);
    double w0, w1;
    const double val = softmin(r0, r1, options_.softmin_sharpness, w0, w1);
    c[ts.k] -= val * mbit_per_unit_rate_;
    if (jac) {
      add_slot_grad(jac + static_cast<std::size_t>(ts.k) * nv, ts.n,
                    -mbit_per_unit_rate_ * (w0 * ts.df0[0] * dz[0] + w1 * ts.df0[1] * dz[1]));
    }
  }
  row = k_count_;
  // Energy row (C3/C4): (flight energy + relay bound) / B_c - 1 <= 0.
  {
    std::vector<Eigen::Vector2d> g;
    const double e_j = relay_energy_j_ + flight_energy_j(q, jac ? &g : nullptr);
    c[row] = e_j / problem_->power.battery_j - 1.0 + margin_;
    if (jac) {
      double* r = jac + static_cast<std::size_t>(row) * nv;
      for (int n = 0; n < n_slots_; ++n) {
        add_slot_grad(r, n, g[static_cast<std::size_t>(n)] / problem_->power.battery_j);
      }
    }
    ++row;
  }
  // Speed rows (C2): |q[n] - q[n-1]|^2 / (v_max delta_t)^2 - 1 <= 0.
  const PowerParams& pw = problem_->power;
  const double vstep = pw.max_speed_mps * pw.slot_s;
  for (int n : speed_rows_) {
    const Eigen::Vector2d d = q[static_cast<std::size_t>(n)] - q[static_cast<std::size_t>(n - 1)];
    c[row] = d.squaredNorm() / (vstep * vstep) - 1.0 + margin_;
    if (jac) {
      double* r = jac + static_cast<std::size_t>(row) * nv;
      const Eigen::Vector2d gd = 2.0 * d / (vstep * vstep);
      add_slot_grad(r, n, gd);
      add_slot_grad(r, n - 1, -gd);
    }
    ++row;
  }
  // Acceleration rows: |q[n+1] - 2 q[n] + q[n-1]|^2 / (a_max delta_t^2)^2 - 1 <= 0 (convex).
  if (!accel_rows_.empty()) {
    const double astep = pw.max_accel_mps2 * pw.slot_s * pw.slot_s;
    for (int n : accel_rows_) {
      const int prev = (n + n_slots_ - 1) % n_slots_, next = (n + 1) % n_slots_;
      const Eigen::Vector2d d = q[static_cast<std::size_t>(next)] -
                                2.0 * q[static_cast<std::size_t>(n)] +
                                q[static_cast<std::size_t>(prev)];
      c[row] = d.squaredNorm() / (astep * astep) - 1.0 + margin_;
      if (jac) {
        double* r = jac + static_cast<std::size_t>(row) * nv;
        const Eigen::Vector2d gd = 2.0 * d / (astep * astep);
        add_slot_grad(r, next, gd);
        add_slot_grad(r, n, -2.0 * gd);
        add_slot_grad(r, prev, gd);
      }
      ++row;
    }
  }
  // C7 rows (threshold), convex with P_u fixed.
  for (const LinearInU& th : thresh_) {
    const Eigen::Vector2d& qn = q[static_cast<std::size_t>(th.n)];
    c[row] = th.a1 * u1(qn, th.k) + th.a2 * u2(qn) - th.c + margin_;
    if (jac) {
      const Eigen::Vector2d gk = problem_->gn_world_m[static_cast<std::size_t>(th.k)].head<2>();
      add_slot_grad(jac + static_cast<std::size_t>(row) * nv, th.n,
                    th.a1 * 2.0 * (qn - gk) + th.a2 * 2.0 * (qn - bs));
    }
    ++row;
  }
  // Rows of the tracked relay power: C7 (z_i >= ln gamma_thr) and P_u <= P_max, with
  // delta_1 replaced by its tangent (a lower bound) so that the row is convex.
  if (tracking_rows_ > 0) {
    const double p = problem_->link.params.path_loss_exponent / 2.0;
    const double ln_thr = std::log(problem_->link.params.snr_threshold);
    for (std::size_t t = 0; t < tracking_.size(); ++t) {
      const TrackingSlot& ts = tracking_[t];
      const Eigen::Vector2d& qn = q[static_cast<std::size_t>(ts.n)];
      const double* z = tz[t].data();
      const Eigen::Vector2d* dz = tdz[t].data();
      for (int i = 0; i < 2; ++i) {
        if (!ts.c7[i]) continue;
        c[row] = ln_thr - z[i] + margin_;
        if (jac) add_slot_grad(jac + static_cast<std::size_t>(row) * nv, ts.n, -dz[i]);
        ++row;
      }
      if (ts.power_row) {
        const Eigen::Vector2d q0 = q0_[static_cast<std::size_t>(ts.n)].head<2>();
        const Eigen::Vector2d gk = problem_->gn_world_m[static_cast<std::size_t>(ts.k)].head<2>();
        const Eigen::Vector2d t1 = 2.0 * (q0 - gk) / ts.u1_0;  // tangent of delta_1 at q0
        const double d2 = (u2(qn) - ts.u2_0) / ts.u2_0;
        c[row] = 0.5 * p * (d2 - t1.dot(qn - q0)) - ts.ln_headroom + margin_;
        if (jac) {
          add_slot_grad(jac + static_cast<std::size_t>(row) * nv, ts.n,
                        0.5 * p * (2.0 * (qn - bs) / ts.u2_0 - t1));
        }
        ++row;
      }
    }
  }
  // C6 rows (area box), only for slots that the trust region lets reach an edge.
  const double half = 0.5 * problem_->area_side_m;
  for (const BoxRow& b : box_) {
    c[row] = b.sign * q[static_cast<std::size_t>(b.n)][b.axis] / half - 1.0;
    if (jac) {
      Eigen::Vector2d g = Eigen::Vector2d::Zero();
      g[b.axis] = b.sign / half;
      add_slot_grad(jac + static_cast<std::size_t>(row) * nv, b.n, g);
    }
    ++row;
  }
}

}  // namespace detail

// ---------------------------------------------------------------------------------

namespace {

struct NloptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};
using NloptPtr = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, NloptDeleter>;

// C callbacks may not throw: the first exception is parked here, the optimiser is
// stopped, and the exception is rethrown after nlopt_optimize returns.
struct CallbackContext {
  const detail::ScaSubproblem* sub = nullptr;
  nlopt_opt opt = nullptr;
  std::exception_ptr error;
  int evaluations = 0;
};

double objective_cb(unsigned, const double* x, double* grad, void* data) {
  auto* ctx = static_cast<CallbackContext*>(data);
  try {
    ++ctx->evaluations;
    return ctx->sub->objective(x, grad);
  } catch (...) {
    if (!ctx->error) ctx->error = std::current_exception();
    nlopt_force_stop(ctx->opt);
    return 0.0;
  }
}

void constraints_cb(unsigned, double* result, unsigned, const double* x, double* grad, void* data) {
  auto* ctx = static_cast<CallbackContext*>(data);
  try {
    ctx->sub->constraints(x, result, grad);
  } catch (...) {
    if (!ctx->error) ctx->error = std::current_exception();
    nlopt_force_stop(ctx->opt);
  }
}

std::string result_name(nlopt_result r) {
  const char* s = nlopt_result_to_string(r);
  return s ? s : std::to_string(static_cast<int>(r));
}

}  // namespace

double true_r_min_bits(const Problem& problem, const std::vector<Eigen::Vector3d>& q_world_m,
                       const std::vector<int>& served_gn) {
  const Eigen::Index k_count = static_cast<Eigen::Index>(problem.gn_world_m.size());
  Eigen::VectorXd bits = Eigen::VectorXd::Zero(k_count);
  for (std::size_t n = 0; n < q_world_m.size(); ++n) {
    const int k = served_gn[n];
    if (k < 0) continue;
    // The plan's priced link (with planner.attitude_aware, at the steady tilt).
    bits[k] += planned_link(problem, static_cast<std::size_t>(k), q_world_m, n).rate_bps *
               problem.power.slot_s;
  }
  return k_count > 0 ? bits.minCoeff() : 0.0;
}

std::string trajectory_violation(const Problem& problem,
                                 const std::vector<Eigen::Vector3d>& q_world_m,
                                 const std::vector<int>& served_gn) {
  // The limits every flown plan is held to (check_plan), so a step the SCA accepts is a plan the
  // flight accepts. The acceleration rows matter here: SLSQP can stop (evaluation limit,
  // round-off) at a point outside them, and a step accepted there is flown late.
  Plan plan;
  plan.slot_s = problem.power.slot_s;
  plan.position_m = q_world_m;
  plan.served_gn = served_gn;
  const std::vector<PlanViolation> v = check_plan(problem, plan, 1);
  return v.empty() ? std::string() : v.front().message;
}

ScaResult sca_trajectory(const Problem& problem, const std::vector<Eigen::Vector3d>& q_init,
                         const std::vector<int>& served_gn, int max_steps,
                         const ScaOptions& options) {
  if (served_gn.size() != q_init.size())
    throw PlanError("SCA: schedule and trajectory differ in N");
  const std::string why = trajectory_violation(problem, q_init, served_gn);
  if (!why.empty()) throw PlanError("SCA: the initial trajectory is infeasible (" + why + ")");
  ScaResult res;
  res.position_m = q_init;
  res.r_min_bits = true_r_min_bits(problem, q_init, served_gn);
  res.termination = "iteration limit";
  // Trust region per control point and axis: a small region keeps the rows that can bind
  // (and so the cost of a step) small; it doubles while full steps reach its edge and
  // shrinks when the true models reject or shorten a step.
  const double rho_max_m = options.trust_region_m * detail::kTrustRegionGrowth;
  const double rho_min_m = options.trust_region_m / 256.0;
  double rho_m = options.trust_region_m;
  for (int step = 0; step < max_steps; ++step) {
    const auto t0 = std::chrono::steady_clock::now();
    ScaOptions step_options = options;
    step_options.trust_region_m = rho_m;
    // Alternate steps shift the knots by half an interval: slots that sat at a knot (and
    // moved alone) now sit between two, so a few steps reach shapes of twice the resolution.
    const detail::ScaSubproblem sub(problem, res.position_m, served_gn, step_options,
                                    step % 2 == 0 ? 0.0 : 0.5);
    std::vector<double> x = sub.start(), lo, hi;
    sub.bounds(lo, hi);
    const unsigned nv = static_cast<unsigned>(sub.dimension());
    NloptPtr opt(nlopt_create(NLOPT_LD_SLSQP, nv));
    if (!opt) throw std::runtime_error("nlopt_create failed");
    CallbackContext ctx;
    ctx.sub = &sub;
    ctx.opt = opt.get();
    nlopt_set_lower_bounds(opt.get(), lo.data());
    nlopt_set_upper_bounds(opt.get(), hi.data());
    nlopt_set_min_objective(opt.get(), objective_cb, &ctx);
    const std::vector<double> tol(static_cast<std::size_t>(sub.constraint_count()), 1e-9);
    nlopt_add_inequality_mconstraint(opt.get(), static_cast<unsigned>(sub.constraint_count()),
                                     constraints_cb, &ctx, tol.data());
    // No ftol: SLSQP reports FTOL_REACHED at points that still violate the energy row by
    // ~1 % when the start sits on it (battery-exact benchmarks); xtol ends it feasible.
    nlopt_set_xtol_rel(opt.get(), 1e-6);
    nlopt_set_maxeval(opt.get(), options.max_evaluations);
    double f = 0.0;
    const nlopt_result rc = nlopt_optimize(opt.get(), x.data(), &f);
    if (ctx.error) std::rethrow_exception(ctx.error);

    ScaStepReport rep;
    rep.r_min_before_bits = res.r_min_bits;
    rep.r_min_after_bits = res.r_min_bits;
    rep.surrogate_bits = -f * 1e6;
    rep.evaluations = ctx.evaluations;
    rep.solver_result = result_name(rc);
    // Accept the longest of 1, 1/2, ..., 1/64 of the move that is feasible on the true
    // models and does not lower the true r_min.
    bool accepted = false;
    if (rc > 0 || rc == NLOPT_ROUNDOFF_LIMITED || rc == NLOPT_MAXEVAL_REACHED) {
      for (double frac = 1.0; frac >= 1.0 / 64.0; frac *= 0.5) {
        std::vector<Eigen::Vector3d> q = sub.positions(x.data(), frac);
        if (!trajectory_violation(problem, q, served_gn).empty()) continue;
        const double r = true_r_min_bits(problem, q, served_gn);
        if (r >= res.r_min_bits) {
          rep.step_fraction = frac;
          rep.r_min_after_bits = r;
          res.position_m = std::move(q);
          accepted = true;
          break;
        }
      }
    }
    rep.trust_region_m = rho_m;
    rep.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res.trace.push_back(rep);
    if (!accepted) {
      rho_m *= 0.25;
      if (rho_m < rho_min_m) {
        res.termination = "no improving step";
        break;
      }
      continue;
    }
    ++res.steps;
    const double gain = rep.r_min_after_bits - res.r_min_bits;
    res.r_min_bits = rep.r_min_after_bits;
    // Did the move reach the trust region's edge? Then a larger region may gain more.
    double reach = 0.0;
    for (int i = 0; i + 1 < sub.dimension(); ++i) {
      reach = std::max(reach, std::abs(x[static_cast<std::size_t>(i)]) * problem.area_side_m);
    }
    const bool at_edge = reach >= 0.9 * rho_m;
    if (rep.step_fraction < 1.0) {
      rho_m = std::max(rho_m * rep.step_fraction, rho_min_m);
    } else if (at_edge) {
      rho_m = std::min(2.0 * rho_m, rho_max_m);
    }
    if (!(gain > options.tolerance * std::max(res.r_min_bits, 1.0)) && !at_edge) {
      res.termination = "converged";
      break;
    }
  }
  return res;
}

}  // namespace skyrelay::planner
