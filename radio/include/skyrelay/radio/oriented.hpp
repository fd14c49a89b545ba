#pragma once
// Links from the flown pose (radio v2). The paper's eq. (6) assumes a RIS whose elements see
// the GN and the BS at boresight and whose phases are aligned to the true geometry; its FDR has
// isotropic antennas, and both hops are free space. This header drops those assumptions one by
// one, on top of the paper's equations in link.hpp (which it calls, never restates):
//
//   RIS (Tang et al., "Wireless communications with reconfigurable intelligent surface: path
//   loss modeling and experimental measurement", IEEE TWC 2021, eq. (7) in the far field):
//     gamma = gamma_eq6 * G_e * F(theta_in) * F(theta_out) * |AF|^2 / M^2 * h_1 * h_2
//   with F(theta) = cos^q(theta) for theta < pi/2, else 0 (the element power pattern, F(0) = 1),
//   G_e the element gain (lossless: 2 (q + 1), element_pattern_gain()), theta_in / theta_out the
//   angles of the GN and the BS from the panel normal in the panel frame, AF the array factor of
//   the rows x columns grid whose phases were aligned to the geometry of `aligned` (the plan's
//   nominal pose, once per slot, or the flown pose itself: |AF| = M), and h_1, h_2 the hop power
//   gains of the channel (1 in free space).
//   FDR: eqs. (10)-(12) and Remark 1 with the relay's receive antennas weighted by their pattern
//   gain towards the GN and the transmit antennas by theirs towards the BS.
//
// Frames: world z up; body as physics defines it (x forward, y left, z up), given as the
// rotation R_world_body (v_world = R_world_body v_body); the panel frame has its z axis along
// the panel normal (the side it reflects from) and its elements in its x-y plane,
// R_body_panel. Angles in rad, powers linear, positions in m. radio knows nothing of physics:
// the caller passes the pose.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "skyrelay/common/names.hpp"
#include "skyrelay/common/rng.hpp"
#include "skyrelay/radio/link.hpp"

