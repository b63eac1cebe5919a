# Test scenario: the vehicle 9 m from the docking component (the near field, where FLS-FLC
# fuses), level with it, clear calm water.
name: approach (tests)
seed: 6
duration: 600
vehicle:
  start: {north: -9.0, east: 1.0, depth: 2.5, yaw_deg: 0.0}
dock: {north: 0.0, east: 0.0, component_depth: 2.5}
waves: {hs: 0.0}
current: {north: 0.0, east: 0.0}
water: {attenuation: 0.1, backscatter: 0.0}
light: {ambient: 0.5, sun_glints: 0}
