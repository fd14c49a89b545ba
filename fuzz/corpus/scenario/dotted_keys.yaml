uav.mass_kg: 3.5
uav.battery_wh: 2
area.side_m: 250
physics.engine: kinematic
planner.algorithm: spiral
mission.takeoff_landing: true
