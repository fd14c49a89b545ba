#pragma once
// A small hand-made scene for renderer tests: 4 GNs in all three states, a served link,
// a square planned path and a partly flown one.

#include <cmath>

#include "skyrelay/render/scene.hpp"

namespace skyrelay::render::testing {

inline Scene synthetic_scene() {
  Scene s;
  s.area_side_m = 400.0;
  s.bs_position_m = {0.0, 0.0, 15.0};
  const Vec3 gn[4] = {{120, 110, 0}, {-130, 90, 0}, {-100, -120, 0}, {140, -100, 0}};
  const GnState st[4] = {GnState::served, GnState::waiting, GnState::outage, GnState::waiting};
  for (int i = 0; i < 4; ++i) {
    GroundNode g;
    g.position_m = gn[i];
    g.state = st[i];
    g.target_bits = 10e6;
    g.delivered_bits = 2.5e6 * i;
    s.gns.push_back(g);
  }
  s.uav.position_m = {60.0, 40.0, 100.0};
  s.uav.heading_rad = 0.6;
  s.uav.payload = PayloadKind::fdr;
  s.uav.fdr_antennas = 12;
  s.uav.fdr_antenna_spacing_m = 0.0625;
  s.uav.hover_thrust_n = 8.0;
  s.uav.thrust_n = {8.0, 8.5, 7.5, 8.0};
  s.uav.rotor_angle_rad = {0.1, 0.9, 1.7, 2.5};
  s.planned_path_m = {
      {-80, -80, 100}, {80, -80, 100}, {80, 80, 100}, {-80, 80, 100}, {-80, -80, 100}};
  s.flown_path_m = {{-80, -80, 100}, {80, -80, 100}, {60, 40, 100}};
  s.link = {true, 0, 12.0};
  s.snr_threshold_db = 0.0;
  s.snr_scale_min_db = -10.0;
  s.snr_scale_max_db = 30.0;
  s.overlay.title = "FDR, 12 antennas \u00b7 test";
  s.overlay.time_s = 42.0;
  s.overlay.duration_s = 100.0;
  s.overlay.slot = 41;
  s.overlay.slots = 100;
  s.overlay.served_gn = 0;
  s.overlay.snr_db = 12.0;
  s.overlay.rate_bps = 4.1e6;
  s.overlay.delivered_bits = 15e6;
  s.overlay.min_delivered_bits = 0.0;
  s.overlay.battery_fraction = 0.58;
  s.overlay.energy_flown_j = 60e3;
  s.overlay.energy_model_j = 59.5e3;
  return s;
}

}  // namespace skyrelay::render::testing
