sensor:
  depth_noise: {sigma0_m: 0.0012, quadratic_per_m: 0.0019, z0_m: 0.4}
  min_depth_m: 0.3
  max_depth_m: 6
detector:
  method: organized
