#pragma once
// Radio link models of the paper, Sec. II-B. All quantities are SI and linear
// (W, Hz, m, power ratios); dB/dBm conversions happen only at the edges.
//
// Geometry: positions are in the world frame (x, y on the ground, z up), in m.

#include <Eigen/Core>

namespace skyrelay::radio {

enum class Payload { ris, fdr };

/// Parameters shared by both payloads (Table II).
struct LinkParams {
  double bandwidth_hz = 1e6;          ///< B
  double noise_power_w = 3.98e-15;    ///< sigma^2 = sigma_1^2 = sigma_2^2, W
  double gn_tx_power_w = 1e-3;        ///< P_t, W
  double snr_threshold = 1.0;         ///< gamma_thr, linear (0 dB)
  double wavelength_m = 0.125;        ///< lambda
  double reference_distance_m = 1.0;  ///< d_0
  double path_loss_exponent = 2.0;    ///< n_p
  double gain_tx = 1.0;               ///< G_t, linear
  double gain_rx = 1.0;               ///< G_r, linear

  /// C_0 = (lambda / 4 pi)^2, path loss at the reference distance.
  double reference_gain() const;
};

/// UAV-mounted reflectarray RIS with perfect beam steering.
struct RisParams {
  int elements = 1400;  ///< M
};

/// UAV-mounted full-duplex decode-and-forward relay with MRC/MRT.
struct FdrParams {
  int antennas_rx = 6;              ///< A_r
  int antennas_tx = 6;              ///< A_t
  double relay_max_power_w = 1e-3;  ///< P_max
  double sic = 1e-9;                ///< omega, residual self-interference fraction (linear)
};

/// The whole link: what the UAV carries and the shared parameters.
struct LinkModel {
  Payload payload = Payload::fdr;
  LinkParams params;
  RisParams ris;
  FdrParams fdr;
};

/// Outcome of one link evaluation.
struct LinkSample {
  double snr = 0.0;            ///< end-to-end SNR at the BS (RIS: eq. (6); FDR: eq. (12)), linear
  double gamma1 = 0.0;         ///< FDR first hop, eq. (10); equals snr for the RIS
  double gamma2 = 0.0;         ///< FDR second hop, eq. (11); equals snr for the RIS
  double relay_power_w = 0.0;  ///< P_u, Remark 1 clipped to [0, P_max]; 0 for the RIS
  double rate_bps = 0.0;       ///< eq. (P1) rate: B log2(1 + snr), 0 below the threshold
};

/// Path loss C_0 d_0^n_p / d^n_p of one hop (eq. (3)), linear gain.
double path_gain(const LinkParams& p, double distance_m);

/// RIS receive SNR, eq. (6) (double path loss), with the exponent n_p kept general.
double ris_snr(const LinkParams& p, const RisParams& ris, double d1_m, double d2_m);

/// FDR first-hop SNR gamma_1 at relay power P_u, eq. (10). `rx_pattern_gain` (linear, 1 for the
/// paper's isotropic antennas) weights the receive antennas' gain towards the GN; the
/// self-interference coupling does not depend on it.
double fdr_gamma1(const LinkParams& p, const FdrParams& fdr, double d1_m, double relay_power_w,
                  double rx_pattern_gain = 1.0);
/// FDR second-hop SNR gamma_2 at relay power P_u, eq. (11); `tx_pattern_gain` (linear) weights
/// the transmit antennas' gain towards the BS.
double fdr_gamma2(const LinkParams& p, const FdrParams& fdr, double d2_m, double relay_power_w,
                  double tx_pattern_gain = 1.0);

/// Relay power that equalises gamma_1 and gamma_2 (Remark 1, eq. (13)), clipped to
/// [0, P_max]. Computed in the cancellation-free form 2c / (b + sqrt(b^2 + 4ac)) of the
/// same root, so it stays exact for omega -> 0 and keeps the general exponent n_p.
/// The pattern gains enter as in fdr_gamma1/fdr_gamma2 (hop gains l1, l2 of the derivation).
double fdr_optimal_relay_power_w(const LinkParams& p, const FdrParams& fdr, double d1_m,
                                 double d2_m, double rx_pattern_gain = 1.0,
                                 double tx_pattern_gain = 1.0);

/// Achievable rate of eq. (P1): B log2(1 + snr) if snr >= gamma_thr, else 0 (outage).
double rate_bps(const LinkParams& p, double snr);

/// Evaluates the link GN -> UAV -> BS at the given positions (world frame, m).
LinkSample evaluate(const LinkModel& model, const Eigen::Vector3d& p_gn_world,
                    const Eigen::Vector3d& p_uav_world, const Eigen::Vector3d& p_bs_world);

}  // namespace skyrelay::radio
