# skyrelay default scenario: the paper's Fig. 5 setting (Tyrovolas et al., IEEE IoT-J 2024).
#
#   UAV-mounted full-duplex relay (payload.type: fdr) with 12 antennas (payload.antennas),
#   10 GNs placed uniformly at random over a 750 m x 750 m area (ground_nodes.count,
#   area.side_m), a 45 Wh battery (uav.battery_wh), noise power -84 dBm.
#
# Only what differs from the built-in defaults (the paper's Tables I-II) is written here:
# the FDR payload, its 12 antennas, the 10 GNs, L = 750 m and 45 Wh are built-in defaults
# already. The one difference is the noise: Fig. 5's caption says "-114 dB", read as dBW
# (= -84 dBm, see docs/MODEL.md), where the built-in default is -114 dBm (Figs. 3-4).
#
# Fig. 5 compares Algorithm 1 with the circle, rhombus and spiral benchmarks; pick one with
# e.g. --set planner.algorithm=alg1 (the built-in default is hover: on this layout two GNs are
# out of the hovering relay's reach, so hover's r_min is 0; Algorithm 1 flies to them).
#
# The run ends with a sped-up video of the flight (render: below; 10 flight seconds per video
# second): OUT/flight.mp4 and its frames in OUT/frames/. --set render.enabled=false skips it.

seed: 1

radio:
  noise_power_dbm: -84

render:
  enabled: true
  width_px: 960
  height_px: 540
