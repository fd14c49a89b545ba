uav: &u
  mass_kg: 4
  battery_wh: !!float 10
render: {enabled: no, camera: top, width_px: 320, height_px: 240, video: none}
seed: 0x10
