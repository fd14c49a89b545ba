#include "skyrelay/radio/link.hpp"

#include <algorithm>
#include <cmath>

#include "skyrelay/common/units.hpp"

namespace skyrelay::radio {

double LinkParams::reference_gain() const {
  const double r = wavelength_m / (4.0 * kPi);
  return r * r;
}

double path_gain(const LinkParams& p, double distance_m) {
  return p.reference_gain() * std::pow(p.reference_distance_m / distance_m, p.path_loss_exponent);
}

double ris_snr(const LinkParams& p, const RisParams& ris, double d1_m, double d2_m) {
  const double m = static_cast<double>(ris.elements);
  const double gamma_t = p.gn_tx_power_w / p.noise_power_w;
  return gamma_t * p.gain_tx * p.gain_rx * path_gain(p, d1_m) * path_gain(p, d2_m) * m * m;
}

double fdr_gamma1(const LinkParams& p, const FdrParams& fdr, double d1_m, double relay_power_w,
                  double rx_pattern_gain) {
  const double interference_w = fdr.antennas_tx * p.gain_rx * relay_power_w * fdr.sic;
  return p.gn_tx_power_w * path_gain(p, d1_m) * p.gain_tx * fdr.antennas_rx * rx_pattern_gain /
         (interference_w + p.noise_power_w);
}

double fdr_gamma2(const LinkParams& p, const FdrParams& fdr, double d2_m, double relay_power_w,
                  double tx_pattern_gain) {
  return fdr.antennas_tx * p.gain_rx * relay_power_w * path_gain(p, d2_m) * tx_pattern_gain /
         p.noise_power_w;
}

double fdr_optimal_relay_power_w(const LinkParams& p, const FdrParams& fdr, double d1_m,
                                 double d2_m, double rx_pattern_gain,
                                 double tx_pattern_gain) {
  // gamma_1 = gamma_2 with x = A_t G_r P_u, l1, l2 the hop gains, s = sigma^2:
  //   P_t l1 G_t A_r / (omega x + s) = x l2 / s
  //   => a x^2 + b x - c = 0, a = omega l2, b = s l2, c = P_t l1 G_t A_r s.
  const double l1 = path_gain(p, d1_m) * rx_pattern_gain;
  const double l2 = path_gain(p, d2_m) * tx_pattern_gain;
  const double s = p.noise_power_w;
  const double a = fdr.sic * l2;
  const double b = s * l2;
  const double c = p.gn_tx_power_w * l1 * p.gain_tx * fdr.antennas_rx * s;
  const double x = 2.0 * c / (b + std::sqrt(b * b + 4.0 * a * c));
  const double pu = x / (fdr.antennas_tx * p.gain_rx);
  return std::clamp(pu, 0.0, fdr.relay_max_power_w);
}

double rate_bps(const LinkParams& p, double snr) {
  if (!(snr >= p.snr_threshold)) return 0.0;
  return p.bandwidth_hz * std::log2(1.0 + snr);
}

LinkSample evaluate(const LinkModel& model, const Eigen::Vector3d& p_gn_world,
                    const Eigen::Vector3d& p_uav_world, const Eigen::Vector3d& p_bs_world) {
  const double d1 = (p_uav_world - p_gn_world).norm();
  const double d2 = (p_bs_world - p_uav_world).norm();
  LinkSample out;
  if (model.payload == Payload::ris) {
    out.snr = ris_snr(model.params, model.ris, d1, d2);
    out.gamma1 = out.gamma2 = out.snr;
  } else {
    out.relay_power_w = fdr_optimal_relay_power_w(model.params, model.fdr, d1, d2);
    out.gamma1 = fdr_gamma1(model.params, model.fdr, d1, out.relay_power_w);
    out.gamma2 = fdr_gamma2(model.params, model.fdr, d2, out.relay_power_w);
    out.snr = std::min(out.gamma1, out.gamma2);
  }
  out.rate_bps = rate_bps(model.params, out.snr);
  return out;
}

}  // namespace skyrelay::radio