namespace skyrelay::radio {

/// When the RIS phases are (re)computed: once per slot for that slot's GN and BS at the plan's
/// nominal pose (the paper's assumption), or at every step for the flown pose.
enum class PhaseTracking { slot, step };
/// Hop model: free space (the paper's, gain 1) or Al-Hourani's probabilistic line of sight
/// with Rician fading (air_to_ground).
enum class Channel { free_space, air_to_ground };
/// FDR antenna power pattern: isotropic (gain 1) or patch-like cos^q, fixed in the body frame.
enum class AntennaPattern { isotropic, cos_q };
/// Al-Hourani et al., "Optimal LAP altitude for maximum coverage", IEEE WCL 2014, Table I.
enum class A2gEnvironment { suburban, urban, dense_urban, highrise_urban };

/// The one name table of each choice (scenario keys, logs, messages).
inline constexpr NameTable<PhaseTracking, 2> kPhaseTrackingNames{
    {{"slot", PhaseTracking::slot}, {"step", PhaseTracking::step}}};
inline constexpr NameTable<Channel, 2> kChannelNames{
    {{"free_space", Channel::free_space}, {"air_to_ground", Channel::air_to_ground}}};
inline constexpr NameTable<AntennaPattern, 2> kAntennaPatternNames{
    {{"isotropic", AntennaPattern::isotropic}, {"cos_q", AntennaPattern::cos_q}}};
inline constexpr NameTable<A2gEnvironment, 4> kA2gEnvironmentNames{
    {{"suburban", A2gEnvironment::suburban},
     {"urban", A2gEnvironment::urban},
     {"dense_urban", A2gEnvironment::dense_urban},
     {"highrise_urban", A2gEnvironment::highrise_urban}}};

using skyrelay::name_of;  // the tables' look-ups (common/names.hpp)
using skyrelay::value_of;

/// Where the UAV is and how it is turned.
struct Pose {
  Eigen::Vector3d p_world_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_world_body = Eigen::Matrix3d::Identity();
};

/// The RIS as a planar array: rows * columns must equal RisParams::elements (M of eq. (6));
/// element (c, r) sits at ((c - (columns - 1) / 2) d, (r - (rows - 1) / 2) d, 0) in the panel
/// frame.
struct RisArray {
  int rows = 35;              ///< along panel y
  int columns = 40;           ///< along panel x
  double spacing_m = 0.0125;  ///< element pitch (lambda/10 of Table I)
  double pattern_q = 3.0;     ///< q of the element power pattern cos^q (Tang et al.: 3)
  double element_gain = 8.0;  ///< G_e, linear (lossless: 2 (q + 1))
  /// Panel in the body frame; default: rotated by pi about body x, so the panel faces down.
  Eigen::Matrix3d R_body_panel = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  PhaseTracking phase_tracking = PhaseTracking::slot;
};

/// The FDR's antennas: one pattern for all, its boresight fixed in the body frame.
struct FdrAntennas {
  AntennaPattern pattern = AntennaPattern::isotropic;
  double pattern_q = 1.0;                          ///< q of cos^q (cos_q only)
  Eigen::Vector3d boresight_body{0.0, 0.0, -1.0};  ///< unit vector; default: down
};

/// Al-Hourani's sigmoid P_LoS(theta) = 1 / (1 + a exp(-b (theta_deg - a))) and mean excess
/// path losses, plus Rician small-scale fading with K in line of sight (Rayleigh, K = 0, out
/// of it). Hop gains are drawn once per slot (block fading over the TDMA slot).
struct AirToGround {
  A2gEnvironment environment = A2gEnvironment::urban;
  double rician_k = 10.0;  ///< K factor in line of sight, linear
};

/// Everything radio v2 adds to a LinkModel. Immutable per run.
struct OrientedModel {
  bool attitude_aware = false;  ///< false: ideal orientation (eq. (6), isotropic FDR)
  Channel channel = Channel::free_space;
  RisArray ris;
  FdrAntennas fdr;
  AirToGround a2g;
};

/// Al-Hourani et al. 2014 parameters of one environment.
struct A2gParams {
  double a = 0.0, b = 0.0;   ///< sigmoid fit, with the elevation in degrees
  double eta_los_db = 0.0;   ///< mean excess loss in line of sight, dB
  double eta_nlos_db = 0.0;  ///< mean excess loss out of it, dB
};
A2gParams a2g_params(A2gEnvironment e);
/// P_LoS at an elevation angle (rad, 0 = horizon, pi/2 = overhead).
double los_probability(A2gEnvironment e, double elevation_rad);

/// Power gains of the two hops (GN -> UAV, UAV -> BS) for one block; 1 in free space.
struct HopGains {
  double hop1 = 1.0, hop2 = 1.0;
  bool los1 = true, los2 = true;
};
/// Draws both hops' gains: line of sight with P_LoS(elevation), then the excess loss of that
/// state times |h|^2 of unit-mean Rician fading (K in line of sight, 0 out of it). Uses `rng`
/// only for air_to_ground (a fixed number of draws per call: 6).
HopGains draw_hop_gains(const OrientedModel& m, const Eigen::Vector3d& p_gn_world,
                        const Eigen::Vector3d& p_uav_world, const Eigen::Vector3d& p_bs_world,
                        Rng& rng);

/// Element (or antenna) power pattern cos^q(theta) for theta in [0, pi/2), else 0, from
/// cos(theta). Templated on the scalar for derivative-carrying types.
template <class T>
T cos_q_pattern(const T& cos_theta, double q) {
  using std::pow;
  return cos_theta > T(0) ? T(pow(cos_theta, q)) : T(0);
}
/// The lossless gain of the cos^q pattern: G = 4 pi / integral of cos^q over the front
/// hemisphere = 2 (q + 1).
double element_pattern_gain(double q);

/// |AF|^2 / M^2 of a uniform rows x columns grid whose phases were set for the directions
/// (a0 + b0) and that now sees (a + b), directions as unit vectors in the panel frame: the
/// product of two Dirichlet kernels of psi = k d (s_x, s_y), s = (a + b) - (a0 + b0).
double array_factor_power(const RisArray& ris, double wavelength_m,
                          const Eigen::Vector3d& sum_now_panel,
                          const Eigen::Vector3d& sum_aligned_panel);

/// What the flown pose did to one link evaluation (logged per step).
struct OrientedDetail {
  double theta_in_rad = 0.0;   ///< RIS: GN from the panel normal; FDR: GN from rx boresight
  double theta_out_rad = 0.0;  ///< RIS: BS from the panel normal; FDR: BS from tx boresight
  double gain_in = 1.0;        ///< pattern gain towards the GN (RIS: F; FDR: G F), linear
  double gain_out = 1.0;       ///< pattern gain towards the BS, linear
  double array_factor = 1.0;   ///< RIS |AF|^2 / M^2 (1 when aligned to this pose; FDR: 1)
  HopGains hops;
};

/// Evaluates GN -> UAV -> BS from the flown pose. `aligned` is the pose the RIS phases were
/// computed for (ignored when phase_tracking is step, or for the FDR). With attitude_aware
/// false the pose's rotation is ignored (ideal orientation: eq. (6) and the isotropic FDR),
/// and only the channel's hop gains apply. With attitude_aware false and `hops` all 1 the
/// result equals radio::evaluate().
LinkSample evaluate_oriented(const LinkModel& link, const OrientedModel& om,
                             const Eigen::Vector3d& p_gn_world, const Pose& flown,
                             const Eigen::Vector3d& p_bs_world, const Pose& aligned,
                             const HopGains& hops, OrientedDetail* detail = nullptr);

/// Rotation from roll, pitch, yaw (rad; R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Matrix3d rotation_rpy(double roll_rad, double pitch_rad, double yaw_rad);

}  // namespace skyrelay::radio
