# Paper §5.1 (software-in-the-loop): the vehicle 50 m in front of the dock at 3 m
# depth, the docking component at 2.5 m, clear calm water, a support vessel nearby.
# Every key, its unit and range: `dockline scenario keys` (and components/sim/README.md).
name: default (paper 5.1, clear and calm)
seed: 1
duration: 300            # [s]
vehicle:
  start: {north: -50.0, east: 0.0, depth: 3.0, yaw_deg: 0.0}
dock:
  north: 0.0
  east: 0.0
  yaw_deg: 0.0
  component_depth: 2.5   # [m]
  cable_length: 10.0     # [m]
current: {north: 0.05, east: 0.02, turbulence: 0.01}   # [m/s]
waves: {hs: 0.2, tp: 5.0, direction_deg: 30.0}         # [m], [s], [deg]
water:
  attenuation: 0.10      # [1/m] clear
  backscatter: 0.02
  seabed_depth: 20.0     # [m]
  sound_speed: 1500.0    # [m/s]
light: {ambient: 0.6, sun_glints: 6}
sonar: {noise: 1.0, stripes: 6, spikes_per_ping: 20, dvl_interference: 0.05}
distractors:
  vessel: {enabled: true, position: [12.0, 18.0], length: 12.0, beam: 4.0, draft: 1.5}
  floaters: [20.0, -15.0]
# What the operator tells the vehicle of the dock, off the truth (errors drawn from the seed).
operator: {dock_sigma_h: 5.0, depth_sigma: 0.3}   # [m] std: each horizontal axis, depth
