#pragma once
// What one rendered frame shows: pure data, no GL, no HDF5, no cosim. cosim::Replay fills
// it from a run log; render::Renderer draws it. World frame: x, y on the ground, z up,
// metres; the area is [-side/2, side/2]^2 centred on the origin.

#include <array>
#include <string>
#include <vector>

namespace skyrelay::render {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

/// What a ground node is doing at this instant.
enum class GnState {
  waiting,  ///< not scheduled in this slot
  served,   ///< scheduled, SNR at or above the threshold: its bits flow
  outage,   ///< scheduled, but the SNR is below the threshold: rate 0
};

enum class PayloadKind { none, ris, fdr };

struct GroundNode {
  Vec3 position_m;
  GnState state = GnState::waiting;
  double delivered_bits = 0.0;  ///< delivered so far
  double target_bits = 0.0;     ///< the GN's bits at the end of the flight (ring full = done)
};

struct Uav {
  Vec3 position_m;
  std::array<double, 4> attitude_wxyz{1.0, 0.0, 0.0, 0.0};  ///< q_world_body (level: identity)
  double heading_rad = 0.0;  ///< direction of travel (from +x, counter-clockwise); chase camera
  double frame_diagonal_m = 0.65;  ///< motor-to-motor distance
  /// Rotor blade angles (drawn) and thrusts (colour of the rotor disc), motors 0..3 at body
  /// +x, +y, -x, -y. The angles already carry the spin rate (see cosim::SceneOptions).
  std::array<double, 4> rotor_angle_rad{};
  std::array<double, 4> thrust_n{};
  double hover_thrust_n = 0.0;  ///< per motor; thrust_n / hover_thrust_n = 1 when hovering
  PayloadKind payload = PayloadKind::none;
  int ris_elements = 0;                ///< M: panel of ceil(sqrt(M))^2 elements
  double ris_element_side_m = 0.0;     ///< lambda / 10
  int fdr_antennas = 0;                ///< A_n: half transmit, half receive
  double fdr_antenna_spacing_m = 0.0;  ///< lambda / 2
};

/// The link of the served GN: GN -> UAV -> BS.
struct Link {
  bool active = false;
  int gn = -1;
  double snr_db = 0.0;
};

/// Numbers written in the overlay panel. NaN hides a value.
struct Overlay {
  std::string title;  ///< e.g. "FDR (12 antennas), hover plan"
  double time_s = 0.0;
  double duration_s = 0.0;
  int slot = 0;  ///< 0-based slot index
  int slots = 0;
  int served_gn = -1;  ///< -1 = idle
  double snr_db = 0.0;
  double rate_bps = 0.0;
  double delivered_bits = 0.0;      ///< all GNs, so far
  double min_delivered_bits = 0.0;  ///< the worst GN so far (the objective of (P1))
  double battery_fraction = 1.0;    ///< remaining / capacity, in [0, 1]
  double energy_flown_j = 0.0;      ///< drawn by the flight (physics or playback)
  double energy_model_j = 0.0;      ///< the plan's power model, eq. (14), up to the same time
};

struct Scene {
  double area_side_m = 750.0;
  Vec3 bs_position_m{0.0, 0.0, 15.0};  ///< antenna top; the tower stands on the ground below
  std::vector<GroundNode> gns;
  Uav uav;
  std::vector<Vec3> planned_path_m;  ///< the plan's waypoints, in order
  std::vector<Vec3> flown_path_m;    ///< flown positions so far, ending at the UAV
  Link link;
  double snr_threshold_db = 0.0;
  double snr_scale_min_db = -10.0;  ///< colour scale of the link (legend)
  double snr_scale_max_db = 30.0;
  Overlay overlay;
};

/// Colour of an SNR on the legend's scale: red (low) through amber to green (high), RGB in
/// [0, 1]. The same function colours the link and the legend, so they cannot disagree.
std::array<float, 3> snr_colour(double snr_db, double min_db, double max_db);

/// Marker colours of the GN states (RGB in [0, 1]).
std::array<float, 3> gn_state_colour(GnState state);

}  // namespace skyrelay::render
