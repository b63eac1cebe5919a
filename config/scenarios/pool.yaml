# Paper §5.2: outdoor seawater pool, 9 x 3 x 2.8 m, docking component at 1.5 m.
# The platform's echo is hard to tell from the walls (as the paper found).
name: pool (paper 5.2)
seed: 2
duration: 120
vehicle:
  start: {north: -3.5, east: 0.0, depth: 1.5, yaw_deg: 0.0}
dock: {north: 2.0, east: 0.0, component_depth: 1.5, cable_length: 10.0}
current: {north: 0.0, east: 0.0, turbulence: 0.0}
waves: {hs: 0.0, tp: 4.0}
water: {attenuation: 0.25, backscatter: 0.05, sound_speed: 1520.0}
light: {ambient: 0.8, sun_glints: 10}
sonar: {noise: 1.5, stripes: 8, spikes_per_ping: 30, dvl_interference: 0.1}
distractors:
  pool: {enabled: true, length: 9.0, width: 3.0, depth: 2.8, center: [0.0, 0.0]}
