# Test scenario: a short docking mission. The vehicle starts 10 m in front of the dock
# at the approach depth, in clear water with a light current and small waves, so the
# whole sequence (FLS, camera, ArUco, handshake, EM terminal phase, latch, lift) runs
# in about two simulated minutes.
name: short mission (tests)
seed: 3
duration: 400
vehicle:
  start: {north: -10.0, east: 0.5, depth: 3.0, yaw_deg: 0.0}
dock: {north: 0.0, east: 0.0, component_depth: 2.5}
current: {north: 0.03, east: 0.02, turbulence: 0.005}
waves: {hs: 0.1, tp: 5.0}
water: {attenuation: 0.1, backscatter: 0.02}
light: {ambient: 0.5, sun_glints: 0}
