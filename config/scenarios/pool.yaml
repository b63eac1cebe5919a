# Paper §5.2: outdoor seawater pool, 9 x 3 x 2.8 m, docking component at 1.5 m, AUV at 2 m
# (Table 3 row 1). The platform lies across the pool near its north wall; the vehicle
# starts with its tail at the south wall, so the longest approach the pool allows puts
# the sonar 6.2 m from the component: the pool, not the sonar, bounds the FLS figure.
# Calibrated to Table 3 with `dockline eval table3` (README "Table 3").
name: pool (paper 5.2, calibrated to Table 3)
seed: 2
duration: 120
vehicle:
  start: {north: -3.5, east: 0.0, depth: 2.0, yaw_deg: 0.0}
dock:
  north: 3.6
  east: 0.0
  yaw_deg: 90.0
  component_depth: 1.5
  cable_length: 10.0
  led_power: 4.5          # [-] Table 3 pool light row: 3.0-3.5 m at 196 x 136 px (paper 4); the same LEDs as at sea
current: {north: 0.0, east: 0.0, turbulence: 0.0}
waves: {hs: 0.0, tp: 4.0}
operator: {dock_sigma_h: 0.5, depth_sigma: 0.1}   # [m] the pool's dock is placed by hand, known to decimetres
water:
  attenuation: 0.25       # [1/m] (not fitted)
  backscatter: 0.05
  halo: 0.1               # [-] Table 3 pool light row: 0.15 gives 3.0 m, 0.17 and above light the whole pool (6.0 m)
  forward_scatter: 0.003  # [rad] Table 3 pool ArUco row: 2.5 m (paper 3)
  sound_speed: 1520.0
light: {ambient: 0.8, sun_glints: 10}
sonar: {noise: 1.5, stripes: 8, spikes_per_ping: 30, dvl_interference: 0.1}
distractors:
  pool: {enabled: true, length: 9.0, width: 3.0, depth: 2.8, center: [0.0, 0.0]}
