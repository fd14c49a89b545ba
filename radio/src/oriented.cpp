#include "skyrelay/radio/oriented.hpp"

#include <algorithm>
#include <cmath>

#include "skyrelay/common/units.hpp"

namespace skyrelay::radio {
namespace {

// |sin(N psi / 2) / (N sin(psi / 2))|^2, the normalised power of N equal phasors with a
// progressive phase psi (1 at psi = 0 mod 2 pi).
double dirichlet_power(int n, double psi) {
  const double half = 0.5 * psi;
  const double den = n * std::sin(half);
  if (std::abs(den) < 1e-12 * n) return 1.0;  // a grating lobe or exact alignment
  const double r = std::sin(n * half) / den;
  return r * r;
}

// Unit-mean |h|^2 of Rician fading with factor K (K = 0: Rayleigh). Two uniforms.
double rician_power(double k, Rng& rng) {
  const double u1 = rng.uniform();
  const double u2 = rng.uniform();
  const double radius = std::sqrt(-2.0 * std::log(1.0 - u1));  // 1 - u1 in (0, 1]
  const double x = radius * std::cos(2.0 * kPi * u2);
  const double y = radius * std::sin(2.0 * kPi * u2);
  const double los = std::sqrt(k / (k + 1.0));
  const double s = std::sqrt(0.5 / (k + 1.0));
  const double re = los + s * x;
  const double im = s * y;
  return re * re + im * im;
}

double elevation_rad(const Eigen::Vector3d& low, const Eigen::Vector3d& high) {
  const Eigen::Vector3d d = high - low;
  const double n = d.norm();
  return n > 0.0 ? std::asin(std::clamp(d.z() / n, -1.0, 1.0)) : 0.5 * kPi;
}

// One hop: LoS with P_LoS, then excess loss and fading. Three uniforms.
double hop_gain(const OrientedModel& m, double elevation, Rng& rng, bool& los) {
  const A2gParams a = a2g_params(m.a2g.environment);
  los = rng.uniform() < los_probability(m.a2g.environment, elevation);
  const double excess = db_to_linear(-(los ? a.eta_los_db : a.eta_nlos_db));
  return excess * rician_power(los ? m.a2g.rician_k : 0.0, rng);
}

Eigen::Vector3d unit(const Eigen::Vector3d& v) {
  const double n = v.norm();
  return n > 0.0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::UnitZ();
}

}  // namespace

A2gParams a2g_params(A2gEnvironment e) {
  switch (e) {
    case A2gEnvironment::suburban:
      return {4.88, 0.43, 0.1, 21.0};
    case A2gEnvironment::urban:
      return {9.61, 0.16, 1.0, 20.0};
    case A2gEnvironment::dense_urban:
      return {12.08, 0.11, 1.6, 23.0};
    case A2gEnvironment::highrise_urban:
      return {27.23, 0.08, 2.3, 34.0};
  }
  throw std::invalid_argument("radio: unknown air-to-ground environment");
}

double los_probability(A2gEnvironment e, double elevation_rad) {
  const A2gParams p = a2g_params(e);
  const double theta_deg = elevation_rad * 180.0 / kPi;
  return 1.0 / (1.0 + p.a * std::exp(-p.b * (theta_deg - p.a)));
}

HopGains draw_hop_gains(const OrientedModel& m, const Eigen::Vector3d& p_gn_world,
                        const Eigen::Vector3d& p_uav_world, const Eigen::Vector3d& p_bs_world,
                        Rng& rng) {
  HopGains g;
  if (m.channel == Channel::free_space) return g;
  g.hop1 = hop_gain(m, elevation_rad(p_gn_world, p_uav_world), rng, g.los1);
  g.hop2 = hop_gain(m, elevation_rad(p_bs_world, p_uav_world), rng, g.los2);
  return g;
}

double element_pattern_gain(double q) {
  return 2.0 * (q + 1.0);
}

double array_factor_power(const RisArray& ris, double wavelength_m,
                          const Eigen::Vector3d& sum_now_panel,
                          const Eigen::Vector3d& sum_aligned_panel) {
  // Element (c, r) at (c d, r d): its residual phase is -k d (c s_x + r s_y).
  const double k = 2.0 * kPi / wavelength_m;
  const Eigen::Vector3d s = sum_now_panel - sum_aligned_panel;
  return dirichlet_power(ris.columns, k * ris.spacing_m * s.x()) *
         dirichlet_power(ris.rows, k * ris.spacing_m * s.y());
}

LinkSample evaluate_oriented(const LinkModel& link, const OrientedModel& om,
                             const Eigen::Vector3d& p_gn_world, const Pose& flown,
                             const Eigen::Vector3d& p_bs_world, const Pose& aligned,
                             const HopGains& hops, OrientedDetail* detail) {
  const Eigen::Vector3d& p_uav = flown.p_world_m;
  const double d1 = (p_uav - p_gn_world).norm();
  const double d2 = (p_bs_world - p_uav).norm();
  OrientedDetail od;
  od.hops = hops;
  LinkSample out;
  if (link.payload == Payload::ris) {
    double orientation = 1.0;
    if (om.attitude_aware) {
      const Eigen::Matrix3d R_world_panel = flown.R_world_body * om.ris.R_body_panel;
      const Eigen::Vector3d a = R_world_panel.transpose() * unit(p_gn_world - p_uav);
      const Eigen::Vector3d b = R_world_panel.transpose() * unit(p_bs_world - p_uav);
      od.theta_in_rad = std::acos(std::clamp(a.z(), -1.0, 1.0));
      od.theta_out_rad = std::acos(std::clamp(b.z(), -1.0, 1.0));
      od.gain_in = cos_q_pattern(a.z(), om.ris.pattern_q);
      od.gain_out = cos_q_pattern(b.z(), om.ris.pattern_q);
      if (om.ris.phase_tracking == PhaseTracking::slot) {
        const Eigen::Matrix3d R0 = aligned.R_world_body * om.ris.R_body_panel;
        const Eigen::Vector3d a0 = R0.transpose() * unit(p_gn_world - aligned.p_world_m);
        const Eigen::Vector3d b0 = R0.transpose() * unit(p_bs_world - aligned.p_world_m);
        od.array_factor = array_factor_power(om.ris, link.params.wavelength_m, a + b, a0 + b0);
      }
      orientation = om.ris.element_gain * od.gain_in * od.gain_out * od.array_factor;
    }
    out.snr = ris_snr(link.params, link.ris, d1, d2) * orientation * hops.hop1 * hops.hop2;
    out.gamma1 = out.gamma2 = out.snr;
  } else {
    double g_rx = 1.0, g_tx = 1.0;
    if (om.attitude_aware) {
      const Eigen::Vector3d boresight_world = flown.R_world_body * om.fdr.boresight_body;
      const double c_in = boresight_world.dot(unit(p_gn_world - p_uav));
      const double c_out = boresight_world.dot(unit(p_bs_world - p_uav));
      od.theta_in_rad = std::acos(std::clamp(c_in, -1.0, 1.0));
      od.theta_out_rad = std::acos(std::clamp(c_out, -1.0, 1.0));
      if (om.fdr.pattern == AntennaPattern::cos_q) {
        const double g = element_pattern_gain(om.fdr.pattern_q);
        od.gain_in = g * cos_q_pattern(c_in, om.fdr.pattern_q);
        od.gain_out = g * cos_q_pattern(c_out, om.fdr.pattern_q);
      }
      g_rx = od.gain_in;
      g_tx = od.gain_out;
    }
    g_rx *= hops.hop1;
    g_tx *= hops.hop2;
    out.relay_power_w =
        fdr_optimal_relay_power_w(link.params, link.fdr, d1, d2, g_rx, g_tx);
    out.gamma1 = fdr_gamma1(link.params, link.fdr, d1, out.relay_power_w, g_rx);
    out.gamma2 = fdr_gamma2(link.params, link.fdr, d2, out.relay_power_w, g_tx);
    out.snr = std::min(out.gamma1, out.gamma2);
  }
  out.rate_bps = rate_bps(link.params, out.snr);
  if (detail) *detail = od;
  return out;
}

Eigen::Matrix3d rotation_rpy(double roll_rad, double pitch_rad, double yaw_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace skyrelay::radio
