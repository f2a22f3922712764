perturbations:
  speed_scale: [2, 1]
  lateral_offset: [0]
  yaw_offset_deg: [-500, 500]
  range_sigma: x
