# skyrelay default scenario: the paper's Fig. 5 setting (Tyrovolas et al., IEEE IoT-J 2024).
#
#   UAV-mounted full-duplex relay (payload.type: fdr) with 12 antennas (payload.antennas),
#   10 GNs placed uniformly at random over a 750 m x 750 m area (ground_nodes.count,
#   area.side_m), a 45 Wh battery (uav.battery_wh), noise power -84 dBm (radio.noise_power_dbm:
#   Fig. 5's caption says "-114 dB", read as dBW, see docs/MODEL.md), seed 1.
#
# There is one set of defaults: every key not written in a scenario file has the value it has
# here, and this file writes no key, because the built-in defaults *are* this scenario. Every
# scenario file inherits exactly what `skyrelay scenario show` prints for it, and
# `skyrelay scenario show FILE --diff` prints only what FILE (and --set) changed.
#
# The default plans with Algorithm 1 (planner.algorithm: alg1): on this layout two GNs are out
# of a hovering relay's reach, so hovering would serve no one's minimum (r_min = 0). Fig. 5
# compares it with the circle, rhombus and spiral benchmarks: --set planner.algorithm=circle.
#
# The run ends with a sped-up video of the flight (render.enabled: true, 960 x 540, 10 flight
# seconds per video second): OUT/flight.mp4. --set render.enabled=false skips it.
